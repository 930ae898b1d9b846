"""A user-made torso FMU: a two-layer skin + rib contact at the six pads (pythonfmu, FMI 2.0).

It offers the torso slot's interface (docs/interop.md): inputs ``x[1..6]`` (platform pose, m and
rad) and ``v[1..6]`` (twist [v; w], base frame), outputs ``f_ext[1..6]`` (contact wrench on the
platform about its origin, base frame) and ``f_pad[1..6]`` (pad normal forces, N), plus
``penetration[1..6]``.

Geometry (as the shipped torso FMU's torso segment, environment 2): the body is fixed to the base;
its surface at pad j is the plane through the pad at the reference pose, moved into the body by
``preload``, with normal n_j = R_ref n_j^platform. The penetration is
d_j = preload + (x + R p_j - x_ref - R_ref p_j) . n_j and its rate d_dot_j = (v + w x R p_j) . n_j.

Two layers in series along n_j (ASSUMPTIONS, plausible magnitudes, not measured): a soft skin of
thickness ``skin_thickness`` and stiffness k_s over a stiff rib k_r. While the skin is not fully
compressed both springs carry the same force, f = k_s k_r / (k_s + k_r) d + c_s d_dot; the skin
bottoms out at d_b = h_s (1 + k_s / k_r) (skin compression h_s), after which the rib alone takes
the rest, f = k_s h_s + k_r (d - d_b) + c_r d_dot. The force is continuous at d_b, only pushes
(f >= 0, and 0 for d <= 0) and, like the shipped torso's, acts along the pad's own normal: on the
platform as -f_j R n_j^platform at R p_j, which is what ideal pad sensors report.

Parameter defaults (pad positions and normals, the reference pose) are read from ``pads.json`` in
the FMU's resources, written by ``build.py`` from spinexo's defaults; running the FMU needs numpy
and a Python process (pythonfmu), not spinexo.
"""

import json
import math

import numpy as np
from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

N_PADS = 6
POSE = ("m", "m", "m", "rad", "rad", "rad")
TWIST = ("m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s")
WRENCH = ("N", "N", "N", "N.m", "N.m", "N.m")
LAYERS = {  # name: (default, unit, description)
    "skin_stiffness": (2.0e4, "N/m", "k_s, skin layer stiffness (ASSUMPTION: 20 N/mm)"),
    "skin_thickness": (4.0e-3, "m", "h_s, skin compression at which the skin bottoms out (ASSUMPTION)"),
    "skin_damping": (50.0, "N.s/m", "c_s, damping while the skin is not bottomed out (ASSUMPTION)"),
    "rib_stiffness": (2.0e5, "N/m", "k_r, rib stiffness (ASSUMPTION: 200 N/mm)"),
    "rib_damping": (200.0, "N.s/m", "c_r, damping once the skin is bottomed out (ASSUMPTION)"),
    "preload": (5.0e-4, "m", "penetration at the reference pose (ASSUMPTION: about 9 N per pad)"),
}


def rotation(alpha, beta, gamma):
    """R = Rz(gamma) Ry(beta) Rx(alpha)."""
    ca, sa, cb, sb, cg, sg = (math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta),
                              math.cos(gamma), math.sin(gamma))
    return np.array([[cg * cb, cg * sb * sa - sg * ca, cg * sb * ca + sg * sa],
                     [sg * cb, sg * sb * sa + cg * ca, sg * sb * ca - cg * sa],
                     [-sb, cb * sa, cb * ca]])


def layer_force(depth, rate, k_s, h_s, c_s, k_r, c_r):
    """Normal force of the skin + rib pair at penetration ``depth`` moving at ``rate`` (>= 0)."""
    if depth <= 0.0:
        return 0.0
    bottom = h_s * (1.0 + k_s / k_r)
    if depth <= bottom:
        force = k_s * k_r / (k_s + k_r) * depth + c_s * rate
    else:
        force = k_s * h_s + k_r * (depth - bottom) + c_r * rate
    return max(force, 0.0)


def contact(x, v, positions, normals, reference, layers):
    """(wrench (6,), pad forces (6,), penetrations (6,)) at pose ``x``, twist ``v``."""
    R, R_ref = rotation(*x[3:]), rotation(*reference[3:])
    wrench = np.zeros(6)
    forces, depths = np.zeros(N_PADS), np.zeros(N_PADS)
    for j in range(N_PADS):
        n = R_ref @ (normals[j] / np.linalg.norm(normals[j]))
        rp, rp_ref = R @ positions[j], R_ref @ positions[j]
        depth = layers["preload"] + (x[:3] + rp - reference[:3] - rp_ref) @ n
        rate = (v[:3] + np.cross(v[3:], rp)) @ n
        force = layer_force(depth, rate, *(layers[k] for k in
                                           ("skin_stiffness", "skin_thickness", "skin_damping",
                                            "rib_stiffness", "rib_damping")))
        push = -force * (R @ normals[j]) / np.linalg.norm(normals[j])
        wrench[:3] += push
        wrench[3:] += np.cross(rp, push)
        forces[j], depths[j] = force, depth
    return wrench, forces, depths


