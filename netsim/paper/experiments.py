"""Run the paper's Experiments 1 and 2 through the rigid-motion network and score them.

:func:`run_rigid` loads a config (``configs/experiment1.yaml``, ``configs/experiment2.yaml``
or any config of ``networks/rigid_motion*.yaml``), steps the network frame by frame,
keeps a snapshot of every parameter space at the end of each frame (for the figures),
and reads the motion estimate the network holds (its ``motion`` population, fed by a
``rigid_estimate`` link: the axis omega (coarse + rescaled space, the sign resolved by
the magnitude stage), |Omega| (the spin stage's M*), the translation at the origin
advanced by (4.2); ``motion_frames`` for the nine-frame sums), and the screw axis.
:func:`motion_errors` compares it with the stimulus's ground truth (both live in
:mod:`netsim.analysis.rigid`, which ``netsim run`` uses for its answer too).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from netsim.analysis.rigid import (  # noqa: F401  (_estimate and the names: bench/rigid.py)
    OMEGA,
    SPACES,
    TRANS,
    TRANS_FINE,
    Frame,
    _estimate,
    motion_errors,
    snapshot,
)
from netsim.shipped import shipped_dir

__all__ = ["Frame", "RigidRun", "load_rigid", "motion_errors", "run_rigid", "step_rigid"]

SHIPPED = shipped_dir()  # holds the shipped configs/ and networks/


@dataclass
class RigidRun:
    """One experiment: the simulator, the per-frame snapshots and the final answers."""

    name: str
    config: str
    sim: object
    frames: list[Frame]
    seconds: float
    axes: dict[str, tuple] = field(default_factory=dict)

    @property
    def stimulus(self):
        return self.sim.stimulus

    @property
    def final(self) -> Frame:
        return self.frames[-1]

    def errors(self) -> dict:
        return motion_errors(self.final, self.stimulus)


def run_rigid(config: str | Path, overrides=(), *, progress: bool = False,
              tracks=None) -> RigidRun:
    """Run a rigid-motion config frame by frame, keeping a snapshot of each frame.

    Parameters
    ----------
    config : path
        A config of ``networks/rigid_motion.yaml`` (or a variant) with a ``rigid_tracks``
        stimulus.
    overrides : sequence of str
        ``KEY=VALUE`` as for ``netsim run --set``.
    progress : bool
        Show a progress bar over the frames.
    tracks : Tracks, optional
        Feed these tracks instead of the config's stimulus (e.g. tracks from an image +
        depth sequence, :mod:`netsim.paper.image_tracks`); the network is sized for them.

    Examples
    --------
    >>> run = run_rigid("configs/experiment1.yaml")   # doctest: +SKIP
    >>> run.errors()["omega_deg"] < 0.1                # doctest: +SKIP
    True
    """
    return step_rigid(load_rigid(config, overrides, tracks=tracks), config,
                      progress=progress)


def load_rigid(config: str | Path, overrides=(), *, tracks=None):
    """The simulator :func:`run_rigid` steps: built, its stimulus loaded and checked
    (``sim.stimulus``), not yet stepped, so a caller can check the stimulus (e.g. for
    truth) before anything runs.

    Examples
    --------
    >>> sim = load_rigid("configs/experiment1.yaml")   # doctest: +SKIP
    >>> sim.n_steps, sim.stimulus.n_frames             # doctest: +SKIP
    (0, 9)
    """
    import netsim

    overrides = list(overrides)
    if tracks is not None:
        n = tracks.n_points
        overrides += [f"stimulus.n_points={n}", "stimulus.noise_ratio=0.0",
                      f"stimulus.n_frames={tracks.n_frames}",
                      f"populations.members.axis.bins={n}",
                      f"populations.members.axis.range=[0, {max(n - 1, 1)}]"]
    sim = netsim.load(config, overrides)
    if tracks is not None:
        sim = _with_tracks(sim, tracks)
    every = int(sim.experiment.config["input"]["every"])
    members = sim.model.populations.get("members")
    if members is not None and members.shape[-1] != sim.stimulus.n_points:
        from netsim.errors import NetsimError

        n = sim.stimulus.n_points
        raise NetsimError(f"population 'members' has {members.shape[-1]} record bins but the "
                          f"stimulus has {n} records; set populations.members.axis to "
                          f"{{bins: {n}, range: [0, {max(n - 1, 1)}]}}",
                          file=str(config), key="populations.members.axis")
    for pop in sim.model.populations.values():  # the clocks must tick with the input
        if pop.unit is not None and pop.unit.name in ("frame_accumulator", "frame_delay") \
                and int(pop.params["every"]) != every:
            from netsim.errors import NetsimError

            raise NetsimError(f"population '{pop.name}' counts frames of "
                              f"{pop.params['every']} steps but input.every is {every}",
                              file=str(config), key="input.every")
    return sim


def step_rigid(sim, config: str | Path, *, progress: bool = False) -> RigidRun:
    """Step a :func:`load_rigid` simulator frame by frame to the stimulus' end, keeping a
    snapshot of each frame (:func:`run_rigid` is both).

    Examples
    --------
    >>> sim = load_rigid("configs/experiment1.yaml", ["stimulus.n_frames=3"])
    >>> run = step_rigid(sim, "configs/experiment1.yaml")
    >>> len(run.frames), sim.n_steps == 3 * int(sim.experiment.config["input"]["every"])
    (3, True)
    """
    every = int(sim.experiment.config["input"]["every"])
    n_frames = sim.stimulus.n_frames
    frames: list[Frame] = []
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n_frames, unit="frame", desc=sim.experiment.name, leave=False)
    start = time.perf_counter()
    pops = sim.model.populations
    for k in range(n_frames):
        sim.step(every)
        frames.append(snapshot(sim, k))
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    seconds = time.perf_counter() - start
    axes = {s: tuple(pops[s].axes) for s in SPACES if s in pops}
    return RigidRun(sim.experiment.name, str(config), sim, frames, seconds, axes)


def _with_tracks(sim, tracks):
    """A simulator of the same model whose input schedule plays ``tracks``."""
    from netsim.simulate import InputSchedule, Simulator
    from netsim.stimuli.rigid import tracks_frames

    old = sim.inputs
    frames = tracks_frames(tracks, old.fields).astype(old.frames.dtype)
    inputs = InputSchedule(frames, old.population, old.fields, old.every, old.start,
                           stacked=True)
    cfg = sim.experiment.config
    probes = [(p["population"], p["fields"], p["every"]) for p in cfg["probes"]]
    new = Simulator(sim.model, seed=cfg["seed"], inputs=inputs, probes=probes,
                    threads=sim.threads)
    new.experiment = sim.experiment
    new.stimulus = tracks
    return new
