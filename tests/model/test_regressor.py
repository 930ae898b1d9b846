import numpy as np

from tests.model.conftest import random_state


def test_regressor_identity(sgp):
    rng = np.random.default_rng(20)
    for _ in range(50):
        pose, twist = random_state(sgp, rng)
        acc = rng.normal(size=6)
        M, C, G = sgp.dynamics(pose, twist)
        Y = sgp.regressor(pose, twist, acc)
        assert np.allclose(Y @ sgp.theta, M @ acc + C @ twist + G, rtol=0, atol=1e-10)


def test_regressor_is_independent_of_theta_and_linear(sgp):
    """Y built from the nominal model predicts the dynamics of a model with any other theta."""
    rng = np.random.default_rng(21)
    pose, twist = random_state(sgp, rng)
    acc = rng.normal(size=6)
    Y = sgp.regressor(pose, twist, acc)
    for _ in range(5):
        theta = sgp.theta * rng.uniform(0.3, 2.0, 7)
        other = sgp.with_theta(theta)
        M, C, G = other.dynamics(pose, twist)
        assert np.allclose(Y @ theta, M @ acc + C @ twist + G, rtol=0, atol=1e-10)
        assert np.allclose(other.regressor(pose, twist, acc), Y, atol=1e-14)
