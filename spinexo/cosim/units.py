"""Quantities with units at the edge: ``"12 mm"`` in a diagram file becomes ``0.012`` (SI).

A plain number is taken as SI. A string is a number followed by one unit of the table below.
This is the one place where diagram files' units are converted.
"""

from __future__ import annotations

import math
import re

from spinexo.errors import SpinexoError

_SCALE = {
    "m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6,
    "rad": 1.0, "deg": math.pi / 180.0,
    "s": 1.0, "ms": 1e-3, "us": 1e-6, "min": 60.0,
    "Hz": 1.0, "kHz": 1e3,
    "N": 1.0, "kN": 1e3, "Nm": 1.0, "N*m": 1.0,
    "kg": 1.0, "g": 1e-3,
    "N/m": 1.0, "N/mm": 1e3, "N*s/m": 1.0, "Ns/m": 1.0,
    "m/s": 1.0, "mm/s": 1e-3, "rad/s": 1.0, "deg/s": math.pi / 180.0,
}
_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z/*]+)\s*$")


def to_si(value, where: str):
    """Convert a number, a ``"<number> <unit>"`` string, or a list of them, to SI floats.

    Booleans, integers meant as counts and other strings are returned unchanged, so that
    parameters of any type pass through; only strings that look like quantities are converted.
    """
    if isinstance(value, list):
        return [to_si(item, f"{where}[{i + 1}]") for i, item in enumerate(value)]
    if not isinstance(value, str):
        return value
    match = _QUANTITY.match(value)
    if match is None:
        return value
    number, unit = match.groups()
    if unit not in _SCALE:
        raise SpinexoError(
            f"unknown unit {unit!r} in {value!r} (known: {', '.join(_SCALE)})", where
        )
    return float(number) * _SCALE[unit]


def seconds(value, where: str) -> float:
    """A time: a number (s) or a string such as ``"1 ms"``; must be finite."""
    converted = to_si(value, where)
    if isinstance(converted, bool) or not isinstance(converted, (int, float)) or not math.isfinite(converted):
        raise SpinexoError(f"expected a time in seconds (a number or e.g. \"1 ms\"), got {value!r}", where)
    return float(converted)
