"""Figures of merit of a run, as in the paper's section V (tracking, contact force, chatter).

All functions take plain arrays (time in s, SI signals) so they serve any recorded run.
"""

import numpy as np

from spinexo.model import THETA_NAMES

CONTACT_THRESHOLD = 1e-3  # N: a contact force above this counts as contact


def rms(values: np.ndarray) -> float:
    values = np.asarray(values, dtype=float)
    return float(np.sqrt(np.mean(values ** 2))) if values.size else float("nan")


def peak(values: np.ndarray) -> float:
    values = np.asarray(values, dtype=float)
    return float(np.max(np.abs(values))) if values.size else float("nan")


def contact_start(time: np.ndarray, contact_force_norm: np.ndarray) -> float | None:
    """First time at which the contact force exceeds CONTACT_THRESHOLD (None: never)."""
    touching = np.flatnonzero(contact_force_norm > CONTACT_THRESHOLD)
    return float(time[touching[0]]) if touching.size else None


def chatter(time: np.ndarray, force: np.ndarray) -> float:
    """Force chatter: the RMS of the force's time derivative (N/s), summed over components."""
    force = np.atleast_2d(np.asarray(force, dtype=float).T).T
    rates = np.diff(force, axis=0) / np.diff(time)[:, None]
    return float(np.sqrt(np.mean(np.sum(rates ** 2, axis=1)))) if len(rates) else float("nan")


def tracking_metrics(time, position_error, orientation_error, split_time: float | None) -> dict:
    """RMS and max of |position error| (mm) and |orientation error| (deg) before and after a time."""
    position = np.linalg.norm(position_error, axis=1) * 1e3
    orientation = np.degrees(np.linalg.norm(orientation_error, axis=1))
    split = np.inf if split_time is None else split_time
    before, after = time < split, time >= split
    return {
        "position_error_rms_before_contact_mm": rms(position[before]),
        "position_error_max_before_contact_mm": peak(position[before]),
        "position_error_rms_after_contact_mm": rms(position[after]),
        "position_error_max_after_contact_mm": peak(position[after]),
        "orientation_error_rms_before_contact_deg": rms(orientation[before]),
        "orientation_error_rms_after_contact_deg": rms(orientation[after]),
        "orientation_error_max_after_contact_deg": peak(orientation[after]),
    }


def contact_metrics(time, contact_force, actuator_force, steady_window: float = 1.0) -> dict:
    """Peak and steady (mean over the last ``steady_window`` s) contact force, chatter, peaks."""
    norm = np.linalg.norm(contact_force, axis=1)
    steady = time >= time[-1] - steady_window
    start = contact_start(time, norm)
    return {
        "contact_start_s": start,
        "contact_force_peak_n": peak(norm),
        "contact_force_steady_n": float(np.mean(norm[steady])),
        "contact_force_std_last_second_n": float(np.std(norm[steady])),
        "contact_force_chatter_n_per_s": chatter(time, contact_force),
        "actuator_force_peak_n": peak(actuator_force),
        "actuator_force_chatter_n_per_s": chatter(time, actuator_force),
    }


def adaptation_metrics(theta_true, theta_adapted, theta_initial) -> dict:
    """Exact, initial and adapted value and error % of each parameter (paper Table II)."""
    table = {}
    for name, exact, adapted, initial in zip(THETA_NAMES, theta_true, theta_adapted, theta_initial):
        table[name] = {
            "exact": float(exact),
            "initial": float(initial),
            "adapted": float(adapted),
            "error_percent": float(abs(adapted - exact) / abs(exact) * 100.0),
        }
    return table


def window_rms(time, error_norm, start: float, stop: float) -> float:
    selected = (time >= start) & (time <= stop)
    return rms(np.asarray(error_norm)[selected])
