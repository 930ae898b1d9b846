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

from spinexo.blocks.core import DEFAULT_DT, DEG, MM, ParamReader, make_block, memo_last, names
from spinexo.blocks.model_terms import ModelTerms

INPUTS = names("duty_cmd", 6) + names("q_meas", 6) + names("f_meas", 6) + names("X_hat", 6) + \
    names("X_hat_dot", 6) + ["fk_ok"]
OUTPUTS = names("duty", 6) + ["supervisor_tripped", "supervisor_reason"]
STATES = ["tripped", "reason"] + names("last_duty", 6) + names("last_q", 6) + \
    names("frozen_count", 6)
REASONS = {"pad_force": 1, "workspace": 2, "velocity": 4, "frozen_sensor": 8, "fk_failure": 16,
           "non_finite": 32}
TABLE_I_LOWER = np.array([-25 * MM, -25 * MM, -np.inf, -np.inf, -np.inf, -6 * DEG])
TABLE_I_UPPER = -TABLE_I_LOWER


def describe(reason: float) -> list[str]:
    """The names of the checks set in a ``supervisor_reason`` bit mask."""
    code = int(reason)
    return [name for name, bit in REASONS.items() if code & bit]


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

    def violations(x, u):
        duty_cmd, q, f, X, V, fk_ok = u[0:6], u[6:12], u[12:18], u[18:24], u[24:30], u[30]
        reason = 0
        if not np.all(np.isfinite(u)):
            reason |= REASONS["non_finite"]
        if np.any(f > force_limit):
            reason |= REASONS["pad_force"]
        if np.any(X < lower) or np.any(X > upper):
            reason |= REASONS["workspace"]
        if np.linalg.norm(V[:3]) > v_limit or np.linalg.norm(V[3:]) > w_limit:
            reason |= REASONS["velocity"]
        if fk_ok < 0.5:
            reason |= REASONS["fk_failure"]
        still = (q == x[8:14]) & (np.abs(x[2:8]) >= frozen_min_duty)
        counts = np.where(still, x[14:20] + 1.0, 0.0)
        if frozen_samples > 0 and np.any(counts >= frozen_samples):
            reason |= REASONS["frozen_sensor"]
        return reason, counts

    @memo_last
    def step(t, x, u):
        reason, counts = violations(x, u)
        tripped = x[0] >= 0.5 or reason != 0
        if tripped:
            last = x[2:8]
            duty = np.sign(last) * np.maximum(np.abs(last) - ramp_step, 0.0)
            latched_reason = x[1] if x[0] >= 0.5 else float(reason)
        else:
            duty = u[0:6].copy()
            latched_reason = 0.0
        flag = 1.0 if tripped else 0.0
        output = np.concatenate((duty, (flag, latched_reason)))
        q = np.where(np.isfinite(u[6:12]), u[6:12], 0.0)
        state = np.concatenate(((flag, latched_reason), duty, q, counts))
        return output, state

    return make_block(name, inputs=INPUTS, outputs=OUTPUTS, states=STATES,
                      output_fn=lambda t, x, u: step(t, x, u)[0],
                      update_fn=lambda t, x, u: step(t, x, u)[1], dt=dt)
