"""netsim validate: unit, link and byte counts and the pipeline depth of a network.
"""

from __future__ import annotations

from conftest import ROOT

SINUSOID = str(ROOT / "configs/hs_sinusoid1.yaml")


def test_validate_reports_sizes(cli):
    rc, out, err = cli("validate", SINUSOID, str(ROOT / "networks/horn_schunck.yaml"))
    assert rc == 0, err
    lines = out.splitlines()
    # 3 populations of 100 x 100 with 2 + 3 + 2 fields, double-buffered float64.
    assert "30,000 units" in lines[0] and f"{2 * 8 * 7 * 100 * 100:,} bytes" in lines[0]
    assert "pipeline depth 2" in lines[0]
    assert lines[1].startswith("ok ") and "3 populations, 3 link families" in lines[1]
