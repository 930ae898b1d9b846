"""Benchmark of the main job, `spinexo reproduce all` (issue 6 target: every scenario at least
10x faster than real time on this 2-core machine).

Run: .venv/bin/python bench/bench_reproduce.py [--runs 3]   (appends to bench/RESULTS.md)

Per scenario and variant: wall time, simulated time, real-time factor and the loop's time per
macro step, medians over the runs. The peer, measured in the same process, is the plant FMU
alone stepped by the same master for the same macro step: the ratio says how many "plant steps"
one closed-loop step costs.
"""

from results_file import append, heading  # bench/results_file.py

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from spinexo.cosim.diagram import diagram_from_dict
from spinexo.cosim.run import RunOptions, run_diagram
from spinexo.experiments.reproduce import run_scenario
from spinexo.experiments.scenarios import SCENARIOS

PLANT_ALONE = {
    "experiment": {"stop": 5.0, "step": 0.001},
    "components": {"plant": {"kind": "fmu", "fmu": "builtin:sgp_plant",
                             "inputs": {f"duty[{i}]": 0.05 for i in range(1, 7)}}},
}


def plant_alone_us() -> float:
    result = run_diagram(diagram_from_dict(PLANT_ALONE), RunOptions())
    return result.time_per_step * 1e6


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    samples: dict[tuple[str, str], list[dict]] = {}
    totals = []
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(args.runs):
            start = time.perf_counter()
            for name in SCENARIOS:
                _, timing = run_scenario(name, Path(folder))
                for label, figures in timing.items():
                    samples.setdefault((name, label), []).append(figures)
            totals.append(time.perf_counter() - start)
    peer = statistics.median(plant_alone_us() for _ in range(3))
    lines = [heading("Reproduction (spinexo reproduce all)", f"median of {args.runs} runs"), "",
             f"Whole job (simulation, figures, report): {statistics.median(totals):.1f} s wall.", "",
             "| scenario | variant | simulated s | wall s | x real time | us per macro step | "
             "ratio to the plant FMU alone |", "|---|---|---|---|---|---|---|"]
    for (name, label), runs in samples.items():
        wall = statistics.median(r["wall_time_s"] for r in runs)
        step = statistics.median(r["us_per_macro_step"] for r in runs)
        simulated = runs[0]["simulated_s"]
        lines.append(f"| {name} | {label} | {simulated:.1f} | {wall:.2f} | {simulated / wall:.1f} | "
                     f"{step:.0f} | {step / peer:.1f} |")
    lines.append(f"| peer | plant FMU alone, same master | 5.0 | - | - | {peer:.1f} | 1.0 |")
    append("\n".join(lines))


if __name__ == "__main__":
    main()
