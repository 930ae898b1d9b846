"""Desired trajectory X_d, X_d_dot, X_d_ddot (paper section IV: Delta x_d reached in t_f).

Outputs ``X_d[1..6]`` (pose, Euler angles), ``X_d_dot[1..6]`` (the desired twist [v, w]) and
``X_d_ddot[1..6]`` (its rate [v_dot, w_dot]) in the base frame -- the same coordinates as the
model (paper eq. (6)): the angular parts are w = E(angles) angles_dot and
w_dot = E angles_ddot + E_dot angles_dot, not Euler-angle rates. No inputs, no state: the
outputs are functions of time, so the block has no direct feedthrough.

Two kinds:

- ``"waypoints"`` (default): rest-to-rest minimum-jerk (quintic) segments. From
  ``start_pose`` (default: the model's home pose) at ``t_start``, either to
  ``start_pose + delta_x`` at ``t_start + t_f`` (the paper's Delta x_d, t_f), or through
  ``waypoints`` (offsets from the start pose) reached at ``waypoint_times`` (absolute times,
  increasing). Before ``t_start`` and after the last waypoint the pose is held.
- ``"multisine"``: ``start_pose + amplitude * sin(2 pi frequency (t - t_start) + phase)`` per
  axis, faded in over ``ramp_time`` with a minimum-jerk envelope so it starts at rest; a
  persistently exciting trajectory for parameter adaptation.
"""

from __future__ import annotations

import bisect
import math

import numpy as np
from numba import njit

from spinexo.blocks.core import DEFAULT_DT, ParamReader, make_block, names
from spinexo.blocks.model_terms import ModelTerms
from spinexo.errors import SpinexoError
from spinexo.model import kernels

OUTPUTS = names("X_d", 6) + names("X_d_dot", 6) + names("X_d_ddot", 6)


def min_jerk(tau: float) -> tuple[float, float, float]:
    """s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 and its first two derivatives, tau in [0, 1]."""
    if tau <= 0.0:
        return 0.0, 0.0, 0.0
    if tau >= 1.0:
        return 1.0, 0.0, 0.0
    t2 = tau * tau
    return (t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2),
            30.0 * t2 * (1.0 - 2.0 * tau + t2),
            60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2))


@njit(cache=True)
def euler_rate_matrix_dot(angles, rates):
    """d/dt E(alpha, beta, gamma) for R = Rz Ry Rx (E from spinexo.model.kernels)."""
    beta, gamma = angles[1], angles[2]
    beta_dot, gamma_dot = rates[1], rates[2]
    cb, sb, cg, sg = np.cos(beta), np.sin(beta), np.cos(gamma), np.sin(gamma)
    out = np.zeros((3, 3))
    out[0, 0] = -sg * cb * gamma_dot - cg * sb * beta_dot
    out[1, 0] = cg * cb * gamma_dot - sg * sb * beta_dot
    out[2, 0] = -cb * beta_dot
    out[0, 1] = -cg * gamma_dot
    out[1, 1] = -sg * gamma_dot
    return out


@njit(cache=True)
def pose_rates_to_twist(pose, pose_rate, pose_acc):
    """[X, X_dot_euler, X_ddot_euler] -> [X, twist, twist rate] (18 values)."""
    angles = pose[3:]
    E = kernels.euler_rate_matrix(angles[0], angles[1], angles[2])
    out = np.empty(18)
    out[:6] = pose
    out[6:9] = pose_rate[:3]
    out[9:12] = E @ pose_rate[3:]
    out[12:15] = pose_acc[:3]
    out[15:18] = E @ pose_acc[3:] + euler_rate_matrix_dot(angles, pose_rate[3:]) @ pose_rate[3:]
    return out


