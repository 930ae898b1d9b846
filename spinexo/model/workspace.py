"""The single-SGP workspace of the paper's Table I and checks of a robot against it."""

import itertools
from dataclasses import dataclass

import numpy as np

from spinexo.model.parameters import DEG, MM
from spinexo.model.sgp import SGP

# Table I, single SGP: x, y in [-25, 25] mm, gamma in [-6, 6] deg (z, alpha, beta at home).
TABLE_I_HALF_RANGE = np.array([25 * MM, 25 * MM, 6 * DEG])
ROTATION_SCALE = 0.1  # m: turns rotation columns of J into lengths for its condition number


@dataclass(frozen=True)
class WorkspaceReport:
    poses: np.ndarray            # (n, 6) poses checked
    worst_stroke_margin: float   # smallest distance of any leg to a stroke end, m (< 0: outside)
    worst_condition: float       # largest condition number of the scaled Jacobian


def table_i_poses(sgp: SGP, points_per_axis: int = 3) -> np.ndarray:
    """Poses on a grid over Table I's (x, y, gamma) box around home; 3 points = the corners and
    the centres of faces and edges (every combination of the extremes)."""
    axes = [np.linspace(-h, h, points_per_axis) for h in TABLE_I_HALF_RANGE]
    poses = []
    for x, y, gamma in itertools.product(*axes):
        pose = sgp.home_pose
        pose[[0, 1, 5]] += (x, y, gamma)
        poses.append(pose)
    return np.array(poses)


def scaled_condition(sgp: SGP, pose) -> float:
    """Condition number of J with its rotational columns scaled by ROTATION_SCALE."""
    J = sgp.jacobian(pose).copy()
    J[:, 3:] /= ROTATION_SCALE
    return float(np.linalg.cond(J))


def check_workspace(sgp: SGP, points_per_axis: int = 3) -> WorkspaceReport:
    poses = table_i_poses(sgp, points_per_axis)
    low, high = sgp.stroke_limits
    margins = [np.min(np.minimum(sgp.leg_lengths(p) - low, high - sgp.leg_lengths(p))) for p in poses]
    conditions = [scaled_condition(sgp, p) for p in poses]
    return WorkspaceReport(poses, float(min(margins)), float(max(conditions)))
