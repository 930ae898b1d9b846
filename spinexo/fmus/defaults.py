"""Start values that come from elsewhere in the project, named ``"<source>:<key>"`` in fmu.toml.

``sgp:<key>`` reads the default robot (spinexo/model/data/default_sgp.toml, in SI through
``spinexo.model.load_parameters``), so the plant FMU's parameter defaults are the model's by
construction: the start values are generated from that file at build time, and a change of the
file changes the FMU's hash and rebuilds it. ``actuator:<key>`` are the DC motor parameters
derived from the same file (``spinexo.fmus.actuators``); ``pads:<key>`` the contact pads
(``spinexo.fmus.pads``).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from spinexo.errors import SpinexoError
from spinexo.fmus.actuators import actuator_defaults
from spinexo.fmus.pads import pad_defaults


@lru_cache(maxsize=1)
def sgp_defaults() -> dict[str, np.ndarray]:
    """The default robot's parameters in SI, by key (arrays of the model's shapes)."""
    from spinexo.model.parameters import default_path, load_parameters

    p = load_parameters(default_path())
    values = {name: np.asarray(getattr(p, name), dtype=float) for name in (
        "base_joints", "platform_joints", "retracted_length", "stroke", "max_force",
        "no_load_speed", "cylinder_com", "piston_com", "gravity", "home_pose")}
    # theta = [m_p, I_pxx, I_pyy, I_pzz, m_cylinder, m_piston, I_limb_xx] (paper eq. (23))
    values.update(platform_mass=p.theta[0], platform_inertia=p.theta[1:4],
                  cylinder_mass=p.theta[4], piston_mass=p.theta[5], limb_inertia=p.theta[6])
    return {key: np.asarray(value, dtype=float) for key, value in values.items()}


SOURCES = {"sgp": sgp_defaults, "actuator": actuator_defaults, "pads": pad_defaults}


def resolve_default(reference: str, where: str):
    """The value of ``"<source>:<key>"``; raises SpinexoError naming ``where`` if unknown."""
    source, _, key = reference.partition(":")
    if source not in SOURCES:
        raise SpinexoError(f"unknown start source {source!r} (known: {', '.join(SOURCES)})", where)
    values = SOURCES[source]()
    if key not in values:
        raise SpinexoError(f"{source} has no default {key!r} (known: {', '.join(values)})", where)
    return values[key]
