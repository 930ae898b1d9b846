"""A diagram's simulated hardware group (e.g. plant + torso + sensors FMUs) as one participant.

The emulator serves it behind the protocol. ``hardware_factory(diagram)`` takes the components
with ``group = "hardware"`` (``[hardware] group`` names another) and the connections among
them, with their parameters and the experiment's step and seed, and builds them with the
master's own blocks: ``spinexo.cosim.build.build_system`` on that sub-diagram (FMU
participants, parameters, wiring), the master's initialisation and the Gauss-Seidel plan of
``spinexo.cosim.graph.FeedthroughGraph``. After every step the group publishes and
re-evaluates its members exactly as the master does at a communication point, and all members
step from the same consistent inputs, so a lock-step run through the emulator repeats the
in-process run of the same diagram bit for bit.

The boundary is the one ``spinexo run --hardware`` cuts (``spinexo.cosim.build``): the group's
inputs fed from outside must be ``duty[1..6]`` (what a command carries); its outputs read from
outside keep the master's link names (the port, or ``component.port`` when two members share
it). The cRIO's fixed channels ``q_meas[1..6]`` / ``f_meas[1..6]`` are the group outputs of
those names, else the ones the diagram feeds into inputs of those names (the controller's);
``f_meas`` reads 0 if nothing in the group provides it (no FSRs, e.g. free-space runs).
Every member output is also offered as ``component.port`` (and as the bare port when only one
member has it) for auxiliary channels.
"""

from __future__ import annotations

import dataclasses
from collections import Counter
from dataclasses import dataclass

import numpy as np

from spinexo.cosim import Participant
from spinexo.cosim.diagram import Connection, Diagram, diagram_from_dict
from spinexo.cosim.signals import PortRef
from spinexo.errors import SpinexoError

DUTIES = [f"duty[{i}]" for i in range(1, 7)]
POTENTIOMETERS = [f"q_meas[{i}]" for i in range(1, 7)]
FSRS = [f"f_meas[{i}]" for i in range(1, 7)]

# Without a diagram: the three builtin FMUs with their defaults, wired as in the lab.
DEFAULT_HARDWARE = {
    "name": "default-hardware",
    "experiment": {"stop": 1.0, "step": "1 ms"},
    "components": {name: {"kind": "fmu", "fmu": f"builtin:{name}", "group": "hardware"}
                   for name in ("sgp_plant", "torso", "sensors")},
    "connections": {
        "sgp_plant.f_ext[1:6]": "torso.f_ext[1:6]",
        "torso.x[1:6]": "sgp_plant.x[1:6]",
        "torso.v[1:6]": "sgp_plant.v[1:6]",
        "sensors.q[1:6]": "sgp_plant.q[1:6]",
        "sensors.f_pad[1:6]": "torso.f_pad[1:6]",
    },
}


@dataclass(frozen=True)
class GroupSpec:
    """What ``hardware_spec`` finds: the sub-diagram and the group's boundary."""

    diagram: Diagram                            # the members and the connections among them
    step: float | None                          # the group's step; None: any the host asks
    outputs: dict[str, tuple[str, str] | None]  # offered name -> (member, port); None reads 0
    duties: dict[str, list[tuple[str, str]]]    # duty[i] -> the member inputs it drives
    notes: tuple[str, ...] = ()


def _ports(diagram: Diagram, members: list[str]) -> dict[str, tuple[list[str], list[str]]]:
    from spinexo.cosim.fmu import FmuDescription, resolve_fmu_path

    ports = {}
    for name in members:
        spec = diagram.components[name]
        if spec.kind != "fmu":
            raise SpinexoError(f"the emulator serves FMUs; {name} is a {spec.kind!r} component",
                               f"{spec.where}.kind")
        description = FmuDescription(resolve_fmu_path(spec.source, diagram.base_dir,
                                                      spec.locate("fmu")), spec.locate("fmu"))
        ports[name] = (description.inputs, description.outputs)
    return ports


def _outside_names(ref: PortRef, count: int) -> list[str]:
    """Scalar names of a reference to a component outside the group (its ports unknown here)."""
    if ref.first is not None:
        return [f"{ref.port}[{i}]" for i in range(ref.first, ref.last + 1)]
    return [ref.port] if count == 1 else [f"{ref.port}[{i}]" for i in range(1, count + 1)]


