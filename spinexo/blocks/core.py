"""What every block shares: signal names, the block constructor, and parameter reading.

A block is a discrete-time ``control.NonlinearIOSystem`` with named scalar signals
(``"X_hat[1]"`` ... ``"X_hat[6]"``, 1-based like the FMU variables) and one extra attribute,
``direct_feedthrough``: whether its outputs depend on its inputs at the same instant. The fast
evaluator (``spinexo.controllers.fast``) orders blocks by it.

All of a block's memory lives in its python-control state vector, and the zero vector is every
block's initial state (offsets from the defaults are stored, not absolute values), so a master
that starts from ``x0 = 0`` -- or snapshots and restores ``x`` -- needs to know nothing else.

Parameters come from keyword arguments (a diagram file's TOML table): SI numbers, or, where the
name says so, millimetres and degrees (``start_pose_mm_deg``, ``velocity_limit_mm_s``...).
``ParamReader`` is the one place that converts them.
"""

from __future__ import annotations

import difflib
import math

import control
import numpy as np

from spinexo.errors import SpinexoError

MM = 1e-3
DEG = math.pi / 180.0
POSE_MM_DEG = np.array([MM, MM, MM, DEG, DEG, DEG])
DEFAULT_DT = 1e-3  # s, the control period (1 kHz)

# Unit suffixes a parameter name may carry, and the factor to SI. A "pose" is [x, y, z, alpha,
# beta, gamma]; a "twist" is [v, w]; "_mm_deg" scales them element by element.
_SUFFIXES = {
    "length": ("_mm", MM),
    "angle": ("_deg", DEG),
    "speed": ("_mm_s", MM),
    "angular_speed": ("_deg_s", DEG),
    "pose": ("_mm_deg", POSE_MM_DEG),
}


def names(base: str, n: int) -> list[str]:
    """Scalar signal names ``base[1]`` ... ``base[n]``."""
    return [f"{base}[{i}]" for i in range(1, n + 1)]


def make_block(name: str, *, inputs: list[str], outputs: list[str], states: list[str],
               output_fn, update_fn=None, dt: float = DEFAULT_DT,
               direct_feedthrough: bool = True) -> control.NonlinearIOSystem:
    """A discrete-time python-control block.

    ``output_fn(t, x, u)`` and ``update_fn(t, x, u)`` (the next state) are plain functions of
    their arguments; they must return finite values for any finite state, because
    python-control's interconnect sweeps also call them with not-yet-settled inputs.
    """
    update = None
    if states:
        if update_fn is None:
            raise ValueError(f"block {name} has states but no update function")
        update = lambda t, x, u, params: update_fn(t, x, u)  # noqa: E731
    block = control.nlsys(
        update, lambda t, x, u, params: output_fn(t, x, u),
        inputs=list(inputs), outputs=list(outputs), states=list(states) if states else None,
        dt=dt, name=name)
    block.direct_feedthrough = bool(direct_feedthrough)
    return block


def make_step_block(name: str, *, inputs: list[str], outputs: list[str], states: list[str],
                    step_fn, dt: float = DEFAULT_DT) -> control.NonlinearIOSystem:
    """A stateful block whose output and next state come from one computation:
    ``step_fn(t, x, u) -> (y, x_next)``, evaluated once per ``(t, x, u)`` (see ``memo_last``)."""
    step = memo_last(step_fn)
    return make_block(name, inputs=inputs, outputs=outputs, states=states,
                      output_fn=lambda t, x, u: step(t, x, u)[0],
                      update_fn=lambda t, x, u: step(t, x, u)[1], dt=dt)


def memo_last(fn):
    """Remember ``fn(t, x, u)`` for the last arguments.

    For a block whose output and update share an expensive computation (forward kinematics,
    the model's M, C, G): python-control calls ``output`` and ``dynamics`` separately with the
    same ``(t, x, u)``. ``fn`` must be a pure function; the memo is not state (a snapshot or reset
    of ``x`` changes the key), and callers must not modify what it returns.
    """
    last_key = [None]
    last_value = [None]

    def wrapped(t, x, u):
        key = (t, x.tobytes(), u.tobytes())
        if key != last_key[0]:
            last_value[0] = fn(t, x, u)
            last_key[0] = key
        return last_value[0]

    return wrapped


