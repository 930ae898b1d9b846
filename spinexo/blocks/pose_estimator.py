"""Pose and twist estimate from the measured leg lengths.

Input ``q_meas[1..6]`` (m). Outputs ``X_hat[1..6]`` (pose), ``X_hat_dot[1..6]`` (twist
[v, w], base frame), ``X_hat_ddot[1..6]`` (its rate, for the AIDC regressor on the measured
state), ``fk_ok`` (1 if forward kinematics converged this period, else 0) and
``fk_iterations``.

Pose: forward kinematics by Newton-Raphson, warm-started from the last pose (paper section
II: "the forward kinematic problem is solved continuously"). A failure (no convergence in
``fk_max_iter`` iterations, or a non-finite reading) is flagged by ``fk_ok = 0``; the block then
holds the last pose and twist, and the supervisor trips.

Twist: backward difference of consecutive poses (the angle difference mapped to w with E at
the mid-angle), then a first-order low-pass y_k = a y_(k-1) + (1 - a) raw_k with
a = exp(-2 pi f_c dt). Its lag at low frequency is dt/2 (the difference) plus a dt / (1 - a)
(the filter): 0.5 ms + 1.1 ms = 1.6 ms at the defaults (dt = 1 ms, f_c = 100 Hz); with
``velocity_cutoff_hz = inf`` only the 0.5 ms of the difference remain. The twist rate is the
same construction on the twist (``acceleration_cutoff_hz``, default 20 Hz).

State (19): [initialised flag, pose - initial_pose (6), twist (6), twist rate (6)]; zero means
"no reading yet, start from initial_pose" (default: the model's home pose).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from spinexo.blocks.core import DEFAULT_DT, ParamReader, make_step_block, names
from spinexo.blocks.model_terms import ModelTerms
from spinexo.model import kernels

INPUTS = names("q_meas", 6)
OUTPUTS = names("X_hat", 6) + names("X_hat_dot", 6) + names("X_hat_ddot", 6) + \
    ["fk_ok", "fk_iterations"]
STATES = ["initialised"] + names("pose_offset", 6) + names("twist", 6) + names("twist_rate", 6)


def low_pass_coefficient(cutoff_hz: float, dt: float) -> float:
    """a of y_k = a y_(k-1) + (1 - a) x_k; 0 (no filtering) for an infinite cutoff."""
    return math.exp(-2.0 * math.pi * cutoff_hz * dt)


@njit(cache=True)
def estimate(x, q, initial, a_v, a_a, dt, tol, max_iter, base_joints, platform_joints):
    """One period: (outputs (20,), next state (19,)); see the module docstring."""
    previous = initial + x[1:7]
    pose = previous.copy()
    iterations = 0
    ok = True
    for i in range(6):
        if not np.isfinite(q[i]):
            ok = False
    if ok:
        candidate, iterations, residual = kernels.forward_kinematics(
            q, previous, base_joints, platform_joints, tol, max_iter)
        ok = iterations <= max_iter and np.isfinite(residual) and np.all(np.isfinite(candidate))
        if ok:
            pose = candidate
    twist = x[7:13].copy()
    rate = x[13:19].copy()
    if ok and x[0] < 0.5:
        twist[:] = 0.0
        rate[:] = 0.0
    elif ok:
        raw = np.empty(6)
        raw[:3] = (pose[:3] - previous[:3]) / dt
        mid = 0.5 * (pose + previous)
        raw[3:] = kernels.euler_rate_matrix(mid[3], mid[4], mid[5]) @ \
            ((pose[3:] - previous[3:]) / dt)
        twist = a_v * x[7:13] + (1.0 - a_v) * raw
        rate = a_a * x[13:19] + (1.0 - a_a) * (twist - x[7:13]) / dt
    out = np.empty(20)
    out[:6], out[6:12], out[12:18] = pose, twist, rate
    out[18] = 1.0 if ok else 0.0
    out[19] = iterations
    state = np.empty(19)
    state[0] = 1.0 if (ok or x[0] >= 0.5) else 0.0
    state[1:7], state[7:13], state[13:19] = pose - initial, twist, rate
    return out, state


def pose_estimator(model: ModelTerms, *, dt: float = DEFAULT_DT, name: str = "pose_estimator",
                   where: str = "pose_estimator", **params):
    reader = ParamReader(params, where)
    initial = reader.vector("initial_pose", model.home_pose, 6, unit="pose")
    a_v = low_pass_coefficient(reader.number("velocity_cutoff_hz", 100.0, minimum=1e-9,
                                             allow_inf=True), dt)
    a_a = low_pass_coefficient(reader.number("acceleration_cutoff_hz", 20.0, minimum=1e-9,
                                             allow_inf=True), dt)
    tol = reader.number("fk_tolerance", 1e-12, minimum=0.0)
    max_iter = int(reader.number("fk_max_iter", 20, minimum=1))
    reader.finish()
    geometry = (model.base_joints, model.platform_joints)

    def step(t, x, u):
        return estimate(x, u, initial, a_v, a_a, dt, tol, max_iter, *geometry)

    return make_step_block(name, inputs=INPUTS, outputs=OUTPUTS, states=STATES,
                           step_fn=step, dt=dt)
