import numpy as np
from scipy.integrate import solve_ivp

from spinexo.model.kernels import leg_vectors, rotation
from tests.model.conftest import random_state


def test_mass_matrix_is_symmetric_positive_definite(sgp):
    rng = np.random.default_rng(10)
    for _ in range(100):
        pose, twist = random_state(sgp, rng)
        M, _, _ = sgp.dynamics(pose, twist)
        assert np.allclose(M, M.T, atol=1e-15)
        assert np.min(np.linalg.eigvalsh(M)) > 0


def test_power_balance_twist_m_dot_minus_2c_twist_vanishes(sgp):
    """t^T (M_dot - 2 C) t = 0 along the motion, M_dot by central differences in time."""
    rng = np.random.default_rng(11)
    for _ in range(20):
        pose, twist = random_state(sgp, rng)
        M, C, _ = sgp.dynamics(pose, twist)
        rate = sgp.state_derivative(np.r_[pose, twist], np.zeros(6))[:6]  # X_dot (Euler rates)
        h = 1e-6
        M_plus, _, _ = sgp.dynamics(pose + h * rate, twist)
        M_minus, _, _ = sgp.dynamics(pose - h * rate, twist)
        M_dot = (M_plus - M_minus) / (2 * h)
        scale = twist @ M_dot @ twist
        assert abs(twist @ (M_dot - 2 * C) @ twist) < 1e-7 * max(1.0, abs(scale))


def test_free_motion_conserves_total_energy(sgp):
    rng = np.random.default_rng(12)
    pose, twist = random_state(sgp, rng)

    def rhs(_, state):
        return sgp.state_derivative(state, np.zeros(6))

    solution = solve_ivp(rhs, (0.0, 1.0), np.r_[pose, twist], method="DOP853", rtol=1e-12, atol=1e-12)
    energies = [sum(sgp.energy(y[:6], y[6:])) for y in solution.y.T]
    kinetic_start = sgp.energy(pose, twist)[0]
    assert kinetic_start > 1e-3  # the test moves the robot noticeably
    assert np.max(np.abs(np.array(energies) - energies[0])) < 1e-8 * abs(energies[0])
    assert np.ptp(solution.y[2]) > 0.05  # it fell under gravity, the energy moved between forms


def test_kinetic_energy_equals_sum_over_bodies(sgp):
    rng = np.random.default_rng(13)
    p = sgp.params
    m_p, i_pxx, i_pyy, i_pzz, m1, m2, i_xx = sgp.theta
    for _ in range(20):
        pose, twist = random_state(sgp, rng)
        v, w = twist[:3], twist[3:]
        R = rotation(*pose[3:])
        inertia = R @ np.diag([i_pxx, i_pyy, i_pzz]) @ R.T
        kinetic = 0.5 * m_p * v @ v + 0.5 * w @ inertia @ w
        lengths, units, rb = leg_vectors(pose, p.base_joints, p.platform_joints)
        for i in range(6):
            v_joint = v + np.cross(w, rb[i])
            w_leg = np.cross(units[i], v_joint) / lengths[i]
            v_cylinder = p.cylinder_com[i] * np.cross(w_leg, units[i])
            v_piston = v_joint - p.piston_com[i] * np.cross(w_leg, units[i])
            kinetic += 0.5 * (m1 * v_cylinder @ v_cylinder + m2 * v_piston @ v_piston + i_xx * w_leg @ w_leg)
        assert np.isclose(sgp.energy(pose, twist)[0], kinetic, rtol=1e-12)


def test_gravity_term_is_the_gradient_of_potential_energy(sgp):
    """G = dU/dX mapped to twist coordinates: U(X + h * move) - U(X) = h * G . twist."""
    rng = np.random.default_rng(14)
    pose, twist = random_state(sgp, rng)
    rate = sgp.state_derivative(np.r_[pose, twist], np.zeros(6))[:6]
    h = 1e-6
    dU = (sgp.energy(pose + h * rate, twist)[1] - sgp.energy(pose - h * rate, twist)[1]) / (2 * h)
    _, _, G = sgp.dynamics(pose, twist)
    assert np.isclose(dU, G @ twist, rtol=1e-7, atol=1e-10)


def test_rk4_step_converges_with_fourth_order(sgp):
    from spinexo.model import rk4_step

    rng = np.random.default_rng(15)
    pose, twist = random_state(sgp, rng)
    state = np.r_[pose, twist]

    def run(h, n):
        s = state.copy()
        for _ in range(n):
            s = rk4_step(sgp, s, np.zeros(6), h)
        return s

    reference = run(0.1 / 400, 400)
    error_coarse = np.max(np.abs(run(0.1 / 25, 25) - reference))
    error_fine = np.max(np.abs(run(0.1 / 50, 50) - reference))
    assert 12 < error_coarse / error_fine < 20  # 2^4 = 16
