"""The FMI 3.0 builds: same model sources, another glue; results identical to FMI 2.0."""

import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from spinexo.fmus import available, fmu_path
from tests.fmus.test_conformance import SCENARIOS

NAMES = available()


@pytest.fixture(scope="session")
def fmus3() -> dict:
    return {name: fmu_path(name, fmi_version=3) for name in NAMES}


def _outputs(path):
    return [v.name for v in read_model_description(str(path)).modelVariables
            if v.causality == "output" and v.type == "Float64"]


@pytest.mark.parametrize("name", NAMES)
def test_fmi3_validates_with_the_fmi2_interface(fmus, fmus3, name):
    assert validate_fmu(str(fmus3[name])) == []
    two = {v.name: (v.valueReference, v.causality, v.start)
           for v in read_model_description(str(fmus[name])).modelVariables}
    three = {v.name: (v.valueReference, v.causality, v.start)
             for v in read_model_description(str(fmus3[name])).modelVariables if v.name != "time"}
    assert {k: (r, c) for k, (r, c, _) in three.items()} == {k: (r, c) for k, (r, c, _) in two.items()}
    for key, (_, _, start) in two.items():
        assert _number(three[key][2]) == _number(start), key


def _number(start):
    """FMPy keeps start values as text ("true", "1.5") or None."""
    if start is None:
        return None
    text = str(start)
    return {"true": 1.0, "false": 0.0}[text] if text in ("true", "false") else float(text)


@pytest.mark.parametrize("name", NAMES)
def test_fmi3_results_equal_fmi2(fmus, fmus3, name):
    parameters, inputs = SCENARIOS[name]
    outputs = _outputs(fmus3[name])
    signals = None
    if inputs:
        dtype = [("time", float)] + [(n, float) for n in inputs]
        signals = np.array([(0.0, *inputs.values()), (0.05, *inputs.values())], dtype=dtype)
    runs = [simulate_fmu(str(path), start_values=parameters, input=signals, output=outputs,
                         stop_time=0.05, step_size=1e-3, output_interval=1e-3)
            for path in (fmus[name], fmus3[name])]
    for output in outputs:
        np.testing.assert_array_equal(runs[0][output], runs[1][output], err_msg=output)


class _Slave3:
    def __init__(self, path):
        self.description = read_model_description(str(path))
        self.refs = {v.name: v.valueReference for v in self.description.modelVariables}
        self.unzipped = extract(str(path))
        self.messages = []
        self.fmu = FMU3Slave(guid=self.description.guid, unzipDirectory=self.unzipped,
                             modelIdentifier=self.description.coSimulation.modelIdentifier,
                             instanceName="under_test")
        self.fmu.instantiate(logMessage=lambda env, status, category, message:
                             self.messages.append(message.decode()))

    def close(self):
        self.fmu.freeInstance()
        shutil.rmtree(self.unzipped, ignore_errors=True)


def test_fmi3_errors_name_the_variable(fmus3):
    slave = _Slave3(fmus3["sgp_plant"])
    try:
        slave.fmu.setFloat64([slave.refs["stroke[2]"]], [0.0])
        slave.fmu.enterInitializationMode()
        with pytest.raises(FMICallException):
            slave.fmu.exitInitializationMode()
        assert any("parameter stroke[2] = 0 must be positive" in m for m in slave.messages)
        slave.fmu.reset()
        slave.fmu.enterInitializationMode()
        slave.fmu.exitInitializationMode()
        with pytest.raises(FMICallException):
            slave.fmu.setFloat64([slave.refs["duty[4]"]], [float("nan")])
        assert any("variable duty[4] set to nan" in m for m in slave.messages)
    finally:
        slave.close()


def test_fmi3_state_serialisation_reproduces_the_run(fmus3):
    slave = _Slave3(fmus3["sensors"])
    try:
        slave.fmu.enterInitializationMode()
        slave.fmu.exitInitializationMode()
        q = slave.refs["q_meas[1]"]
        t = 0.0
        for _ in range(5):
            slave.fmu.doStep(t, 1e-3)
            t += 1e-3
        blob = slave.fmu.serializeFMUState(slave.fmu.getFMUState())
        reference = []
        for k in range(5):
            slave.fmu.doStep(t + k * 1e-3, 1e-3)
            reference.append(slave.fmu.getFloat64([q])[0])
        slave.fmu.setFMUState(slave.fmu.deserializeFMUState(blob))
        again = []
        for k in range(5):
            slave.fmu.doStep(t + k * 1e-3, 1e-3)
            again.append(slave.fmu.getFloat64([q])[0])
        assert again == reference and len(set(reference)) > 1      # the noise is reproduced
        assert slave.fmu.getFloat64([slave.refs["time"]]) == [pytest.approx(t + 5e-3)]
    finally:
        slave.close()
