"""``write_figures`` draws in forked workers by default: the same files, byte for byte, as
drawing them one after the other in this process."""

import multiprocessing as mp

import pytest

from netsim.paper import run_rigid
from netsim.paper.figures import write_figures


@pytest.mark.slow  # 14 s: two experiments and fourteen figures
@pytest.mark.skipif("fork" not in mp.get_all_start_methods(), reason="needs fork")
def test_two_workers_write_the_same_bytes_as_one(tmp_path):
    runs = {n: run_rigid(f"configs/{n}.yaml", ["stimulus.n_frames=3"])
            for n in ("experiment1", "experiment2")}
    one = write_figures(runs, tmp_path / "one", workers=1)
    two = write_figures(runs, tmp_path / "two", workers=2)
    assert list(one) == list(two) == [6, 7, 8, 9, 10, 11, 12]
    for number in one:
        assert two[number].parent == tmp_path / "two"
        assert one[number].read_bytes() == two[number].read_bytes(), number
    # Nothing but the figures (no temporary file of a worker) is left in either folder.
    assert sorted(p.name for p in (tmp_path / "two").iterdir()) == \
        sorted(p.name for p in (tmp_path / "one").iterdir())
