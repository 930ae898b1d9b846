"""Joint-space PID on the leg lengths: the RoSE baseline of the paper's introduction.

    tau = K_p (q_d - q) + K_i integral(q_d - q) dt + K_d (q_d_dot - q_dot^)
    F = J(X^)^T tau (+ G^(X^) with ``gravity_compensation``)

with q_d = IK(X_d), q_d_dot = J(X_d) X_d_dot, q = q_meas and q_dot^ = J(X^) X^_dot (the pose
estimator's filtered twist, so no second differentiator). The output is the task-space wrench
F, so the same wrench -> duty block and diagnostics serve every controller
(J^-T J^T tau = tau). The integral is clamped so that |K_i integral| <= ``integral_limit`` per
leg (anti-windup; default the smallest actuator force of the model).

Inputs ``q_meas``, ``X_hat``, ``X_hat_dot``, ``X_d``, ``X_d_dot``; outputs ``F``,
``theta_hat`` (the model parameters used for gravity compensation). Parameters ``K_p`` (N/m,
default 5000), ``K_i`` (N/(m s), default 20000), ``K_d`` (N s/m, default 100), per leg: a number
or 6 values; ``integral_limit`` (N); ``gravity_compensation`` (default false, as RoSE);
``theta_hat`` / ``theta_scale``. State: the integral of q_d - q (6), m s.
"""

from __future__ import annotations

import numpy as np

from spinexo.blocks.core import DEFAULT_DT, ParamReader, make_step_block, names
from spinexo.blocks.model_terms import ModelTerms
from spinexo.blocks.tracking import LAW_OUTPUTS, theta_estimate

INPUTS = names("q_meas", 6) + names("X_hat", 6) + names("X_hat_dot", 6) + names("X_d", 6) + \
    names("X_d_dot", 6)
STATES = names("integral", 6)


def joint_pid(model: ModelTerms, *, dt: float = DEFAULT_DT, name: str = "joint_pid",
              where: str = "joint_pid", **params):
    reader = ParamReader(params, where)
    K_p = reader.vector("K_p", 5000.0, 6)
    K_i = reader.vector("K_i", 20000.0, 6)
    K_d = reader.vector("K_d", 100.0, 6)
    limit = reader.vector("integral_limit", np.min(model.max_force), 6)
    gravity = reader.flag("gravity_compensation", False)
    theta = theta_estimate(reader, model)
    reader.finish()
    bound = np.where(K_i > 0, limit / np.where(K_i > 0, K_i, 1.0), 0.0)

    def law(t, x, u):
        q, X, V, X_d, V_d = u[0:6], u[6:12], u[12:18], u[18:24], u[24:30]
        J = model.jacobian(X)
        error = model.leg_lengths(X_d) - q
        rate_error = model.jacobian(X_d) @ V_d - J @ V
        integral = np.clip(x + dt * error, -bound, bound)
        tau = K_p * error + K_i * x + K_d * rate_error
        F = J.T @ tau
        if gravity:
            F = F + model.dynamics(X, np.zeros(6), theta)[2]
        return np.concatenate((F, theta)), integral

    return make_step_block(name, inputs=INPUTS, outputs=LAW_OUTPUTS, states=STATES,
                           step_fn=law, dt=dt)