def hardware_spec(diagram: Diagram, fixed_step: bool = True) -> GroupSpec:
    """The hardware group of ``diagram`` (see the module docstring); raises ``SpinexoError``."""
    where = str(diagram.path or "<diagram>")
    members = [name for name, spec in diagram.components.items()
               if spec.group == diagram.hardware_group]
    if not members:
        raise SpinexoError(f"no components with group = \"{diagram.hardware_group}\" to serve",
                           where)
    ports = _ports(diagram, members)
    inner: list[Connection] = []
    fed_inside: set[tuple[str, str]] = set()
    fed_from_outside: list[tuple[str, str]] = []
    read_outside: list[tuple[str, tuple[str, str]]] = []   # (outside input, member output)
    for connection in diagram.connections:
        dst, src = connection.destination, connection.source
        if dst.component in ports and src.component in ports:
            inner.append(connection)
            fed_inside.update((dst.component, n) for n in dst.scalars(ports[dst.component][0]))
        elif dst.component in ports:
            fed_from_outside.extend((dst.component, n) for n in dst.scalars(ports[dst.component][0]))
        elif src.component in ports:
            sources = src.scalars(ports[src.component][1])
            read_outside.extend(zip(_outside_names(dst, len(sources)),
                                    ((src.component, n) for n in sources)))
    alone = len(members) == len(diagram.components)
    if alone:   # nothing outside: the members' free duty inputs take the commands
        fed_from_outside = [(m, d) for m in members for d in DUTIES
                            if d in ports[m][0] and (m, d) not in fed_inside]
    others = sorted({f"{m}.{port}" for m, port in fed_from_outside if port not in DUTIES})
    if others:
        raise SpinexoError(f"the rest of the diagram feeds {', '.join(others)}; a command "
                           f"carries only {DUTIES[0]}..{DUTIES[-1]}", where)
    duties = {d: [(m, port) for m, port in fed_from_outside if port == d] for d in DUTIES}
    if not any(duties.values()):
        raise SpinexoError("no input duty[1..6] of the hardware group is fed from outside", where)

    outputs = _offered(members, ports, read_outside)
    notes = []
    if any(outputs[name] is None for name in POTENTIOMETERS):
        raise SpinexoError("the hardware group has no potentiometer signals: no output "
                           "q_meas[i], and nothing outside reads one as q_meas[i]", where)
    if any(outputs[name] is None for name in FSRS):
        notes.append("f_meas[1..6] read 0: nothing in the hardware group provides them")

    rates = {diagram.components[m].rate or 1 for m in members}
    if len(rates) != 1:
        raise SpinexoError(f"the hardware group's components run at different rates "
                           f"{sorted(rates)}; the link needs one", where)
    constants = {m: {port: 0.0 for d in DUTIES for mm, port in duties[d] if mm == m}
                 for m in members}
    components = {m: dataclasses.replace(diagram.components[m],
                                         inputs={**diagram.components[m].inputs, **constants[m]})
                  for m in members}
    sub = dataclasses.replace(diagram, components=components, connections=inner, record=None,
                              events=[])
    step = rates.pop() * diagram.experiment.step if fixed_step else None
    return GroupSpec(sub, step, outputs, duties, tuple(notes))


def _offered(members, ports, read_outside) -> dict[str, tuple[str, str] | None]:
    """Offered output name -> member output, in the order of precedence of the module doc."""
    boundary = list(dict.fromkeys(source for _, source in read_outside))
    shared = Counter(port for _, port in boundary)
    link_names = {(port if shared[port] == 1 else f"{m}.{port}"): (m, port) for m, port in boundary}
    everywhere = Counter(port for m in members for port in ports[m][1])
    outputs: dict[str, tuple[str, str] | None] = {}
    for name in POTENTIOMETERS + FSRS:
        fed = [source for into, source in read_outside if into == name]
        own = [(m, name) for m in members if name in ports[m][1]]
        outputs[name] = (link_names.get(name) or (fed[0] if fed else None)
                         or (own[0] if len(own) == 1 else None))
    for name, source in link_names.items():
        outputs.setdefault(name, source)
    for m in members:
        for port in ports[m][1]:
            outputs.setdefault(f"{m}.{port}", (m, port))
            if everywhere[port] == 1:
                outputs.setdefault(port, (m, port))
    return outputs