class TwoLayerTorso(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        with open(f"{self.resources}/pads.json", encoding="utf-8") as handle:
            defaults = json.load(handle)
        self.description = "Torso with a two-layer skin + rib contact at the six pads (spinexo example, pythonfmu)"
        self.author = "spinexo examples/torso_two_layer"
        self.default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-3)
        self.x = np.array(defaults["reference_pose"], dtype=float)
        self.v = np.zeros(6)
        self.positions = np.array(defaults["pad_position"], dtype=float)
        self.normals = np.array(defaults["pad_normal"], dtype=float)
        self.reference = np.array(defaults["reference_pose"], dtype=float)
        self.layers = {name: value for name, (value, _, _) in LAYERS.items()}
        self.units = {}
        self._outputs = None
        self._vector("x", self.x, Fmi2Causality.input, POSE, "platform pose (from the plant)")
        self._vector("v", self.v, Fmi2Causality.input, TWIST, "platform twist [v; w], base frame")
        for name, (_, unit, text) in LAYERS.items():
            self._real(name, Fmi2Causality.parameter, Fmi2Variability.fixed, unit, text,
                       getter=lambda name=name: self.layers[name],
                       setter=lambda value, name=name: self._set_layer(name, value))
        for label, array in (("pad_position", self.positions), ("pad_normal", self.normals)):
            for j in range(N_PADS):
                for k in range(3):
                    self._real(f"{label}[{j + 1},{k + 1}]", Fmi2Causality.parameter, Fmi2Variability.fixed,
                               "m" if label == "pad_position" else "1", f"{label}, pad {j + 1}, platform frame",
                               getter=lambda a=array, j=j, k=k: float(a[j, k]),
                               setter=lambda value, a=array, j=j, k=k: self._store(a, (j, k), value))
        self._vector("reference_pose", self.reference, Fmi2Causality.parameter, POSE,
                     "pose at which the pads touch the skin with the preload", Fmi2Variability.fixed)
        for i, unit in enumerate(WRENCH):
            self._real(f"f_ext[{i + 1}]", Fmi2Causality.output, Fmi2Variability.continuous, unit,
                       "contact wrench on the platform, base frame", getter=lambda i=i: self._output(0, i))
        for name, slot, unit in (("f_pad", 1, "N"), ("penetration", 2, "m")):
            for j in range(N_PADS):
                self._real(f"{name}[{j + 1}]", Fmi2Causality.output, Fmi2Variability.continuous, unit,
                           f"{name} at pad {j + 1}", getter=lambda j=j, slot=slot: self._output(slot, j))

    def _real(self, name, causality, variability, unit, description, getter, setter=None):
        self.units[name] = unit
        self.register_variable(Real(name, causality=causality, variability=variability,
                                    description=description, getter=getter, setter=setter))

    def _vector(self, base, array, causality, units, description, variability=Fmi2Variability.continuous):
        for i, unit in enumerate(units):
            self._real(f"{base}[{i + 1}]", causality, variability, unit, description,
                       getter=lambda i=i: float(array[i]),
                       setter=lambda value, i=i: self._store(array, i, value))

    def _store(self, array, index, value):
        array[index] = value
        self._outputs = None

    def _set_layer(self, name, value):
        self.layers[name] = float(value)
        self._outputs = None

    def _output(self, which, index):
        if self._outputs is None:
            self._outputs = contact(self.x, self.v, self.positions, self.normals, self.reference, self.layers)
        return float(self._outputs[which][index])

    def do_step(self, current_time, step_size):
        return True  # no state: the outputs follow the inputs

    def to_xml(self, model_options=dict()):  # noqa: B006 - pythonfmu's signature
        from spinexo.interop.pythonfmu_xml import finish  # build time only

        pose = [f"x[{i}]" for i in range(1, 7)]
        depends = {f"penetration[{j}]": pose for j in range(1, 7)}
        everything = pose + [f"v[{i}]" for i in range(1, 7)]
        depends.update({name: everything for name in self.units
                        if name.startswith(("f_ext", "f_pad"))})
        return finish(super().to_xml(model_options), self.units, depends)
