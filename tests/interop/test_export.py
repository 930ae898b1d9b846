"""spinexo export-fmu: the FMU behaves like the python-control controller it was made from."""

import json
import zipfile

import numpy as np
import pytest

from spinexo.cli import main
from spinexo.controllers import HARDWARE_INPUTS, OUTPUTS
from spinexo.cosim.fmu import FmuDescription, make_fmu_participant
from spinexo.cosim.participant import StepError
from spinexo.interop import matrix


def resources(fmu, name):
    with zipfile.ZipFile(fmu) as archive:
        return archive.read(f"resources/{name}")


def test_interface_units_and_fmpy_validation(controller_fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(controller_fmu)) == []
    description = FmuDescription(controller_fmu, "test")
    assert description.inputs == HARDWARE_INPUTS and description.outputs == OUTPUTS
    units = {name: description.variables[name].unit for name in ("q_meas[1]", "f_meas[6]", "duty[3]",
                                                                 "X_hat[4]", "X_hat_dot[2]", "F[6]", "theta_hat[2]")}
    assert units == {"q_meas[1]": "m", "f_meas[6]": "N", "duty[3]": "1", "X_hat[4]": "rad",
                     "X_hat_dot[2]": "m/s", "F[6]": "N.m", "theta_hat[2]": "kg.m2"}
    assert float(description.model.defaultExperiment.stepSize) == 1e-3
    spec = json.loads(resources(controller_fmu, "controller.json"))
    name, parameters = matrix.LOOP_CONTROLLER
    assert (spec["controller"], spec["parameters"]) == (name, parameters)


def test_in_a_closed_loop_it_equals_python_control_up_to_one_ulp_of_time(controller_fmu, monkeypatch):
    with_fmu = matrix.run_spinexo(matrix.closed_loop(controller_fmu), matrix.LOOP_STEPS)
    native = matrix.run_spinexo(matrix.closed_loop(None), matrix.LOOP_STEPS)
    cell = matrix.compare(native, with_fmu)
    assert cell.ok and cell.error < 1e-13
    # The reason: spinexo.cosim.pycontrol.ControlParticipant evaluates its outputs at
    # t_k + h (an addition) while the FMU counts periods, t_0 + k dt, as the master counts ticks;
    # the trajectory block sees the two times, an ulp apart. With the participant's output time
    # on the tick grid, the runs are the same bit for bit.
    from spinexo.cosim.pycontrol import ControlParticipant

    do_step = ControlParticipant.do_step

    def on_ticks(self, time, step):
        do_step(self, time, step)
        self._time = round(self._time / matrix.STEP) * matrix.STEP

    monkeypatch.setattr(ControlParticipant, "do_step", on_ticks)
    on_grid = matrix.run_spinexo(matrix.closed_loop(None), matrix.LOOP_STEPS)
    assert matrix.compare(on_grid, with_fmu).status == "equal"


def participant(fmu):
    description = FmuDescription(fmu, "test")
    unit = make_fmu_participant("c", description, description.inputs, description.outputs, {}, "test")
    unit.setup(0.0)
    unit.set_inputs(np.array([float(description.variables[n].start) for n in description.inputs]))
    unit.exit_initialization()
    return unit


def test_a_step_of_several_periods_equals_that_many_single_steps(controller_fmu):
    single, double = participant(controller_fmu), participant(controller_fmu)
    try:
        for k in range(10):
            single.do_step(k * 1e-3, 1e-3)
        for k in range(5):
            double.do_step(k * 2e-3, 2e-3)
        np.testing.assert_array_equal(single.get_outputs(), double.get_outputs())
        with pytest.raises(StepError, match="fmi2DoStep returned discard"):
            single.do_step(10e-3, 1.5e-3)
    finally:
        single.terminate()
        double.terminate()


_REFUSED_STEP = """
import sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

path = sys.argv[1]
description = read_model_description(path)
fmu = FMU2Slave(guid=description.guid, unzipDirectory=extract(path),
                modelIdentifier=description.coSimulation.modelIdentifier, instanceName="c")
fmu.instantiate(loggingOn=True)
fmu.setDebugLogging(True, [])  # pythonfmu forwards messages only with debug logging on
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
fmu.doStep(0.0, 2e-3)
try:
    fmu.doStep(2e-3, 1.5e-3)
except Exception as error:
    print("refused:", error)
fmu.terminate()
fmu.freeInstance()
"""


