"""Generate modelDescription.xml and the C header ``model_variables.h`` from an ``FmuSpec``.

Both come from the same spec, so the value references, start values and bounds that the C glue
checks are the ones the XML declares. The GUID is a hash of the generated description, so it
changes whenever an interface or a default changes and the glue refuses a stale binary.
"""

from __future__ import annotations

import hashlib
import math
import uuid
import xml.etree.ElementTree as ET

from spinexo.errors import SpinexoError
from spinexo.fmus.spec import FmuSpec, Variable

GENERATION_TOOL = "spinexo.fmus"

# SI base-unit exponents of every unit a variable may use, and display units (factor from SI).
UNITS: dict[str, tuple[dict[str, int], dict[str, float]]] = {
    "1": ({}, {}),
    "s": ({"s": 1}, {"ms": 1e3}),
    "m": ({"m": 1}, {"mm": 1e3}),
    "m/s": ({"m": 1, "s": -1}, {"mm/s": 1e3}),
    "m/s2": ({"m": 1, "s": -2}, {}),
    "rad": ({"rad": 1}, {"deg": 180.0 / math.pi}),
    "rad/s": ({"rad": 1, "s": -1}, {"deg/s": 180.0 / math.pi}),
    "kg": ({"kg": 1}, {}),
    "kg.m2": ({"kg": 1, "m": 2}, {}),
    "N": ({"kg": 1, "m": 1, "s": -2}, {}),
    "N.m": ({"kg": 1, "m": 2, "s": -2}, {}),
    "N/m": ({"kg": 1, "s": -2}, {}),
    "N.s/m": ({"kg": 1, "s": -1}, {}),
    "N.m/rad": ({"kg": 1, "m": 2, "s": -2, "rad": -1}, {}),
    "N.m.s/rad": ({"kg": 1, "m": 2, "s": -1, "rad": -1}, {}),
    "N/m1.5": ({"kg": 1, "s": -2}, {}),        # Hunt-Crossley stiffness (approximate SI base)
    "s/m": ({"s": 1, "m": -1}, {}),
    "V": ({"kg": 1, "m": 2, "s": -3, "A": -1}, {}),
    "A": ({"A": 1}, {}),
    "Ohm": ({"kg": 1, "m": 2, "s": -3, "A": -2}, {}),
    "N.m/A": ({"kg": 1, "m": 2, "s": -2, "A": -1}, {}),
    "V.s/rad": ({"kg": 1, "m": 2, "s": -2, "A": -1, "rad": -1}, {}),
    "m/rad": ({"m": 1, "rad": -1}, {}),
    "rad/m": ({"rad": 1, "m": -1}, {}),
    "1/N": ({"kg": -1, "m": -1, "s": 2}, {}),
}

LOG_CATEGORIES = {
    "logEvents": "information (only with logging on)",
    "logStatusWarning": "warnings, e.g. status inquiries of a synchronous doStep",
    "logStatusError": "errors: bad parameters, non-finite inputs, failed steps (always logged)",
}


def _xml_number(variable: Variable, value: float) -> str:
    if variable.type == "Boolean":
        return "true" if value else "false"
    if variable.type == "Integer":
        return str(int(value))
    return repr(float(value))


def model_description_fmi2(spec: FmuSpec) -> bytes:
    """modelDescription.xml for FMI 2.0 co-simulation (sources listed for a source FMU)."""
    root = _fmi2_tree(spec, guid="")
    guid = _guid(ET.tostring(root))
    root.set("guid", guid)
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root) + b"\n"


def guid_of(description: bytes) -> str:
    return ET.fromstring(description).get("guid")


def _guid(content: bytes) -> str:
    return "{" + str(uuid.UUID(hashlib.sha256(content).hexdigest()[:32])) + "}"


