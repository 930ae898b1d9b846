"""The SI units of the signals at spinexo's FMU boundaries, as FMI unit definitions.

``BASE_UNITS[name]`` gives the exponents of the SI base units (FMI's ``BaseUnit`` attributes
kg, m, s, A, K, mol, cd, rad) of each unit name spinexo's FMUs and slots use; factor 1, offset 0.
"""

from __future__ import annotations

BASE_UNIT_KEYS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")

BASE_UNITS: dict[str, dict[str, int]] = {
    "1": {},
    "m": {"m": 1},
    "rad": {"rad": 1},
    "s": {"s": 1},
    "kg": {"kg": 1},
    "kg.m2": {"kg": 1, "m": 2},
    "m/s": {"m": 1, "s": -1},
    "rad/s": {"rad": 1, "s": -1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N/m": {"kg": 1, "s": -2},
    "N.s/m": {"kg": 1, "s": -1},
}


def exponents(name: str) -> tuple[int, ...]:
    """The base-unit exponents of ``name`` in the order of ``BASE_UNIT_KEYS``."""
    table = BASE_UNITS[name]
    return tuple(table.get(key, 0) for key in BASE_UNIT_KEYS)


POSE_UNITS = ("m", "m", "m", "rad", "rad", "rad")
TWIST_UNITS = ("m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s")
WRENCH_UNITS = ("N", "N", "N", "N.m", "N.m", "N.m")
