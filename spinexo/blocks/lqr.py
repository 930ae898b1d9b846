"""LQR state feedback on the tracking error, the paper's benchmark controller (section V).

    F = M^(X^) X_d_ddot + G^(X^) - K [X~; X~_dot]                   (design = "home")
    F = M^ (X_d_ddot - K [X~; X~_dot]) + C^ X_dot + G^            (design = "double_integrator")

Design model (``design``):

- ``"home"`` (default): the dynamics with gravity compensated, linearised at the home pose at
  rest: d/dt [X~; X~_dot] = [[0, I], [0, 0]] [X~; X~_dot] + [0; M(home)^-1] u, u = F - G^ -
  M^ X_d_ddot. (At rest C vanishes, and with G^ compensated at X^ its slope does too; at home
  the Euler angles are zero, so E = I and X~_dot is the rate of X~.) K is in N/m, N s/m.
- ``"double_integrator"``: the feedback-linearised plant, one unit double integrator per axis
  (B = [0; I]); K is in 1/s^2, 1/s, the law is IDC with these gains.

Gains (``gains``): ``"lqr"`` (default) K = control.lqr(A, B, Q, R), with Q, R from Bryson's
rule by default (1 mm, 0.01 rad, 0.1 m/s, 1 rad/s; 10 N, 1 N m):
Q = diag(1e6 x3, 1e4 x3, 1e2 x3, 1 x3), R = diag(1e-2 x3, 1 x3); or ``"fixed"``
K = [K_p I, K_d I] with the paper's experiment gains K_p = 7244.69, K_d = 1106.22 as defaults.

Inputs: the tracking inputs; outputs ``F``, ``theta_hat``. The block carries ``design_A``,
``design_B``, ``Q``, ``R`` and ``gain`` (K, 6 x 12) for inspection.
"""

from __future__ import annotations

import control
import numpy as np
from numba import njit

from spinexo.blocks.core import DEFAULT_DT, ParamReader, make_block
from spinexo.blocks.model_terms import ModelTerms
from spinexo.blocks.tracking import LAW_OUTPUTS, TRACKING_INPUTS, theta_estimate
from spinexo.model import kernels

PAPER_K_P = 7244.69
PAPER_K_D = 1106.22
BRYSON_Q = np.diag([1e6] * 3 + [1e4] * 3 + [1e2] * 3 + [1.0] * 3)
BRYSON_R = np.diag([1e-2] * 3 + [1.0] * 3)


def design_model(model: ModelTerms, theta, design: str) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of the design model (see the module docstring)."""
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [np.zeros((6, 6)), np.zeros((6, 6))]])
    if design == "home":
        M, _, _ = model.dynamics(model.home_pose, np.zeros(6), theta)
        lower = np.linalg.inv(M)
    else:
        lower = np.eye(6)
    return A, np.vstack((np.zeros((6, 6)), lower))


@njit(cache=True)
def lqr_wrench(u, theta, K, feedback_linearised, base_joints, platform_joints, cylinder_com,
               piston_com, gravity):
    """The law of the module docstring from the tracking inputs u."""
    X, V, A_d = u[0:6], u[6:12], u[24:30]
    error = np.empty(12)
    error[:6] = X - u[12:18]
    error[6:] = V - u[18:24]
    M, C, G = kernels.dynamics(X, V, theta, base_joints, platform_joints, cylinder_com,
                               piston_com, gravity)
    feedback = K @ error
    if feedback_linearised:
        return M @ (A_d - feedback) + C @ V + G
    return M @ A_d + G - feedback


def lqr(model: ModelTerms, *, dt: float = DEFAULT_DT, name: str = "lqr", where: str = "lqr",
        **params):
    reader = ParamReader(params, where)
    design = reader.choice("design", "home", ("home", "double_integrator"))
    gains = reader.choice("gains", "lqr", ("lqr", "fixed"))
    theta = theta_estimate(reader, model)
    A, B = design_model(model, theta, design)
    Q = R = None
    if gains == "lqr":
        Q = reader.matrix("Q", BRYSON_Q, 12)
        R = reader.matrix("R", BRYSON_R, 6, positive_definite=True)
        K, _, _ = control.lqr(A, B, Q, R)
        K = np.asarray(K)
    else:
        K_p = reader.matrix("K_p", PAPER_K_P, 6)
        K_d = reader.matrix("K_d", PAPER_K_D, 6)
        K = np.hstack((K_p, K_d))
    reader.finish()
    settings = (theta, np.ascontiguousarray(K), design == "double_integrator") + \
        model.kernel_arguments

    def output(t, x, u):
        return np.concatenate((lqr_wrench(u, *settings), theta))

    block = make_block(name, inputs=TRACKING_INPUTS, outputs=LAW_OUTPUTS, states=[],
                       output_fn=output, dt=dt)
    block.design_A, block.design_B, block.Q, block.R, block.gain = A, B, Q, R, K
    return block
