"""A closed loop in pure Python: a compiled controller against the numpy SGP model.

The plant integrates ``sgp.state_derivative`` with RK4 (``spinexo.model.rk4_step``) over
``substeps`` sub-steps of each control period, with the ideal actuators (leg force = duty *
max_force) and an optional external push; the sensors are exact (q = IK(X), f = the pad
forces of the push). Sampling as the master does it: at t_k the controller sees the readings
of the plant state at t_k, its duty is held over [t_k, t_k+1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spinexo.controllers.fast import compile
from spinexo.fmus import pads
from spinexo.model import kernels, rk4_step


@dataclass
class Run:
    time: np.ndarray        # (n,)
    state: np.ndarray       # (n, 12) plant [X, twist] at each control instant
    outputs: np.ndarray     # (n, noutputs) controller outputs
    labels: list[str]
    theta_state: np.ndarray | None = None

    def signal(self, base: str) -> np.ndarray:
        """Columns base[1..] (or the scalar ``base``) of the controller outputs."""
        if base in self.labels:
            return self.outputs[:, self.labels.index(base)]
        columns = [i for i, label in enumerate(self.labels) if label.startswith(base + "[")]
        return self.outputs[:, columns]


def pad_wrench(pose, forces):
    """The wrench on the platform of pad forces ``forces`` at the default pads (base frame), as
    the torso FMU's module computes it."""
    positions, normals = pads.default_pads()
    return pads.pad_wrench(positions, normals, forces, kernels.rotation(pose[3], pose[4], pose[5]))


def simulate(controller, sgp, duration: float, *, start_state=None, push=None, substeps: int = 1,
             hardware=None) -> Run:
    """Run ``controller`` (python-control system or compiled) for ``duration`` seconds.

    ``push(t) -> pad forces (6,)`` applies forces at the default pads (and reports them as
    f_meas); ``hardware(k, q, f) -> (q, f)`` may alter the readings (sensor faults).
    """
    fast = controller if hasattr(controller, "_order") else compile(controller)
    dt = fast.dt
    steps = int(round(duration / dt))
    state = np.concatenate((sgp.home_pose, np.zeros(6))) if start_state is None else \
        np.asarray(start_state, dtype=float).copy()
    x = np.zeros(fast.nstates)
    max_force = sgp.params.max_force
    times = np.arange(steps) * dt
    states = np.empty((steps, 12))
    outputs = np.empty((steps, fast.noutputs))
    for k, t in enumerate(times):
        pose = state[:6]
        forces = np.zeros(6) if push is None else np.asarray(push(t), dtype=float)
        q = sgp.leg_lengths(pose)
        f = forces.copy()
        if hardware is not None:
            q, f = hardware(k, q, f)
        u = np.concatenate((q, f))
        y = fast.output(t, x, u)
        x = fast.dynamics(t, x, u)
        states[k] = state
        outputs[k] = y
        duty = y[:6]
        h = dt / substeps
        for _ in range(substeps):
            wrench = sgp.jacobian(state[:6]).T @ (duty * max_force) + pad_wrench(state[:6], forces)
            state = rk4_step(sgp, state, wrench, h)
    return Run(times, states, outputs, fast.output_labels)


def tracking_error(run: Run) -> np.ndarray:
    """X - X_d at each instant (n, 6), from the true plant pose."""
    return run.state[:, :6] - run.signal("X_d")
