# yaml-language-server: $schema=../schemas/network.schema.json
# Rigid body motion from 3-d flow (Ballard & Kimball, Section 4, Experiments 1 and 2):
# a Hough decomposition of the six unknowns (omega, |Omega|, v_T) into 2-d spaces.
#   omega        <(a1, a2), (omega_y, omega_z), rotation_axis_from_accelerations> (4.5), all frames
#   omega_fine   the same votes in a tangent space around the omega maximum (Figure 7b)
#   spin         <(x, v) pairs, omega*, M>: v_i - v_j = M omega x (x_i - x_j), signed-log axis
#   T<k>         <(rho, omega*), (|Omega|, v_Tk), (4.6)_k> for k = x, y, z            (4.7)
#                with |Omega| = M* r, r in [-2, 2], about the records' centroid
#   T<k>_fine    the same lines in offsets around each T<k> maximum (r around 1)
#   T<k>_frames  the nine-frame sums (Figure 8b), about the screw axis point
#   members      recursive filtering: the records that satisfy (4.6) (Figure 12)
#   motion       the estimate as network state (a rigid_estimate link: omega, |Omega| = M*,
#                v_T carried from the centroid to the viewer's origin, x_b(t) by (4.2))
#   motion_frames  the nine-frame sums' estimate (their |Omega| and v_T at the screw point)
# The records are the 3-d flow vectors (x, y, z, vx, vy, vz) and the frame time t: one unit
# per track, a retina of (1, N) for a Tracks stimulus.  Every space is sized from the data
# (issue 11): v_Tk within +-speed_max (the velocity at the records' centroid is a mean of
# theirs), |Omega| relative to the spin maximum M* (one log axis for every scale), one
# members bin per record (n_records).  The answer is also given in the paper's terms: the
# origin x_b(t) = x_b(0) + t v_b (4.2), x_b(0) the viewer's origin, v_b solved from the
# per-frame spaces (netsim.relations.rigid.advanced_translation).
# Schedule (input.every = 7 steps per frame; the clocks below must match it):
#   phase 0 accelerations, 1 omega votes (and the delayed accelerations), 2 omega_fine votes,
#   3 spin with the settled omega*, 4 T<k> around M*, 5 T<k>_fine; 6 the nine-frame sums
#   T<k>_frames and the members take the settled readouts, and motion and motion_frames
#   take the estimate of the settled readouts.  From spin on every stage is on the frame
#   clock (frame_accumulator, frame_delay at its phase), so each space votes once a frame
#   after what it reads settled; each phase is one step after the stage it reads.
# Votes carry the declared velocity noise (params.velocity_noise of spin_votes and
# member_votes: the quantity velocity_noise, declared once for the data by the config's
# measurement.velocity_noise or the npz archive's; 0, the paper's exact votes, by
# default): docs/rigid-body.md, docs/your-data.md.
# Variants: rigid_motion_great_circle.yaml and rigid_motion_velocity_pairs.yaml extend this
# file with another axis relation.  Each <k> entry is one declaration expanded over x, y, z
# (foreach); `netsim validate --expand rigid_motion` prints the expanded network.
# Bins and ranges are choices the paper leaves open (docs/rigid-body.md).
name: rigid_motion
description: Rigid body motion by the pair method (4.4)-(4.5), then (|Omega|, v_Tk) (4.7).
retina: input
populations:
  records:
    kind: retinotopic
    doc: 3-d flow records, one per track (set by the input schedule).
    fields: [x, y, z, vx, vy, vz, t]
  accel:
    kind: retinotopic
    doc: The last three velocities of each record and the accelerations a1, a2 (4.3).
    fields: [v0x, v0y, v0z, v1x, v1y, v1z, v2x, v2y, v2z, t0, t1, t2, a1x, a1y, a1z, a2x, a2y, a2z, frames, valid]
    unit: {function: accelerations}
    sites: {input: {function: sum}}
  accel_late:
    kind: retinotopic
    doc: The accelerations one step later, so that omega_fine sees them with omega's update.
    fields: [a1x, a1y, a1z, a2x, a2y, a2z, valid]
    unit: {function: delay}
    sites: {input: {function: sum}}
  omega:
    kind: parameter
    doc: H(omega_y, omega_z), folded onto omega_x >= 0 (the paper's H(omega_1, omega_2), axes OY, OZ).
    axes:
      - {name: omega_y, range: [-1.0, 1.0], bins: 129}
      - {name: omega_z, range: [-1.0, 1.0], bins: 129}
    unit: {function: accumulator, mode: integrate}
    sites: &votes {votes: {function: sum}}
  omega_fine:
    kind: parameter
    doc: The omega space rescaled around its maximum (gnomonic tangent coordinates, ~radians).
    axes:
      - {name: d1, range: [-0.2, 0.2], bins: 257, units: rad}
      - {name: d2, range: [-0.2, 0.2], bins: 257, units: rad}
    unit: {function: accumulator, mode: integrate}   # once per frame: accel_late and omega change together
    sites: *votes
  spin:
    kind: parameter
    doc: H(M), M the signed |Omega| of record pairs with omega* known, on a signed-log axis sign(M) (ln|M| + 16).
    axes:
      - {name: spin, range: [-17.2, 17.2], bins: 34401, units: signed ln(rad/frame) + 16}
    unit: &frame_clock {function: frame_accumulator, every: 7, phase: 3, mode: replace}   # omega* settled
    sites: *votes
  T<k>:
    foreach: &xyz {k: [x, y, z]}
    kind: parameter
    doc: H(|Omega|, v_T<k>) of the current frame, |Omega| = M* (1 + u) around the spin maximum M*, rho = x - c about the records' centroid c (4.7).
    axes: &T_axes
      - {name: magnitude, range: [-2.0, 2.0], bins: 129, units: '|Omega| / M*'}
      - {name: v_T<k>, range: [-speed_max, speed_max], bins: 129, units: per frame}
    unit: {<<: *frame_clock, phase: 4}   # M* settled
    sites: *votes
  T<k>_fine:
    foreach: *xyz
    kind: parameter
    doc: The finer space around the T<k> maximum (offsets, +-3 coarse bins).
    axes:
      - {name: d_magnitude, range: [-0.02, 0.02], bins: 257, units: '|Omega| / M* - 1'}
      - {name: d_v_T<k>, range: [-0.046875 * speed_max, 0.046875 * speed_max], bins: 257, units: per frame}
    unit: {<<: *frame_clock, phase: 5}   # T<k>* settled
    sites: *votes
  T<k>_frames:
    foreach: *xyz
    kind: parameter
    doc: H(|Omega|, v_T<k>) summed over the frames (Figure 8b), the origin advanced by (4.2).
    axes: *T_axes
    unit: {<<: *frame_clock, phase: 6, mode: integrate}
    sites: *votes
  members:
    kind: value
    doc: 1 for the records that satisfy (4.6) for the found parameters (recursive filtering).
    axis: {name: record, range: [0, 'max(n_records - 1, 1)'], bins: n_records}   # one bin per record
    unit: {<<: *frame_clock, phase: 6, normalise: false}
    sites: *votes
  motion:
    kind: value
    doc: The estimate (found, omega, Omega, v_T at the viewer's origin, x_b(t) and v_b by (4.2), t, the voted origin and its velocity, the spaces' |Omega|), held as network state.
    axis: {name: estimate, range: [0, 1], bins: 1}
    fields: &estimate [found, omega_x, omega_y, omega_z, Omega_x, Omega_y, Omega_z, vT_x, vT_y, vT_z, xb_x, xb_y, xb_z, vb_x, vb_y, vb_z, t, origin_x, origin_y, origin_z, vorigin_x, vorigin_y, vorigin_z, mag_x, mag_y, mag_z]
    unit: &estimate_clock {function: frame_delay, every: 7, phase: 6}   # the settled readouts
    sites: {input: {function: sum}}
  motion_frames:
    kind: value
    doc: The nine-frame sums' estimate (Figure 8b) in the same fields, voted about the screw axis point (v_T there in vorigin, the spaces' |Omega| in mag; x_b, v_b NaN).
    axis: {name: estimate, range: [0, 1], bins: 1}
    fields: *estimate
    unit: *estimate_clock
    sites: {input: {function: sum}}
links:
  accel_in: {kind: one_to_one, from: records, fields: [vx, vy, vz, t], to: accel.input}
  omega_votes: &omega_votes
    kind: constraint
    from: accel
    fields: [a1x, a1y, a1z, a2x, a2y, a2z]
    to: omega.votes
    relation: rotation_axis_from_accelerations
    weight: valid
    delta: 0.5
    params: {min_conditioning: 0.0, max_conditioning: 0.5}
  omega_star: {kind: readout, from: omega, refine: none}   # the bin centre: a fixed centre for omega_fine
  accel_delay: {kind: one_to_one, from: accel, fields: [a1x, a1y, a1z, a2x, a2y, a2z, valid], to: accel_late.input}
  omega_fine_votes:
    <<: *omega_votes
    from: accel_late
    to: omega_fine.votes
    readouts: [omega_star]
    params: {min_conditioning: 0.0, max_conditioning: 0.5, centre: [omega_star]}
  omega_fine_star: {kind: readout, from: omega_fine, refine: centroid, radius: 1}
  spin_votes:
    kind: constraint
    from: records
    fields: [x, y, z, vx, vy, vz]
    to: spin.votes
    relation: rigid_magnitude_from_velocity_differences
    readouts: [omega_star, omega_fine_star]
    delta: 0.5
    params: {omega: [omega_star, omega_fine_star], pairs: 4, seed: 0, min_lever: 0.1, velocity_noise: velocity_noise}
  spin_star: {kind: readout, from: spin, refine: centroid, radius: 1}
  T<k>_votes:
    foreach: *xyz
    kind: constraint
    from: records
    fields: &record [x, y, z, vx, vy, vz, t]
    to: T<k>.votes
    relation: rigid_translation_component
    readouts: [omega_star, omega_fine_star, spin_star]
    delta: 0.5
    params: {component: <k>, omega: &omega [omega_star, omega_fine_star], magnitude: &magnitude [spin_star], origin: centroid, origin0: &origin0 [0.0, 0.0, 0.0]}
  T<k>_star: {foreach: *xyz, kind: readout, from: T<k>, refine: centroid, radius: 1}
  T<k>_fine_votes:
    foreach: *xyz
    kind: constraint
    from: records
    fields: *record
    to: T<k>_fine.votes
    relation: rigid_translation_component
    readouts: [omega_star, omega_fine_star, spin_star, T<k>_star]
    delta: 0.5
    params: {component: <k>, omega: *omega, magnitude: *magnitude, origin: centroid, origin0: *origin0, centre: [T<k>_star]}
  T<k>_fine_star: {foreach: *xyz, kind: readout, from: T<k>_fine, refine: centroid, radius: 2}
  T<k>_frames_votes:
    foreach: *xyz
    kind: constraint
    from: records
    fields: *record
    to: T<k>_frames.votes
    relation: rigid_translation_component
    readouts: &solution [omega_star, omega_fine_star, spin_star, Tx_star, Ty_star, Tz_star, Tx_fine_star, Ty_fine_star, Tz_fine_star]
    delta: 0.5
    params:
      component: <k>
      omega: *omega
      origin: screw
      translation: &translation [Tx_star, Ty_star, Tz_star]
      translation_fine: &translation_fine [Tx_fine_star, Ty_fine_star, Tz_fine_star]
      translation_origin: centroid
      magnitude: *magnitude
      origin0: *origin0
      reference_time: 0.0
  T<k>_frames_star: {foreach: *xyz, kind: readout, from: T<k>_frames, refine: centroid, radius: 1}
  member_votes:
    kind: constraint
    from: records
    fields: *record
    to: members.votes
    relation: rigid_membership
    readouts: *solution
    delta: 0.5
    params: {omega: *omega, translation: *translation, translation_fine: *translation_fine, translation_origin: centroid, magnitude: *magnitude, origin0: *origin0, tolerance: 0.02, speed_floor: 0.002, velocity_noise: velocity_noise}
  motion_hold:
    kind: rigid_estimate
    from: records
    to: motion.input
    readouts: *solution
    omega: *omega
    translation: *translation
    translation_fine: *translation_fine
    magnitude: *magnitude
    origin: centroid
    origin0: *origin0
  motion_frames_hold:
    kind: rigid_estimate
    from: records
    to: motion_frames.input
    readouts: [omega_star, omega_fine_star, spin_star, Tx_frames_star, Ty_frames_star, Tz_frames_star]
    omega: *omega
    translation: [Tx_frames_star, Ty_frames_star, Tz_frames_star]
    magnitude: *magnitude
    origin: screw
    origin0: *origin0
