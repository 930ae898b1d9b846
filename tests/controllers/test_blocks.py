"""Blocks on their own: trajectory derivatives, estimators, wrench -> duty, parameter errors."""

import numpy as np
import pytest

from spinexo.blocks import (pose_estimator, trajectory, wrench_estimator, wrench_to_duty)
from spinexo.blocks.core import DEG, MM
from spinexo.errors import SpinexoError
from spinexo.model import kernels


def twist_from_poses(poses, dt):
    """Central differences of poses mapped to twists (angle rates through E), independently."""
    rates = (poses[2:] - poses[:-2]) / (2 * dt)
    out = rates.copy()
    for k, pose in enumerate(poses[1:-1]):
        out[k, 3:] = kernels.euler_rate_matrix(*pose[3:]) @ rates[k, 3:]
    return out


@pytest.mark.parametrize("params", [
    {"delta_x_mm_deg": [10, -8, 5, 3, -2, 6], "t_f": 2.0, "t_start": 0.5},
    {"kind": "multisine", "amplitude_mm_deg": [5, 4, 3, 4, 3, 5],
     "frequency": [0.5, 0.7, 0.9, 1.1, 1.3, 0.6], "ramp_time": 0.5},
])
def test_trajectory_rates_are_the_derivatives_of_the_pose(model, params):
    block = trajectory(model, **params)
    h = 1e-5
    for t in np.linspace(0.3, 2.4, 15):
        samples = np.array([block.output(t + k * h, [], []) for k in (-1, 0, 1)])
        twist = twist_from_poses(samples[:, :6], h)[0]
        rate = (samples[2, 6:12] - samples[0, 6:12]) / (2 * h)
        np.testing.assert_allclose(samples[1, 6:12], twist, atol=1e-8)
        np.testing.assert_allclose(samples[1, 12:18], rate, atol=1e-6)


def test_trajectory_reaches_delta_x_at_t_f_and_rests_at_both_ends(model):
    block = trajectory(model, delta_x_mm_deg=[10, -8, 5, 3, -2, 6], t_f=2.0, t_start=0.5)
    goal = model.home_pose + np.array([10, -8, 5, 3, -2, 6]) * [MM, MM, MM, DEG, DEG, DEG]
    for t, pose in ((0.0, model.home_pose), (0.5, model.home_pose), (2.5, goal), (9.0, goal)):
        y = block.output(t, [], [])
        np.testing.assert_allclose(y[:6], pose, atol=1e-15)
        np.testing.assert_array_equal(y[6:], 0.0)


def test_waypoints_pass_each_point_at_its_time(model):
    offsets = [[5, 0, 0, 0, 0, 0], [5, 5, 0, 0, 0, 2], [0, 0, 0, 0, 0, 0]]
    block = trajectory(model, waypoints_mm_deg=offsets, waypoint_times=[1.0, 2.5, 4.0])
    for offset, t in zip(offsets, [1.0, 2.5, 4.0]):
        expected = model.home_pose + np.array(offset) * [MM, MM, MM, DEG, DEG, DEG]
        np.testing.assert_allclose(block.output(t, [], [])[:6], expected, atol=1e-15)


@pytest.mark.parametrize("params, where, text", [
    ({"delta_x": [0.01] * 6, "delta_x_mm_deg": [1] * 6}, "trajectory.delta_x", "not both"),
    ({"delta_x_mm": [1] * 6}, "trajectory.delta_x_mm", "did you mean 'delta_x_mm_deg'"),
    ({"waypoints": [[0] * 6, [0] * 6], "waypoint_times": [2.0, 1.0]}, "trajectory.waypoint_times",
     "must increase"),
    ({"delta_x": [1, 2, 3]}, "trajectory.delta_x", "expected 6 numbers"),
    ({"waypoints": [[0] * 6], "t_f": 3}, "trajectory.t_f", "not both"),
])
def test_trajectory_parameter_errors_name_the_field(model, params, where, text):
    with pytest.raises(SpinexoError) as info:
        trajectory(model, **params)
    assert info.value.where == where and text in info.value.problem


