"""Runs of the combined networks that slow tests share: each run is stepped the first time a
test asks for it, scored, and kept for the module's other tests."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import netsim


class LazyRuns(dict):
    """``runs[key]``: the scores of ``runs_by_key[key] = (config, overrides)`` after
    ``steps`` steps, ``score(sim)``; run once, printed (the numbers the docs quote, with
    ``pytest -s``).  ``extra(config, overrides)`` adds overrides to the keys ending
    ``_off`` (the feedback switch, :func:`netsim.paper.combined.feedback_off`)."""

    def __init__(self, runs_by_key: Mapping[str, tuple[str, Sequence[str]]], steps: int,
                 score: Callable[[object], dict],
                 extra: Callable[[str, list], list] | None = None) -> None:
        super().__init__()
        self.runs_by_key, self.steps, self.score, self.extra = runs_by_key, steps, score, extra

    def __missing__(self, key: str) -> dict:
        config, overrides = self.runs_by_key[key]
        overrides = list(overrides)
        if self.extra is not None and key.endswith("_off"):
            overrides += self.extra(config, overrides)
        sim = netsim.load(config, overrides)
        sim.step(self.steps)
        self[key] = self.score(sim)
        print(key, self[key])
        return self[key]

    def change(self, on: str, off: str, what: str) -> float:
        """The relative change of score ``what`` from run ``off`` to run ``on``."""
        return self[on][what] / self[off][what] - 1.0
