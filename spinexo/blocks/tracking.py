"""What the task-space control laws share: their input signals, the tracking error, theta_hat.

Every law takes the estimate (``X_hat``, ``X_hat_dot``) and the desired trajectory (``X_d``,
``X_d_dot``, ``X_d_ddot``) and outputs the wrench ``F[1..6]`` (base frame, moment about the
platform origin) and the model parameters it used, ``theta_hat[1..7]``.

The error follows the paper (after eq. (12)): X~ = X - X_d (pose vectors, Euler angles) and
X~_dot = X_dot - X_d_dot (twists). For the rotations these two are consistent (X~_dot is the
rate of X~) only to first order in the angles, which is the paper's approximation; within
Table I's workspace (gamma up to 6 deg, small alpha and beta) the difference is second order.
"""

from __future__ import annotations

import numpy as np

from spinexo.blocks.core import ParamReader, names
from spinexo.blocks.model_terms import ModelTerms
from spinexo.errors import SpinexoError

TRACKING_INPUTS = names("X_hat", 6) + names("X_hat_dot", 6) + names("X_d", 6) + \
    names("X_d_dot", 6) + names("X_d_ddot", 6)
LAW_OUTPUTS = names("F", 6) + names("theta_hat", 7)


def theta_estimate(reader: ParamReader, model: ModelTerms) -> np.ndarray:
    """The model parameters a law uses: ``theta_hat`` (7 values, SI) or ``theta_scale``
    (one factor or 7, times the model's theta; e.g. 0.6 for the paper's 40 % perturbation)."""
    given = reader.given("theta_hat", "theta_scale")
    if len(given) > 1:
        raise SpinexoError("give either theta_hat or theta_scale, not both",
                           reader.here("theta_scale"))
    theta = reader.vector("theta_hat", model.theta, 7)
    theta = theta * reader.vector("theta_scale", np.ones(7), 7)
    if np.any(theta < 0):
        raise SpinexoError(f"masses and inertias must not be negative, got {theta.tolist()}",
                           reader.here(given[0] if given else "theta_hat"))
    return theta
