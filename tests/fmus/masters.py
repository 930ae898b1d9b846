"""Run one FMU alone, with constant inputs, in two independent masters: FMPy's simulate_fmu and
libcosim (through libcosimpy). Both return the outputs after each communication step."""

from __future__ import annotations

import numpy as np
from fmpy import read_model_description, simulate_fmu


def run_fmpy(path, parameters: dict, inputs: dict, outputs: list[str], step: float, steps: int):
    signals = None
    if inputs:
        dtype = [("time", float)] + [(name, float) for name in inputs]
        signals = np.array([(0.0, *inputs.values()), (step * steps, *inputs.values())], dtype=dtype)
    result = simulate_fmu(str(path), start_values=parameters, input=signals, output=outputs,
                          stop_time=step * steps, step_size=step, output_interval=step)
    return np.column_stack([result[name] for name in outputs])[1:]


def run_libcosim(path, parameters: dict, inputs: dict, outputs: list[str], step: float, steps: int):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    refs = {v.name: (v.valueReference, v.type) for v in read_model_description(str(path)).modelVariables}
    execution = CosimExecution.from_step_size(round(step * 1e9))
    slave = CosimLocalSlave(fmu_path=str(path), instance_name="under_test")
    index = execution.add_local_slave(slave)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator)
    setters = {"Real": execution.real_initial_value, "Integer": execution.integer_initial_value,
               "Boolean": execution.boolean_initial_value}
    for name, value in {**parameters, **inputs}.items():
        reference, type_name = refs[name]
        setters[type_name](index, reference, value)
    rows = []
    for _ in range(steps):
        execution.step(1)
        rows.append(observer.last_real_values(index, [refs[name][0] for name in outputs]))
    return np.array(rows)
