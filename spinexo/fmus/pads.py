"""The six contact pads (FSR 402 sensors) on the platform: default positions and normals.

The platform is a printed elliptical ring around the torso (default_sgp.toml: inner semi-axes
65 mm along x and 85 mm along y). ASSUMPTION (the paper shows the pads but gives no
coordinates): one pad per platform joint, on the ring's inner edge in the direction of that
joint's horizontal position, in the plane of the platform's centre of mass (z = 0 of the platform
frame), with its normal horizontal and perpendicular to the ellipse, pointing inward, towards the
torso. A pad pressed by the body with normal force f >= 0 pushes the platform by -f n.

The torso FMU takes these as its parameter defaults (``pads:position``, ``pads:normal``), and
the controllers' wrench estimator imports them from here, so both use the same pads::

    from spinexo.fmus.pads import default_pads
    positions, normals = default_pads()      # (6, 3) m and (6, 3) unit vectors, platform frame
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

RING_INNER_SEMI_AXES = (0.065, 0.085)   # m, along x and y of the platform frame (default_sgp.toml)


@lru_cache(maxsize=1)
def _pads() -> tuple[np.ndarray, np.ndarray]:
    from spinexo.model.parameters import default_path, load_parameters

    joints = load_parameters(default_path()).platform_joints
    a, b = RING_INNER_SEMI_AXES
    scale = 1.0 / np.sqrt((joints[:, 0] / a) ** 2 + (joints[:, 1] / b) ** 2)
    positions = np.column_stack([joints[:, 0] * scale, joints[:, 1] * scale, np.zeros(len(joints))])
    normals = -np.column_stack([positions[:, 0] / a ** 2, positions[:, 1] / b ** 2,
                                np.zeros(len(joints))])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    positions.flags.writeable = False
    normals.flags.writeable = False
    return positions, normals


def default_pads() -> tuple[np.ndarray, np.ndarray]:
    """(positions (6, 3) m, inward unit normals (6, 3)) in the platform frame."""
    positions, normals = _pads()
    return positions.copy(), normals.copy()


def pad_wrench(positions, normals, forces, rotation=np.eye(3)) -> np.ndarray:
    """The wrench [force; moment about the platform origin] (base frame) that pad normal forces
    f (N, >= 0) exert on the platform: sum of -f_j R n_j at R p_j."""
    p = np.asarray(positions) @ np.asarray(rotation).T
    n = np.asarray(normals) @ np.asarray(rotation).T
    push = -np.asarray(forces, dtype=float)[:, None] * n
    return np.concatenate([push.sum(axis=0), np.cross(p, push).sum(axis=0)])


def pad_defaults() -> dict[str, np.ndarray]:
    positions, normals = _pads()
    return {"position": positions, "normal": normals}
