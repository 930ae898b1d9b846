"""Wrench -> PWM duty: tau = J(X^)^-T F, duty = tau / F_max, saturated and rate limited.

Inputs ``F[1..6]``, ``X_hat[1..6]``; outputs ``duty_cmd[1..6]`` (to the supervisor) and
``tau[1..6]`` (the leg forces asked for, N, before saturation). In the ideal actuator model the
leg force is duty * max_force.

Parameters: ``max_force`` (N per leg, default the model's), ``saturation`` (largest |duty|,
default 1), ``rate_limit`` (largest |d duty / dt|, 1/s, default 500: a full swing 0 -> 1 in
2 ms; ``inf`` switches it off). A non-finite input or a singular J (|det J| < 1e-12) holds the
last duty (the supervisor trips on the cause). State: the last duty (6), zero at the start.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from spinexo.blocks.core import DEFAULT_DT, ParamReader, make_step_block, names
from spinexo.blocks.model_terms import ModelTerms
from spinexo.model import kernels

INPUTS = names("F", 6) + names("X_hat", 6)
OUTPUTS = names("duty_cmd", 6) + names("tau", 6)
STATES = names("last_duty", 6)


@njit(cache=True)
def to_duty(x, u, max_force, saturation, step, base_joints, platform_joints):
    """One period: (outputs (12,), next state (6,)); see the module docstring."""
    out = np.zeros(12)
    out[:6] = x
    if not np.all(np.isfinite(u)):
        return out, x.copy()
    _, units, rb = kernels.leg_vectors(u[6:12], base_joints, platform_joints)
    J = kernels.jacobian_from_legs(units, rb)
    if abs(np.linalg.det(J)) < 1e-12:
        return out, x.copy()
    tau = np.linalg.solve(J.T, u[:6])
    for i in range(6):
        duty = min(max(tau[i] / max_force[i], -saturation), saturation)
        out[i] = min(max(duty, x[i] - step), x[i] + step)
        out[6 + i] = tau[i]
    return out, out[:6].copy()


def wrench_to_duty(model: ModelTerms, *, dt: float = DEFAULT_DT, name: str = "wrench_to_duty",
                   where: str = "wrench_to_duty", **params):
    reader = ParamReader(params, where)
    max_force = reader.vector("max_force", model.max_force, 6)
    saturation = reader.number("saturation", 1.0, minimum=0.0)
    rate_limit = reader.number("rate_limit", 500.0, minimum=0.0, allow_inf=True)
    reader.finish()
    step = rate_limit * dt if math.isfinite(rate_limit) else math.inf
    settings = (max_force, saturation, step, model.base_joints, model.platform_joints)

    def convert(t, x, u):
        return to_duty(x, u, *settings)

    return make_step_block(name, inputs=INPUTS, outputs=OUTPUTS, states=STATES,
                           step_fn=convert, dt=dt)
