"""Figure 7b/10b: the rescaled omega space is a slanted patch of (omega_y, omega_z) (its
tangent axes are not OY and OZ), so corners of the panel lie outside it; they are hatched
and named in the legend instead of being left an unexplained white wedge."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import QuadMesh  # noqa: E402
from matplotlib.path import Path as MplPath  # noqa: E402


def test_the_corners_outside_the_rescaled_patch_are_explained(tmp_path):
    from netsim.paper import run_rigid
    from netsim.paper.figures import figure_omega, keep_figures

    run = run_rigid("configs/experiment1.yaml", ["stimulus.n_frames=3"])
    with keep_figures() as figs:
        figure_omega(run, tmp_path / "f7.png", title="Figure 7")
    (fig,) = figs
    try:
        fine = [ax for ax in fig.axes if ax.get_title().startswith("(b)")][0]
        (mesh,) = [c for c in fine.collections if isinstance(c, QuadMesh)]
        # The patch's outline in data coordinates: the mesh's outer ring of vertices.
        c = mesh.get_coordinates()
        ring = np.concatenate([c[0, :], c[1:, -1], c[-1, -2::-1], c[-2:0:-1, 0]])
        outline = MplPath(ring)
        x0, x1 = fine.get_xlim()
        y0, y1 = fine.get_ylim()
        corners = [(x0, y0), (x0, y1), (x1, y0), (x1, y1)]
        assert not all(outline.contains_point(p) for p in corners)  # there is a wedge
        hatched = [p for p in fine.patches if p.get_hatch()]
        assert len(hatched) == 1
        fig.canvas.draw()  # the hatch fills the whole panel, behind the patch
        assert np.allclose(hatched[0].get_window_extent().bounds,
                           fine.get_window_extent().bounds, atol=1)
        assert hatched[0].get_zorder() < mesh.get_zorder()
        labels = [t.get_text() for t in fine.get_legend().get_texts()]
        n = c.shape[0] - 1
        assert f"outside the {n} x {c.shape[1] - 1} rescaled bins shown" in labels
        assert {"truth", "winner"} <= set(labels)
    finally:
        plt.close(fig)
