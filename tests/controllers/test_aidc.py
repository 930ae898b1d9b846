"""AIDC from the paper's 40 % perturbation: the tracking error falls, the estimates move to
the truth as far as the excitation of the trajectory allows (measured by its Gram matrix)."""

import numpy as np
import pytest

from spinexo.blocks import trajectory
from spinexo.blocks.aidc import error_dynamics, lyapunov_matrix
from spinexo.controllers import make_controller

from .closed_loop import simulate, tracking_error
from .conftest import EXACT_SENSING

EXCITING = {"kind": "multisine", "amplitude_mm_deg": [15, 15, 8, 4, 4, 5],
            "frequency": [1.0, 1.4, 1.8, 2.2, 2.6, 1.2], "ramp_time": 1.0}
FAST_MOTION = {"velocity_limit": 1.0, "angular_velocity_limit": 10.0}   # the test's trajectory


def relative_gram(model, profile, times):
    """sum Phi^T Phi dt along the trajectory, Phi = M^-1 Y with columns scaled by theta (so
    that its entries compare relative parameter errors)."""
    gram = np.zeros((7, 7))
    for t in times:
        y = profile(t)
        M, _, _ = model.dynamics(y[:6], y[6:12], model.theta)
        phi = np.linalg.solve(M, model.regressor(y[:6], y[6:12], y[12:18])) * model.theta
        gram += phi.T @ phi * (times[1] - times[0])
    return gram


def test_lyapunov_matrix_solves_the_paper_equation():
    A, _ = error_dynamics(np.diag([1.0, 2, 3, 4, 5, 6]), np.diag([2.0, 3, 4, 5, 6, 7]))
    Q = np.diag(np.arange(1.0, 13.0))
    P = lyapunov_matrix(A, Q)
    np.testing.assert_allclose(A.T @ P + P @ A, -Q, atol=1e-12)
    assert np.min(np.linalg.eigvalsh(P)) > 0


@pytest.fixture(scope="module")
def adaptive_run(sgp):
    law = {"K_p": 100, "K_d": 20, "theta_scale": 0.6,
           "Gamma": (2000 * sgp.theta ** 2).tolist(), "regressor": "measured"}
    controller = make_controller("aidc", trajectory=EXCITING, law=law, supervisor=FAST_MOTION,
                                 pose_estimator=EXACT_SENSING)
    fixed = make_controller("idc", trajectory=EXCITING, supervisor=FAST_MOTION,
                            law={"K_p": 100, "K_d": 20, "theta_scale": 0.6},
                            pose_estimator=EXACT_SENSING)
    return simulate(controller, sgp, 12.0), simulate(fixed, sgp, 12.0)


def test_aidc_reduces_the_tracking_error(adaptive_run):
    run, fixed = adaptive_run
    error = np.linalg.norm(tracking_error(run)[:, :3], axis=1)
    early = error[run.time < 1.0].max()
    late = error[run.time > 10.0].max()
    assert late < 0.5 * early
    assert late < 0.05 * np.linalg.norm(tracking_error(fixed)[:, :3], axis=1)[run.time > 10].max()
    assert run.signal("supervisor_tripped").max() == 0


def test_aidc_estimates_approach_the_truth_as_far_as_excited(sgp, model, adaptive_run):
    run, _ = adaptive_run
    relative = run.signal("theta_hat")[-1] / sgp.theta - 1.0
    profile = trajectory(model, **EXCITING).profile
    gram = relative_gram(model, profile, np.arange(1.0, 12.0, 0.01))
    singular = np.linalg.svd(gram, compute_uv=False)
    print(f"\nrelative Gram singular values {np.array2string(singular, precision=3)}; "
          f"final relative errors {np.array2string(relative, precision=3)}")
    # Measured (12 s): platform and piston masses within 2-3 %, the platform inertias wander
    # within about 6 %; the cylinder mass (its centre of mass sits near the base joint) and the
    # leg inertia (the smallest singular value, ~1e-4 of the largest) are poorly excited and
    # are still at -14 % and -33 % (from -40 %).
    assert np.all(np.abs(relative) < 0.4)            # every estimate moved towards the truth
    assert np.abs(relative[[0, 5]]).max() < 0.03
    assert np.abs(relative[[1, 2, 3]]).max() < 0.08
    assert singular[-1] < 1e-3 * singular[0]
