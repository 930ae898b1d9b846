"""Faults stop the run and keep what was recorded; scenario events act at their tick."""

import numpy as np
from fmpy.util import read_csv

from tests.cosim import helpers
from tests.cosim.conftest import chain


def faulty_diagram(error="value"):
    return {
        "experiment": {"stop": 1.0, "step": 0.01},
        "components": {
            "ramp": {"kind": "python", "class": "tests.cosim.helpers.Ramp"},
            "bad": {"kind": "python", "class": "tests.cosim.helpers.Faulty",
                    "parameters": {"at": 0.5, "error": error}},
        },
        "connections": {"bad.u": "ramp.y"},
    }


def test_exception_in_a_block_stops_keeps_and_writes_the_results(run, tmp_path):
    helpers.TERMINATED.clear()
    r = run(faulty_diagram(), out_dir=tmp_path)
    assert r.status == "stopped"
    assert "component bad" in r.reason and "ValueError: the block broke" in r.reason and "t = 0.5 s" in r.reason
    assert r.fault["component"] == "bad" and r.fault["time"] == 0.5
    # the points up to and including t = 0.5 (recorded before the failing step) are kept
    np.testing.assert_allclose(r.signals["time"], np.arange(51) * 0.01)
    on_disk = read_csv(r.files["csv"])
    np.testing.assert_array_equal(on_disk["bad.y"], r.signals["bad.y"])
    assert helpers.TERMINATED == ["bad"]  # terminate() ran after the fault


def test_ctrl_c_stops_the_run_like_a_fault(run):
    r = run(faulty_diagram(error="interrupt"))
    assert r.status == "stopped" and "interrupted (Ctrl-C)" in r.reason and len(r.signals) == 51


def test_nan_into_an_fmu_is_reported_as_the_nan_not_as_the_fmu_refusing_it(run, tmp_path):
    raw = chain(stop=0.1, loop=False)
    raw["events"] = [{"time": 0.05, "override": "g1.u", "value": float("nan")}]
    r = run(raw, out_dir=tmp_path)
    assert r.status == "stopped"
    assert r.fault == {"component": "g1", "signal": "g1.u (override)", "time": 0.05,
                       "reason": "nan on a connection"}
    assert r.signals["time"][-1] == 0.049 and np.isfinite(r.signals["g1.y"]).all()
    assert len(read_csv(r.files["csv"])) == 50


def test_nan_from_an_output_names_component_signal_and_time_and_is_recorded(run):
    raw = {
        "experiment": {"stop": 0.1, "step": 0.01},
        "components": {
            "ramp": {"kind": "python", "class": "tests.cosim.helpers.Ramp"},
            "g": {"kind": "python", "class": "spinexo.cosim.blocks.Gain", "parameters": {"k": 0.0}},
        },
        "connections": {"g.u": "ramp.y"},
        "events": [{"time": 0.05, "set": "g.k", "value": float("inf")}],
    }
    r = run(raw)
    assert r.status == "stopped" and r.fault["component"] == "g" and r.fault["signal"] == "g.y"
    assert "inf on a connection at t = 0.05 s (component g, signal g.y)" == r.reason
    assert r.signals["time"][-1] == 0.05 and np.isinf(r.signals["g.y"][-1])


def test_parameter_event_changes_the_fmu_at_its_tick(run):
    raw = chain(stop=0.1, loop=False)
    raw["events"] = [{"time": 0.04, "set": "g1.k", "value": 3.0}]
    s = run(raw).signals
    before = s["time"] < 0.04 - 1e-12
    np.testing.assert_array_equal(s["g1.y"][before], 2.0 * s["osc.x"][before])
    np.testing.assert_array_equal(s["g1.y"][~before], 3.0 * s["osc.x"][~before])


def test_override_of_an_input_holds_then_releases(run):
    raw = chain(stop=0.1, loop=False)
    raw["record"] = {"signals": ["osc.x", "g1.u", "g1.y"]}
    raw["events"] = [{"time": 0.02, "override": "g1.u", "value": "5 mm", "until": 0.06}]
    s = run(raw).signals
    active = (s["time"] > 0.02 - 1e-12) & (s["time"] < 0.06 - 1e-12)
    np.testing.assert_array_equal(s["g1.u"][active], 0.005)
    np.testing.assert_array_equal(s["g1.y"][active], 0.010)
    np.testing.assert_array_equal(s["g1.u"][~active], s["osc.x"][~active])


def test_override_of_an_output_reaches_every_consumer_but_not_the_record_of_the_output(run):
    raw = chain(stop=0.05, loop=False)
    raw["components"]["g3"] = {"kind": "fmu", "fmu": "builtin:test_gain"}
    raw["connections"]["g3.u"] = "osc.x"
    raw["events"] = [{"time": 0.0, "override": "osc.x", "value": 1.0}]
    s = run(raw).signals
    np.testing.assert_array_equal(s["g1.y"], 2.0)
    np.testing.assert_array_equal(s["g3.y"], 1.0)
    assert s["osc.x"][0] == 0.1  # the oscillator's own output is recorded as it is


def test_experiment_seed_reaches_components_that_take_one_and_is_recorded(run, tmp_path):
    import json

    raw = {
        "experiment": {"stop": 0.01, "step": 1e-3, "seed": 42},
        "components": {"a": {"kind": "python", "class": "tests.cosim.helpers.Noise"},
                       "b": {"kind": "python", "class": "tests.cosim.helpers.Noise", "parameters": {"seed": 7}}},
    }
    r = run(raw, out_dir=tmp_path)
    expected = np.random.default_rng(42).standard_normal(11)
    np.testing.assert_array_equal(r.signals["a.y"], expected)
    np.testing.assert_array_equal(r.signals["b.y"], np.random.default_rng(7).standard_normal(11))
    seeds = json.loads(r.files["json"].read_text())["seeds"]
    assert seeds == {"experiment": 42, "a.seed": 42, "b.seed": 7}
