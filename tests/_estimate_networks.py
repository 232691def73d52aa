"""A small network around one ``rigid_estimate`` link, for the tests of that link
(tests/builder/test_consistency.py, tests/analysis/test_estimate_state.py): an omega space
``w`` and three (|Omega|, v_Tk) spaces ``T<k>`` on 21-bin axes over [-1, 1], their readouts,
the records and a one-unit ``motion`` population fed by the link."""

from __future__ import annotations

from netsim.builder.links.estimate import ESTIMATE_FIELDS
from netsim.spec.network import network_from_data


def estimate_network(record_fields, origin0=(0.0, 0.0, 0.0), **estimate):
    """The network spec; ``estimate``: more parameters of the ``est`` link (origin,
    combine, ...)."""
    ax = lambda n: {"name": n, "range": [-1, 1], "bins": 21}  # noqa: E731
    pops = {"records": {"kind": "retinotopic", "fields": list(record_fields)},
            "w": {"kind": "parameter", "axes": [ax("omega_y"), ax("omega_z")]},
            "motion": {"kind": "value", "axis": {"name": "e", "range": [0, 1], "bins": 1},
                       "fields": list(ESTIMATE_FIELDS), "unit": {"function": "delay"},
                       "sites": {"input": {}}}}
    links = {"w_star": {"kind": "readout", "from": "w", "refine": "none"}}
    for k in "xyz":
        pops[f"T{k}"] = {"kind": "parameter", "axes": [ax("m"), ax("v")]}
        links[f"T{k}_star"] = {"kind": "readout", "from": f"T{k}", "refine": "none"}
    links["est"] = {"kind": "rigid_estimate", "from": "records", "to": "motion.input",
                    "readouts": ["w_star", "Tx_star", "Ty_star", "Tz_star"],
                    "omega": ["w_star"], "translation": ["Tx_star", "Ty_star", "Tz_star"],
                    "origin0": list(origin0), **estimate}
    return network_from_data({"name": "e", "retina": [1, 4], "populations": pops,
                              "links": links})
