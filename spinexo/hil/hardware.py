"""The simulated hardware group (plant + torso + sensors FMUs) as one participant.

The emulator runs it behind the protocol. Members are wired by signal name (an input takes the
member output of the same name; ``duty[1..6]`` come from outside) and stepped the way the
master steps them in-process with Gauss-Seidel (``spinexo.cosim.master``): after every step
all outputs are fetched, then the members with direct feedthrough are re-evaluated in order
(set inputs, get outputs), then all members step from the same consistent inputs. So a
lock-step run through the emulator repeats the in-process run of the same FMUs.
"""

from __future__ import annotations

import numpy as np

from spinexo.cosim import Participant
from spinexo.errors import SpinexoError

DUTIES = [f"duty[{i}]" for i in range(1, 7)]
MEMBERS = ("sgp_plant", "torso", "sensors")


class HardwareGroup(Participant):
    """``members`` in evaluation order; their outputs, by plain name, are the group's."""

    def __init__(self, members: list[Participant], name: str = "hardware"):
        self.name = name
        self.members = members
        self.inputs = list(DUTIES)
        self.outputs = [port for member in members for port in member.outputs]
        if len(set(self.outputs)) != len(self.outputs):
            raise SpinexoError("two members share an output name", f"component {name}")
        slot = {port: i for i, port in enumerate(self.outputs)}
        external = {port: len(self.outputs) + i for i, port in enumerate(DUTIES)}
        self._sources = []
        for member in members:
            missing = [port for port in member.inputs if port not in slot and port not in external]
            if missing:
                raise SpinexoError(f"inputs {missing} of {member.name} have no source in the group",
                                   f"component {name}")
            self._sources.append(np.array([slot.get(port, external.get(port))
                                           for port in member.inputs], dtype=np.intp))
        self._offsets = np.cumsum([0] + [len(m.outputs) for m in members])
        self._values = np.zeros(len(self.outputs) + 6)
        self._direct = [k for k, m in enumerate(members) if any(m.feedthrough().values())]

    def feedthrough(self) -> dict[str, set[str]]:
        """None: the plant integrates the duties (the hardware boundary has no feedthrough)."""
        return {output: set() for output in self.outputs}

    def _publish(self, k: int) -> None:
        self._values[self._offsets[k]:self._offsets[k + 1]] = self.members[k].get_outputs()

    def _resolve(self) -> None:
        for k in range(len(self.members)):
            self._publish(k)
        for k in self._direct:
            self.members[k].set_inputs(self._values[self._sources[k]])
            self._publish(k)

    def setup(self, start_time: float) -> None:
        for member in self.members:
            member.setup(start_time)
        for _ in range(2):          # init: iterate to consistent outputs, as the master does
            for k, member in enumerate(self.members):
                member.set_inputs(self._values[self._sources[k]])
                self._publish(k)

    def set_inputs(self, values: np.ndarray) -> None:
        self._values[len(self.outputs):] = values

    def exit_initialization(self) -> None:
        for member in self.members:
            member.exit_initialization()
        self._resolve()

    def get_outputs(self) -> np.ndarray:
        return self._values[:len(self.outputs)].copy()

    def do_step(self, time: float, step: float) -> None:
        for k, member in enumerate(self.members):
            member.set_inputs(self._values[self._sources[k]])
        for member in self.members:
            member.do_step(time, step)
        self._resolve()

    def terminate(self) -> None:
        for member in self.members:
            member.terminate()

    def metadata(self) -> dict:
        return {"type": type(self).__name__, "members": [m.metadata() for m in self.members]}


def fmu_hardware_factory(parameters: dict[str, dict] | None = None):
    """A callable making a fresh ``HardwareGroup`` of the builtin FMUs (``MEMBERS``)."""
    from spinexo.cosim.fmu import FmuDescription, make_fmu_participant
    from spinexo.fmus import available, fmu_path

    missing = [name for name in MEMBERS if name not in available()]
    if missing:
        raise SpinexoError(f"FMUs {missing} are not available yet; use --hardware standin",
                           "crio-emulator --hardware fmus")
    parameters = parameters or {}
    descriptions = {name: FmuDescription(fmu_path(name), f"builtin:{name}") for name in MEMBERS}
    outputs = {port for d in descriptions.values() for port in d.outputs}

    def make() -> HardwareGroup:
        members = []
        for name, description in descriptions.items():
            inputs = [port for port in description.inputs if port in outputs or port in DUTIES]
            members.append(make_fmu_participant(name, description, inputs, description.outputs,
                                                parameters.get(name, {}), f"builtin:{name}"))
        return HardwareGroup(members)

    return make
