import numpy as np
import pytest

from spinexo.model import SGP
from spinexo.model.workspace import TABLE_I_HALF_RANGE


@pytest.fixture(scope="session")
def sgp():
    return SGP.default()


def random_pose(sgp, rng):
    """A pose inside Table I's box, with small z, alpha, beta excursions too."""
    pose = sgp.home_pose
    pose[[0, 1, 5]] += rng.uniform(-1, 1, 3) * TABLE_I_HALF_RANGE
    pose[[2, 3, 4]] += rng.uniform(-1, 1, 3) * np.array([5e-3, 0.03, 0.03])
    return pose


def random_state(sgp, rng):
    return random_pose(sgp, rng), rng.normal(size=6) * np.array([0.05, 0.05, 0.05, 0.5, 0.5, 0.5])