def test_a_step_that_is_no_whole_number_of_periods_is_refused_with_a_message(controller_fmu):
    """In a fresh process. Inside the whole test session, after other FMPy instances of
    pythonfmu FMUs came and went, this instance's log message was lost in one CI run and its
    doStep crashed the process in another: pythonfmu's binary seems to keep a logger from an
    earlier instance (not proven; its C++ sources are not in the wheel)."""
    import subprocess
    import sys

    run = subprocess.run([sys.executable, "-c", _REFUSED_STEP, str(controller_fmu)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert "refused:" in run.stdout and "status 2 (discard)" in run.stdout
    assert ("controller impedance: communication step 0.0015 s is not a whole number of controller "
            "periods (dt = 0.001 s)") in run.stdout


def test_export_a_diagram_component_with_its_robot_file(tmp_path, capsys):
    from spinexo.model.parameters import default_path

    robot = default_path().read_text().replace("mass = 0.502 ", "mass = 0.602 ", 1)
    (tmp_path / "heavy.toml").write_text(robot)
    (tmp_path / "loop.toml").write_text(
        '[experiment]\nstop = 0.01\nstep = "1 ms"\n'
        '[components.ctrl]\nkind = "controller"\ncontroller = "idc"\n'
        '[components.ctrl.parameters]\nmodel = "heavy.toml"\n'
        'trajectory = { delta_x_mm_deg = [0.0, 0.0, 5.0, 0.0, 0.0, 0.0], t_f = 0.05 }\n')
    out = tmp_path / "idc.fmu"
    assert main(["export-fmu", f"{tmp_path / 'loop.toml'}:ctrl", str(out)]) == 0
    assert capsys.readouterr().out.strip() == f"wrote {out}"
    spec = json.loads(resources(out, "controller.json"))
    assert spec["controller"] == "idc" and spec["model_file"] == "model_heavy.toml"
    assert spec["parameters"] == {"trajectory": {"delta_x_mm_deg": [0.0, 0.0, 5.0, 0.0, 0.0, 0.0], "t_f": 0.05}}
    assert resources(out, "model_heavy.toml").decode() == robot
    # the FMU runs with the heavy platform: equal to python-control given the same file, and
    # not to the default robot
    inputs = matrix.start_inputs(out)
    parameters = {"model": str(tmp_path / "heavy.toml"), "trajectory": spec["parameters"]["trajectory"]}
    heavy = matrix.controller_reference("idc", parameters, inputs, 20)
    default = matrix.controller_reference("idc", {"trajectory": parameters["trajectory"]}, inputs, 20)
    theirs = matrix.run_fmpy_fmu(out, inputs, OUTPUTS, 20)
    assert matrix.compare(heavy, theirs).ok
    assert not matrix.compare(default, theirs).ok


def test_named_controller_with_settings_and_errors(tmp_path, capsys):
    from spinexo.interop.export_fmu import nested_settings

    assert nested_settings(["law.K_d=4000", "law.C_d=80.5", "trajectory.kind=\"multisine\"", "dt=0.002"]) == {
        "law": {"K_d": 4000, "C_d": 80.5}, "trajectory": {"kind": "multisine"}, "dt": 0.002}
    assert main(["export-fmu", "impedence", str(tmp_path / "x.fmu")]) == 2
    error = capsys.readouterr().err
    assert "unknown controller 'impedence'" in error and "did you mean 'impedance'" in error
    assert main(["export-fmu", "impedance", str(tmp_path / "x.fmu"), "--set", "law.K_x=1"]) == 2
    assert "K_x" in capsys.readouterr().err
    assert main(["export-fmu", "impedance", str(tmp_path / "x.zip")]) == 2
    assert "must end in .fmu" in capsys.readouterr().err
    assert not (tmp_path / "x.fmu").exists()
