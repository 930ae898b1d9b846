"""Plain Python blocks: small participants written directly against the step contract.

A diagram component of kind ``"python"`` names a class by dotted path (``class =
"spinexo.cosim.blocks.Gain"``); the master constructs it as ``cls(name=..., **parameters)``.
``StaticBlock`` is a convenient base for memoryless blocks ``y = f(u)``.
"""

from __future__ import annotations

import numpy as np

from spinexo.cosim.participant import Participant
from spinexo.errors import SpinexoError


class StaticBlock(Participant):
    """A memoryless block: ``compute(u, t)`` gives the outputs; every output feeds through."""

    def __init__(self, name: str, inputs: list[str], outputs: list[str]):
        self.name = name
        self.inputs = list(inputs)
        self.outputs = list(outputs)
        self._u = np.zeros(len(self.inputs))
        self._time = 0.0

    def compute(self, u: np.ndarray, time: float) -> np.ndarray:
        raise NotImplementedError

    def setup(self, start_time: float) -> None:
        self._time = start_time

    def set_inputs(self, values: np.ndarray) -> None:
        self._u[:] = values

    def exit_initialization(self) -> None:
        pass

    def get_outputs(self) -> np.ndarray:
        return np.asarray(self.compute(self._u, self._time), dtype=float)

    def do_step(self, time: float, step: float) -> None:
        self._time = time + step

    def terminate(self) -> None:
        pass


def _vector_names(base: str, size: int) -> list[str]:
    return [base] if size == 1 else [f"{base}[{i}]" for i in range(1, size + 1)]


class Constant(StaticBlock):
    """Outputs ``y`` (or ``y[1..n]``) held at ``value``; ``set_parameter("value", v)`` changes it."""

    def __init__(self, name: str, value=0.0):
        self.value = np.atleast_1d(np.asarray(value, dtype=float))
        super().__init__(name, [], _vector_names("y", self.value.size))

    def compute(self, u, time):
        return self.value

    def feedthrough(self):
        return {o: set() for o in self.outputs}

    def set_parameter(self, name, value):
        if name != "value":
            super().set_parameter(name, value)
        new = np.atleast_1d(np.asarray(value, dtype=float))
        if new.shape != self.value.shape:
            raise SpinexoError(f"value must have {self.value.size} entries", f"component {self.name}")
        self.value = new

    def metadata(self):
        return {"type": "python", "class": "Constant", "value": self.value.tolist()}


class Gain(StaticBlock):
    """``y[i] = k * u[i]`` for ``size`` channels (ports ``u``/``y`` when ``size == 1``)."""

    def __init__(self, name: str, k: float = 1.0, size: int = 1):
        self.k = float(k)
        super().__init__(name, _vector_names("u", size), _vector_names("y", size))

    def compute(self, u, time):
        return self.k * u

    def feedthrough(self):
        return {o: {i} for o, i in zip(self.outputs, self.inputs)}

    def set_parameter(self, name, value):
        if name != "k":
            super().set_parameter(name, value)
        self.k = float(value)

    def metadata(self):
        return {"type": "python", "class": "Gain", "k": self.k}
