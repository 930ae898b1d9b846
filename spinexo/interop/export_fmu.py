"""``spinexo export-fmu``: a controller (name + parameters) as an FMI 2.0 co-simulation FMU.

The FMU is built with pythonfmu: its resources hold ``controller.json`` (controller name,
parameters, initial state, the spinexo version it was made with), the robot data file if the
parameters name one, the slave script (``controller_slave.py``, stored under a name derived
from its content so that FMUs of different spinexo versions loaded into one process do not share
a module) and pythonfmu's Python package. Running it needs a Python process with spinexo
installed: FMPy and libcosim (libcosimpy) in Python qualify, which is how the interop tests run
it. See ``controller_runtime`` for the step semantics.

A controller is given either as a registered name (``impedance``, ``lqr``...) with
``--set SECTION.KEY=VALUE`` parameters, or as ``DIAGRAM.toml:COMPONENT``, a diagram's controller
component with its parameters and ``x0``.
"""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import sys
import tempfile
import tomllib
from pathlib import Path

import spinexo
from spinexo.errors import SpinexoError
from spinexo.interop.controller_runtime import SPEC_FILE, SPEC_FORMAT

SLAVE_SOURCE = Path(__file__).with_name("controller_slave.py")


def export_controller_fmu(controller: str, parameters: dict, out: str | Path, *, x0=None,
                          model_name: str | None = None, base_dir: Path | None = None) -> Path:
    """Build ``out`` (.fmu) for ``make_controller(controller, **parameters)`` started at ``x0``.

    A relative ``parameters["model"]`` is resolved against ``base_dir`` (default: the working
    directory) and the file is copied into the FMU.
    """
    from pythonfmu import FmuBuilder

    out = Path(out)
    if out.suffix.lower() != ".fmu":
        raise SpinexoError("the output file must end in .fmu", str(out))
    model_name = model_name or _identifier(out.stem)
    source = SLAVE_SOURCE.read_bytes()
    module = f"spinexo_controller_{hashlib.sha256(source).hexdigest()[:12]}"
    with tempfile.TemporaryDirectory(prefix="spinexo-export-") as tmp:
        folder = Path(tmp)
        spec = {"format": SPEC_FORMAT, "controller": controller, "model_name": model_name,
                "parameters": _plain(parameters), "x0": None if x0 is None else [float(v) for v in x0],
                "spinexo_version": spinexo.__version__}
        project_files = [folder / SPEC_FILE]
        if "model" in parameters:
            model = Path(parameters["model"]).expanduser()
            if not model.is_absolute():
                model = (base_dir or Path.cwd()) / model
            if not model.is_file():
                raise SpinexoError(f"no robot data file {str(model)!r}", f"controller {controller}.model")
            spec["model_file"] = f"model_{model.name}"
            del spec["parameters"]["model"]
            shutil.copyfile(model, folder / spec["model_file"])
            project_files.append(folder / spec["model_file"])
        (folder / SPEC_FILE).write_text(json.dumps(spec, indent=2), encoding="utf-8")
        script = folder / f"{module}.py"
        script.write_bytes(source)
        out.parent.mkdir(parents=True, exist_ok=True)
        saved_path = list(sys.path)
        try:
            FmuBuilder.build_FMU(script, dest=out, project_files=project_files)
        finally:
            sys.path[:] = saved_path
            sys.modules.pop(module, None)
    return out


def export_diagram_component(diagram, component: str, out: str | Path) -> Path:
    """Export the controller component ``component`` of a loaded diagram."""
    spec = diagram.components.get(component)
    if spec is None:
        from spinexo.cosim.signals import closest

        near = closest(component, list(diagram.components))
        raise SpinexoError(f"no component {component!r}" + (f" (closest: {', '.join(near)})" if near else ""),
                           str(diagram.path or "<diagram>"))
    if spec.kind != "controller":
        raise SpinexoError(f"component {component} is of kind {spec.kind!r}; only controller components "
                           "are exported", spec.where)
    return export_controller_fmu(spec.source, spec.parameters, out, x0=spec.x0, base_dir=diagram.base_dir)


def parse_controller(text: str, settings: list[str]):
    """``(kind, ...)`` for the CLI's CONTROLLER argument: ``("name", name, parameters)`` or
    ``("diagram", path, component)``; ``settings`` are ``KEY.SUBKEY=VALUE`` for a name."""
    path, sep, component = text.rpartition(":")
    if sep and path.lower().endswith((".toml", ".ssp")):
        return "diagram", path, component
    if text.lower().endswith(".toml"):
        return "diagram", text, None
    return "name", text, nested_settings(settings)


def nested_settings(settings: list[str]) -> dict:
    """``["law.K_p=400", "dt=0.001"]`` -> ``{"law": {"K_p": 400}, "dt": 0.001}`` (TOML values)."""
    parameters: dict = {}
    for text in settings:
        key, sep, value_text = text.partition("=")
        if not sep or not key.strip():
            raise SpinexoError("expected KEY=VALUE (e.g. law.K_p=400)", f"--set {text}")
        try:
            value = tomllib.loads(f"v = {value_text.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            value = value_text.strip()
        *tables, last = key.strip().split(".")
        table = parameters
        for name in tables:
            table = table.setdefault(name, {})
            if not isinstance(table, dict):
                raise SpinexoError(f"{name} is a value, not a table", f"--set {text}")
        table[last] = value
    return parameters


def _identifier(stem: str) -> str:
    name = re.sub(r"[^A-Za-z0-9_]", "_", stem)
    return name if name[:1].isalpha() else f"controller_{name}"


def _plain(value):
    """Parameters as JSON values (tuples and numpy arrays become lists)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "tolist"):
        return value.tolist()
    return value


def diagram_with_controller_fmus(diagram, folder: str | Path):
    """The same diagram with every controller component exported (into ``folder``) and taken in
    as an FMU, so that the whole closed loop goes into an SSP file."""
    import dataclasses

    components = dict(diagram.components)
    for name, spec in diagram.components.items():
        if spec.kind == "controller":
            path = export_diagram_component(diagram, name, Path(folder) / f"{name}.fmu")
            components[name] = dataclasses.replace(spec, kind="fmu", source=str(path), parameters={}, x0=None)
    return dataclasses.replace(diagram, components=components)
