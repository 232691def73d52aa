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


@pytest.mark.skipif("fork" not in mp.get_all_start_methods(), reason="needs fork")
def test_a_job_submitted_later_sees_what_was_made_after_the_first_fork(tmp_path):
    from netsim.paper.figures import FigureDrawer

    made = {}

    def write(key):
        def job(path):
            path.write_text(made[key])  # a KeyError in a worker forked too early
            return path
        return job

    with FigureDrawer(tmp_path / "figs", workers=2) as drawer:
        made["a"] = "first run"
        drawer.submit([(1, write("a"))])
        made["b"] = "second run"  # made while figure 1 may still be drawn
        drawer.submit([(2, write("b")), (3, write("a"))])
        paths = drawer.wait()
    assert list(paths) == [1, 2, 3]
    assert [paths[n].read_text() for n in paths] == ["first run", "second run", "first run"]


@pytest.mark.parametrize("workers", [1, 2])
def test_a_failing_figure_leaves_nothing_behind(tmp_path, workers):
    from netsim.paper.figures import FigureDrawer

    def good(path):
        path.write_text("ok")
        return path

    def bad(path):
        raise ValueError("no such axis")

    out = tmp_path / "figs"
    with pytest.raises((RuntimeError, ValueError), match="no such axis"):
        with FigureDrawer(out, workers=workers) as drawer:
            drawer.submit([(1, good), (2, bad), (3, good)])
            drawer.wait()
    assert not out.exists()  # the drawer made it, and removed it with what it held


@pytest.mark.skipif("fork" not in mp.get_all_start_methods(), reason="needs fork")
def test_a_ctrl_c_while_workers_write_leaves_no_temporary_file(tmp_path):
    import time

    from netsim import atomic
    from netsim.paper.figures import FigureDrawer

    def slow(path):
        with atomic.replacing(path, suffix=".png") as tmp:
            tmp.write_bytes(b"half a figure")
            time.sleep(30)  # interrupted here, its temporary file on disk
        return path

    out = tmp_path / "figs"
    with pytest.raises(KeyboardInterrupt):
        with FigureDrawer(out, workers=2) as drawer:
            drawer.submit([(1, slow), (2, slow)])
            deadline = time.time() + 20
            while len(list(out.glob(".*.tmp*"))) < 2 and time.time() < deadline:
                time.sleep(0.02)
            assert len(list(out.glob(".*.tmp*"))) == 2  # both are mid-write
            raise KeyboardInterrupt
    assert not out.exists()
