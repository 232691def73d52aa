# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies_shared.yaml whose estimates take the sense of rotation that fits the
# records (docs/combined.md, "The sense of rotation of an axis on the fold"):
#   motion_est_<b>, motion_hold_<b>   sign: fit.  The (|Omega|, v_Tk) spaces are voted
#              with the axis of the step before, the estimate reads the axis of this step;
#              for an axis near the equal-area chart's fold (omega_x near 0) the coarse
#              maximum hops between the rim's two ends and the axis turns end for end
#              between the two, so the spaces' sign gives -Omega and v_T at the viewer's
#              origin is off by 2 Omega x c.  Two bodies, seed 14 of the count sweep: the
#              2,279 px ellipsoid (axis (-0.05, -0.70, 0.71)) lost all its members on 20
#              of the 60 steps 141-200 (its estimate off by twice its speed), and at step
#              300 it was a found body with no member (a phantom) and a missed body.  With
#              the sense that fits, none of the steps 151-200 lost them.  Folding the axis instead
#              (omega_x >= 0) moved the flips to the refinement's jitter across
#              omega_x = 0: 10 of 50 steps
extends: combined_bodies_shared.yaml
name: combined_bodies_signed
description: combined_bodies_shared whose estimates take, of Omega and -Omega, the sense that fits the records, so an axis turned end for end between the spaces' votes and their readout does not reverse the body.
links:
  motion_est_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: rigid_estimate
    from: rec0
    to: members_<b>.motion
    readouts: &solution [omega_star_<b>, omega_fine_star_<b>, Tx_star_<b>, Ty_star_<b>, Tz_star_<b>, Tx_fine_star_<b>, Ty_fine_star_<b>, Tz_fine_star_<b>]
    omega: &omega [omega_star_<b>, omega_fine_star_<b>]
    translation: &translation [Tx_star_<b>, Ty_star_<b>, Tz_star_<b>]
    translation_fine: &translation_fine [Tx_fine_star_<b>, Ty_fine_star_<b>, Tz_fine_star_<b>]
    origin: centroid
    combine: slope_spread
    origin0: &origin0 [0.0, 0.0, 0.0]
    sign: fit
  motion_hold_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: rigid_estimate
    from: rec0
    to: motion_<b>.input
    readouts: *solution
    omega: *omega
    translation: *translation
    translation_fine: *translation_fine
    origin: centroid
    combine: slope_spread
    origin0: *origin0
    sign: fit
