"""Closed loops against the SGP model: IDC, impedance, LQR, joint PID."""

import numpy as np
import pytest
import scipy.linalg

from spinexo.blocks import idc, impedance, lqr
from spinexo.blocks.lqr import PAPER_K_D, PAPER_K_P
from spinexo.controllers import make_controller

from .closed_loop import simulate, tracking_error
from .conftest import EXACT_SENSING

MOVE = {"delta_x_mm_deg": [10, -10, 5, 1, -1, 3], "t_f": 4.0}


def test_idc_with_exact_parameters_tracks_to_a_micrometre(sgp):
    controller = make_controller("idc", trajectory=MOVE, law={"K_p": 2500, "K_d": 100},
                                 pose_estimator=EXACT_SENSING)
    run = simulate(controller, sgp, 4.5)
    error = tracking_error(run)
    assert np.abs(error[:, :3]).max() < 1e-6
    assert np.abs(error[:, 3:]).max() < 1e-6
    assert run.signal("supervisor_tripped").max() == 0


def test_impedance_without_contact_is_idc_with_scaled_gains(model, rng):
    M_d, C_d, K_d = np.diag(rng.uniform(0.5, 2, 6)), np.diag(rng.uniform(50, 150, 6)), \
        np.diag(rng.uniform(3000, 8000, 6))
    law = impedance(model, M_d=M_d.tolist(), C_d=C_d.tolist(), K_d=K_d.tolist())
    same = idc(model, K_p=(np.linalg.inv(M_d) @ K_d).tolist(),
               K_d=(np.linalg.inv(M_d) @ C_d).tolist())
    for _ in range(5):
        tracking = np.concatenate((model.home_pose + rng.normal(size=6) * 1e-3,
                                   rng.normal(size=6) * 0.01, model.home_pose,
                                   rng.normal(size=6) * 0.01, rng.normal(size=6) * 0.1))
        with_contact = law.output(0.0, [], np.concatenate((tracking, np.zeros(6))))
        np.testing.assert_allclose(with_contact, same.output(0.0, [], tracking), rtol=1e-12,
                                   atol=1e-12)


def test_impedance_apparent_stiffness_is_K_d(sgp):
    """A slow push (pad forces ramped over 2 s) against a robot holding its pose."""
    K_d = 5000.0
    controller = make_controller("impedance", law={"K_d": K_d},
                                 pose_estimator=EXACT_SENSING)
    peak = np.array([6.0, 0.0, 3.0, 0.0, 0.0, 2.0])
    run = simulate(controller, sgp, 2.5, push=lambda t: peak * min(t / 2.0, 1.0))
    measured = run.signal("F_m")
    displacement = run.state[:, :6] - sgp.home_pose
    moving = (run.time > 0.3) & (run.time < 2.0)
    # The default pads push horizontally: the push loads x, y and the moment about z.
    assert np.abs(measured[-1, [0, 1]]).min() > 1.0 and abs(measured[-1, 5]) > 0.01
    for axis in (0, 1, 5):
        slope = np.polyfit(displacement[moving, axis], measured[moving, axis], 1)[0]
        assert slope == pytest.approx(K_d, rel=0.02), axis


def test_lqr_gains_solve_the_riccati_equation_of_the_design_model(model):
    block = lqr(model)
    A, B, Q, R = block.design_A, block.design_B, block.Q, block.R
    P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    np.testing.assert_allclose(block.gain, np.linalg.solve(R, B.T @ P), rtol=1e-8)
    assert np.max(np.linalg.eigvals(A - B @ block.gain).real) < 0
    M, _, _ = model.dynamics(model.home_pose, np.zeros(6), model.theta)
    np.testing.assert_allclose(B[6:], np.linalg.inv(M), rtol=1e-12)
    fixed = lqr(model, gains="fixed")
    np.testing.assert_array_equal(fixed.gain, np.hstack((PAPER_K_P * np.eye(6),
                                                         PAPER_K_D * np.eye(6))))


@pytest.mark.parametrize("name, law", [("lqr", {}), ("lqr", {"design": "double_integrator"}),
                                       ("joint_pid", {})])
def test_regulators_settle_on_a_step(sgp, name, law):
    step = {"delta_x_mm_deg": [4, -3, 2, 0.5, -0.5, 1], "t_f": 0.5}
    run = simulate(make_controller(name, trajectory=step, law=law), sgp, 2.0)
    error = np.abs(tracking_error(run))
    assert error[-200:].max() < 2e-5          # settled (the PID's integral removes the sag)
    assert error[-200:].max() < 0.05 * error.max()
    assert run.signal("supervisor_tripped").max() == 0