def _fmi2_tree(spec: FmuSpec, guid: str) -> ET.Element:
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": spec.name, "guid": guid,
        "description": spec.description, "generationTool": GENERATION_TOOL,
        "variableNamingConvention": "structured", "numberOfEventIndicators": "0",
    })
    cs = ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": spec.name,
        "canHandleVariableCommunicationStepSize": "true",
        "canGetAndSetFMUstate": "true",
        "canSerializeFMUstate": "true",
        "providesDirectionalDerivative": "false",
    })
    files = ET.SubElement(cs, "SourceFiles")
    for source in source_file_names(spec, fmi_version=2):
        ET.SubElement(files, "File", {"name": source})
    units = ET.SubElement(root, "UnitDefinitions")
    for unit in sorted({v.unit for v in spec.variables if v.unit}):
        _unit_element(units, unit, spec)
    categories = ET.SubElement(root, "LogCategories")
    for name, text in LOG_CATEGORIES.items():
        ET.SubElement(categories, "Category", {"name": name, "description": text})
    if spec.default_experiment:
        keys = {"start_time": "startTime", "stop_time": "stopTime", "step_size": "stepSize",
                "tolerance": "tolerance"}
        ET.SubElement(root, "DefaultExperiment",
                      {keys[k]: repr(v) for k, v in spec.default_experiment.items()})
    variables = ET.SubElement(root, "ModelVariables")
    index_of = {}
    for position, variable in enumerate(spec.variables, start=1):
        index_of[variable.name] = position
        attributes = {"name": variable.name, "valueReference": str(variable.value_reference),
                      "description": variable.description, "causality": variable.causality,
                      "variability": variable.variability}
        if variable.causality == "parameter":
            attributes["initial"] = "exact"
        element = ET.SubElement(variables, "ScalarVariable", attributes)
        typed = {}
        if variable.unit:
            typed["unit"] = variable.unit
            display = UNITS[variable.unit][1]
            if display:
                typed["displayUnit"] = next(iter(display))
        if variable.minimum is not None:
            typed["min"] = _xml_number(variable, variable.minimum)
        if variable.maximum is not None:
            typed["max"] = _xml_number(variable, variable.maximum)
        if variable.start is not None:
            typed["start"] = _xml_number(variable, variable.start)
        ET.SubElement(element, variable.type, typed)
    structure = ET.SubElement(root, "ModelStructure")
    outputs = [v for v in spec.variables if v.causality == "output"]
    if outputs:
        listed = ET.SubElement(structure, "Outputs")
        for variable in outputs:
            ET.SubElement(listed, "Unknown", {
                "index": str(index_of[variable.name]),
                "dependencies": " ".join(str(index_of[d]) for d in variable.depends_on)})
        initial = ET.SubElement(structure, "InitialUnknowns")
        for variable in outputs:
            ET.SubElement(initial, "Unknown", {"index": str(index_of[variable.name])})
    return root


def _unit_element(parent: ET.Element, unit: str, spec: FmuSpec) -> None:
    if unit not in UNITS:
        raise SpinexoError(f"unit {unit!r} is not in spinexo.fmus.description.UNITS",
                           f"fmus/{spec.name}/fmu.toml")
    exponents, display = UNITS[unit]
    element = ET.SubElement(parent, "Unit", {"name": unit})
    ET.SubElement(element, "BaseUnit", {k: str(v) for k, v in exponents.items()})
    for name, factor in display.items():
        ET.SubElement(element, "DisplayUnit", {"name": name, "factor": repr(factor)})


def source_file_names(spec: FmuSpec, fmi_version: int) -> list[str]:
    """The C files compiled into the binary (flat in the FMU's sources/ folder)."""
    return [f"fmi{fmi_version}_glue.c", "glue_core.c", *spec.common_sources, *spec.sources]


def _c_number(value: float | None, fallback: str) -> str:
    if value is None:
        return fallback
    if math.isinf(value):
        return "INFINITY" if value > 0 else "-INFINITY"
    return repr(float(value))


def c_header(spec: FmuSpec, guid: str) -> bytes:
    """model_variables.h: counts, VR_<name> (first element of an array), tables for the glue."""
    reals, integers, booleans = (spec.of_type(t) for t in ("Real", "Integer", "Boolean"))
    lines = [
        f"/* Generated by {GENERATION_TOOL} from fmus/{spec.name}/fmu.toml; do not edit. */",
        "#ifndef MODEL_VARIABLES_H", "#define MODEL_VARIABLES_H", "", "#include <math.h>", "",
        f'#define MODEL_IDENTIFIER "{spec.name}"',
        f'#define MODEL_GUID "{guid}"',
        f"#define N_REAL {len(reals)}",
        f"#define N_INTEGER {len(integers)}",
        f"#define N_BOOLEAN {len(booleans)}",
        f"#define VR_INTEGER_OFFSET {len(reals)}",
        f"#define VR_BOOLEAN_OFFSET {len(reals) + len(integers)}",
        "",
    ]
    for declaration in spec.declarations:
        first = next(v for v in spec.variables if v.base == declaration.base)
        lines.append(f"#define VR_{declaration.base} {first.value_reference}")
        if declaration.shape:
            lines.append(f"#define SIZE_{declaration.base} {math.prod(declaration.shape)}")
    causality = {"parameter": "CAUSALITY_PARAMETER", "input": "CAUSALITY_INPUT",
                 "output": "CAUSALITY_OUTPUT", "local": "CAUSALITY_LOCAL"}
    lines += ["", "#ifdef MODEL_VARIABLE_TABLES"]
    for table, group in (("REAL_INFO", reals), ("INTEGER_INFO", integers),
                         ("BOOLEAN_INFO", booleans)):
        lines.append(f"static const VariableInfo {table}[{len(group)} + 1] = {{")
        for v in group:
            lines.append(
                f'    {{"{v.name}", {causality[v.causality]}, VARIABILITY_{v.variability.upper()}, '
                f"{_c_number(v.start, '0.0')}, {_c_number(v.minimum, '-INFINITY')}, "
                f"{_c_number(v.maximum, 'INFINITY')}}},")
        lines.append('    {"", 0, 0, 0.0, 0.0, 0.0}')
        lines.append("};")
    lines += ["#endif", "", "#endif", ""]
    return "\n".join(lines).encode()
