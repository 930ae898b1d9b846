"""Fixtures of the cosim tests: diagrams built from dicts, the test FMUs."""

import pytest

from spinexo.cosim.diagram import diagram_from_dict
from spinexo.cosim.run import RunOptions, run_diagram


@pytest.fixture
def run():
    """run(dict, **options) -> RunResult for a diagram given as a dict."""

    def _run(raw, overrides=(), **options):
        return run_diagram(diagram_from_dict(raw, overrides=list(overrides)),
                           RunOptions(overrides=tuple(overrides), **options))

    return _run


@pytest.fixture(scope="session")
def test_fmus():
    from spinexo.fmus import fmu_path

    return {"gain": fmu_path("test_gain"), "oscillator": fmu_path("test_oscillator")}


def chain(stop=0.2, step=1e-3, loop=True, **experiment):
    """oscillator -> gain (k=2) -> gain (k=-0.5) [-> back into the oscillator]."""
    raw = {
        "experiment": {"stop": stop, "step": step, **experiment},
        "components": {
            "osc": {"kind": "fmu", "fmu": "builtin:test_oscillator", "parameters": {"x0": 0.1}},
            "g1": {"kind": "fmu", "fmu": "builtin:test_gain", "parameters": {"k": 2.0}},
            "g2": {"kind": "fmu", "fmu": "builtin:test_gain", "parameters": {"k": -0.5}},
        },
        "connections": {"g1.u": "osc.x", "g2.u": "g1.y"},
    }
    if loop:
        raw["connections"]["osc.u"] = "g2.y"
    return raw
