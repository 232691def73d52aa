"""Measurements of the combined flow-and-motion network (``networks/combined.yaml``).

The network computes everything itself; this module only reads its state and compares it
with the scene's truth (:mod:`netsim.stimuli.scenes3d`):

- the endpoint error of ``flow0`` (frames 0-1) in a band of ``width`` px around the true
  motion boundaries (label changes) and in the interior (everything else, away from the
  image border), :func:`flow_errors`;
- the rigid estimate the readouts hold, and its errors against body 1: the axis in
  degrees, |Omega| relative, v_T (the velocity at the origin ``origin0``) relative to the
  body's RMS point speed, :func:`motion_errors`;
- the smoothing links the masks deleted (:func:`deleted_links`);
- the same run with the feedback switch off (``populations.gate.unit.enabled=false``),
  :func:`compare_feedback`, and with the masks' marks fixed to the true labels
  (:func:`oracle_cut`): what recursive filtering could give at best on that scene;
- for a several-bodies network (``networks/combined_bodies.yaml``: ``gate_<b>``,
  ``members_<b>`` and the readouts ``omega_star_<b>``, ``T<k>_star_<b>`` per body b), the
  bodies it found, matched to the true bodies by their members' labels as
  :func:`netsim.analysis.bodies.match_bodies` does for tracks, and each one's errors
  (:func:`bodies_errors`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

import netsim
from netsim.analysis.scenes import (  # noqa: F401 (re-exported: this module's names)
    bodies_errors,
    boundary_band,
    flow_errors,
    motion_errors,
    network_bodies,
    segmentation_iou,
)

__all__ = ["bodies_errors", "boundary_band", "compare_feedback", "deleted_links", "exact_flow",
           "feedback_off", "flow_errors", "figures", "main", "measure", "motion_errors",
           "network_bodies", "oracle_cut", "run_curves", "segmentation_iou", "size_overrides"]

FEEDBACK_OFF = "populations.gate.unit.enabled=false"
_GATES = ("open_until_marked", "body_gate", "pair_axis_consistency")


def feedback_off(config: str, overrides: Sequence[str] = ()) -> list[str]:
    """The ``--set`` values that turn the feedback off in ``config``'s network: ``enabled:
    false`` for every gate (``open_until_marked`` or ``body_gate`` unit) and every axis
    test that masks votes (``pair_axis_consistency``), so every record votes for every
    body and nothing is cut.

    Examples
    --------
    >>> feedback_off("configs/combined_one_body.yaml") == [FEEDBACK_OFF]
    True
    >>> feedback_off("configs/combined_two_bodies.yaml",
    ...              ["network=../networks/combined_bodies.yaml"])[:2]
    ['populations.gate_1.unit.enabled=false', 'populations.gate_2.unit.enabled=false']
    """
    from netsim.spec.config import load_config

    net = load_config(config, list(overrides)).network
    return [f"populations.{name}.unit.enabled=false" for name, pop in net.populations.items()
            if pop.unit is not None and pop.unit.function in _GATES]


def deleted_links(sim, family: str = "avg0") -> int:
    """Number of existing links of stencil ``family`` whose enabled bit is off.

    Examples
    --------
    >>> sim = netsim.load("configs/combined_one_body.yaml",
    ...                   SMALL)
    >>> deleted_links(sim)
    0
    """
    fam = sim.model.links[family]
    return int((fam.exists & ~fam.enabled).sum())


def run_curves(config: str, steps: int, overrides: Sequence[str] = (), every: int = 10,
               oracle: bool = False) -> dict:
    """Run ``config`` for ``steps`` steps and record, every ``every`` steps (and at the
    last): band and interior endpoint error, deleted links of ``avg0``, and the axis,
    |Omega| and v_T errors (:func:`motion_errors`).  ``oracle``: the masks' marks fixed to
    the true labels of body 1 (:func:`oracle_cut`).

    Examples
    --------
    >>> c = run_curves("configs/combined_one_body.yaml", 4, SMALL, every=2)
    >>> c["step"].tolist(), sorted(c)[:3]
    ([2, 4], ['axis_deg', 'band', 'deleted'])
    """
    sim = netsim.load(config, list(overrides))
    if oracle:
        oracle_cut(sim)
    rows = []
    for s in range(1, steps + 1):
        sim.step()
        if s % every == 0 or s == steps:
            f = flow_errors(sim)
            m = motion_errors(sim)
            rows.append((s, f["band"], f["interior"], deleted_links(sim), m["axis_deg"],
                         m["magnitude_rel"], m["v_T_rel"]))
    keys = ("step", "band", "interior", "deleted", "axis_deg", "magnitude_rel", "v_T_rel")
    arr = np.array(rows, float)
    out = {k: arr[:, i] for i, k in enumerate(keys)}
    out["step"] = out["step"].astype(int)
    out["deleted"] = out["deleted"].astype(int)
    out["sim"] = sim
    return out


def oracle_cut(sim, body: int | None = None) -> None:
    """Fix the marks the feedback masks read (the ``gate`` population) to the true labels
    of frame 0 (``body``: that body only; None: every pixel of any body marked by its
    label's parity, so that links between any two regions are cut) and apply the masks
    now; the gate is never updated again.  What recursive filtering could give at best.
    In a several-bodies network (:func:`network_bodies`) only the cut is fixed: the
    ``labels`` its mask reads hold the true labels (``body``: that body against the rest),
    the gates and votes run as they do.

    Examples
    --------
    >>> sim = netsim.load("configs/combined_one_body.yaml",
    ...                   SMALL)
    >>> oracle_cut(sim)
    >>> deleted_links(sim) > 0
    True
    """
    labels = sim.stimulus.meta["labels"][0]
    if network_bodies(sim.model):  # combined_bodies.yaml: the cut reads labels
        lab = sim.model.populations["labels"]
        value = (labels == body) if body is not None else labels
        for buf in (lab.state, lab.next):
            buf[lab.index["potential"]] = value
        lab.unit = None
        for mask in sim.model.masks:
            if mask.source is lab:
                mask.apply()
                sim._dirty.add(mask.family.target.name)
        return
    gate = sim.model.populations["gate"]
    marks = (labels == body) if body is not None else (labels > 0)
    for f, value in (("output", marks), ("marks", marks), ("closed", ~marks)):
        gate.state[gate.index[f]] = value
        gate.next[gate.index[f]] = value
    gate.unit = None
    fixed = [gate]
    # combined_warped.yaml: the cut reads segment, the gate's marks grown over the depth
    segment = sim.model.populations.get("segment")
    if segment is not None:
        segment.state[segment.index["output"]] = marks
        segment.next[segment.index["output"]] = marks
        segment.unit = None
        fixed.append(segment)
    for mask in sim.model.masks:
        if any(mask.source is p for p in fixed):
            mask.apply()
            sim._dirty.add(mask.family.target.name)


def exact_flow(sim) -> None:
    """Write the scene's exact flow of frame pair ``k`` into ``flow<k>`` (k = 0, 1, 2) and
    remove their Horn-Schunck units, so that they hold it: what the rest of the network
    (3-d flow, point-following, the omega and (|Omega|, v_Tk) spaces, membership, the
    masks) does with perfect optic flow, the upper bound for any flow estimate.  Call it at
    step 0, before stepping.

    Examples
    --------
    >>> sim = netsim.load("configs/combined_one_body.yaml", SMALL)
    >>> exact_flow(sim)
    >>> sim.step(3)
    >>> bool(np.allclose(sim["flow0"].field("u"), sim.stimulus.flow[0, ..., 0]))
    True
    >>> flow_errors(sim)["band"]
    0.0
    """
    flow = sim.stimulus.flow
    for k in range(flow.shape[0]):
        pop = sim.model.populations.get(f"flow{k}")
        if pop is None:
            continue
        for i, f in enumerate(("u", "v")):
            pop.state[pop.index[f]] = flow[k, ..., i]
            pop.next[pop.index[f]] = flow[k, ..., i]
        pop.unit = None


def compare_feedback(config: str, steps: int, overrides: Sequence[str] = ()) -> dict:
    """The same config with and without feedback at the same step count: flow errors
    (:func:`flow_errors`), motion errors and deleted links of each, and the relative
    changes ``band_change`` and ``interior_change`` (feedback / no feedback - 1).

    Examples
    --------
    >>> r = compare_feedback("configs/combined_one_body.yaml", 2, SMALL)
    >>> sorted(r)
    ['band_change', 'feedback', 'interior_change', 'no_feedback']
    """
    out = {}
    for key, extra in (("feedback", []), ("no_feedback", feedback_off(config, overrides))):
        sim = netsim.load(config, list(overrides) + extra)
        sim.step(steps)
        out[key] = dict(flow_errors(sim), deleted=deleted_links(sim), **motion_errors(sim))
    out["band_change"] = out["feedback"]["band"] / out["no_feedback"]["band"] - 1.0
    out["interior_change"] = out["feedback"]["interior"] / out["no_feedback"]["interior"] - 1.0
    return out


def size_overrides(height: int, width: int, focal_length: float, bodies: int = 0,
                   members_axis: bool = True) -> list[str]:
    """``--set`` values that size ``networks/combined.yaml`` for an image of
    ``height`` x ``width`` px and a focal length in px: one members bin per pixel, and
    the 3-d flow units' focal length.  The shipped networks size both from the stimulus
    (``bins: width * height``, ``focal_length: focal_length``); these values are for a
    network that declares numbers, and agree with the stimulus's when it is sized so.
    ``bodies`` > 0: a several-bodies network (``networks/combined_bodies.yaml``,
    ``members_1`` .. ``members_<bodies>``, frame pair 0 only).  ``members_axis`` False:
    the members are retinotopic units (the ``consistency`` unit of
    ``networks/combined_bodies_fine.yaml``), sized by the retina, so only the focal length
    is set.

    Examples
    --------
    >>> size_overrides(32, 32, 32.0)[:2]
    ['populations.members.axis.bins=1024', 'populations.members.axis.range=[0, 1023]']
    >>> size_overrides(32, 32, 32.0, bodies=2)[2:]
    ['populations.members_2.axis.bins=1024', 'populations.members_2.axis.range=[0, 1023]', \
'populations.rec0.unit.focal_length=32.0']
    >>> size_overrides(32, 32, 32.0, bodies=4, members_axis=False)
    ['populations.rec0.unit.focal_length=32.0']
    """
    n = int(height) * int(width)
    out = []
    names = [f"members_{b}" for b in range(1, bodies + 1)] if bodies else ["members"]
    for name in names if members_axis else []:
        out += [f"populations.{name}.axis.bins={n}", f"populations.{name}.axis.range=[0, {n - 1}]"]
    out += [f"populations.rec{k}.unit.focal_length={float(focal_length)}"
            for k in (range(1) if bodies else range(3))]
    return out


#: A 32 x 32 one_body scene and the network sized for it (the examples).
SMALL = ["stimulus.image_size=[32, 32]", "stimulus.focal_length=32"] + size_overrides(32, 32, 32)
#: The same for ``networks/combined_bodies.yaml`` (four bodies).
SMALL_BODIES = (["stimulus.image_size=[32, 32]", "stimulus.focal_length=32"]
                + size_overrides(32, 32, 32, bodies=4))
#: The same for ``networks/combined_bodies_fine.yaml`` (retinotopic members).
SMALL_FINE = (["stimulus.image_size=[32, 32]", "stimulus.focal_length=32"]
              + size_overrides(32, 32, 32, bodies=4, members_axis=False))


def measure(scenes: Sequence[str] = ("one_body", "two_bodies"), steps: int = 300,
            overrides: Sequence[str] = (),
            runs: Sequence[str] = ("feedback", "no feedback", "oracle cut")) -> list[dict]:
    """For each shipped ``configs/combined_<scene>.yaml``: feedback on, off, and the
    oracle cut (:func:`oracle_cut`, body 1), ``steps`` steps each; one row per run with
    the band and interior endpoint errors, deleted links and the motion errors (of body 1;
    ``runs``: which of the three;
    for a several-bodies network, :func:`bodies_errors`, and the oracle cuts every body's
    outline).

    Examples
    --------
    >>> rows = measure(["one_body"], 2, SMALL)
    >>> [r["run"] for r in rows]
    ['feedback', 'no feedback', 'oracle cut']
    """
    from netsim.shipped import shipped_dir

    rows = []
    for scene in scenes:
        config = str(shipped_dir() / "configs" / f"combined_{scene}.yaml")
        for run, extra, oracle in (("feedback", [], False), ("no feedback", [FEEDBACK_OFF], False),
                                   ("oracle cut", [], True)):
            if run not in runs:
                continue
            if extra == [FEEDBACK_OFF]:
                extra = feedback_off(config, overrides)
            sim = netsim.load(config, list(overrides) + extra)
            several = network_bodies(sim.model) > 0
            if oracle:
                oracle_cut(sim, body=None if several else 1)
            sim.step(steps)
            row = dict(scene=scene, run=run, steps=steps, **flow_errors(sim),
                       deleted=deleted_links(sim))
            if several:
                row.update(bodies_errors(sim))
            else:
                row.update(motion_errors(sim))
            rows.append(row)
    return rows


def figures(out: str, scene: str = "one_body", steps: int = 300, every: int = 10,
            overrides: Sequence[str] = ()) -> list:
    """The combined network's figures (issue 10 item 8) for ``configs/combined_<scene>``:
    ``recursive_filtering.png`` (Figure 5's counterpart after ``steps`` steps with
    feedback: the members dark, the deleted smoothing links of ``avg0`` red) and
    ``convergence.png`` (band and interior error, axis error and deleted links against
    step, with and without feedback), written into folder ``out``.

    Examples
    --------
    >>> import tempfile
    >>> [p.name for p in figures(tempfile.mkdtemp(), steps=4, every=2, overrides=SMALL)]
    ['recursive_filtering.png', 'convergence.png']
    """
    from netsim.shipped import shipped_dir
    from netsim.viz.combined import save_combined_figures

    config = str(shipped_dir() / "configs" / f"combined_{scene}.yaml")
    on = run_curves(config, steps, overrides, every)
    off = run_curves(config, steps, list(overrides) + [FEEDBACK_OFF], every)
    sim = on.pop("sim")
    off.pop("sim")
    gate = sim["gate"]
    return save_combined_figures(out, sim.stimulus.frames[0], gate.field("marks") > 0.5,
                                 sim.model.links["avg0"], {"feedback": on, "no feedback": off})


def main(argv: Sequence[str] | None = None) -> None:
    """``python -m netsim.paper.combined [--steps N] [SCENE ...]``: print :func:`measure`.

    Examples
    --------
    >>> main(["--steps", "0", "one_body", "--small"])  # doctest: +ELLIPSIS
    scene       run          band px  interior px  deleted  axis deg  |Omega| rel  v_T rel
    one_body    feedback ...
    """
    import argparse

    ap = argparse.ArgumentParser(prog="python -m netsim.paper.combined",
                                 description="The combined network with and without feedback.")
    ap.add_argument("scenes", nargs="*", default=["one_body", "two_bodies"])
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--small", action="store_true", help="a 32 x 32 scene (a quick look)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a config override for every run (as netsim run --set)")
    ap.add_argument("--runs", default="feedback,no feedback,oracle cut",
                    help="comma-separated runs of each scene (default: all three)")
    ap.add_argument("--figures", default=None, metavar="DIR",
                    help="also write the first scene's figures into DIR (figures())")
    args = ap.parse_args(argv)
    overrides = (SMALL if args.small else []) + list(args.set)
    if args.figures:
        figures(args.figures, args.scenes[0], args.steps, overrides=overrides)
    rows = measure(args.scenes, args.steps, overrides, args.runs.split(","))
    print(f"{'scene':<11} {'run':<12} {'band px':>7}  {'interior px':>11}  {'deleted':>7}  "
          f"{'axis deg':>8}  {'|Omega| rel':>11}  {'v_T rel':>7}")
    for r in rows:
        if "bodies" not in r:
            print(f"{r['scene']:<11} {r['run']:<12} {r['band']:>7.3f}  {r['interior']:>11.3f}  "
                  f"{r['deleted']:>7d}  {r['axis_deg']:>8.1f}  {r['magnitude_rel']:>11.3f}  "
                  f"{r['v_T_rel']:>7.3f}")
            continue
        print(f"{r['scene']:<11} {r['run']:<12} {r['band']:>7.3f}  {r['interior']:>11.3f}  "
              f"{r['deleted']:>7d}  bodies: {r['n_found']} found of {r['n_true']}, "
              f"{r['duplicates']} duplicate, {r['phantoms']} phantom, {r['missed']} missed")
        for b in r["bodies"]:
            if b["truth"] <= 0:
                print(f"{'':<25}body {b['body']}: a phantom ({b['n_members']} members)")
                continue
            print(f"{'':<25}body {b['body']} = true body {b['truth']}: axis "
                  f"{b['axis_deg']:.2f} deg, |Omega| {b['magnitude_rel']:.3f}, v_T "
                  f"{b['v_T_rel']:.3f}, IoU {b['iou']:.3f} ({b['n_members']} members)")


def _main() -> int:
    """``main`` as a command: a user's mistake (a bad ``--set`` key or value, a scene with
    no shipped config) is one line on stderr and exit code 2, as ``netsim``'s own."""
    import sys

    from netsim.errors import NetsimError

    try:
        main()
    except NetsimError as exc:
        sys.stderr.write(f"python -m netsim.paper.combined: error: {exc.one_line()}\n")
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
