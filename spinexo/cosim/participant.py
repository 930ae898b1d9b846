"""The step contract every co-simulation participant implements.

A participant is anything the master can step: an FMU (FMI 2.0 or 3.0), a python-control system,
a plain Python block, or the UDP link to the cRIO. It exposes scalar signals by name
(``"duty[1]"``, ``"q_meas[3]"``...) and exchanges them as float64 arrays in the order of
``inputs`` / ``outputs``. The master knows nothing about FMI; a participant knows nothing about
the stepping algorithm.

Call order used by the master::

    setup(start_time)
    (set_inputs, get_outputs)*      # initialisation: iterated to consistent outputs
    exit_initialization()
    (set_inputs, do_step, get_outputs)*   # one per tick of the participant's rate
    terminate()                     # always, also after a fault

``get_outputs`` after ``do_step(t, h)`` returns the outputs at ``t + h`` for the inputs last
set; for an output with direct feedthrough the master sets the inputs first.
"""

from __future__ import annotations

import abc

import numpy as np

from spinexo.errors import SpinexoError


class StepError(SpinexoError):
    """A participant failed to step (FMU error or discard, NaN, exception in a block).

    ``component`` names the participant, ``reason`` says what happened, ``time`` is the
    communication point (s) at which the failing step started. ``signal`` optionally names the
    signal at fault (for a NaN on a connection).
    """

    def __init__(self, component: str, reason: str, time: float, signal: str | None = None):
        self.component = component
        self.reason = reason
        self.time = float(time)
        self.signal = signal
        where = f"component {component}" + (f", signal {signal}" if signal else "")
        super().__init__(f"{reason} (t = {self.time:.6g} s)", where)


class Participant(abc.ABC):
    """One block of a co-simulation (see the module docstring for the call order)."""

    name: str
    inputs: list[str]
    outputs: list[str]

    def feedthrough(self) -> dict[str, set[str]]:
        """Map each output to the inputs it depends on directly (within the same step).

        The default says "every output depends on every input", the safe assumption; override
        it with the real structure (FMU ModelStructure, D != 0) so the master can order
        Gauss-Seidel and find algebraic loops.
        """
        return {output: set(self.inputs) for output in self.outputs}

    @abc.abstractmethod
    def setup(self, start_time: float) -> None:
        """Instantiate, apply parameters and enter initialisation mode at ``start_time`` (s)."""

    @abc.abstractmethod
    def set_inputs(self, values: np.ndarray) -> None:
        """Set all inputs; ``values`` is float64 in the order of ``inputs``."""

    @abc.abstractmethod
    def exit_initialization(self) -> None:
        """Leave initialisation mode; the next call is ``set_inputs`` / ``do_step``."""

    @abc.abstractmethod
    def get_outputs(self) -> np.ndarray:
        """Return all outputs as float64 in the order of ``outputs`` (may be a reused buffer)."""

    @abc.abstractmethod
    def do_step(self, time: float, step: float) -> None:
        """Advance from ``time`` to ``time + step`` (s); raise ``StepError`` on failure."""

    def set_parameter(self, name: str, value) -> None:
        """Change a parameter during the run (scenario events)."""
        raise SpinexoError(f"has no settable parameter {name!r}", f"component {self.name}")

    @abc.abstractmethod
    def terminate(self) -> None:
        """Release everything; always called, also after a fault, and must not raise."""

    def metadata(self) -> dict:
        """What the run's JSON records about this participant (paths, parameters, seeds)."""
        return {"type": type(self).__name__}
