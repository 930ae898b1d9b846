"""Benchmark of one controller step (issue 5 target: <= 150 us median).

Run: .venv/bin/python bench/bench_controllers.py   (appends to bench/RESULTS.md)

A step is output(t, x, u) then dynamics(t, x, u) at the same instant, as the master calls them,
along inputs recorded from a closed loop (so every step sees a new state and reading). Per
controller: the compiled evaluator (spinexo.controllers.fast), python-control's own
InterconnectedSystem evaluation of the same system (the peer), and the blocks called directly
with their inputs already gathered (the floor: what the blocks themselves cost).
"""

from results_file import append, heading  # bench/results_file.py

import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from spinexo.controllers import CONTROLLERS, make_controller  # noqa: E402
from spinexo.controllers.fast import compile  # noqa: E402
from spinexo.model import SGP  # noqa: E402
from tests.controllers.closed_loop import simulate  # noqa: E402

MOVE = {"delta_x_mm_deg": [10, -10, 5, 1, -1, 3], "t_f": 1.0}


def recorded_steps(fast, sgp, steps):
    """(t, x, u) of a closed-loop run."""
    run = simulate(fast, sgp, steps * fast.dt, push=lambda t: np.full(6, 1.0))
    x = np.zeros(fast.nstates)
    samples = []
    for k, t in enumerate(run.time):
        u = np.concatenate((sgp.leg_lengths(run.state[k, :6]), np.full(6, 1.0)))
        samples.append((t, x, u))
        fast.output(t, x, u)
        x = fast.dynamics(t, x, u)
    return samples


def per_step_us(system, samples, repeats):
    medians = []
    for _ in range(repeats):
        start = time.perf_counter()
        for t, x, u in samples:
            system.output(t, x, u)
            system.dynamics(t, x, u)
        medians.append((time.perf_counter() - start) / len(samples) * 1e6)
    return statistics.median(medians)


def direct_us(fast, samples, repeats):
    """The blocks alone: each block's output and update on pre-gathered inputs."""
    calls = []
    for t, x, u in samples:
        sub_inputs, _, _ = fast._signals(t, x, u, None)
        for step in fast._order:
            calls.append((step.block, t, x[step.states].copy(), sub_inputs[step.inputs].copy()))
    medians = []
    for _ in range(repeats):
        start = time.perf_counter()
        for block, t, x, u in calls:
            block.outfcn(t, x, u, {})
            if block.nstates:
                block.updfcn(t, x, u, {})
        medians.append((time.perf_counter() - start) / len(samples) * 1e6)
    return statistics.median(medians)


def main():
    sgp = SGP.default()
    rows = []
    for name in CONTROLLERS:
        system = make_controller(name, trajectory=MOVE)
        fast = compile(system)
        samples = recorded_steps(fast, sgp, 1000)
        compiled = per_step_us(compile(system), samples, 7)
        peer = per_step_us(system, samples[:100], 3)
        floor = direct_us(fast, samples, 7)
        rows.append((name, compiled, floor, peer))
    lines = [heading("Controllers", "one step = output + dynamics; median of 7 x 1000 steps, "
                     "python-control 3 x 100"), "",
             "| controller | compiled us | blocks alone us | python-control interconnect us "
             "| target us | compiled / python-control |", "|---|---|---|---|---|---|"]
    for name, compiled, floor, peer in rows:
        lines.append(f"| {name} | {compiled:.1f} | {floor:.1f} | {peer:.1f} | 150 | "
                     f"{compiled / peer:.3f} |")
    append("\n".join(lines))


if __name__ == "__main__":
    main()
