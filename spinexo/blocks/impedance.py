"""Impedance control in task space, paper eq. (10).

    F = (M^ M_d^-1 - I) F_m + C^ X_dot + G^ + M^ M_d^-1 (M_d X_d_ddot - C_d X~_dot - K_d X~)

with the model estimates M^(X), C^(X, X_dot), G^(X) at the estimated state. With exact
estimates and F_m = F_e the closed loop is the impedance of eq. (8):
F_e = M_d (X_ddot - X_d_ddot) + C_d X~_dot + K_d X~; with F_m = 0 it tracks like IDC with
K_p = M_d^-1 K_d and K_d(IDC) = M_d^-1 C_d.

Inputs: the tracking inputs (``spinexo.blocks.tracking``) and ``F_m[1..6]``; outputs ``F``,
``theta_hat``. Parameters: ``M_d``, ``C_d``, ``K_d`` (a number s = s I, 6 diagonal values or a
6 x 6 matrix; defaults the paper's collision simulation: 1, 100, 5000), ``theta_hat`` /
``theta_scale``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from spinexo.blocks.core import DEFAULT_DT, ParamReader, make_block, names
from spinexo.blocks.model_terms import ModelTerms
from spinexo.blocks.tracking import LAW_OUTPUTS, TRACKING_INPUTS, theta_estimate
from spinexo.model import kernels

INPUTS = TRACKING_INPUTS + names("F_m", 6)


@njit(cache=True)
def impedance_wrench(u, theta, M_d, M_d_inv, C_d, K_d, base_joints, platform_joints,
                     cylinder_com, piston_com, gravity):
    """Paper eq. (10) from the block's inputs u."""
    X, V = u[0:6], u[6:12]
    e, e_dot, A_d, F_m = X - u[12:18], V - u[18:24], u[24:30], u[30:36]
    M, C, G = kernels.dynamics(X, V, theta, base_joints, platform_joints, cylinder_com,
                               piston_com, gravity)
    weight = M @ M_d_inv
    return (weight @ F_m - F_m) + C @ V + G + weight @ (M_d @ A_d - C_d @ e_dot - K_d @ e)


def impedance(model: ModelTerms, *, dt: float = DEFAULT_DT, name: str = "impedance",
              where: str = "impedance", **params):
    reader = ParamReader(params, where)
    M_d = reader.matrix("M_d", 1.0, 6, positive_definite=True)
    C_d = reader.matrix("C_d", 100.0, 6)
    K_d = reader.matrix("K_d", 5000.0, 6)
    theta = theta_estimate(reader, model)
    reader.finish()
    settings = (theta, M_d, np.linalg.inv(M_d), C_d, K_d) + model.kernel_arguments

    def output(t, x, u):
        return np.concatenate((impedance_wrench(u, *settings), theta))

    return make_block(name, inputs=INPUTS, outputs=LAW_OUTPUTS, states=[], output_fn=output,
                      dt=dt)
