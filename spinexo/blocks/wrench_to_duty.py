"""Wrench -> PWM duty: tau = J(X^)^-T F, duty = tau / F_max, saturated and rate limited.

Inputs ``F[1..6]``, ``X_hat[1..6]``; outputs ``duty_cmd[1..6]`` (to the supervisor) and
``tau[1..6]`` (the leg forces asked for, N, before saturation). In the ideal actuator model the
leg force is duty * max_force.

Parameters: ``max_force`` (N per leg, default the model's), ``saturation`` (largest |duty|,
default 1), ``rate_limit`` (largest |d duty / dt|, 1/s, default 500: a full swing 0 -> 1 in
2 ms; ``inf`` switches it off). A non-finite F or a singular J holds the last duty (the
supervisor trips on the cause). State: the last duty (6), zero at the start.
"""

from __future__ import annotations

import math

import numpy as np

from spinexo.blocks.core import DEFAULT_DT, ParamReader, make_block, memo_last, names
from spinexo.blocks.model_terms import ModelTerms

INPUTS = names("F", 6) + names("X_hat", 6)
OUTPUTS = names("duty_cmd", 6) + names("tau", 6)
STATES = names("last_duty", 6)


def wrench_to_duty(model: ModelTerms, *, dt: float = DEFAULT_DT, name: str = "wrench_to_duty",
                   where: str = "wrench_to_duty", **params):
    reader = ParamReader(params, where)
    max_force = reader.vector("max_force", model.max_force, 6)
    saturation = reader.number("saturation", 1.0, minimum=0.0)
    rate_limit = reader.number("rate_limit", 500.0, minimum=0.0, allow_inf=True)
    reader.finish()
    step = rate_limit * dt if math.isfinite(rate_limit) else np.inf

    @memo_last
    def convert(t, x, u):
        F, X = u[0:6], u[6:12]
        tau = np.zeros(6)
        duty = x
        if np.all(np.isfinite(u)):
            try:
                tau = np.linalg.solve(model.jacobian(X).T, F)
            except np.linalg.LinAlgError:
                tau = None
            if tau is not None and np.all(np.isfinite(tau)):
                duty = np.clip(np.clip(tau / max_force, -saturation, saturation),
                               x - step, x + step)
            else:
                tau = np.zeros(6)
        return np.concatenate((duty, tau)), duty

    return make_block(name, inputs=INPUTS, outputs=OUTPUTS, states=STATES,
                      output_fn=lambda t, x, u: convert(t, x, u)[0],
                      update_fn=lambda t, x, u: convert(t, x, u)[1], dt=dt)
