# yaml-language-server: $schema=../../../schemas/network.schema.json
# What networks/NAME.yaml expands to (netsim validate --expand), regenerated when it changes.
# network 'rigid_motion_great_circle' from networks/rigid_motion_great_circle.yaml, expanded: foreach and extends resolved, overrides applied
name: rigid_motion_great_circle
description: Rigid body motion with the alternative axis constraint a . omega = 0, then (4.7).
retina: input
populations:
  records:
    kind: retinotopic
    doc: 3-d flow records, one per track (set by the input schedule).
    fields: [x, y, z, vx, vy, vz, t]
  accel:
    kind: retinotopic
    doc: The last three velocities of each record and the accelerations a1, a2 (4.3).
    fields: [v0x, v0y, v0z, v1x, v1y, v1z, v2x, v2y, v2z, t0, t1, t2, a1x, a1y, a1z, a2x, a2y, a2z, frames,
      valid]
    unit: {function: accelerations}
    sites:
      input: {function: sum}
  accel_late:
    kind: retinotopic
    doc: The accelerations one step later, so that omega_fine sees them with omega's update.
    fields: [a1x, a1y, a1z, a2x, a2y, a2z, valid]
    unit: {function: delay}
    sites:
      input: {function: sum}
  omega:
    kind: parameter
    doc: H(omega_y, omega_z), folded onto omega_x >= 0 (the paper's H(omega_1, omega_2), axes OY, OZ).
    axes:
    - name: omega_y
      range: [-1.0, 1.0]
      bins: 129
    - name: omega_z
      range: [-1.0, 1.0]
      bins: 129
    unit: {function: accumulator, mode: integrate}
    sites:
      votes: {function: sum}
  omega_fine:
    kind: parameter
    doc: The omega space rescaled around its maximum (gnomonic tangent coordinates, ~radians).
    axes:
    - name: d1
      range: [-0.2, 0.2]
      bins: 257
      units: rad
    - name: d2
      range: [-0.2, 0.2]
      bins: 257
      units: rad
    unit: {function: accumulator, mode: integrate}
    sites:
      votes: {function: sum}
  spin:
    kind: parameter
    doc: H(M), M the signed |Omega| of record pairs with omega* known, on a signed-log axis sign(M) (ln|M|
      + 16).
    axes:
    - name: spin
      range: [-17.2, 17.2]
      bins: 34401
      units: signed ln(rad/frame) + 16
    unit: {function: frame_accumulator, every: 7, phase: 3, mode: replace}
    sites:
      votes: {function: sum}
  Tx:
    kind: parameter
    doc: H(|Omega|, v_Tx) of the current frame, |Omega| = M* (1 + u) around the spin maximum M*, rho =
      x - c about the records' centroid c (4.7).
    axes:
    - name: magnitude
      range: [-2.0, 2.0]
      bins: 129
      units: '|Omega| / M*'
    - name: v_Tx
      range: [-speed_max, speed_max]
      bins: 129
      units: per frame
    unit: {function: frame_accumulator, every: 7, mode: replace, phase: 4}
    sites:
      votes: {function: sum}
  Ty:
    kind: parameter
    doc: H(|Omega|, v_Ty) of the current frame, |Omega| = M* (1 + u) around the spin maximum M*, rho =
      x - c about the records' centroid c (4.7).
    axes:
    - name: magnitude
      range: [-2.0, 2.0]
      bins: 129
      units: '|Omega| / M*'
    - name: v_Ty
      range: [-speed_max, speed_max]
      bins: 129
      units: per frame
    unit: {function: frame_accumulator, every: 7, mode: replace, phase: 4}
    sites:
      votes: {function: sum}
  Tz:
    kind: parameter
    doc: H(|Omega|, v_Tz) of the current frame, |Omega| = M* (1 + u) around the spin maximum M*, rho =
      x - c about the records' centroid c (4.7).
    axes:
    - name: magnitude
      range: [-2.0, 2.0]
      bins: 129
      units: '|Omega| / M*'
    - name: v_Tz
      range: [-speed_max, speed_max]
      bins: 129
      units: per frame
    unit: {function: frame_accumulator, every: 7, mode: replace, phase: 4}
    sites:
      votes: {function: sum}
  Tx_fine:
    kind: parameter
    doc: The finer space around the Tx maximum (offsets, +-3 coarse bins).
    axes:
    - name: d_magnitude
      range: [-0.02, 0.02]
      bins: 257
      units: '|Omega| / M* - 1'
    - name: d_v_Tx
      range: [-0.046875 * speed_max, 0.046875 * speed_max]
      bins: 257
      units: per frame
    unit: {function: frame_accumulator, every: 7, mode: replace, phase: 5}
    sites:
      votes: {function: sum}
  Ty_fine:
    kind: parameter
    doc: The finer space around the Ty maximum (offsets, +-3 coarse bins).
    axes:
    - name: d_magnitude
      range: [-0.02, 0.02]
      bins: 257
      units: '|Omega| / M* - 1'
    - name: d_v_Ty
      range: [-0.046875 * speed_max, 0.046875 * speed_max]
      bins: 257
      units: per frame
    unit: {function: frame_accumulator, every: 7, mode: replace, phase: 5}
    sites:
      votes: {function: sum}
  Tz_fine:
    kind: parameter
    doc: The finer space around the Tz maximum (offsets, +-3 coarse bins).
    axes:
    - name: d_magnitude
      range: [-0.02, 0.02]
      bins: 257
      units: '|Omega| / M* - 1'
    - name: d_v_Tz
      range: [-0.046875 * speed_max, 0.046875 * speed_max]
      bins: 257
      units: per frame
    unit: {function: frame_accumulator, every: 7, mode: replace, phase: 5}
    sites:
      votes: {function: sum}
  Tx_frames:
    kind: parameter
    doc: H(|Omega|, v_Tx) summed over the frames (Figure 8b), the origin advanced by (4.2).
    axes:
    - name: magnitude
      range: [-2.0, 2.0]
      bins: 129
      units: '|Omega| / M*'
    - name: v_Tx
      range: [-speed_max, speed_max]
      bins: 129
      units: per frame
    unit: {function: frame_accumulator, every: 7, phase: 6, mode: integrate}
    sites:
      votes: {function: sum}
  Ty_frames:
    kind: parameter
    doc: H(|Omega|, v_Ty) summed over the frames (Figure 8b), the origin advanced by (4.2).
    axes:
    - name: magnitude
      range: [-2.0, 2.0]
      bins: 129
      units: '|Omega| / M*'
    - name: v_Ty
      range: [-speed_max, speed_max]
      bins: 129
      units: per frame
    unit: {function: frame_accumulator, every: 7, phase: 6, mode: integrate}
    sites:
      votes: {function: sum}
  Tz_frames:
    kind: parameter
    doc: H(|Omega|, v_Tz) summed over the frames (Figure 8b), the origin advanced by (4.2).
    axes:
    - name: magnitude
      range: [-2.0, 2.0]
      bins: 129
      units: '|Omega| / M*'
    - name: v_Tz
      range: [-speed_max, speed_max]
      bins: 129
      units: per frame
    unit: {function: frame_accumulator, every: 7, phase: 6, mode: integrate}
    sites:
      votes: {function: sum}
  members:
    kind: value
    doc: 1 for the records that satisfy (4.6) for the found parameters (recursive filtering).
    axis:
      name: record
      range: [0, 'max(n_records - 1, 1)']
      bins: n_records
    unit: {function: frame_accumulator, every: 7, mode: replace, phase: 6, normalise: false}
    sites:
      votes: {function: sum}
  motion:
    kind: value
    doc: The estimate (found, omega, Omega, v_T at the viewer's origin, x_b(t) and v_b by (4.2), t, the
      voted origin and its velocity, the spaces' |Omega|), held as network state.
    axis:
      name: estimate
      range: [0, 1]
      bins: 1
    fields: [found, omega_x, omega_y, omega_z, Omega_x, Omega_y, Omega_z, vT_x, vT_y, vT_z, xb_x, xb_y,
      xb_z, vb_x, vb_y, vb_z, t, origin_x, origin_y, origin_z, vorigin_x, vorigin_y, vorigin_z, mag_x,
      mag_y, mag_z]
    unit: {function: frame_delay, every: 7, phase: 6}
    sites:
      input: {function: sum}
  motion_frames:
    kind: value
    doc: The nine-frame sums' estimate (Figure 8b) in the same fields, voted about the screw axis point
      (v_T there in vorigin, the spaces' |Omega| in mag; x_b, v_b NaN).
    axis:
      name: estimate
      range: [0, 1]
      bins: 1
    fields: [found, omega_x, omega_y, omega_z, Omega_x, Omega_y, Omega_z, vT_x, vT_y, vT_z, xb_x, xb_y,
      xb_z, vb_x, vb_y, vb_z, t, origin_x, origin_y, origin_z, vorigin_x, vorigin_y, vorigin_z, mag_x,
      mag_y, mag_z]
    unit: {function: frame_delay, every: 7, phase: 6}
    sites:
      input: {function: sum}
links:
  accel_in:
    kind: one_to_one
    from: records
    fields: [vx, vy, vz, t]
    to: accel.input
  omega_votes:
    kind: constraint
    from: accel
    fields: [a1x, a1y, a1z, a2x, a2y, a2z]
    to: omega.votes
    relation: rotation_axis_great_circle
    weight: valid
    delta: 0.5
    params: {}
  omega_star: {kind: readout, from: omega, refine: none}
  accel_delay:
    kind: one_to_one
    from: accel
    fields: [a1x, a1y, a1z, a2x, a2y, a2z, valid]
    to: accel_late.input
  omega_fine_votes:
    kind: constraint
    fields: [a1x, a1y, a1z, a2x, a2y, a2z]
    relation: rotation_axis_great_circle
    weight: valid
    delta: 0.5
    from: accel_late
    to: omega_fine.votes
    readouts: [omega_star]
    params:
      centre: [omega_star]
  omega_fine_star: {kind: readout, from: omega_fine, refine: centroid, radius: 1}
  spin_votes:
    kind: constraint
    from: records
    fields: [x, y, z, vx, vy, vz]
    to: spin.votes
    relation: rigid_magnitude_from_velocity_differences
    readouts: [omega_star, omega_fine_star]
    delta: 0.5
    params:
      omega: [omega_star, omega_fine_star]
      pairs: 4
      seed: 0
      min_lever: 0.1
      velocity_noise: velocity_noise
  spin_star: {kind: readout, from: spin, refine: centroid, radius: 1}
  Tx_votes:
    kind: constraint
    from: records
    fields: [x, y, z, vx, vy, vz, t]
    to: Tx.votes
    relation: rigid_translation_component
    readouts: [omega_star, omega_fine_star, spin_star]
    delta: 0.5
    params:
      component: x
      omega: [omega_star, omega_fine_star]
      magnitude: [spin_star]
      origin: centroid
      origin0: [0.0, 0.0, 0.0]
  Ty_votes:
    kind: constraint
    from: records
    fields: [x, y, z, vx, vy, vz, t]
    to: Ty.votes
    relation: rigid_translation_component
    readouts: [omega_star, omega_fine_star, spin_star]
    delta: 0.5
    params:
      component: y
      omega: [omega_star, omega_fine_star]
      magnitude: [spin_star]
      origin: centroid
      origin0: [0.0, 0.0, 0.0]
  Tz_votes:
    kind: constraint
    from: records
    fields: [x, y, z, vx, vy, vz, t]
    to: Tz.votes
    relation: rigid_translation_component
    readouts: [omega_star, omega_fine_star, spin_star]
    delta: 0.5
    params:
      component: z
      omega: [omega_star, omega_fine_star]
      magnitude: [spin_star]
      origin: centroid
      origin0: [0.0, 0.0, 0.0]
  Tx_star: {kind: readout, from: Tx, refine: centroid, radius: 1}
  Ty_star: {kind: readout, from: Ty, refine: centroid, radius: 1}
  Tz_star: {kind: readout, from: Tz, refine: centroid, radius: 1}
  Tx_fine_votes:
    kind: constraint
    from: records
    fields: [x, y, z, vx, vy, vz, t]
    to: Tx_fine.votes
    relation: rigid_translation_component
    readouts: [omega_star, omega_fine_star, spin_star, Tx_star]
    delta: 0.5
    params:
      component: x
      omega: [omega_star, omega_fine_star]
      magnitude: [spin_star]
      origin: centroid
      origin0: [0.0, 0.0, 0.0]
      centre: [Tx_star]
  Ty_fine_votes:
    kind: constraint
    from: records
    fields: [x, y, z, vx, vy, vz, t]
    to: Ty_fine.votes
    relation: rigid_translation_component
    readouts: [omega_star, omega_fine_star, spin_star, Ty_star]
    delta: 0.5
    params:
      component: y
      omega: [omega_star, omega_fine_star]
      magnitude: [spin_star]
      origin: centroid
      origin0: [0.0, 0.0, 0.0]
      centre: [Ty_star]
  Tz_fine_votes:
    kind: constraint
    from: records
    fields: [x, y, z, vx, vy, vz, t]
    to: Tz_fine.votes
    relation: rigid_translation_component
    readouts: [omega_star, omega_fine_star, spin_star, Tz_star]
    delta: 0.5
    params:
      component: z
      omega: [omega_star, omega_fine_star]
      magnitude: [spin_star]
      origin: centroid
      origin0: [0.0, 0.0, 0.0]
      centre: [Tz_star]
  Tx_fine_star: {kind: readout, from: Tx_fine, refine: centroid, radius: 2}
  Ty_fine_star: {kind: readout, from: Ty_fine, refine: centroid, radius: 2}
  Tz_fine_star: {kind: readout, from: Tz_fine, refine: centroid, radius: 2}
  Tx_frames_votes:
    kind: constraint
    from: records
    fields: [x, y, z, vx, vy, vz, t]
    to: Tx_frames.votes
    relation: rigid_translation_component
    readouts: [omega_star, omega_fine_star, spin_star, Tx_star, Ty_star, Tz_star, Tx_fine_star, Ty_fine_star,
      Tz_fine_star]
    delta: 0.5
    params:
      component: x
      omega: [omega_star, omega_fine_star]
      origin: screw
      translation: [Tx_star, Ty_star, Tz_star]
      translation_fine: [Tx_fine_star, Ty_fine_star, Tz_fine_star]
      translation_origin: centroid
      magnitude: [spin_star]
      origin0: [0.0, 0.0, 0.0]
      reference_time: 0.0
  Ty_frames_votes:
    kind: constraint
    from: records
    fields: [x, y, z, vx, vy, vz, t]
    to: Ty_frames.votes
    relation: rigid_translation_component
    readouts: [omega_star, omega_fine_star, spin_star, Tx_star, Ty_star, Tz_star, Tx_fine_star, Ty_fine_star,
      Tz_fine_star]
    delta: 0.5
    params:
      component: y
      omega: [omega_star, omega_fine_star]
      origin: screw
      translation: [Tx_star, Ty_star, Tz_star]
      translation_fine: [Tx_fine_star, Ty_fine_star, Tz_fine_star]
      translation_origin: centroid
      magnitude: [spin_star]
      origin0: [0.0, 0.0, 0.0]
      reference_time: 0.0
  Tz_frames_votes:
    kind: constraint
    from: records
    fields: [x, y, z, vx, vy, vz, t]
    to: Tz_frames.votes
    relation: rigid_translation_component
    readouts: [omega_star, omega_fine_star, spin_star, Tx_star, Ty_star, Tz_star, Tx_fine_star, Ty_fine_star,
      Tz_fine_star]
    delta: 0.5
    params:
      component: z
      omega: [omega_star, omega_fine_star]
      origin: screw
      translation: [Tx_star, Ty_star, Tz_star]
      translation_fine: [Tx_fine_star, Ty_fine_star, Tz_fine_star]
      translation_origin: centroid
      magnitude: [spin_star]
      origin0: [0.0, 0.0, 0.0]
      reference_time: 0.0
  Tx_frames_star: {kind: readout, from: Tx_frames, refine: centroid, radius: 1}
  Ty_frames_star: {kind: readout, from: Ty_frames, refine: centroid, radius: 1}
  Tz_frames_star: {kind: readout, from: Tz_frames, refine: centroid, radius: 1}
  member_votes:
    kind: constraint
    from: records
    fields: [x, y, z, vx, vy, vz, t]
    to: members.votes
    relation: rigid_membership
    readouts: [omega_star, omega_fine_star, spin_star, Tx_star, Ty_star, Tz_star, Tx_fine_star, Ty_fine_star,
      Tz_fine_star]
    delta: 0.5
    params:
      omega: [omega_star, omega_fine_star]
      translation: [Tx_star, Ty_star, Tz_star]
      translation_fine: [Tx_fine_star, Ty_fine_star, Tz_fine_star]
      translation_origin: centroid
      magnitude: [spin_star]
      origin0: [0.0, 0.0, 0.0]
      tolerance: 0.02
      speed_floor: 0.002
      velocity_noise: velocity_noise
  motion_hold:
    kind: rigid_estimate
    from: records
    to: motion.input
    readouts: [omega_star, omega_fine_star, spin_star, Tx_star, Ty_star, Tz_star, Tx_fine_star, Ty_fine_star,
      Tz_fine_star]
    omega: [omega_star, omega_fine_star]
    translation: [Tx_star, Ty_star, Tz_star]
    translation_fine: [Tx_fine_star, Ty_fine_star, Tz_fine_star]
    magnitude: [spin_star]
    origin: centroid
    origin0: [0.0, 0.0, 0.0]
  motion_frames_hold:
    kind: rigid_estimate
    from: records
    to: motion_frames.input
    readouts: [omega_star, omega_fine_star, spin_star, Tx_frames_star, Ty_frames_star, Tz_frames_star]
    omega: [omega_star, omega_fine_star]
    translation: [Tx_frames_star, Ty_frames_star, Tz_frames_star]
    magnitude: [spin_star]
    origin: screw
    origin0: [0.0, 0.0, 0.0]