class Waypoints:
    """Minimum-jerk segments through ``points`` (k+1, 6) at ``times`` (k+1,)."""

    def __init__(self, points: np.ndarray, times: np.ndarray):
        self.points = points
        self.times = times
        self._times_list = list(times)

    def __call__(self, t: float) -> np.ndarray:
        times = self.times
        if t <= times[0]:
            return pose_rates_to_twist(self.points[0], np.zeros(6), np.zeros(6))
        if t >= times[-1]:
            return pose_rates_to_twist(self.points[-1], np.zeros(6), np.zeros(6))
        k = bisect.bisect_right(self._times_list, t) - 1
        duration = times[k + 1] - times[k]
        s, ds, dds = min_jerk((t - times[k]) / duration)
        step = self.points[k + 1] - self.points[k]
        return pose_rates_to_twist(self.points[k] + s * step, (ds / duration) * step,
                                   (dds / duration ** 2) * step)


class Multisine:
    """start + envelope(t) * amplitude * sin(omega t + phase), per axis."""

    def __init__(self, start, t_start, amplitude, frequency, phase, ramp_time):
        self.start = start
        self.t_start = t_start
        self.amplitude = amplitude
        self.omega = 2.0 * math.pi * frequency
        self.phase = phase
        self.ramp_time = ramp_time

    def __call__(self, t: float) -> np.ndarray:
        tau = t - self.t_start
        if tau <= 0.0:
            return pose_rates_to_twist(self.start, np.zeros(6), np.zeros(6))
        if self.ramp_time > 0.0:
            e, de, dde = min_jerk(tau / self.ramp_time)
            de, dde = de / self.ramp_time, dde / self.ramp_time ** 2
        else:
            e, de, dde = 1.0, 0.0, 0.0
        arg = self.omega * tau + self.phase
        sin, cos = np.sin(arg), np.cos(arg)
        w, a = self.omega, self.amplitude
        pose = self.start + a * e * sin
        rate = a * (de * sin + e * w * cos)
        acc = a * (dde * sin + 2.0 * de * w * cos - e * w * w * sin)
        return pose_rates_to_twist(pose, rate, acc)


def trajectory(model: ModelTerms, *, dt: float = DEFAULT_DT, name: str = "trajectory",
               where: str = "trajectory", **params):
    """The trajectory block (see the module docstring for the kinds and parameters)."""
    reader = ParamReader(params, where)
    kind = reader.choice("kind", "waypoints", ("waypoints", "multisine"))
    start = reader.vector("start_pose", model.home_pose, 6, unit="pose")
    t_start = reader.number("t_start", 0.0)
    if kind == "waypoints":
        profile = _waypoints(reader, start, t_start)
    else:
        profile = Multisine(
            start, t_start,
            reader.vector("amplitude", np.zeros(6), 6, unit="pose"),
            reader.vector("frequency", np.ones(6), 6),
            reader.vector("phase", np.zeros(6), 6),
            reader.number("ramp_time", 1.0, minimum=0.0))
    reader.finish()
    block = make_block(name, inputs=[], outputs=OUTPUTS, states=[],
                       output_fn=lambda t, x, u: profile(t), dt=dt, direct_feedthrough=False)
    block.profile = profile
    return block


def _waypoints(reader: ParamReader, start: np.ndarray, t_start: float) -> Waypoints:
    given = reader.given("waypoints", "waypoints_mm_deg", "waypoint_times")
    if given:
        clash = reader.given("delta_x", "delta_x_mm_deg", "t_f")
        if clash:
            raise SpinexoError(f"give either delta_x and t_f or waypoints and waypoint_times,"
                               f" not both ({clash[0]} and {given[0]})", reader.here(clash[0]))
        offsets = reader.poses("waypoints", np.zeros((0, 6)))
        times = reader.vector("waypoint_times", [], offsets.shape[0])
    else:
        offsets = reader.vector("delta_x", np.zeros(6), 6, unit="pose")[None, :]
        times = np.array([t_start + reader.number("t_f", 5.0, minimum=1e-9)])
    all_times = np.concatenate(([t_start], times))
    if np.any(np.diff(all_times) <= 0):
        raise SpinexoError(f"waypoint times must increase and follow t_start = {t_start}, got "
                           f"{times.tolist()}", reader.here("waypoint_times"))
    points = np.vstack((start, start + offsets))
    return Waypoints(points, all_times)