def test_pose_estimator_recovers_pose_and_twist(model, rng):
    block = pose_estimator(model, velocity_cutoff_hz=float("inf"))
    dt = block.dt
    twist_euler = np.array([0.01, -0.02, 0.005, 0.05, -0.03, 0.1])
    x = np.zeros(block.nstates)
    for k in range(5):
        pose = model.home_pose + np.array([1e-3, 2e-3, -1e-3, 0.01, 0.02, -0.03]) \
            + k * dt * twist_euler
        q = model.leg_lengths(pose)
        y = block.output(k * dt, x, q)
        x = block.dynamics(k * dt, x, q)
    np.testing.assert_allclose(y[:6], pose, atol=1e-12)
    E = kernels.euler_rate_matrix(*pose[3:])
    expected = np.concatenate((twist_euler[:3], E @ twist_euler[3:]))
    np.testing.assert_allclose(y[6:12], expected, atol=2e-4 * np.abs(expected).max())
    assert y[18] == 1.0


def test_pose_estimator_flags_a_failure_and_holds_the_last_pose(model):
    block = pose_estimator(model)
    q = model.leg_lengths(model.home_pose)
    x = block.dynamics(0.0, np.zeros(block.nstates), q)
    for bad in (np.full(6, 10.0), np.full(6, np.nan)):
        y = block.output(0.001, x, bad)
        assert y[18] == 0.0
        np.testing.assert_allclose(y[:6], model.home_pose, atol=1e-12)


def test_wrench_estimator_matches_per_pad_forces_and_moments(model, rng):
    positions = rng.uniform(-0.08, 0.08, (6, 3))
    normals = rng.normal(size=(6, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    block = wrench_estimator(model, pad_positions=positions.tolist(), pad_normals=normals.tolist())
    pose = model.home_pose + np.array([0.003, -0.002, 0.001, 0.05, -0.04, 0.08])
    forces = rng.uniform(0, 20, 6)
    R = kernels.rotation(*pose[3:])
    force = sum(-f * (R @ n) for f, n in zip(forces, normals))   # normals point inward
    moment = sum(np.cross(R @ p, -f * (R @ n)) for f, p, n in zip(forces, positions, normals))
    y = block.output(0.0, [], np.concatenate((forces, pose)))
    np.testing.assert_allclose(y, np.concatenate((force, moment)), atol=1e-12)
    masked = wrench_estimator(model, wrench_mask=[1, 1, 0, 0, 0, 0])
    assert np.all(masked.output(0.0, [], np.concatenate((forces, pose)))[2:] == 0.0)


def test_wrench_to_duty_inverts_the_jacobian_transpose(sgp, model, rng):
    block = wrench_to_duty(model, rate_limit=float("inf"))
    pose = sgp.home_pose + np.array([0.004, -0.003, 0.002, 0.02, -0.01, 0.05])
    wrench = rng.normal(size=6) * [5, 5, 5, 0.3, 0.3, 0.3]
    y = block.output(0.0, np.zeros(6), np.concatenate((wrench, pose)))
    tau = sgp.actuator_forces(pose, wrench)
    np.testing.assert_allclose(y[6:], tau, rtol=1e-10)
    np.testing.assert_allclose(y[:6], np.clip(tau / sgp.params.max_force, -1, 1), rtol=1e-10)


def test_wrench_to_duty_saturates_and_limits_the_rate(sgp, model):
    block = wrench_to_duty(model, rate_limit=100.0)   # 0.1 per 1 ms period
    u = np.concatenate((np.full(6, 1e4), sgp.home_pose))
    x = np.zeros(6)
    duties = []
    for k in range(20):
        y = block.output(k * 1e-3, x, u)
        x = block.dynamics(k * 1e-3, x, u)
        duties.append(y[:6])
    duties = np.array(duties)
    assert np.max(np.abs(np.diff(duties, axis=0))) <= 0.1 + 1e-12
    assert np.max(np.abs(duties)) == 1.0
