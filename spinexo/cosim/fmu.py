"""FMU participants: FMI 2.0 and FMI 3.0 co-simulation FMUs through fmpy's low-level classes.

Value references are resolved once and the ctypes arrays are preallocated; the hot path calls
the FMI functions (``fmi2SetReal`` / ``fmi2DoStep`` / ``fmi2GetReal`` and their FMI 3.0 peers)
directly. ``FmuDescription`` reads the modelDescription once and checks a diagram's use of an
FMU (missing variables, wrong causality or type, with the closest names the FMU has).
"""

from __future__ import annotations

import collections
import ctypes
import shutil
from pathlib import Path

import numpy as np

from spinexo.cosim.fmu_checks import check_fmu_file
from spinexo.cosim.participant import Participant, StepError
from spinexo.cosim.signals import closest
from spinexo.errors import SpinexoError

_STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]
_ERROR, _FATAL = _STATUS.index("error"), _STATUS.index("fatal")
_REAL = {"Real", "Float64"}
_INTEGER = {"Integer", "Enumeration", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64"}


def resolve_fmu_path(source: str, base_dir: Path, where: str) -> Path:
    """``builtin:NAME`` -> ``spinexo.fmus.fmu_path(NAME)`` (``builtin:NAME-fmi3``: the FMI 3.0
    build); else a path relative to ``base_dir``."""
    if source.startswith("builtin:"):
        name = source[len("builtin:"):]
        version = 3 if name.endswith("-fmi3") else 2
        name = name.removesuffix("-fmi3")
        try:
            from spinexo.fmus import available, fmu_path
        except ImportError:
            raise SpinexoError(f"builtin FMU {name!r}: the spinexo.fmus package is not available", where) from None
        names = list(available())
        if name not in names:
            near = closest(name, names)
            raise SpinexoError(f"no builtin FMU {name!r}" + (f" (closest: {', '.join(near)})" if near else
                                                             f" (builtin: {', '.join(names)})"), where)
        return Path(fmu_path(name, version))
    path = Path(source).expanduser()
    if not path.is_absolute():
        path = base_dir / path
    if not path.is_file():
        raise SpinexoError(f"no FMU file {str(path)!r}", where)
    return path


class FmuDescription:
    """The interface of one FMU file, read once: variables by name, causalities, feedthrough."""

    def __init__(self, path: Path, where: str):
        from fmpy import read_model_description

        check_fmu_file(path, where)  # archive, schema, FMI version, binary, GUID: one clear message
        self.path = Path(path)
        self.where = where
        try:
            self.model = read_model_description(str(self.path), validate=False)
        except Exception as error:  # fmpy raises plain exceptions for unreadable files
            raise SpinexoError(f"cannot read the FMU {self.path.name}: {error}", where) from None
        self.version = self.model.fmiMajorVersion
        if self.version not in (2, 3):
            raise SpinexoError(f"{self.path.name} is an FMI {self.model.fmiVersion} FMU; "
                               "spinexo runs FMI 2.0 and 3.0", where)
        if self.model.coSimulation is None:
            raise SpinexoError(f"{self.path.name} has no co-simulation interface "
                               "(model exchange only)", where)
        self.variables = {v.name: v for v in self.model.modelVariables}
        self.inputs = [v.name for v in self.model.modelVariables if v.causality == "input"]
        self.outputs = [v.name for v in self.model.modelVariables if v.causality == "output"]
        self.parameters = [v.name for v in self.model.modelVariables if v.causality == "parameter"]

    def feedthrough(self) -> dict[str, set[str]]:
        """Output -> inputs it depends on directly, from the ModelStructure.

        An output without a ``dependencies`` attribute depends on every input (FMI 2.0 and 3.0
        say so); a dependency of kind ``fixed`` acts only during initialisation and is left out.
        """
        inputs = set(self.inputs)
        structure = {}
        for unknown in self.model.outputs:
            name = unknown.variable.name
            if unknown.dependencies is None:
                structure[name] = set(inputs)
                continue
            kinds = unknown.dependenciesKind or ["dependent"] * len(unknown.dependencies)
            structure[name] = {
                dep.name for dep, kind in zip(unknown.dependencies, kinds)
                if dep.name in inputs and kind != "fixed"
            }
        for name in self.outputs:
            structure.setdefault(name, set(inputs))
        return structure

    def check(self, inputs: list[str], outputs: list[str], parameters: list[str], locate=None) -> None:
        """Raise one ``SpinexoError`` listing every variable the diagram needs and the FMU lacks.

        ``locate(field)`` names where a parameter was given (for the message); without it the
        FMU's own location is used.
        """
        problems = []
        for names, causality in ((inputs, "input"), (outputs, "output")):
            candidates = self.inputs if causality == "input" else self.outputs
            for name in names:
                variable = self.variables.get(name)
                if variable is None:
                    near = closest(name, candidates) or closest(name, list(self.variables))
                    problems.append(f"no {causality} {name}" + (f" (closest: {', '.join(near)})" if near else ""))
                elif variable.causality != causality:
                    problems.append(f"{name} is a {variable.causality}, not an {causality}")
                elif variable.type not in _REAL or variable.shape:
                    problems.append(f"{name} is {variable.type}, not a scalar Real/Float64")
        if problems:
            raise SpinexoError(f"{self.path.name} does not fit the diagram: " + "; ".join(problems), self.where)
        for name in parameters:
            variable = self.variables.get(name)
            where = locate(f"parameters.{name}") if locate else self.where
            if variable is None:
                near = closest(name, self.parameters) or closest(name, list(self.variables))
                raise SpinexoError(f"{self.path.name} has no parameter {name}"
                                   + (f" (closest: {', '.join(near)})" if near else ""), where)
            if variable.causality not in ("parameter", "input") or variable.variability == "constant":
                raise SpinexoError(f"{name} is a {variable.variability} {variable.causality} of "
                                   f"{self.path.name}; only parameters (and inputs' start values) can be set", where)

    def is_tunable(self, name: str) -> bool:
        variable = self.variables[name]
        return variable.variability == "tunable" or variable.causality == "input"


def expand_array_parameters(parameters: dict, description: FmuDescription, locate) -> dict:
    """Give an FMU's array parameter as a list: ``max_force = [...]`` sets ``max_force[1]``...,
    ``base_joint = [[...], ...]`` sets ``base_joint[1,1]``... (FMI 2.0 scalar names)."""
    expanded = {}
    for name, value in parameters.items():
        if not isinstance(value, list) or name in description.variables:
            expanded[name] = value
            continue
        array = np.asarray(value, dtype=object)
        indexed = {f"{name}[{','.join(str(i + 1) for i in index)}]": item
                   for index, item in np.ndenumerate(array)}
        present = [key for key in indexed if key in description.variables]
        width = sum(1 for variable in description.variables if variable.startswith(f"{name}["))
        if not present or len(present) != width:
            raise SpinexoError(f"{description.path.name} has {width} elements {name}[...], "
                               f"the list gives {array.shape} values", locate(f"parameters.{name}"))
        expanded.update(indexed)
    return expanded


class FmuParticipant(Participant):
    """Base for the FMI 2.0 / 3.0 participants: arrays, parameters, errors, clean-up."""

    def __init__(self, name: str, description: FmuDescription, inputs: list[str], outputs: list[str],
                 parameters: dict, where: str, locate=None):
        description.check(inputs, outputs, list(parameters), locate)
        self._locate = locate or (lambda field: f"{where}.{field}")
        self.name = name
        self.inputs = list(inputs)
        self.outputs = list(outputs)
        self.description = description
        self.parameters = dict(parameters)
        self.where = where
        structure = description.feedthrough()
        wanted = set(self.inputs)
        self._feedthrough = {o: structure[o] & wanted for o in self.outputs}
        self._vr_in = _vr_array([description.variables[n].valueReference for n in self.inputs])
        self._vr_out = _vr_array([description.variables[n].valueReference for n in self.outputs])
        self._u = (ctypes.c_double * max(1, len(self.inputs)))()
        self._y = (ctypes.c_double * max(1, len(self.outputs)))()
        self._u_np = np.ctypeslib.as_array(self._u)[: len(self.inputs)]
        self._y_np = np.ctypeslib.as_array(self._y)[: len(self.outputs)]
        self._n_in = ctypes.c_size_t(len(self.inputs))
        self._n_out = ctypes.c_size_t(len(self.outputs))
        self._messages: collections.deque[str] = collections.deque(maxlen=4)
        self._fmu = None
        self._worst_status = 0  # FMI: after error only freeInstance is allowed, after fatal nothing
        self._unzip_dir: str | None = None
        self._time = 0.0

    def feedthrough(self) -> dict[str, set[str]]:
        return {o: set(deps) for o, deps in self._feedthrough.items()}

    def metadata(self) -> dict:
        return {
            "type": "fmu",
            "path": str(self.description.path),
            "fmi_version": self.description.model.fmiVersion,
            "model_name": self.description.model.modelName,
            "guid": self.description.model.guid,
            "generation_tool": self.description.model.generationTool,
            "parameters": self.parameters,
        }

    def _log(self, status: int, message: bytes | None) -> None:
        text = message.decode("utf-8", "replace") if message else ""
        if status > 0 and text:
            self._messages.append(f"[{_STATUS[status] if status < len(_STATUS) else status}] {text}")

    def _failure(self, call: str, status: int, time: float) -> StepError:
        self._worst_status = max(self._worst_status, status)
        label = _STATUS[status] if 0 <= status < len(_STATUS) else str(status)
        log = f"; FMU log: {' | '.join(self._messages)}" if self._messages else ""
        return StepError(self.name, f"{call} returned {label}{log}", time)

    def _extract(self):
        from fmpy import extract

        self._unzip_dir = extract(str(self.description.path))
        model = self.description.model
        return dict(guid=model.guid, unzipDirectory=self._unzip_dir,
                    modelIdentifier=model.coSimulation.modelIdentifier, instanceName=self.name)

    def _apply_parameters(self, setters: dict, time: float) -> None:
        for name, value in self.parameters.items():
            self._set_variable(setters, name, value, time)

    def _set_variable(self, setters: dict, name: str, value, time: float) -> None:
        variable = self.description.variables[name]
        vr = [variable.valueReference]
        kind = "real" if variable.type in _REAL else "int" if variable.type in _INTEGER else variable.type.lower()
        try:
            if kind == "real":
                setters["real"](vr, [float(value)])
            elif kind == "int":
                setters["int"](vr, [int(value)])
            elif kind == "boolean":
                setters["boolean"](vr, [bool(value)])
            elif kind == "string":
                setters["string"](vr, [str(value)])
            else:
                raise SpinexoError(f"parameter {name} has type {variable.type}, which spinexo cannot set",
                                   self._locate(f"parameters.{name}"))
        except (TypeError, ValueError):
            raise SpinexoError(f"parameter {name} expects a {variable.type}, got {value!r}",
                               self._locate(f"parameters.{name}")) from None
        except SpinexoError:
            raise
        except Exception as error:
            raise StepError(self.name, f"setting {name} = {value!r} failed: {error}", time) from None

    def set_parameter(self, name: str, value) -> None:
        if name not in self.description.variables:
            near = closest(name, self.description.parameters)
            raise SpinexoError(f"no parameter {name}" + (f" (closest: {', '.join(near)})" if near else ""),
                               self.where)
        if not self.description.is_tunable(name):
            raise SpinexoError(f"{name} is not tunable (variability "
                               f"{self.description.variables[name].variability}); it cannot change during a run",
                               self.where)
        self._set_variable(self._setters(), name, value, self._time)

    def terminate(self) -> None:
        _FMI2_LOGS.pop(self.name.encode("utf-8"), None)
        fmu, self._fmu = self._fmu, None
        if fmu is not None and self._worst_status < _FATAL:
            calls = (fmu.terminate, fmu.freeInstance) if self._worst_status < _ERROR else (fmu.freeInstance,)
            for call in calls:
                try:
                    call()
                except Exception:  # already failed; freeing is best effort
                    pass
        if self._unzip_dir is not None:
            shutil.rmtree(self._unzip_dir, ignore_errors=True)
            self._unzip_dir = None


class Fmu2Participant(FmuParticipant):
    """An FMI 2.0 co-simulation FMU."""

    def setup(self, start_time: float) -> None:
        from fmpy.fmi2 import FMU2Slave

        self._time = start_time
        self._fmu = fmu = FMU2Slave(**self._extract())
        callbacks = _fmi2_callbacks()
        _FMI2_LOGS[self.name.encode("utf-8")] = self._log
        try:
            fmu.instantiate(callbacks=callbacks)
            fmu.setupExperiment(startTime=start_time)
            self._apply_parameters(self._setters(), start_time)
            fmu.enterInitializationMode()
        except (SpinexoError, StepError):
            raise
        except Exception as error:
            raise StepError(self.name, f"instantiation failed: {error}", start_time) from None
        self._set_real, self._get_real = _raw(fmu, "fmi2SetReal"), _raw(fmu, "fmi2GetReal")
        self._do_step = fmu._functions["fmi2DoStep"]
        self._component = ctypes.c_void_p(fmu.component)

    def _setters(self) -> dict:
        fmu = self._fmu
        return {"real": fmu.setReal, "int": fmu.setInteger, "boolean": fmu.setBoolean, "string": fmu.setString}

    def set_inputs(self, values: np.ndarray) -> None:
        self._u_np[:] = values
        status = self._set_real(self._component, self._vr_in, self._n_in, self._u)
        if status > 1:
            raise self._failure("fmi2SetReal", status, self._time)

    def get_outputs(self) -> np.ndarray:
        status = self._get_real(self._component, self._vr_out, self._n_out, self._y)
        if status > 1:
            raise self._failure("fmi2GetReal", status, self._time)
        return self._y_np

    def exit_initialization(self) -> None:
        try:
            self._fmu.exitInitializationMode()
        except Exception as error:
            raise StepError(self.name, f"fmi2ExitInitializationMode failed: {error}", self._time) from None

    def do_step(self, time: float, step: float) -> None:
        status = self._do_step(self._component, time, step, 1)
        if status > 1:
            raise self._failure("fmi2DoStep", status, time)
        self._time = time + step


class Fmu3Participant(FmuParticipant):
    """An FMI 3.0 co-simulation FMU."""

    def setup(self, start_time: float) -> None:
        from fmpy.fmi3 import FMU3Slave

        self._time = start_time
        self._fmu = fmu = FMU3Slave(**self._extract())
        try:
            fmu.instantiate(logMessage=lambda env, status, category, message: self._log(status, message))
            self._apply_parameters(self._setters(), start_time)
            fmu.enterInitializationMode(startTime=start_time)
        except (SpinexoError, StepError):
            raise
        except Exception as error:
            raise StepError(self.name, f"instantiation failed: {error}", start_time) from None
        self._set_float, self._get_float = _raw(fmu, "fmi3SetFloat64"), _raw(fmu, "fmi3GetFloat64")
        self._do_step = fmu._functions["fmi3DoStep"]
        self._component = ctypes.c_void_p(fmu.component)
        self._event = ctypes.c_bool()
        self._terminate = ctypes.c_bool()
        self._early = ctypes.c_bool()
        self._last_time = ctypes.c_double()
        self._step_refs = (ctypes.byref(self._event), ctypes.byref(self._terminate),
                           ctypes.byref(self._early), ctypes.byref(self._last_time))

    def _setters(self) -> dict:
        fmu = self._fmu
        return {"real": fmu.setFloat64, "int": fmu.setInt32, "boolean": fmu.setBoolean, "string": fmu.setString}

    def set_inputs(self, values: np.ndarray) -> None:
        self._u_np[:] = values
        status = self._set_float(self._component, self._vr_in, self._n_in, self._u, self._n_in)
        if status > 1:
            raise self._failure("fmi3SetFloat64", status, self._time)

    def get_outputs(self) -> np.ndarray:
        status = self._get_float(self._component, self._vr_out, self._n_out, self._y, self._n_out)
        if status > 1:
            raise self._failure("fmi3GetFloat64", status, self._time)
        return self._y_np

    def exit_initialization(self) -> None:
        try:
            self._fmu.exitInitializationMode()
        except Exception as error:
            raise StepError(self.name, f"fmi3ExitInitializationMode failed: {error}", self._time) from None

    def do_step(self, time: float, step: float) -> None:
        status = self._do_step(self._component, time, step, True, *self._step_refs)
        if status > 1:
            raise self._failure("fmi3DoStep", status, time)
        if self._terminate.value:
            raise StepError(self.name, "the FMU asked to terminate the simulation", time)
        self._time = time + step


def make_fmu_participant(name: str, description: FmuDescription, inputs: list[str], outputs: list[str],
                         parameters: dict, where: str, locate=None) -> FmuParticipant:
    """The participant class for the FMU's FMI version."""
    cls = Fmu2Participant if description.version == 2 else Fmu3Participant
    return cls(name, description, inputs, outputs, parameters, where, locate)


_FMI2_LOGS: dict[bytes, object] = {}  # instance name -> the participant's log sink
_FMI2_CALLBACKS = []


def _fmi2_callbacks():
    """One callbacks struct for every FMI 2.0 instance, its logger routed by instance name.

    fmpy's native logger proxy (which formats the variadic message) keeps one Python logger
    per process, so the routing happens here; messages of instances that are not ours are
    printed the way fmpy prints them. Anything else in the process that calls addLoggerProxy
    (fmpy.simulate_fmu with a logger, say) replaces that one logger, and may let it be freed;
    so the proxy is pointed at our router again at every instantiation.
    """
    from fmpy.logging import addLoggerProxy

    if not _FMI2_CALLBACKS:
        from fmpy.fmi1 import printLogMessage
        from fmpy.fmi2 import defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

        def route(env, instance, status, category, message):
            sink = _FMI2_LOGS.get(instance)
            if sink is not None:
                sink(status, message)
            else:
                printLogMessage(env, instance, status, category, message)

        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(route)
        callbacks.allocateMemory = defaultCallbacks.allocateMemory
        callbacks.freeMemory = defaultCallbacks.freeMemory
        _FMI2_CALLBACKS.append(callbacks)
    addLoggerProxy(ctypes.byref(_FMI2_CALLBACKS[0]))
    return _FMI2_CALLBACKS[0]


def _raw(fmu, name: str):
    """A separate handle on an FMI function without argtypes: the hot-path calls pass ctypes
    objects of the exact C types (void*, unsigned[], size_t, double[]), which skips the
    per-call argument conversion (about half the cost of a set/get of a few values)."""
    function = fmu.dll[name]
    function.restype = ctypes.c_int
    return function


def _vr_array(refs: list[int]):
    return (ctypes.c_uint * max(1, len(refs)))(*refs)
