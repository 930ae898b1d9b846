"""Measured contact wrench F_m from the six pad forces (paper eq. (10): F_m replaces F_e).

Inputs ``f_meas[1..6]`` (N, the normal force at each pad, pushing) and ``X_hat[1..6]``;
output ``F_m[1..6]``: the wrench the environment (the patient) exerts on the platform, in the
base frame, moment about the platform origin -- the sign of F_e in paper eq. (7).

Pad j sits at p_j with unit normal n_j, both in the platform frame; n_j points inward, towards
the torso, so a pad pressed with normal force f_j >= 0 pushes the platform by -f_j n_j (the
convention of the torso FMU, whose default pads -- ``spinexo.fmus.pads.default_pads`` -- are the
defaults here too). Then

    F_m = -sum_j f_j [R n_j; (R p_j) x (R n_j)] = blkdiag(R, R) W f,  W = -[n_j; p_j x n_j]_j,

with R = R(X_hat). ``wrench_mask`` (6 zeros/ones) keeps only some components (the paper fed back
the forces in x and y only: ``wrench_mask = [1, 1, 0, 0, 0, 0]``); the default keeps all six.
A non-finite reading counts as zero here (the supervisor trips on it).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from spinexo.blocks.core import DEFAULT_DT, ParamReader, make_block, names
from spinexo.blocks.model_terms import ModelTerms
from spinexo.errors import SpinexoError
from spinexo.fmus.pads import default_pads
from spinexo.model import kernels

INPUTS = names("f_meas", 6) + names("X_hat", 6)
OUTPUTS = names("F_m", 6)


def pad_wrench_matrix(positions: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """W (6, 6) with column j = -[n_j; p_j x n_j] (platform frame)."""
    return -np.vstack((normals.T, np.cross(positions, normals).T))


def wrench_estimator(model: ModelTerms, *, dt: float = DEFAULT_DT, name: str = "wrench_estimator",
                     where: str = "wrench_estimator", **params):
    reader = ParamReader(params, where)
    default_positions, default_normals = default_pads()
    positions = reader.array("pad_positions", default_positions, (6, 3), unit="length")
    normals = reader.array("pad_normals", default_normals, (6, 3))
    mask = reader.vector("wrench_mask", np.ones(6), 6)
    reader.finish()
    lengths = np.linalg.norm(normals, axis=1)
    if np.any(np.abs(lengths - 1.0) > 1e-6):
        raise SpinexoError(f"pad normals must be unit vectors, lengths {lengths.tolist()}",
                           reader.here("pad_normals"))
    W = np.ascontiguousarray(pad_wrench_matrix(positions, normals))

    return make_block(name, inputs=INPUTS, outputs=OUTPUTS, states=[],
                      output_fn=lambda t, x, u: measured_wrench(u, W, mask), dt=dt)


@njit(cache=True)
def measured_wrench(u, W, mask):
    """F_m from the inputs u = [f_meas, X_hat] (the formula of the module docstring)."""
    forces = np.empty(6)
    for j in range(6):
        forces[j] = u[j] if np.isfinite(u[j]) else 0.0
    R = kernels.rotation(u[9], u[10], u[11])
    local = W @ forces
    out = np.empty(6)
    out[:3] = R @ local[:3]
    out[3:] = R @ local[3:]
    return out * mask
