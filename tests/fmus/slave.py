"""A thin driver of one FMI 2.0 co-simulation instance through FMPy's low-level FMU2Slave,
recording what the FMU logs, for the tests (not a participant of the master)."""

from __future__ import annotations

import shutil
from ctypes import byref

from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy import calloc, free
from fmpy.logging import addLoggerProxy


_PROXIED_CALLBACKS: list = []


class Slave:
    """Open with ``Slave(path)``; ``start(params)`` instantiates and enters initialisation."""

    def __init__(self, path, instance_name: str = "under_test"):
        self.description = read_model_description(str(path))
        self.variables = {v.name: v for v in self.description.modelVariables}
        self.unzipped = extract(str(path))
        self.messages: list[tuple[int, str]] = []
        self.fmu = FMU2Slave(guid=self.description.guid, unzipDirectory=self.unzipped,
                             modelIdentifier=self.description.coSimulation.modelIdentifier,
                             instanceName=instance_name)
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(self._callbacks))
        # fmpy's native proxy keeps this logger as the process's one Python logger: it must
        # outlive the slave, or a later FMU message in the session calls freed memory.
        _PROXIED_CALLBACKS.append(self._callbacks)
        self.time = 0.0

    def _log(self, component, instance_name, status, category, message):
        self.messages.append((status, message.decode()))

    def errors(self) -> str:
        return "\n".join(text for status, text in self.messages if status >= 3)

    def start(self, parameters: dict | None = None, start_time: float = 0.0) -> None:
        self.fmu.instantiate(callbacks=self._callbacks)
        self.fmu.setupExperiment(startTime=start_time)
        self.set(parameters or {})
        self.fmu.enterInitializationMode()
        self.time = start_time

    def init(self, parameters: dict | None = None, inputs: dict | None = None) -> None:
        self.start(parameters)
        self.set(inputs or {})
        self.fmu.exitInitializationMode()

    def refs(self, names, type_name: str) -> list[int]:
        return [self.variables[n].valueReference for n in names if self.variables[n].type == type_name]

    def set(self, values: dict) -> None:
        for type_name, setter in (("Real", self.fmu.setReal), ("Integer", self.fmu.setInteger),
                                  ("Boolean", self.fmu.setBoolean)):
            names = [n for n in values if self.variables[n].type == type_name]
            if names:
                setter([self.variables[n].valueReference for n in names], [values[n] for n in names])

    def get(self, names) -> list:
        out = {}
        for type_name, getter in (("Real", self.fmu.getReal), ("Integer", self.fmu.getInteger),
                                  ("Boolean", self.fmu.getBoolean)):
            chosen = [n for n in names if self.variables[n].type == type_name]
            if chosen:
                out.update(zip(chosen, getter([self.variables[n].valueReference for n in chosen])))
        return [out[n] for n in names]

    def step(self, h: float) -> None:
        self.fmu.doStep(self.time, h)
        self.time += h

    def close(self) -> None:
        try:
            self.fmu.terminate()
        except Exception:     # an instance in the error state may refuse; free it anyway
            pass
        self.fmu.freeInstance()
        shutil.rmtree(self.unzipped, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
