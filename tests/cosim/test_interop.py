"""The same system of FMUs run by our master (Jacobi), by libcosim from the SSP file we export,
and by fmpy.ssp: equal trajectories, and where they differ, the exact reason, checked."""

import numpy as np
import pytest

from spinexo.cosim.diagram import diagram_from_dict, load_diagram
from spinexo.cosim.run import RunOptions, run_diagram
from spinexo.cosim.ssp import export_ssp, read_ssp
from tests.cosim.conftest import chain

STEPS = 200
SIGNALS = ["osc.x", "osc.v", "g1.y", "g2.y"]


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    raw = chain(stop=STEPS * 1e-3, algorithm="jacobi")
    raw["components"]["osc"]["parameters"].update({"k": 400.0, "c": 0.5})
    path = tmp_path_factory.mktemp("ssp") / "chain.ssp"
    assert export_ssp(diagram_from_dict(raw), path) == []
    ours = run_diagram(diagram_from_dict(raw), RunOptions()).signals
    return raw, path, ours


def test_ssp_round_trip_runs_identically(exported):
    raw, path, ours = exported
    again = run_diagram(load_diagram(path), RunOptions()).signals
    for name in SIGNALS:
        np.testing.assert_array_equal(again[name], ours[name])
    assert read_ssp(path)["experiment"]["algorithm"] == "jacobi"


def run_libcosim(path) -> np.ndarray:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(str(path))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    slaves = {info.name.decode(): info.index for info in execution.slave_infos()}
    refs = {(name, v.name.decode()): v.reference
            for name, index in slaves.items() for v in execution.slave_variables(index)}
    rows = []
    for _ in range(STEPS):
        execution.step(1)
        rows.append([observer.last_real_values(slaves[s.split(".")[0]], [refs[tuple(s.split("."))]])[0]
                     for s in SIGNALS])
    return np.array(rows)


def test_libcosim_equals_our_jacobi_up_to_its_step_sizes(exported, monkeypatch):
    from spinexo.cosim.fmu import Fmu2Participant

    raw, path, ours = exported
    theirs = run_libcosim(path)
    # libcosim also iterates initial values to consistency, then steps every FMU from the
    # outputs of the previous point (Jacobi); its observer reads after each step: t_1 ... t_N.
    # The one difference: its time is integer nanoseconds and each doStep gets the step as
    # t_{k+1} - t_k in doubles, which is off 0.001 by an ulp at some k. Equal to 1e-15 ...
    for k, name in enumerate(SIGNALS):
        np.testing.assert_allclose(theirs[:, k], ours[name][1:], rtol=1e-13, atol=1e-16)
    assert not np.array_equal(theirs[:, 0], ours["osc.x"][1:])

    # ... and bit for bit once our FMU participants are handed the same step sizes
    do_step = Fmu2Participant.do_step

    def libcosim_step(self, time, step):
        k, n = round(time / 1e-3), round(step / 1e-3)
        start, end = (k * 1_000_000) / 1e9, ((k + n) * 1_000_000) / 1e9
        do_step(self, start, end - start)

    monkeypatch.setattr(Fmu2Participant, "do_step", libcosim_step)
    same_steps = run_diagram(diagram_from_dict(raw), RunOptions()).signals
    for k, name in enumerate(SIGNALS):
        np.testing.assert_array_equal(theirs[:, k], same_steps[name][1:])


def test_fmpy_ssp_differs_only_by_zero_initial_inputs_and_its_time_labels(exported):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet

    raw, path, ours = exported
    # fmpy.ssp ignores the parameter bindings in the file: hand them over as one set
    parameters = ParameterSet(parameters=[
        Parameter(name=f"{name}.{key}", type="Real", value=str(value))
        for name, spec in raw["components"].items() for key, value in spec["parameters"].items()])
    theirs = simulate_ssp(str(path), stop_time=STEPS * 1e-3, step_size=1e-3, parameter_set=parameters)
    # Reason 1: fmpy.ssp starts every connector at 0.0 instead of propagating the initial
    # outputs, so its first step runs with zero inputs. Reason 2: its row labelled t_k holds
    # the values after the step from t_k, i.e. at t_{k+1}. Our Jacobi with the inputs held at
    # zero over the first step, read one row later, is then the same run.
    zeroed = dict(raw, events=[{"time": 0.0, "until": 1e-3, "override": f"{c}.u", "value": 0.0}
                               for c in ("osc", "g1", "g2")])
    shifted = run_diagram(diagram_from_dict(zeroed), RunOptions()).signals
    n = min(len(theirs), STEPS)
    for name in SIGNALS:
        np.testing.assert_array_equal(theirs[name][:n], shifted[name][1:n + 1])
    # and without the zeroing the runs really differ (the reason is needed)
    assert not np.array_equal(theirs["g2.y"][:n], ours["g2.y"][1:n + 1])
