import numpy as np
import pytest

from spinexo.blocks import ModelTerms
from spinexo.model import SGP

EXACT_SENSING = {"velocity_cutoff_hz": float("inf"), "acceleration_cutoff_hz": float("inf")}


@pytest.fixture(scope="session")
def sgp():
    return SGP.default()


@pytest.fixture(scope="session")
def model(sgp):
    return ModelTerms(sgp)


@pytest.fixture()
def rng():
    return np.random.default_rng(20240605)
