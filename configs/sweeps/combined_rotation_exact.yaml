# yaml-language-server: $schema=../../schemas/sweep.schema.json
# The combined network's acceptance sweep (issue 10): where does the acceleration method
# stop working as the rotation per frame grows, and does the alternative constraint
# (velocity pairs) go further?  The one_body scene at 64 x 64 (focal length 64 px, brick box
# before the camera-picture wall, 4 frames), the scene's exact flow written into flow0..2, 300 steps,
# feedback on.  The same with the network's own Horn-Schunck flow: combined_rotation.yaml.
#   netsim sweep combined_rotation_exact --out out/combined_rotation_exact --workers 1
name: combined_rotation_exact
description: >-
  The combined flow-and-motion network on one_body (64 x 64) from the scene's exact flow (the upper bound),
  rotation 1 to 12 deg per frame: the acceleration axis constraint (combined.yaml) against
  velocity pairs (combined_velocity_pairs.yaml); axis, |Omega|, v_T errors and the
  segmentation IoU after 300 steps.
config: ../combined_one_body.yaml
set: &set
  figures: []
  stimulus.image_size: [64, 64]
  stimulus.focal_length: 64.0
  populations.members.axis.bins: 4096          # one bin per pixel (size_overrides(64, 64, 64))
  populations.members.axis.range: [0, 4095]
  populations.rec0.unit.focal_length: 64.0
  populations.rec1.unit.focal_length: 64.0
  populations.rec2.unit.focal_length: 64.0
  # |Omega| up to 0.32 rad/frame (18 deg) and v_T up to 1.0 per frame, so that 12 deg per
  # frame (0.21 rad, v_T about 0.84 at 4 units) is inside the spaces; bins as the defaults.
  populations.Tx.axes: &T
    - {name: magnitude, range: [-0.32, 0.32], bins: 257, units: rad/frame}
    - {name: v_T, range: [-1.0, 1.0], bins: 401, units: per frame}
  populations.Ty.axes: *T
  populations.Tz.axes: *T
point: {function: combined_motion, flow: exact, steps: 300}
grid:
  network: [../networks/combined.yaml, ../networks/combined_velocity_pairs.yaml]
  point.rotation_deg: [1.0, 2.0, 3.5, 5.0, 8.0, 12.0]
seeds: [0]
plot: &plot
  x: point.rotation_deg
  y: [axis_deg, magnitude_rel, v_T_rel, iou]
  hue: network
  aggregate: median
  log_y: false
  x_label: rotation per frame (deg)
  y_scale: {magnitude_rel: 100, v_T_rel: 100}
  y_label: {axis_deg: axis error (deg), magnitude_rel: abs(Omega) error (%),
            v_T_rel: v_T error (% of RMS speed), iou: segmentation IoU (body 1)}
  file: combined_rotation_exact.png
  width: 16
