"""Recorded signals in memory and in files: a numpy structured array, CSV, .mat and JSON.

The CSV follows the FMI cross-check layout that ``fmpy.util.read_csv`` reads (a header of quoted
names, ``time`` first, one row per output point). The .mat file (``scipy.io.savemat``) holds
``time``, the full ``data`` matrix with its ``names``, and a struct ``signals`` grouped by
component and signal so that ``r.signals.plant.q(:, 3)`` reads ``plant.q[3]`` in MATLAB.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

_INDEXED = re.compile(r"^(.*)\[(\d+)\]$")


def structured(names: list[str], rows: np.ndarray) -> np.ndarray:
    """A structured array with a ``time`` field and one float64 field per recorded signal."""
    dtype = np.dtype([("time", np.float64)] + [(name, np.float64) for name in names])
    data = np.ascontiguousarray(rows, dtype=np.float64).reshape(-1, len(dtype.names))
    return data.view(dtype).reshape(-1).copy()


def write_csv(path: Path, signals: np.ndarray) -> Path:
    names = signals.dtype.names
    matrix = signals.view(np.float64).reshape(len(signals), len(names)) if len(signals) else np.empty((0, len(names)))
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(",".join(f'"{name}"' for name in names) + "\n")
        np.savetxt(handle, matrix, delimiter=",", fmt="%.17g")
    return path


def _identifier(text: str) -> str:
    name = re.sub(r"\W", "_", text)
    return name if name[:1].isalpha() else f"x_{name}"


def mat_struct(signals: np.ndarray) -> dict:
    """``{component: {signal: column or matrix}}`` for the recorded ``component.signal`` names."""
    grouped: dict[str, dict[str, dict[int, np.ndarray] | np.ndarray]] = {}
    for name in signals.dtype.names[1:]:
        component, _, port = name.partition(".")
        match = _INDEXED.match(port)
        table = grouped.setdefault(_identifier(component), {})
        if match:
            table.setdefault(_identifier(match.group(1)), {})[int(match.group(2))] = signals[name]
        else:
            table[_identifier(port)] = signals[name]
    out = {}
    for component, table in grouped.items():
        out[component] = {}
        for key, value in table.items():
            if isinstance(value, dict):
                matrix = np.full((len(signals), max(value)), np.nan)
                for index, column in value.items():
                    matrix[:, index - 1] = column
                out[component][key] = matrix
            else:
                out[component][key] = np.asarray(value)
    return out


def write_mat(path: Path, signals: np.ndarray) -> Path:
    from scipy.io import savemat

    names = list(signals.dtype.names)
    matrix = signals.view(np.float64).reshape(len(signals), len(names)) if len(signals) else np.empty((0, len(names)))
    names_cell = np.empty((len(names) - 1,), dtype=object)
    names_cell[:] = names[1:]
    savemat(path, {"time": matrix[:, :1], "data": matrix[:, 1:], "names": names_cell,
                   "signals": mat_struct(signals)}, long_field_names=True, do_compression=True)
    return path


def write_json(path: Path, metadata: dict) -> Path:
    path.write_text(json.dumps(metadata, indent=2, default=_jsonable) + "\n", encoding="utf-8")
    return path


def _jsonable(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    return repr(value)


def package_versions() -> dict:
    import platform
    from importlib import metadata

    versions = {"python": platform.python_version(), "platform": platform.platform()}
    for name in ("spinexo", "numpy", "scipy", "control", "fmpy", "libcosimpy", "matplotlib"):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions
