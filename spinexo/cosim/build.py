"""From a validated diagram to a runnable system: participants, wiring, record list, events.

Everything that can go wrong with a diagram's use of its components is found here, before any
participant is set up: unknown ports (with the closest names), an FMU variable with another
causality or type, inputs fed twice, unconnected controller inputs, rates that do not fit.
With ``hardware=URL`` the components of the diagram's hardware group are replaced by one link
participant from ``spinexo.hil.make_link`` whose inputs and outputs are the group's boundary.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
from dataclasses import dataclass, field

import numpy as np

from spinexo.cosim.diagram import KINDS, ComponentSpec, Diagram
from spinexo.cosim.participant import Participant
from spinexo.cosim.signals import PortRef, closest
from spinexo.errors import SpinexoError


@dataclass
class Override:
    """A compiled override event: at ``tick`` feed ``value`` to the inputs ``targets``."""

    tick: int
    until_tick: int | None
    targets: list[tuple[int, int]]  # (participant, input position)
    slots: list[int]  # value slots, one per target
    values: list[float]
    label: str


@dataclass
class ParameterChange:
    tick: int
    participant: int
    name: str
    value: object
    label: str


@dataclass
class System:
    """A diagram ready to run: the master reads only this."""

    participants: list[Participant]
    rates: list[int]
    offsets: list[int]  # outputs of participant p live in values[offsets[p]:offsets[p] + n_out]
    sources: list[np.ndarray]  # sources[p][i]: the value slot feeding input i of participant p
    values: np.ndarray  # initial content of every slot (outputs, constants, override slots)
    slot_names: list[str]
    slot_owners: list[int]  # the participant producing (outputs) or taking (constants, overrides) a slot
    record_names: list[str]
    record_slots: list[int | tuple[int, int]]  # a value slot, or (participant, input) for inputs
    overrides: list[Override]
    changes: list[ParameterChange]
    step: float
    start: float
    stop_tick: int
    record_every: int
    algorithm: str
    notes: list[str] = field(default_factory=list)
    component_specs: dict = field(default_factory=dict)


class _Component:
    """A diagram component whose ports are known (before its participant is made)."""

    def __init__(self, spec: ComponentSpec, diagram: Diagram):
        self.description = None
        self.instance: Participant | None = None
        self.system = None
        kind = spec.kind
        seed = diagram.experiment.seed
        if kind == "fmu":
            from spinexo.cosim.fmu import FmuDescription, expand_array_parameters, resolve_fmu_path

            path = resolve_fmu_path(spec.source, diagram.base_dir, spec.locate("fmu"))
            self.description = FmuDescription(path, spec.locate("fmu"))
            spec = dataclasses.replace(spec, parameters=expand_array_parameters(
                spec.parameters, self.description, spec.locate))
            self.inputs, self.outputs = self.description.inputs, self.description.outputs
            if seed is not None and "seed" in self.description.parameters:
                spec = _seeded(spec, seed)
        elif seed is not None and kind in ("system", "python") and _takes_seed(
                _import(spec.source, spec.locate(KINDS[kind]))):
            spec = _seeded(spec, seed)
        self.spec = spec
        if kind in ("controller", "system"):
            self.system = _make_system(spec)
            self.inputs, self.outputs = list(self.system.input_labels), list(self.system.output_labels)
        elif kind == "python":
            self.instance = _make_block(spec)
            self.inputs, self.outputs = list(self.instance.inputs), list(self.instance.outputs)

    def explain_missing(self, name: str, direction: str) -> str:
        """Why ``name`` is not a port of this direction, with the closest names."""
        if self.description is not None:
            variable = self.description.variables.get(name)
            if variable is not None and variable.causality != direction:
                article = "an" if variable.causality[0] in "aeiou" else "a"
                return f"{name} is {article} {variable.causality} of {self.description.path.name}, not an {direction}"
        ports = self.inputs if direction == "input" else self.outputs
        other = self.outputs if direction == "input" else self.inputs
        if name in other:
            side = "left (input)" if direction == "output" else "right (output)"
            return f"{name} is an {'output' if direction == 'input' else 'input'}; it belongs on the {side} side"
        near = closest(name, ports)
        what = self.description.path.name if self.description is not None else self.spec.source
        return f"{what} has no {direction} {name}" + (f" (closest: {', '.join(near)})" if near else "")

    def expand(self, ref: PortRef, direction: str, problems: list[str]) -> list[str]:
        ports = self.inputs if direction == "input" else self.outputs
        try:
            names = ref.scalars(ports)
        except SpinexoError:
            if ref.first is None:
                problems.append(self.explain_missing(ref.port, direction))
                return []
            names = [f"{ref.port}[{i}]" for i in range(ref.first, ref.last + 1)]
        missing = [n for n in names if n not in ports]
        problems.extend(self.explain_missing(n, direction) for n in missing)
        return [] if missing else names


def _takes_seed(factory) -> bool:
    try:
        return "seed" in inspect.signature(factory).parameters
    except (TypeError, ValueError):
        return False


def _seeded(spec: ComponentSpec, seed: int) -> ComponentSpec:
    """``experiment.seed`` for a component that takes a ``seed`` and does not set its own."""
    if "seed" in spec.parameters:
        return spec
    return dataclasses.replace(spec, parameters={**spec.parameters, "seed": seed})


def _import(dotted: str, where: str):
    module_name, sep, attribute = dotted.partition(":")
    if not sep:
        module_name, _, attribute = dotted.rpartition(".")
    try:
        module = importlib.import_module(module_name)
        return getattr(module, attribute)
    except (ImportError, AttributeError, ValueError) as error:
        raise SpinexoError(f"cannot import {dotted!r}: {error}", where) from None


def _make_system(spec: ComponentSpec):
    where = f"{spec.where}.{'controller' if spec.kind == 'controller' else 'factory'}"
    if spec.kind == "controller":
        try:
            from spinexo.controllers import make_controller
        except ImportError as error:
            raise SpinexoError(f"controllers are not available ({error})", where) from None
        factory, args = make_controller, (spec.source,)
    else:
        factory, args = _import(spec.source, where), ()
    try:
        system = factory(*args, **spec.parameters)
    except SpinexoError:
        raise
    except TypeError as error:
        raise SpinexoError(f"bad parameters for {spec.source!r}: {error}", f"{spec.where}.parameters") from None
    return _fast(system)


def _fast(system):
    """An interconnected python-control system is stepped through the evaluation order computed
    once by ``spinexo.controllers.fast`` (same results, ~10x faster than interconnect's sweeps)."""
    import control

    if isinstance(system, control.InterconnectedSystem):
        from spinexo.controllers.fast import compile as compile_interconnection

        return compile_interconnection(system)
    return system


def _make_block(spec: ComponentSpec) -> Participant:
    cls = _import(spec.source, f"{spec.where}.class")
    if not (isinstance(cls, type) and issubclass(cls, Participant)):
        raise SpinexoError(f"{spec.source} is not a Participant class", f"{spec.where}.class")
    try:
        return cls(name=spec.name, **spec.parameters)
    except SpinexoError:
        raise
    except TypeError as error:
        raise SpinexoError(f"bad parameters for {spec.source}: {error}", f"{spec.where}.parameters") from None


def build_system(diagram: Diagram, hardware: str | None = None, algorithm: str | None = None) -> System:
    """Make the participants and the wiring of ``diagram`` (see the module docstring)."""
    experiment = diagram.experiment
    components = {name: _Component(spec, diagram) for name, spec in diagram.components.items()}
    components_all = dict(components)

    # 1. connections, expanded to scalars: (dst component, dst port) <- (src component, src port)
    links: dict[tuple[str, str], tuple[str, str]] = {}
    link_where: dict[tuple[str, str], str] = {}
    problems: dict[str, list[str]] = {}
    for connection in diagram.connections:
        local: list[str] = []
        dst, src = connection.destination, connection.source
        dst_names = components[dst.component].expand(dst, "input", local)
        src_names = components[src.component].expand(src, "output", local)
        if local:
            problems.setdefault(connection.where, []).extend(local)
            continue
        if len(dst_names) != len(src_names):
            problems.setdefault(connection.where, []).append(
                f"{dst} has {len(dst_names)} signals but {src} has {len(src_names)}")
            continue
        for d, s in zip(dst_names, src_names):
            key = (dst.component, d)
            if key in links:
                problems.setdefault(connection.where, []).append(
                    f"{dst.component}.{d} is already fed (by {link_where[key]})")
            links[key] = (src.component, s)
            link_where[key] = connection.where
    if problems:
        (where, first), *others = problems.items()
        text = "; ".join(first) + "".join(f" | also at {w}: {'; '.join(p)}" for w, p in others)
        raise SpinexoError(text, where)

    # 2. rates
    rates = {name: _rate(c, experiment.step) for name, c in components.items()}

    # 3. the hardware group, replaced by one link participant
    alias: dict[tuple[str, str], tuple[str, str]] = {}  # original (component, port) -> link port
    notes: list[str] = []
    group = [name for name, c in components.items() if c.spec.group == diagram.hardware_group]
    link_participant = None
    if hardware is not None:
        if not group:
            raise SpinexoError(f"--hardware needs components marked group = \"{diagram.hardware_group}\"; "
                               "this diagram has none", str(diagram.path or "<diagram>"))
        link_participant, alias, links, link_rate = _hardware_link(diagram, hardware, group, links, rates)
        for name in group:
            del components[name]
            del rates[name]
        rates["hardware"] = link_rate
        notes.append(f"hardware: {', '.join(group)} replaced by {hardware}")

    # 4. which inputs each participant takes, and the participants
    overridden_inputs = _override_inputs(diagram, components, alias, links)
    participants: list[Participant] = []
    for name, component in components.items():
        participants.append(_make_participant(component, links, overridden_inputs.get(name, set()), notes))
    if link_participant is not None:
        participants.append(link_participant)
    names = [p.name for p in participants]
    if len(set(names)) != len(names):
        raise SpinexoError(f"two participants share a name: {names}")

    # 5. value slots
    offsets, slot_names, slot_owners, position = [], [], [], {}
    for k, p in enumerate(participants):
        offsets.append(len(slot_names))
        for port in p.outputs:
            position[(p.name, port)] = len(slot_names)
            slot_names.append(f"{p.name}.{port}")
            slot_owners.append(k)
    initial: list[float] = [0.0] * len(slot_names)
    sources = []
    for k, p in enumerate(participants):
        spec = diagram.components.get(p.name)
        constants = spec.inputs if spec is not None and p is not link_participant else {}
        index = []
        for port in p.inputs:
            if (p.name, port) in links:
                index.append(position[links[(p.name, port)]])
            else:
                index.append(len(slot_names))
                slot_names.append(f"{p.name}.{port} (constant)")
                slot_owners.append(k)
                initial.append(float(constants.get(port, 0.0)))
        sources.append(np.array(index, dtype=np.intp))

    # 6. record list and events
    record_names, record_slots = _record(diagram, participants, components, position, alias, notes, link_participant)
    overrides, changes = _events(diagram, participants, position, sources, alias, slot_names, slot_owners,
                                 initial, group)
    values = np.array(initial, dtype=float)
    start, step = experiment.start, experiment.step
    return System(
        participants=participants,
        rates=[rates[p.name] for p in participants],
        offsets=offsets,
        sources=sources,
        values=values,
        slot_names=slot_names,
        slot_owners=slot_owners,
        record_names=record_names,
        record_slots=record_slots,
        overrides=overrides,
        changes=changes,
        step=step,
        start=start,
        stop_tick=round((experiment.stop - start) / step),
        record_every=round(experiment.output_interval / step),
        algorithm=algorithm or experiment.algorithm,
        notes=notes,
        component_specs={name: c.spec for name, c in components_all.items()},
    )


def _rate(component: _Component, step: float) -> int:
    spec = component.spec
    if component.system is not None:
        from spinexo.cosim.pycontrol import system_period

        period = system_period(component.system)
        if period is not None:
            ratio = period / step
            rate = round(ratio)
            if rate < 1 or abs(ratio - rate) > 1e-9 * ratio:
                raise SpinexoError(f"the system's sampling period {period} s is not a whole multiple of the "
                                   f"macro step {step} s", spec.where)
            if spec.rate is not None and spec.rate != rate:
                raise SpinexoError(f"rate = {spec.rate} but the system's dt = {period} s means rate = {rate}",
                                   f"{spec.where}.rate")
            return rate
    return spec.rate or 1


def _make_participant(component: _Component, links, overridden: set[str], notes: list[str]) -> Participant:
    spec = component.spec
    connected = {port for (name, port) in links if name == spec.name}
    for port in spec.inputs:
        if port not in component.inputs:
            raise SpinexoError(component.explain_missing(port, "input"), f"{spec.where}.inputs")
        if port in connected:
            raise SpinexoError(f"input {port} is connected and also given a constant value", f"{spec.where}.inputs")
    if component.description is not None:
        from spinexo.cosim.fmu import make_fmu_participant

        used = [port for port in component.inputs if port in connected or port in overridden or port in spec.inputs]
        idle = [port for port in component.inputs if port not in used]
        if idle:
            notes.append(f"{spec.name}: unconnected FMU inputs keep their start values: {', '.join(idle)}")
        return make_fmu_participant(spec.name, component.description, used, component.outputs,
                                    spec.parameters, spec.where, spec.locate)
    unfed = [port for port in component.inputs if port not in connected and port not in spec.inputs]
    if unfed:
        raise SpinexoError(f"inputs not connected: {', '.join(unfed)} (connect them or give constants with "
                           f"inputs = {{ \"{unfed[0]}\" = 0.0 }})", spec.where)
    if component.system is not None:
        from spinexo.cosim.pycontrol import ControlParticipant

        return ControlParticipant(spec.name, component.system, x0=spec.x0, feedthrough=spec.feedthrough,
                                  substeps=spec.substeps, params={}, where=spec.where, source=spec.source)
    return component.instance


def _hardware_link(diagram: Diagram, url: str, group: list[str], links, rates):
    """Replace ``group`` by ``spinexo.hil.make_link(url, inputs, outputs, control_step, **options)``."""
    group_rates = {rates[name] for name in group}
    if len(group_rates) != 1:
        raise SpinexoError(f"the hardware group's components run at different rates {sorted(group_rates)}; "
                           "the link needs one", str(diagram.path or "<diagram>"))
    rate = group_rates.pop()
    members = set(group)

    def boundary_names(pairs: list[tuple[str, str]]) -> dict[tuple[str, str], str]:
        by_port: dict[str, set[str]] = {}
        for component, port in pairs:
            by_port.setdefault(port, set()).add(component)
        return {(c, p): (p if len(by_port[p]) == 1 else f"{c}.{p}") for c, p in pairs}

    into = sorted({dst for dst, src in links.items() if dst[0] in members and src[0] not in members},
                  key=lambda key: (group.index(key[0]), key[1]))
    out_of = sorted({src for dst, src in links.items() if src[0] in members and dst[0] not in members},
                    key=lambda key: (group.index(key[0]), key[1]))
    input_names = boundary_names(into)
    output_names = boundary_names(out_of)
    # group inputs fed from outside by the same signal collapse into one link input
    link_inputs: list[str] = []
    fed_by: dict[str, tuple[str, str]] = {}
    for dst in into:
        name = input_names[dst]
        if name not in fed_by:
            fed_by[name] = links[dst]
            link_inputs.append(name)
    link_outputs = [output_names[src] for src in out_of]
    try:
        from spinexo.hil import make_link
    except ImportError as error:
        raise SpinexoError(f"hardware links are not available ({error})", "--hardware") from None
    participant = make_link(url, link_inputs, link_outputs, rate * diagram.experiment.step,
                            **diagram.hardware_options)
    participant.name = "hardware"
    new_links = {}
    for dst, src in links.items():
        if dst[0] in members:
            continue
        new_links[dst] = ("hardware", output_names[src]) if src[0] in members else src
    for name, src in fed_by.items():
        new_links[("hardware", name)] = src
    alias = {key: ("hardware", name) for key, name in output_names.items()}
    alias.update({key: ("hardware", name) for key, name in input_names.items()})
    return participant, alias, new_links, rate


def _override_inputs(diagram: Diagram, components, alias, links) -> dict[str, set[str]]:
    """Inputs that an override event feeds (so an FMU participant takes them even if unconnected)."""
    out: dict[str, set[str]] = {}
    for event in diagram.events:
        if event.kind != "override" or event.target.component not in components:
            continue
        component = components[event.target.component]
        try:
            names = event.target.scalars(component.inputs)
        except SpinexoError:
            continue
        out.setdefault(event.target.component, set()).update(names)
    return out


def _resolve(ref: PortRef, participants, components, alias, where: str) -> list[tuple[str, str, str, str]]:
    """(participant, port, direction, port as named in the diagram) for each scalar of ``ref``.

    A reference into the replaced hardware group follows the alias to the link's port; a
    group signal that is not on the boundary resolves to nothing.
    """
    by_name = {p.name: p for p in participants}
    if ref.component in by_name:
        p = by_name[ref.component]
        for direction, ports in (("output", p.outputs), ("input", p.inputs)):
            try:
                return [(p.name, port, direction, port) for port in ref.scalars(ports)]
            except SpinexoError:
                continue
        problems: list[str] = []
        component = components.get(ref.component)
        if component is not None:
            component.expand(ref, "output", problems)
        raise SpinexoError("; ".join(problems) or f"{ref} is not a port of {ref.component}", where)
    on_boundary = [port for component, port in alias if component == ref.component]
    try:
        names = ref.scalars(on_boundary)
    except SpinexoError:
        return []
    out = []
    for port in names:
        participant, link_port = alias[(ref.component, port)]
        direction = "output" if link_port in by_name[participant].outputs else "input"
        out.append((participant, link_port, direction, port))
    return out


def _record(diagram, participants, components, position, alias, notes, link):
    names, slots = [], []
    by_name = {p.name: i for i, p in enumerate(participants)}
    if diagram.record is None:
        reverse = {target: original for original, target in alias.items()}
        for p in participants:
            for port in p.outputs:
                original = reverse.get((p.name, port), (p.name, port))
                names.append(f"{original[0]}.{original[1]}")
                slots.append(position[(p.name, port)])
        return names, slots
    for i, ref in enumerate(diagram.record):
        where = f"{diagram.path.name if diagram.path else '<diagram>'}: record.signals[{i + 1}]"
        resolved = _resolve(ref, participants, components, alias, where)
        if not resolved:
            notes.append(f"not recorded with --hardware (inside the hardware group): {ref}")
            continue
        for participant, port, direction, original in resolved:
            names.append(f"{ref.component}.{original}")
            if direction == "output":
                slots.append(position[(participant, port)])
            else:
                p = by_name[participant]
                slots.append((p, participants[p].inputs.index(port)))
    if len(set(names)) != len(names):
        duplicated = sorted({n for n in names if names.count(n) > 1})
        raise SpinexoError(f"signals recorded twice: {', '.join(duplicated)}", "record.signals")
    return names, slots


def _events(diagram, participants, position, sources, alias, slot_names, slot_owners, initial, group):
    start, step = diagram.experiment.start, diagram.experiment.step
    by_name = {p.name: i for i, p in enumerate(participants)}
    overrides, changes = [], []

    def tick(moment: float) -> int:
        return round((moment - start) / step)

    for event in diagram.events:
        target = event.target
        if event.kind == "set":
            if target.component in group and target.component not in by_name:
                raise SpinexoError(f"cannot set a parameter of {target.component}: it is in the hardware group",
                                   event.where)
            p_index = by_name[target.component]
            _check_parameter(participants[p_index], target.port, event.where)
            changes.append(ParameterChange(tick(event.time), p_index, target.port, event.value,
                                           f"{target.component}.{target.port} = {event.value!r}"))
            continue
        resolved = _resolve(target, participants, {}, alias, event.where)
        if not resolved:
            raise SpinexoError(f"{target} is inside the hardware group; it cannot be overridden", event.where)
        values = event.value if isinstance(event.value, list) else [event.value] * len(resolved)
        if len(values) != len(resolved):
            raise SpinexoError(f"{len(values)} values for {len(resolved)} signals", event.where)
        targets = []
        for participant, port, direction, _ in resolved:
            p_index = by_name[participant]
            if direction == "input":
                targets.append((p_index, participants[p_index].inputs.index(port)))
            else:
                slot = position[(participant, port)]
                consumers = [(q, i) for q, index in enumerate(sources) for i, s in enumerate(index) if s == slot]
                if not consumers:
                    raise SpinexoError(f"{participant}.{port} feeds nothing; overriding it changes nothing",
                                       event.where)
                targets.extend(consumers)
        scalar_values = []
        for k, (participant, port, direction, _) in enumerate(resolved):
            slot = position.get((participant, port))
            count = 1 if direction == "input" else sum(int(np.count_nonzero(index == slot)) for index in sources)
            scalar_values.extend([float(values[k])] * count)
        slots = []
        for p_index, i in targets:
            slots.append(len(slot_names))
            slot_names.append(f"{participants[p_index].name}.{participants[p_index].inputs[i]} (override)")
            slot_owners.append(p_index)
            initial.append(0.0)  # holds the value only while the override is active
        overrides.append(Override(tick(event.time), tick(event.until) if event.until is not None else None,
                                  targets, slots, scalar_values, f"override {target} = {event.value!r}"))
    return overrides, changes


def _check_parameter(participant: Participant, name: str, where: str) -> None:
    description = getattr(participant, "description", None)
    if description is None or not hasattr(description, "is_tunable"):
        return
    if name not in description.variables:
        near = closest(name, description.parameters)
        raise SpinexoError(f"{participant.name} has no parameter {name}"
                           + (f" (closest: {', '.join(near)})" if near else ""), where)
    if not description.is_tunable(name):
        raise SpinexoError(f"{participant.name}.{name} is not tunable; it cannot change during a run", where)
