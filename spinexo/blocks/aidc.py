"""Adaptive inverse dynamics control, paper eqs. (12), (16)-(21).

The law is IDC (eq. (12)) with the current estimate theta^; the estimate adapts by

    theta^_dot = -Gamma Phi^T B^T P e,   Phi = M^^-1 Y,   e = [X~; X~_dot]     (eqs. (17)-(21))

with A = [[0, I], [-K_p, -K_d]], B = [0; I] and P from the Lyapunov equation
A^T P + P A = -Q (``control.lyap``). Gamma is used as a gain, not as Gamma^-1 as printed in
eq. (21): with zeros on its diagonal (the paper's Gamma = diag(35, 0, 0, 0, 0.05, 0.05, 0))
only the gain reading makes sense (reference/facts.md section 1). A zero entry keeps that
parameter at its initial estimate.

Regressor (``regressor``): ``"measured"`` Y(X^, X^_dot, X^_ddot) as derived (Craig, Hsu &
Sastry), or ``"desired"`` Y(X_d, X_d_dot, X_d_ddot), the low-cost variant the paper cites
(Sadegh & Horowitz); M^ is the estimate at X^ in both.

Discrete time: theta^_(k+1) = max(theta^_k + dt theta^_dot, theta_min) -- a projection on the
box theta >= theta_min (default 1e-3 times the model's values), which keeps masses and inertias
positive and so M^ positive definite, and with a diagonal Gamma does not increase V of
eq. (19). State: theta^ - theta^_0 (7), zero at the start.

Inputs: the tracking inputs and ``X_hat_ddot[1..6]``; outputs ``F``, ``theta_hat``.
Parameters: ``K_p``, ``K_d`` (defaults 1, 1), ``Gamma`` (7 diagonal values or 7 x 7), ``Q``
(12 x 12 or diagonal, default I), ``regressor``, ``theta_min``, ``theta_hat`` /
``theta_scale`` (the initial estimate).
"""

from __future__ import annotations

import control
import numpy as np
from numba import njit

from spinexo.blocks.core import DEFAULT_DT, ParamReader, make_block, memo_last, names
from spinexo.blocks.idc import idc_wrench, read_gains
from spinexo.blocks.model_terms import ModelTerms
from spinexo.blocks.tracking import LAW_OUTPUTS, TRACKING_INPUTS, theta_estimate
from spinexo.model import kernels
from spinexo.errors import SpinexoError

INPUTS = TRACKING_INPUTS + names("X_hat_ddot", 6)
STATES = names("theta_offset", 7)
PAPER_GAMMA = (35.0, 0.0, 0.0, 0.0, 0.05, 0.05, 0.0)


def error_dynamics(K_p: np.ndarray, K_d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A and B of e_dot = A e + B Phi theta~ (paper eq. (18))."""
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [-K_p, -K_d]])
    B = np.vstack((np.zeros((6, 6)), np.eye(6)))
    return A, B


def lyapunov_matrix(A: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """P with A^T P + P A = -Q (control.lyap solves A X + X A^T + Q = 0)."""
    return control.lyap(A.T, Q)


@njit(cache=True)
def adapt(u, theta, M, measured, Gamma, BtP, dt, theta_min, base_joints, platform_joints,
          cylinder_com, piston_com, gravity):
    """theta^ of the next period: eq. (21) with Gamma as a gain, then the projection."""
    if measured:
        X, V, A = u[0:6], u[6:12], u[30:36]
    else:
        X, V, A = u[12:18], u[18:24], u[24:30]
    Y = kernels.regressor(X, V, A, base_joints, platform_joints, cylinder_com, piston_com,
                          gravity)
    e = np.empty(12)
    e[:6] = u[0:6] - u[12:18]
    e[6:] = u[6:12] - u[18:24]
    rate = -Gamma @ (Y.T @ np.linalg.solve(M, BtP @ e))   # Phi^T B^T P e with Phi = M^-1 Y
    return np.maximum(theta + dt * rate, theta_min)


def aidc(model: ModelTerms, *, dt: float = DEFAULT_DT, name: str = "aidc", where: str = "aidc",
         **params):
    reader = ParamReader(params, where)
    K_p, K_d = read_gains(reader)
    Gamma = reader.matrix("Gamma", np.array(PAPER_GAMMA), 7)
    Q = reader.matrix("Q", 1.0, 12, positive_definite=True)
    variant = reader.choice("regressor", "measured", ("measured", "desired"))
    theta0 = theta_estimate(reader, model)
    theta_min = reader.vector("theta_min", np.maximum(1e-3 * model.theta, 1e-12), 7)
    reader.finish()
    A, B = error_dynamics(K_p, K_d)
    if np.max(np.linalg.eigvals(A).real) >= 0:
        raise SpinexoError("K_p and K_d must make A = [[0, I], [-K_p, -K_d]] Hurwitz",
                           f"{where}.K_p")
    if np.any(theta0 < theta_min):
        raise SpinexoError(f"the initial estimate {theta0.tolist()} is below theta_min "
                           f"{theta_min.tolist()}", f"{where}.theta_min")
    BtP = np.ascontiguousarray(B.T @ lyapunov_matrix(A, Q))

    gains = (K_p, K_d) + model.kernel_arguments
    measured = variant == "measured"

    @memo_last
    def law(t, x, u):
        theta = theta0 + x
        F, M = idc_wrench(u, theta, *gains)
        return F, M, theta

    def output(t, x, u):
        F, _, theta = law(t, x, u)
        return np.concatenate((F, theta))

    def update(t, x, u):
        _, M, theta = law(t, x, u)
        return adapt(u, theta, M, measured, Gamma, BtP, dt, theta_min, *model.kernel_arguments) \
            - theta0

    return make_block(name, inputs=INPUTS, outputs=LAW_OUTPUTS, states=STATES,
                      output_fn=output, update_fn=update, dt=dt)
