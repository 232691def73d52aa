"""``netsim figures --combined`` (netsim.paper.combined_report) and the rotation-per-frame
sweep of the combined network (configs/sweeps/combined_rotation*.yaml, docs/combined.md).

Fast tests run a 32 x 32 one_body scene for a few steps: the report's numbers are the runs'
own (measured again by compare_feedback at the same settings, not copied), every figure
has labelled axes with units, and a target that is not met reads FAILS.  The slow test
runs the sweep's point function at a few rotations and asserts the trend docs/combined.md
reports: the acceleration method recovers the axis within 2 deg from the exact flow where
it fails from Horn-Schunck's, fails even from the exact flow at 1 deg per frame, where the
velocity-pairs constraint still holds.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

SIZE, STEPS = 32, 20


@pytest.fixture(scope="module")
def combined(tmp_path_factory):
    from netsim.paper.combined_report import run_combined, write_combined_figures
    from netsim.paper.figures import keep_figures

    run = run_combined(size=SIZE, steps=STEPS, every=5)
    out = tmp_path_factory.mktemp("combined")
    with keep_figures() as figs:
        paths = write_combined_figures(run, out)
    yield run, paths, list(figs), out
    import matplotlib.pyplot as plt

    for f in figs:
        plt.close(f)


def test_the_report_measures_what_compare_feedback_measures(combined):
    from netsim.paper.combined import SMALL, compare_feedback

    run, paths, _, _ = combined
    s = run.summary()
    again = compare_feedback("configs/combined_one_body.yaml", STEPS, SMALL)
    assert s["band_change"] == pytest.approx(again["band_change"], rel=1e-9)
    assert s["interior_change"] == pytest.approx(again["interior_change"], rel=1e-9)
    for key, other in (("feedback", "feedback"), ("no_feedback", "no_feedback")):
        for m in ("band", "interior", "deleted"):
            assert s[key][m] == pytest.approx(again[other][m], rel=1e-9), (key, m)
    # The curves end at the final state: their last row is the report's numbers.
    for key in ("feedback", "no feedback"):
        c = run.curves[key]
        assert c["step"][-1] == STEPS
        assert c["band"][-1] == pytest.approx(run.errors[key]["band"])
        assert c["deleted"][-1] == run.errors[key]["deleted"]
    assert run.errors["no feedback"]["deleted"] == 0  # the switch off deletes nothing


def test_the_report_states_each_target_and_where_the_claim_fails(combined):
    from netsim.paper.combined_report import ACCEPTANCE, report_lines

    run, paths, _, _ = combined
    text = "\n".join(report_lines(run, paths))
    met = run.summary()["met"]
    assert set(met) == set(ACCEPTANCE)
    table = [line for line in text.splitlines() if line.startswith("| ") and "---" not in line]
    verdicts = [line.rstrip(" |").rsplit("| ", 1)[-1] for line in table[1:7]]
    assert verdicts == ["ok" if met[k] else "FAILS" for k in ACCEPTANCE]
    if not all(met.values()):
        assert "**The paper's claim fails here**" in text
    on = run.errors["feedback"]
    assert f"{on['band']:.3f} px" in text and f"{on['iou']:.3f}" in text
    for name in ("figure5.png", "combined_segmentation.png", "combined_convergence.png"):
        assert f"]({name})" in text


def test_every_combined_figure_has_labelled_axes_with_units(combined):
    _, paths, figs, _ = combined
    assert len(figs) == len(paths) == 3
    for fig in figs:
        for ax in fig.axes:
            if ax.get_label() == "<colorbar>" or not ax.axison:
                continue
            for text in (ax.get_xlabel(), ax.get_ylabel()):
                assert text and "(" in text and ")" in text, text


def test_figure_5_draws_the_links_the_masks_deleted(combined):
    from matplotlib.collections import LineCollection

    from netsim.paper.combined import deleted_links

    run, _, figs, _ = combined
    ax = figs[0].axes[0]
    segs = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(segs) == 1
    assert len(segs[0].get_segments()) == deleted_links(run.sim) > 0


def test_netsim_figures_combined_needs_the_flag_for_its_options(tmp_path):
    from netsim.cli.main import main

    assert main(["figures", "--out", str(tmp_path / "f"), "--combined-size", "32",
                 "--no-progress"]) == 2
    assert main(["figures", "--out", str(tmp_path / "f"), "--combined-network",
                 "combined_fill", "--no-progress"]) == 2
    assert not (tmp_path / "f" / "report.md").exists()


def test_another_one_body_network_runs_and_is_named_in_the_report(tmp_path):
    from netsim.errors import NetsimError
    from netsim.paper.combined_report import report_lines, run_combined, write_combined_figures

    run = run_combined(size=32, steps=4, every=2, network="combined_fill")
    assert "edge" in run.sims["feedback"].model.populations  # combined_fill's own unit
    assert "edge" in run.sims["no feedback"].model.populations
    text = "\n".join(report_lines(run, write_combined_figures(run, tmp_path)))
    assert "through `networks/combined_fill.yaml`" in text
    with pytest.raises(NetsimError, match="combined_bodies.*expected one of"):
        run_combined(size=32, steps=4, network="combined_bodies")


@pytest.mark.slow
def test_the_rotation_sweep_trend():
    """docs/combined.md's sweep, at three of its points each way (64 x 64, 300 steps)."""
    import json

    from netsim.spec.config import load_config
    from netsim.sweep.spec import load_sweep
    from netsim.sweep.studies import combined_motion

    sweep = load_sweep("configs/sweeps/combined_rotation.yaml")
    sets = [f"{k}={json.dumps(v)}" for k, v in sweep.data["set"].items()]

    def point(network, flow, deg, steps=300):
        exp = load_config("configs/combined_one_body.yaml",
                          [*sets, f"network=../networks/{network}.yaml"])
        return combined_motion(exp, Path("."), {"flow": flow, "rotation_deg": deg,
                                                "steps": steps}, 0)

    acc_exact = {d: point("combined", "exact", d) for d in (1.0, 3.5, 12.0)}
    # From the exact flow the acceleration method holds the axis within 2 deg from
    # 2 deg per frame up ...
    assert acc_exact[3.5]["axis_deg"] < 2.0 and acc_exact[12.0]["axis_deg"] < 2.0
    assert acc_exact[3.5]["iou"] >= 0.9 and acc_exact[3.5]["magnitude_rel"] < 0.03
    # ... but not at 1 deg per frame (accelerations |Omega|^2 |rho| too small), where the
    # velocity-pairs constraint still does.
    assert acc_exact[1.0]["axis_deg"] > 4.0
    assert point("combined_velocity_pairs", "exact", 1.0)["axis_deg"] < 0.5
    # From Horn-Schunck's flow the same network, the same scene, fails at the scene's
    # default 3.5 deg per frame.
    hs = point("combined", "horn_schunck", 3.5)
    assert hs["axis_deg"] > 10.0 and hs["iou"] < 0.5


