"""The stepping loop: initialisation, Gauss-Seidel or Jacobi in integer ticks, events, faults.

Time is ``t_k = start + k * step`` for integer ticks ``k``; a participant with rate ``n`` steps
at ticks ``k % n == 0`` over ``n * step``, and its outputs become visible when the time reaches
the end of that step (sample and hold in between). At each tick:

1. scenario events due at this tick (parameter changes; input overrides start or end);
2. the due participants' outputs are fetched (*publish*);
3. Gauss-Seidel only: participants with direct feedthrough are re-evaluated in the order of the
   feedthrough graph (set inputs, get outputs), so that every output at ``t_k`` is consistent
   with the inputs at ``t_k``; Jacobi leaves outputs as they came from the step (a feedthrough
   path then lags one step, as in other fixed-step Jacobi masters);
4. the values are checked for NaN and recorded;
5. every due participant gets its inputs at ``t_k`` and steps to ``t_k + n * step``.

Gauss-Seidel here resolves the communication point sequentially and then steps all
participants from the same consistent inputs. The other reading of "Gauss-Seidel" (step one
participant, hand its *new* outputs to the next) feeds a sampled-data controller the
measurement of the end of the step as if it were the start, which breaks e.g. a
finite-difference velocity estimate; docs/cosim.md shows the example.
"""

from __future__ import annotations

import math
import time as clock

import numpy as np

from spinexo.cosim.build import System
from spinexo.cosim.graph import FeedthroughGraph
from spinexo.cosim.participant import StepError
from spinexo.errors import SpinexoError


class Fault(Exception):
    """Internal: a stop with a message (component, signal, time)."""

    def __init__(self, component: str | None, signal: str | None, time: float, reason: str):
        self.component, self.signal, self.time, self.reason = component, signal, time, reason
        super().__init__(reason)


class Outcome:
    """What ``simulate`` returns: the recorded rows and how the run ended."""

    def __init__(self, names, rows, status, reason, fault, ticks, wall_time, init_sweeps, loop_time):
        self.names = names
        self.rows = rows  # (n, 1 + len(names)) float64: time, then the recorded signals
        self.status = status
        self.reason = reason
        self.fault = fault  # dict(component, signal, time) or None
        self.ticks = ticks  # macro steps completed
        self.wall_time = wall_time
        self.init_sweeps = init_sweeps
        self.loop_time = loop_time  # s spent in the stepping loop (without setup and initialisation)


