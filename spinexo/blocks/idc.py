"""Inverse dynamics control in task space, paper eq. (12).

    F = M^ (X_d_ddot - K_d X~_dot - K_p X~) + C^ X_dot + G^

Inputs: the tracking inputs (``spinexo.blocks.tracking``); outputs ``F``, ``theta_hat``.
Parameters: ``K_p``, ``K_d`` (acceleration gains, 1/s^2 and 1/s: a number s = s I, 6 diagonal
values or a 6 x 6 matrix; defaults 1 and 1, the paper's AIDC simulation), ``theta_hat`` /
``theta_scale``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from spinexo.blocks.core import DEFAULT_DT, ParamReader, make_block
from spinexo.blocks.model_terms import ModelTerms
from spinexo.blocks.tracking import LAW_OUTPUTS, TRACKING_INPUTS, theta_estimate
from spinexo.model import kernels


@njit(cache=True)
def idc_wrench(u, theta, K_p, K_d, base_joints, platform_joints, cylinder_com, piston_com,
               gravity):
    """Paper eq. (12) from the tracking inputs u; also returns M^ (AIDC's Phi = M^-1 Y)."""
    X, V = u[0:6], u[6:12]
    e, e_dot, A_d = X - u[12:18], V - u[18:24], u[24:30]
    M, C, G = kernels.dynamics(X, V, theta, base_joints, platform_joints, cylinder_com,
                               piston_com, gravity)
    return M @ (A_d - K_d @ e_dot - K_p @ e) + C @ V + G, M


def read_gains(reader: ParamReader) -> tuple[np.ndarray, np.ndarray]:
    return reader.matrix("K_p", 1.0, 6), reader.matrix("K_d", 1.0, 6)


def idc(model: ModelTerms, *, dt: float = DEFAULT_DT, name: str = "idc", where: str = "idc",
        **params):
    reader = ParamReader(params, where)
    K_p, K_d = read_gains(reader)
    theta = theta_estimate(reader, model)
    reader.finish()

    settings = (theta, K_p, K_d) + model.kernel_arguments

    def output(t, x, u):
        return np.concatenate((idc_wrench(u, *settings)[0], theta))

    return make_block(name, inputs=TRACKING_INPUTS, outputs=LAW_OUTPUTS, states=[],
                      output_fn=output, dt=dt)
