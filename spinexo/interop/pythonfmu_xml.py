"""Complete the modelDescription.xml that pythonfmu writes: units and the model structure.

pythonfmu (0.7) writes no units and lists the outputs without ``InitialUnknowns``, which FMPy's
validation rejects ("ModelStructure/InitialUnknowns does not contain the expected set of
variables"). A slave class calls ``finish`` from its ``to_xml`` override::

    def to_xml(self, model_options=dict()):
        from spinexo.interop.pythonfmu_xml import finish
        return finish(super().to_xml(model_options), UNITS, DEPENDENCIES)

``to_xml`` runs only when the FMU is built, so the FMU itself does not need spinexo to run.
"""

from __future__ import annotations

from xml.etree.ElementTree import Element, SubElement

from spinexo.interop.fmi_units import BASE_UNITS


def finish(root: Element, units: dict[str, str], dependencies: dict[str, list[str]] | None = None) -> Element:
    """Add ``unit`` to the Real variables named in ``units`` (with their UnitDefinitions), and
    write ``Outputs`` and ``InitialUnknowns``; ``dependencies[output]`` lists the inputs the
    output depends on directly (an output not in it depends on every input)."""
    variables = root.find("ModelVariables")
    index = {v.get("name"): i + 1 for i, v in enumerate(variables)}
    used = []
    for variable in variables:
        unit = units.get(variable.get("name"))
        real = variable.find("Real")
        if unit is None or real is None:
            continue
        if unit not in BASE_UNITS:
            raise ValueError(f"unit {unit!r} of {variable.get('name')} has no base-unit definition "
                             f"(known: {', '.join(BASE_UNITS)})")
        real.set("unit", unit)
        if unit not in used:
            used.append(unit)
    if used:
        definitions = Element("UnitDefinitions")
        for unit in sorted(used):
            SubElement(SubElement(definitions, "Unit", {"name": unit}), "BaseUnit",
                       {key: str(value) for key, value in BASE_UNITS[unit].items()})
        position = [child.tag for child in root].index("CoSimulation") + 1
        root.insert(position, definitions)

    outputs = [v.get("name") for v in variables if v.get("causality") == "output"]
    structure = root.find("ModelStructure")
    for child in list(structure):
        structure.remove(child)
    for tag in ("Outputs", "InitialUnknowns"):
        if not outputs:
            break
        group = SubElement(structure, tag)
        for name in outputs:
            attributes = {"index": str(index[name])}
            if dependencies is not None and name in dependencies:
                attributes["dependencies"] = " ".join(str(index[i]) for i in dependencies[name])
            SubElement(group, "Unknown", attributes)
    return root