class ParamReader:
    """Reads a block's keyword parameters with defaults, checks and unit suffixes.

    ``where`` prefixes every error (e.g. ``"controller impedance: law"``). Call ``finish()``
    last: an unknown key raises ``SpinexoError`` naming the closest known one.
    """

    def __init__(self, params: dict | None, where: str):
        params = dict(params or {})
        self._params = params
        self._where = where
        self._known: set[str] = set()

    def here(self, key: str) -> str:
        return f"{self._where}.{key}"

    def given(self, *keys: str) -> list[str]:
        """Those of ``keys`` that the caller set."""
        return [key for key in keys if key in self._params]

    def _take(self, key: str, unit: str | None = None):
        """(value in SI or None, the key it came from)."""
        self._known.add(key)
        found = [(key, 1.0)] if key in self._params else []
        if unit is not None:
            suffix, scale = _SUFFIXES[unit]
            self._known.add(key + suffix)
            if key + suffix in self._params:
                found.append((key + suffix, scale))
        if len(found) > 1:
            raise SpinexoError(f"give either {found[0][0]} or {found[1][0]}, not both",
                               self.here(key))
        if not found:
            return None, key
        name, scale = found[0]
        raw = self._params[name]
        try:
            value = np.asarray(raw, dtype=float) * scale
        except (TypeError, ValueError):
            raise SpinexoError(f"expected numbers, got {raw!r}", self.here(name)) from None
        return value, name

    def number(self, key: str, default: float, *, unit: str | None = None,
               minimum: float | None = None, allow_inf: bool = False) -> float:
        value, name = self._take(key, unit)
        if value is None:
            return float(default)
        if value.shape != ():
            raise SpinexoError(f"expected one number, got shape {value.shape}", self.here(name))
        value = float(value)
        if math.isnan(value) or (math.isinf(value) and not allow_inf):
            raise SpinexoError(f"expected a finite number, got {value}", self.here(name))
        if minimum is not None and value < minimum:
            raise SpinexoError(f"must be >= {minimum}, got {value}", self.here(name))
        return value

    def vector(self, key: str, default, n: int, *, unit: str | None = None,
               allow_inf: bool = False) -> np.ndarray:
        """n numbers; a single number is repeated n times."""
        value, name = self._take(key, unit)
        if value is None:
            value = np.asarray(default, dtype=float)
        if value.shape == ():
            value = np.full(n, float(value))
        if value.shape != (n,):
            raise SpinexoError(f"expected {n} numbers, got shape {value.shape}", self.here(name))
        bad = np.isnan(value) | (np.isinf(value) & (not allow_inf))
        if bad.any():
            raise SpinexoError(f"expected finite numbers, got {value.tolist()}", self.here(name))
        return value.copy()

    def array(self, key: str, default, shape: tuple[int, ...], *,
              unit: str | None = None) -> np.ndarray:
        """Finite numbers of exactly this shape (e.g. (6, 3) pad positions)."""
        value, name = self._take(key, unit)
        if value is None:
            value = np.asarray(default, dtype=float)
        if value.shape != tuple(shape) or not np.all(np.isfinite(value)):
            raise SpinexoError(f"expected finite numbers of shape {tuple(shape)}, got shape "
                               f"{value.shape}", self.here(name))
        return value.copy()

    def matrix(self, key: str, default, n: int, *, positive_definite: bool = False) -> np.ndarray:
        """An n x n matrix: a number s means s I, n numbers mean diag(...), or n x n numbers."""
        value, name = self._take(key)
        if value is None:
            value = np.asarray(default, dtype=float)
        if value.shape == ():
            value = float(value) * np.eye(n)
        elif value.shape == (n,):
            value = np.diag(value)
        if value.shape != (n, n):
            raise SpinexoError(f"expected a number, {n} numbers (a diagonal) or {n} x {n} numbers,"
                               f" got shape {value.shape}", self.here(name))
        if not np.all(np.isfinite(value)):
            raise SpinexoError("expected finite numbers", self.here(name))
        if positive_definite:
            symmetric = np.allclose(value, value.T)
            if not symmetric or np.min(np.linalg.eigvalsh(0.5 * (value + value.T))) <= 0:
                raise SpinexoError("must be symmetric positive definite", self.here(name))
        return value

    def poses(self, key: str, default) -> np.ndarray:
        """A list of poses (k, 6); the ``_mm_deg`` variant scales each row."""
        value, name = self._take(key, "pose")
        if value is None:
            return np.asarray(default, dtype=float).reshape(-1, 6)
        if value.ndim == 1 and value.shape[0] == 6:
            value = value[None, :]
        if value.ndim != 2 or value.shape[1] != 6 or not np.all(np.isfinite(value)):
            raise SpinexoError(f"expected a list of poses of 6 finite numbers each, got shape "
                               f"{value.shape}", self.here(name))
        return value

    def flag(self, key: str, default: bool) -> bool:
        self._known.add(key)
        value = self._params.get(key, default)
        if not isinstance(value, bool):
            raise SpinexoError(f"expected true or false, got {value!r}", self.here(key))
        return value

    def choice(self, key: str, default: str, choices) -> str:
        self._known.add(key)
        value = self._params.get(key, default)
        if value not in choices:
            raise SpinexoError(f"must be one of {', '.join(map(repr, choices))}, got {value!r}",
                               self.here(key))
        return value

    def finish(self) -> None:
        unknown = sorted(set(self._params) - self._known)
        if unknown:
            key = unknown[0]
            close = difflib.get_close_matches(key, sorted(self._known), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else \
                f"; known: {', '.join(sorted(self._known))}"
            raise SpinexoError(f"unknown parameter {key!r}{hint}", self.here(key))