class GroupParticipant(Participant):
    """``duty[1..6]`` in, the offered outputs out; steps the members as the master does."""

    def __init__(self, spec: GroupSpec, name: str = "hardware"):
        from spinexo.cosim.build import build_system
        from spinexo.cosim.graph import FeedthroughGraph

        self.name = name
        self.spec = spec
        self.system = build_system(spec.diagram)
        members = self.system.participants
        self.inputs = list(DUTIES)
        self.outputs = list(spec.outputs)
        position = {(p.name, port): self.system.offsets[k] + i
                    for k, p in enumerate(members) for i, port in enumerate(p.outputs)}
        self._values = np.append(self.system.values, 0.0)   # the last slot reads 0
        zero = len(self._values) - 1
        self._output_index = np.array([position[source] if source else zero
                                       for source in spec.outputs.values()], dtype=np.intp)
        index = {p.name: k for k, p in enumerate(members)}
        targets = [(i, index[m], port) for i, d in enumerate(DUTIES) for m, port in spec.duties[d]]
        self._duty_pick = np.array([i for i, _, _ in targets], dtype=np.intp)
        self._duty_slots = np.array([self.system.sources[k][members[k].inputs.index(port)]
                                     for _, k, port in targets], dtype=np.intp)
        self._duty = np.zeros(6)
        self._graph = FeedthroughGraph(members, self.system.offsets, self.system.sources)
        plan = self._graph.plan([True] * len(members), self.system.algorithm)
        self._publish = [self._member(k) for k in plan.publish]
        self._evaluate = [self._member(k) for k in plan.evaluate]
        self._members = [self._member(k) for k in range(len(members))]

    def _member(self, k: int):
        p = self.system.participants[k]
        low = self.system.offsets[k]
        return p, self.system.sources[k], low, low + len(p.outputs)

    def feedthrough(self) -> dict[str, set[str]]:
        """None: a command's duties act through the step (the hardware boundary of the link)."""
        return {output: set() for output in self.outputs}

    def setup(self, start_time: float) -> None:
        """Set up and initialise the members as the master does (its sweeps to a fixed point)."""
        from spinexo.cosim.master import initialise

        system = dataclasses.replace(self.system, start=float(start_time))
        initialise(system, self._graph, self._values, self.system.sources, {})

    def set_inputs(self, values: np.ndarray) -> None:
        self._duty = np.asarray(values, dtype=np.float64)

    def exit_initialization(self) -> None:
        """The members left initialisation in ``setup``; resolve the outputs at the start."""
        self._resolve()

    def _resolve(self) -> None:
        values = self._values
        for p, _, low, high in self._publish:
            values[low:high] = p.get_outputs()
        for p, sources, low, high in self._evaluate:
            p.set_inputs(values[sources])
            values[low:high] = p.get_outputs()

    def get_outputs(self) -> np.ndarray:
        return self._values[self._output_index]

    def do_step(self, time: float, step: float) -> None:
        values = self._values
        values[self._duty_slots] = self._duty[self._duty_pick]
        for p, sources, _, _ in self._members:
            p.set_inputs(values[sources])
            p.do_step(time, step)
        self._resolve()

    def terminate(self) -> None:
        for p in self.system.participants:
            try:
                p.terminate()
            except Exception:   # noqa: BLE001 -- terminate every member, whatever one does
                pass

    def metadata(self) -> dict:
        return {"type": type(self).__name__, "diagram": self.spec.diagram.name,
                "members": {p.name: p.metadata() for p in self.system.participants}}


def hardware_factory(diagram: Diagram | None = None):
    """``(make, spec)``: ``make()`` builds a fresh group of ``diagram``'s hardware (or of the
    three builtin FMUs with their defaults, any step); the first build checks everything."""
    if diagram is None:
        spec = hardware_spec(diagram_from_dict(DEFAULT_HARDWARE), fixed_step=False)
    else:
        spec = hardware_spec(diagram)
    first = [GroupParticipant(spec)]

    def make() -> GroupParticipant:
        return first.pop() if first else GroupParticipant(spec)

    return make, spec