@pytest.mark.slow
def test_netsim_figures_combined_writes_the_section(tmp_path, capsys):
    """The whole command with --combined (a 32 x 32 scene, 4 steps): report.md gains the
    section and its three figures, report.html embeds them with the combined config under
    Figure 5, results.json holds the numbers."""
    import json
    import re

    from netsim.cli.main import main

    assert main(["figures", "--out", str(tmp_path), "--no-progress", "--combined",
                 "--combined-size", "32", "--combined-steps", "4"]) == 0
    assert "combined one_body: band EPE" in capsys.readouterr().out
    report = (tmp_path / "report.md").read_text(encoding="utf-8")
    assert report.index("### Figure 4") < report.index("### Figure 6") \
        < report.index("## The combined flow-and-motion network")
    for name in ("figure4.png", "figure5.png", "combined_segmentation.png",
                 "combined_convergence.png"):
        assert (tmp_path / name).stat().st_size > 10_000, name
    page = (tmp_path / "report.html").read_text(encoding="utf-8")
    figures = re.findall(r"<figure>.*?</figure>", page, re.S)
    assert len(figures) == 11
    fig5 = next(f for f in figures if "Figure 5 counterpart" in f)
    assert "name: combined_one_body" in fig5 and "image_size: [32, 32]" in fig5
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["combined"]["steps"] == 4 and results["figure4"]["error_px"] < 0.5
