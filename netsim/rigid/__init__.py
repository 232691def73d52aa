"""Rigid-body motion from 3-d flow: Ballard & Kimball's Section 4 as plain array functions.

Modules, each with one job (equation numbers are the paper's):

- :mod:`~netsim.rigid.motion`: the motion model (2.3)-(2.8), the origin update (4.2),
  exact poses, and the screw axis.
- :mod:`~netsim.rigid.flow3d`: 3-d flow records from depth and optic flow, (2.1), (2.2),
  (4.1), in the paper's and the pinhole convention.
- :mod:`~netsim.rigid.rotation`: the rotation axis from acceleration pairs (4.3)-(4.5)
  (with the (4.4) erratum corrected), the great-circle alternative, the hemisphere.
- :mod:`~netsim.rigid.translation`: the (|Omega|, v_Tk) lines of (4.6)-(4.7) and the sign.
- :mod:`~netsim.rigid.filtering`: recursive filtering, precision and recall.
- :mod:`~netsim.rigid.baselines`: least squares and RANSAC over (4.6).

Examples
--------
>>> from netsim.rigid import pair_votes, axial_mean, axis_angle
>>> from netsim.stimuli.rigid import rigid_tracks
>>> tracks = rigid_tracks(rng=0)
>>> omega, weight = pair_votes(tracks.velocities)
>>> truth = tracks.meta["truth"]["Omega"][0]
>>> bool(axis_angle(axial_mean(omega, weight), truth) < 1e-6)
True
"""

from netsim.rigid.baselines import (
    RigidMotionModel,
    design_matrix,
    least_squares_motion,
    ransac_motion,
)
from netsim.rigid.filtering import (
    DEFAULT_TOLERANCE,
    consistent,
    precision_recall,
    rigid_residuals,
    velocity_spread,
)
from netsim.rigid.flow3d import (
    CONVENTIONS,
    FIELDS,
    Flow3D,
    back_project,
    flow3d_records,
    project,
    project_velocity,
    retinal_coordinates,
    secant_angular_speed,
    velocity_from_flow,
    vz_along_flow,
)
from netsim.rigid.motion import (
    Poses,
    ScrewAxis,
    advance_origin,
    change_origin,
    origin_track,
    rigid_acceleration,
    rigid_poses,
    rigid_velocity,
    screw_axis,
)
from netsim.rigid.rotation import (
    accelerations,
    axial_mean,
    axis_angle,
    chart_to_omega,
    equal_area_to_omega,
    fold_hemisphere,
    great_circle,
    great_circle_plane,
    normal_axis,
    omega_to_equal_area,
    omega_to_plane,
    pair_axes,
    pair_axes_paper,
    pair_votes,
    plane_to_omega,
)
from netsim.rigid.translation import (
    agree_magnitudes,
    line_coefficients,
    predicted_velocity,
    resolve_sign,
    translation_lines,
)

__all__ = [
    "CONVENTIONS",
    "DEFAULT_TOLERANCE",
    "FIELDS",
    "Flow3D",
    "Poses",
    "RigidMotionModel",
    "ScrewAxis",
    "accelerations",
    "advance_origin",
    "agree_magnitudes",
    "axial_mean",
    "axis_angle",
    "back_project",
    "change_origin",
    "consistent",
    "design_matrix",
    "flow3d_records",
    "fold_hemisphere",
    "great_circle",
    "great_circle_plane",
    "least_squares_motion",
    "line_coefficients",
    "normal_axis",
    "omega_to_plane",
    "origin_track",
    "pair_axes",
    "pair_axes_paper",
    "pair_votes",
    "plane_to_omega",
    "omega_to_equal_area",
    "equal_area_to_omega",
    "chart_to_omega",
    "precision_recall",
    "predicted_velocity",
    "project",
    "project_velocity",
    "ransac_motion",
    "resolve_sign",
    "retinal_coordinates",
    "rigid_acceleration",
    "rigid_poses",
    "rigid_residuals",
    "rigid_velocity",
    "screw_axis",
    "secant_angular_speed",
    "translation_lines",
    "velocity_from_flow",
    "velocity_spread",
    "vz_along_flow",
]
