"""A pure-Python stand-in for the hardware group: six first-order actuators and pad springs.

It lets the link and the emulator be tested without the FMUs. Each leg's speed follows its
duty through a first-order lag, v' = (duty v_max - v) / tau, integrated exactly over a step;
the length stops at the ends of the stroke. A pad spring pushes back once a leg is longer than
its contact length. ASSUMPTIONS (stand-in only, not the robot): tau = 20 ms, contact at 60 % of
the stroke, pad stiffness 2 N/mm.
"""

from __future__ import annotations

import numpy as np

from spinexo.cosim import Participant, StepError
from spinexo.model import SGP

DUTIES = [f"duty[{i}]" for i in range(1, 7)]


def _names(base: str) -> list[str]:
    return [f"{base}[{i}]" for i in range(1, 7)]


class FirstOrderLegs(Participant):
    """duty[1..6] -> q_meas, f_meas (and the true q, q_dot as extra outputs)."""

    def __init__(self, sgp: SGP | None = None, tau: float = 0.02, contact_share: float = 0.6,
                 pad_stiffness: float = 2000.0, name: str = "standin"):
        sgp = sgp or SGP.default()
        self.name = name
        self.inputs = list(DUTIES)
        self.outputs = _names("q_meas") + _names("f_meas") + _names("q") + _names("q_dot")
        self.l_min, self.l_max = (np.asarray(v, dtype=np.float64) for v in sgp.stroke_limits)
        self.q0 = sgp.leg_lengths(sgp.home_pose)
        self.v_max = np.asarray(sgp.params.no_load_speed, dtype=np.float64)
        self.tau = tau
        self.q_contact = self.l_min + contact_share * (self.l_max - self.l_min)
        self.pad_stiffness = pad_stiffness
        self._duty = np.zeros(6)
        self._q = self.q0.copy()
        self._v = np.zeros(6)

    def feedthrough(self) -> dict[str, set[str]]:
        return {output: set() for output in self.outputs}

    def setup(self, start_time: float) -> None:
        self._q = self.q0.copy()
        self._v = np.zeros(6)

    def set_inputs(self, values: np.ndarray) -> None:
        self._duty = np.asarray(values, dtype=np.float64).copy()

    def exit_initialization(self) -> None:
        pass

    def get_outputs(self) -> np.ndarray:
        force = self.pad_stiffness * np.maximum(self._q - self.q_contact, 0.0)
        return np.concatenate([self._q, force, self._q, self._v])

    def do_step(self, time: float, step: float) -> None:
        if not np.all(np.isfinite(self._duty)):
            raise StepError(self.name, "duty is not finite", time)
        target = np.clip(self._duty, -1.0, 1.0) * self.v_max
        decay = np.exp(-step / self.tau)
        q = self._q + target * step + (self._v - target) * self.tau * (1.0 - decay)
        v = target + (self._v - target) * decay
        at_end = (q <= self.l_min) | (q >= self.l_max)
        self._q = np.clip(q, self.l_min, self.l_max)
        self._v = np.where(at_end, 0.0, v)

    def terminate(self) -> None:
        pass

    def metadata(self) -> dict:
        return {"type": type(self).__name__, "tau": self.tau,
                "pad_stiffness": self.pad_stiffness}