def simulate(system: System, progress=None, progress_every: int = 0) -> Outcome:
    """Run ``system`` from start to stop; always terminates every participant.

    ``progress(tick)`` is called every ``progress_every`` ticks if given. A ``StepError``, a NaN,
    any exception from a participant or Ctrl-C stops the run; the rows recorded so far are kept.
    """
    participants = system.participants
    graph = FeedthroughGraph(participants, system.offsets, system.sources)
    n_ticks = system.stop_tick
    for p, rate in enumerate(system.rates):
        if n_ticks % rate:
            raise SpinexoError(f"the run ({n_ticks} macro steps) is not a whole number of this "
                               f"component's steps (rate {rate})", f"component {participants[p].name}")
    values = system.values.copy()
    sources = [index.copy() for index in system.sources]
    record_every = system.record_every
    rows = np.full((n_ticks // record_every + 2, 1 + len(system.record_names)), np.nan)
    record_index = _record_index(system, sources)
    n_rows = 0
    status, reason, fault = "completed", "", None
    ticks_done = 0
    init_sweeps = 0
    started = clock.perf_counter()
    state = {"who": None}
    try:
        try:
            init_sweeps = initialise(system, graph, values, sources, state)
            state["loop_started"] = clock.perf_counter()
            n_rows, ticks_done = _loop(system, graph, values, sources, rows, record_index, state,
                                       progress, progress_every)
        except KeyboardInterrupt:
            raise Fault(None, None, state.get("time", system.start), "interrupted (Ctrl-C)")
        except StepError as error:
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:  # a participant refused a NaN: the NaN is the cause to report
                raise _nan_fault(system, int(bad[0]), values, error.time)
            raise Fault(error.component, error.signal, error.time, error.reason)
        except Fault:
            raise
        except SpinexoError as error:
            who = state["who"]
            raise Fault(participants[who].name if who is not None else None, None,
                        state.get("time", system.start), str(error))
        except Exception as error:
            who = state["who"]
            raise Fault(participants[who].name if who is not None else None, None,
                        state.get("time", system.start), f"{type(error).__name__}: {error}")
    except Fault as stop:
        status = "stopped"
        where = ", ".join(part for part in (
            f"component {stop.component}" if stop.component else "",
            f"signal {stop.signal}" if stop.signal else "") if part)
        reason = f"{stop.reason} at t = {stop.time:.6g} s" + (f" ({where})" if where else "")
        fault = {"component": stop.component, "signal": stop.signal, "time": stop.time, "reason": stop.reason}
        n_rows = state.get("rows", n_rows)
        ticks_done = state.get("tick", ticks_done)
    finally:
        state["loop_ended"] = clock.perf_counter()
        for participant in participants:
            try:
                participant.terminate()
            except Exception:  # terminate must not hide the run's own outcome
                pass
    ended = state["loop_ended"]
    loop = ended - state.get("loop_started", ended)
    return Outcome(system.record_names, rows[:n_rows].copy(), status, reason, fault, ticks_done,
                   clock.perf_counter() - started, init_sweeps, loop)


def _record_index(system: System, sources) -> np.ndarray:
    return np.array([s if isinstance(s, int) else int(sources[s[0]][s[1]]) for s in system.record_slots],
                    dtype=np.intp)


def initialise(system: System, graph: FeedthroughGraph, values, sources, state) -> int:
    """Set up every participant, then sweep (set inputs, get outputs) to consistent outputs."""
    participants = system.participants
    start = system.start
    state["time"] = start
    for p, participant in enumerate(participants):
        state["who"] = p
        participant.setup(start)
    order = graph.initialisation_order()
    sweeps = len(participants) + 2
    for sweep in range(1, sweeps + 1):
        before = values.copy()
        for p in order:
            state["who"] = p
            participant = participants[p]
            participant.set_inputs(values[sources[p]])
            a = system.offsets[p]
            values[a: a + len(participant.outputs)] = participant.get_outputs()
        if np.array_equal(before, values, equal_nan=True):
            break
    else:
        changing = [system.slot_names[s] for s in np.flatnonzero(before != values)]
        raise Fault(None, ", ".join(changing[:6]), start,
                    f"initialisation did not settle after {sweeps} sweeps")
    for p in order:
        state["who"] = p
        participants[p].set_inputs(values[sources[p]])
    for p, participant in enumerate(participants):
        state["who"] = p
        participant.exit_initialization()
    state["who"] = None
    return sweep


def _loop(system: System, graph: FeedthroughGraph, values, sources, rows, record_index, state,
          progress, progress_every):
    participants = system.participants
    n = len(participants)
    rates = system.rates
    step, start = system.step, system.start
    n_ticks = system.stop_tick
    record_every = system.record_every
    period = math.lcm(*rates) if rates else 1
    gets = [p.get_outputs for p in participants]
    sets = [p.set_inputs for p in participants]
    steps = [p.do_step for p in participants]
    lows = list(system.offsets)
    highs = [system.offsets[p] + len(participants[p].outputs) for p in range(n)]
    step_sizes = [rate * step for rate in rates]
    plans = []
    for phase in range(period):
        plan = graph.plan([phase % rate == 0 for rate in rates], system.algorithm)
        plans.append((
            [(gets[p], lows[p], highs[p]) for p in plan.publish],
            [(sets[p], sources[p], gets[p], lows[p], highs[p]) for p in plan.evaluate],
            [(sets[p] if need else None, sources[p], steps[p], step_sizes[p], p) for p, need in plan.step],
        ))
    final_plan = graph.plan([n_ticks % rate == 0 for rate in rates], system.algorithm)
    events = _schedule(system)
    next_event = min(events) if events else -1
    next_progress = progress_every if progress and progress_every else -1
    n_rows = 0
    dot = values.dot
    for tick in range(n_ticks + 1):
        t = start + tick * step
        state["tick"], state["time"], state["rows"] = tick, t, n_rows
        if tick == next_event:
            _apply_events(events.pop(tick), system, values, sources, record_index, state)
            next_event = min(events) if events else -1
        if tick == n_ticks:
            publish = [(gets[p], lows[p], highs[p]) for p in final_plan.publish]
            evaluate = [(sets[p], sources[p], gets[p], lows[p], highs[p]) for p in final_plan.evaluate]
            stepping = ()
        else:
            publish, evaluate, stepping = plans[tick % period]
        for get, low, high in publish:
            values[low:high] = get()
        for set_inputs, index, get, low, high in evaluate:
            set_inputs(values[index])
            values[low:high] = get()
        if tick % record_every == 0:
            row = rows[n_rows]
            row[0] = t
            row[1:] = values[record_index]
            n_rows += 1
            state["rows"] = n_rows
        total = dot(values)  # NaN or inf if any value is (or, harmlessly, on overflow)
        if total != total or total == math.inf:
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                if tick % record_every:
                    row = rows[n_rows]
                    row[0] = t
                    row[1:] = values[record_index]
                    state["rows"] = n_rows + 1
                raise _nan_fault(system, int(bad[0]), values, t)
        for set_inputs, index, do_step, size, p in stepping:
            state["who"] = p
            if set_inputs is not None:
                set_inputs(values[index])
            do_step(t, size)
        state["who"] = None
        if tick == next_progress:
            progress(tick)
            next_progress += progress_every
    state["tick"] = n_ticks
    return n_rows, n_ticks


def _nan_fault(system: System, slot: int, values, t: float) -> Fault:
    component = system.participants[system.slot_owners[slot]].name
    return Fault(component, system.slot_names[slot], t, f"{values[slot]} on a connection")


def _schedule(system: System) -> dict[int, list]:
    events: dict[int, list] = {}
    for change in system.changes:
        events.setdefault(change.tick, []).append(("set", change))
    for override in system.overrides:
        events.setdefault(override.tick, []).append(("start", override))
        if override.until_tick is not None:
            events.setdefault(override.until_tick, []).append(("end", override))
    return events


def _apply_events(items, system: System, values, sources, record_index, state) -> None:
    for action, event in sorted(items, key=lambda item: item[0] != "end"):
        if action == "set":
            state["who"] = event.participant
            system.participants[event.participant].set_parameter(event.name, event.value)
        elif action == "start":
            for (p, i), slot, value in zip(event.targets, event.slots, event.values):
                values[slot] = value
                sources[p][i] = slot
        else:
            for (p, i), slot in zip(event.targets, event.slots):
                sources[p][i] = system.sources[p][i]
                values[slot] = 0.0
    record_index[:] = _record_index(system, sources)
    state["who"] = None
