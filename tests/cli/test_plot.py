"""netsim plot: a PNG of a population of a finished run, and a bad field as a user error.
"""

from __future__ import annotations

import matplotlib.image as mpimg
import pytest


@pytest.mark.parametrize(("population", "field"), [("flow", None), ("gradient", "fx"),
                                                   ("marks", None)])
def test_plot_writes_a_png(cli, finished_run, tmp_path, population, field):
    png = tmp_path / f"{population}.png"
    argv = ["plot", finished_run, "--population", population, "--out", png]
    if field:
        argv += ["--field", field]
    rc, out, err = cli(*argv)
    assert rc == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = mpimg.imread(png)
    assert img.ndim == 3 and img.shape[2] in (3, 4) and min(img.shape[:2]) > 100
    assert img[..., :3].std() > 0  # not a blank canvas


def test_plot_bad_field(cli, finished_run, tmp_path):
    rc, out, err = cli("plot", finished_run, "--population", "flow", "--field", "w", "--out",
                       tmp_path / "x.png")
    assert rc == 2 and "has no field 'w'" in err and not (tmp_path / "x.png").exists()
