"""Safety supervisor: the last block before the actuators; it latches on a violation.

Inputs ``duty_cmd[1..6]`` (the controller's duty), ``q_meas``, ``f_meas``, ``X_hat``,
``X_hat_dot``, ``fk_ok``; outputs ``duty[1..6]`` (to the hardware), ``supervisor_tripped``
(0/1) and ``supervisor_reason`` (a bit mask, see ``REASONS``; ``describe`` turns it into
words). Checks, on the readings of the current period (so a violation acts within one control
period; the output of that very period is already the ramp):

- ``pad_force``: any f_meas above ``pad_force_limit`` (default 107 N, the thoracic pad force
  of a TLSO, reference/facts.md section 5);
- ``workspace``: X^ outside [``workspace_lower``, ``workspace_upper``] (default Table I:
  x, y in +-25 mm, gamma in +-6 deg; z, alpha, beta unlimited);
- ``velocity``: |v^| above ``velocity_limit`` (default 0.05 m/s, about three times the
  actuators' no-load speed) or |w^| above ``angular_velocity_limit`` (default 1 rad/s);
- ``frozen_sensor``: a leg reading bit-for-bit unchanged for ``frozen_samples`` periods
  (default 100) while that leg's duty was at least ``frozen_min_duty`` (default 0.1) -- a
  stuck potentiometer or a stale link; a reading can rightly repeat when the leg is idle;
- ``fk_failure``: the pose estimator flagged no convergence;
- ``non_finite``: a NaN or infinite reading.

Tripped, it latches (until the state is reset) and ramps every duty linearly to zero from the
last duty it let through, at 1 / ``ramp_time`` per second (default 0.1 s; 0 stops at once):
no duty grows in magnitude after the trip. State (20): [tripped, reason, last duty (6), last
q (6), frozen counters (6)].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from spinexo.blocks.core import DEFAULT_DT, DEG, MM, ParamReader, make_step_block, names
from spinexo.blocks.model_terms import ModelTerms

INPUTS = names("duty_cmd", 6) + names("q_meas", 6) + names("f_meas", 6) + names("X_hat", 6) + \
    names("X_hat_dot", 6) + ["fk_ok"]
OUTPUTS = names("duty", 6) + ["supervisor_tripped", "supervisor_reason"]
STATES = ["tripped", "reason"] + names("last_duty", 6) + names("last_q", 6) + \
    names("frozen_count", 6)
PAD_FORCE, WORKSPACE, VELOCITY, FROZEN_SENSOR, FK_FAILURE, NON_FINITE = 1, 2, 4, 8, 16, 32
REASONS = {"pad_force": PAD_FORCE, "workspace": WORKSPACE, "velocity": VELOCITY,
           "frozen_sensor": FROZEN_SENSOR, "fk_failure": FK_FAILURE, "non_finite": NON_FINITE}
TABLE_I_LOWER = np.array([-25 * MM, -25 * MM, -np.inf, -np.inf, -np.inf, -6 * DEG])
TABLE_I_UPPER = -TABLE_I_LOWER


def describe(reason: float) -> list[str]:
    """The names of the checks set in a ``supervisor_reason`` bit mask."""
    code = int(reason)
    return [name for name, bit in REASONS.items() if code & bit]


@njit(cache=True)
def supervise(x, u, force_limit, lower, upper, v_limit, w_limit, frozen_samples,
              frozen_min_duty, ramp_step):
    """One period: (outputs (8,), next state (20,)); see the module docstring."""
    reason = 0
    for i in range(u.shape[0]):
        if not np.isfinite(u[i]):
            reason |= NON_FINITE
            break
    for i in range(6):
        if u[12 + i] > force_limit:
            reason |= PAD_FORCE
        if u[18 + i] < lower[i] or u[18 + i] > upper[i]:
            reason |= WORKSPACE
    v2 = u[24] ** 2 + u[25] ** 2 + u[26] ** 2
    w2 = u[27] ** 2 + u[28] ** 2 + u[29] ** 2
    if v2 > v_limit ** 2 or w2 > w_limit ** 2:
        reason |= VELOCITY
    if not u[30] >= 0.5:
        reason |= FK_FAILURE
    counts = np.zeros(6)
    for i in range(6):
        if u[6 + i] == x[8 + i] and abs(x[2 + i]) >= frozen_min_duty:
            counts[i] = x[14 + i] + 1.0
            if frozen_samples > 0 and counts[i] >= frozen_samples:
                reason |= FROZEN_SENSOR
    was_tripped = x[0] >= 0.5
    tripped = was_tripped or reason != 0
    out = np.empty(8)
    state = np.empty(20)
    for i in range(6):
        if tripped:
            last = x[2 + i]
            out[i] = np.sign(last) * max(abs(last) - ramp_step, 0.0)
        else:
            out[i] = u[i]
        state[2 + i] = out[i]
        state[8 + i] = u[6 + i] if np.isfinite(u[6 + i]) else 0.0
        state[14 + i] = counts[i]
    out[6] = 1.0 if tripped else 0.0
    out[7] = x[1] if was_tripped else float(reason)
    state[0], state[1] = out[6], out[7]
    return out, state


def supervisor(model: ModelTerms | None = None, *, dt: float = DEFAULT_DT,
               name: str = "supervisor", where: str = "supervisor", **params):
    """The supervisor block (``model`` is unused: every block factory takes it)."""
    reader = ParamReader(params, where)
    force_limit = reader.number("pad_force_limit", 107.0, minimum=0.0, allow_inf=True)
    lower = reader.vector("workspace_lower", TABLE_I_LOWER, 6, unit="pose", allow_inf=True)
    upper = reader.vector("workspace_upper", TABLE_I_UPPER, 6, unit="pose", allow_inf=True)
    v_limit = reader.number("velocity_limit", 0.05, unit="speed", minimum=0.0, allow_inf=True)
    w_limit = reader.number("angular_velocity_limit", 1.0, unit="angular_speed", minimum=0.0,
                            allow_inf=True)
    frozen_samples = int(reader.number("frozen_samples", 100, minimum=0))
    frozen_min_duty = reader.number("frozen_min_duty", 0.1, minimum=0.0)
    ramp_time = reader.number("ramp_time", 0.1, minimum=0.0)
    reader.finish()
    ramp_step = dt / ramp_time if ramp_time > 0 else math.inf
    settings = (force_limit, lower, upper, v_limit, w_limit, frozen_samples, frozen_min_duty,
                ramp_step)

    def step(t, x, u):
        return supervise(x, u, *settings)

    return make_step_block(name, inputs=INPUTS, outputs=OUTPUTS, states=STATES,
                           step_fn=step, dt=dt)
