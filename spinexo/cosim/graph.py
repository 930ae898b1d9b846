"""The feedthrough graph: algebraic loops and the Gauss-Seidel evaluation order.

Nodes are output signals. An edge runs from output ``s`` to output ``o`` of participant ``p``
when ``s`` is connected to an input of ``p`` that ``o`` depends on directly (the participant's
``feedthrough()``: FMU ModelStructure, ``D != 0`` of a linear python-control system). A cycle
is an algebraic loop and is reported with the full path of signals. An acyclic graph is
sorted once into a *plan* per set of participants due at a tick: which participants to
re-evaluate (set inputs, get outputs) in which order so that every output at the communication
point is consistent with the inputs at the same point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spinexo.errors import SpinexoError


class AlgebraicLoopError(SpinexoError):
    """A cycle of direct feedthrough; ``path`` lists its signals in order."""

    def __init__(self, path: list[str]):
        self.path = path
        super().__init__("algebraic loop (direct feedthrough all the way round): " + " ".join(path))


@dataclass(frozen=True)
class Plan:
    """What the master does at a tick with these participants due (indices into participants)."""

    publish: tuple[int, ...]  # due participants whose outputs are fetched first
    evaluate: tuple[int, ...]  # then, in this order: set inputs, get outputs
    step: tuple[tuple[int, bool], ...]  # (participant, set inputs before do_step?)


class FeedthroughGraph:
    """Built from the wiring of a ``System`` (participants, offsets, sources)."""

    def __init__(self, participants, offsets, sources):
        self.participants = participants
        self.offsets = offsets
        self.sources = sources
        self.n_outputs = sum(len(p.outputs) for p in participants)
        self.owner = np.empty(self.n_outputs, dtype=np.intp)
        for p, participant in enumerate(participants):
            self.owner[offsets[p]: offsets[p] + len(participant.outputs)] = p
        # deps[slot] = [(input position, source slot)] for the inputs the output depends on directly
        self.deps: dict[int, list[tuple[int, int]]] = {}
        for p, participant in enumerate(participants):
            structure = participant.feedthrough()
            position = {name: i for i, name in enumerate(participant.inputs)}
            for k, output in enumerate(participant.outputs):
                inputs = sorted(position[name] for name in structure.get(output, ()) if name in position)
                if inputs:
                    self.deps[offsets[p] + k] = [(i, int(sources[p][i])) for i in inputs]
        self.check_loops()

    def slot_name(self, slot: int) -> str:
        p = int(self.owner[slot])
        return f"{self.participants[p].name}.{self.participants[p].outputs[slot - self.offsets[p]]}"

    def upstream(self, slot: int) -> list[int]:
        return [src for _, src in self.deps.get(slot, ()) if src < self.n_outputs]

    def check_loops(self) -> None:
        """Raise ``AlgebraicLoopError`` with the signal path of the first cycle found."""
        state = np.zeros(self.n_outputs, dtype=np.int8)  # 0 new, 1 on the stack, 2 done
        for root in range(self.n_outputs):
            if state[root]:
                continue
            stack = [(root, iter(self.upstream(root)))]
            state[root] = 1
            while stack:
                node, children = stack[-1]
                child = next(children, None)
                if child is None:
                    state[node] = 2
                    stack.pop()
                elif state[child] == 1:
                    nodes = [n for n, _ in stack]
                    cycle = nodes[nodes.index(child):][::-1]  # in signal-flow order
                    raise AlgebraicLoopError(self._describe(cycle))
                elif state[child] == 0:
                    state[child] = 1
                    stack.append((child, iter(self.upstream(child))))

    def _describe(self, cycle: list[int]) -> list[str]:
        """``a.y -> b.u => b.y -> a.u => a.y``: ``->`` a connection, ``=>`` feedthrough."""
        path = [self.slot_name(cycle[0])]
        for k in range(len(cycle)):
            src, dst = cycle[k], cycle[(k + 1) % len(cycle)]
            p = int(self.owner[dst])
            position = next(i for i, s in self.deps[dst] if s == src)
            path += ["->", f"{self.participants[p].name}.{self.participants[p].inputs[position]}",
                     "=>", self.slot_name(dst)]
        return path

    def plan(self, due: list[bool], algorithm: str) -> Plan:
        """The plan for one tick (see the module docstring); Jacobi evaluates nothing."""
        due_list = [p for p, flag in enumerate(due) if flag]
        if algorithm == "jacobi":
            return Plan(tuple(due_list), (), tuple((p, True) for p in due_list))
        nodes = [s for s in self.deps if due[int(self.owner[s])]]
        node_set = set(nodes)
        indegree = {s: 0 for s in nodes}
        children: dict[int, list[int]] = {s: [] for s in nodes}
        for s in nodes:
            for src in set(self.upstream(s)):
                if src in node_set:
                    indegree[s] += 1
                    children[src].append(s)
        ready = [s for s in nodes if indegree[s] == 0]
        evaluate: list[int] = []
        finalised: dict[int, int] = {}  # node -> index of the evaluation after which it is final
        while ready:
            # Finish what is ready of the participant being evaluated before moving on, so each
            # participant is evaluated once per tick unless a feedthrough chain makes it return.
            current = evaluate[-1] if evaluate else -1
            s = min(ready, key=lambda node: (int(self.owner[node]) != current, int(self.owner[node]), node))
            ready.remove(s)
            p = int(self.owner[s])
            if not evaluate or evaluate[-1] != p:
                evaluate.append(p)
            finalised[s] = len(evaluate) - 1
            for child in children[s]:
                indegree[child] -= 1
                if indegree[child] == 0:
                    ready.append(child)
        first = {}
        last = {}
        for e, p in enumerate(evaluate):
            first.setdefault(p, e)
            last[p] = e
        publish = []
        for p in due_list:
            if p in first:
                outputs = range(self.offsets[p], self.offsets[p] + len(self.participants[p].outputs))
                read_before = any(
                    int(src) in outputs for q in evaluate[: first[p]] for src in self.sources[q])
                if not read_before:
                    continue
            publish.append(p)
        step = []
        for p in due_list:
            ready_at = max((finalised.get(int(src), -1) for src in self.sources[p]), default=-1)
            step.append((p, not (p in last and last[p] > ready_at)))
        return Plan(tuple(publish), tuple(evaluate), tuple(step))

    def initialisation_order(self) -> list[int]:
        """Participants for one initialisation sweep: sources first, then the evaluation order."""
        full = self.plan([True] * len(self.participants), "gauss-seidel")
        rest = [p for p in range(len(self.participants)) if p not in full.evaluate]
        return rest + list(full.evaluate)
