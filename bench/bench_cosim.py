"""Benchmark of the co-simulation master (issue 4 target: at most 5 us per FMU per macro step,
faster than both peers).

Run: .venv/bin/python bench/bench_cosim.py   (appends to bench/RESULTS.md)
The system: test_oscillator -> test_gain -> test_gain, fed back into the oscillator, at 1 kHz
over 10^5 macro steps, recording four signals at every step to memory. The oscillator takes
one RK4 substep per macro step so the FMUs themselves cost little and the figures show the
masters. Peers on the same FMUs, in the same process: libcosim (libcosimpy, from the SSP file
our exporter writes, with a time-series observer on the same four signals) and fmpy.ssp's
simulate_ssp (a pure-Python master; run over 10^4 steps because it is slow, reported per step).
"""

from results_file import append, heading  # bench/results_file.py

import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from spinexo.cosim.diagram import diagram_from_dict  # noqa: E402
from spinexo.cosim.run import RunOptions, run_diagram  # noqa: E402
from spinexo.cosim.ssp import export_ssp  # noqa: E402

STEP = 1e-3
STEPS = 100_000
FMPY_STEPS = 10_000
REPEATS = 5
FMUS = 3
SIGNALS = [("osc", "x"), ("osc", "v"), ("g1", "y"), ("g2", "y")]


def diagram(algorithm: str, steps: int):
    return diagram_from_dict({
        "name": "bench_chain",
        "experiment": {"stop": steps * STEP, "step": STEP, "algorithm": algorithm},
        "components": {
            "osc": {"kind": "fmu", "fmu": "builtin:test_oscillator",
                    "parameters": {"x0": 0.1, "internal_step": STEP}},
            "g1": {"kind": "fmu", "fmu": "builtin:test_gain", "parameters": {"k": 2.0}},
            "g2": {"kind": "fmu", "fmu": "builtin:test_gain", "parameters": {"k": -0.5}},
        },
        "connections": {"g1.u": "osc.x", "g2.u": "g1.y", "osc.u": "g2.y"},
        "record": {"signals": [f"{c}.{s}" for c, s in SIGNALS]},
    })


def ours(algorithm: str) -> float:
    result = run_diagram(diagram(algorithm, STEPS), RunOptions())
    assert result.status == "completed" and len(result.signals) == STEPS + 1
    return result.loop_time / STEPS


def libcosim(ssp: Path) -> float:
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(str(ssp))
    observer = CosimObserver.create_time_series(buffer_size=STEPS + 10)
    execution.add_observer(observer)
    slaves = {info.name.decode(): info.index for info in execution.slave_infos()}
    for component, signal in SIGNALS:
        index = slaves[component]
        reference = next(v.reference for v in execution.slave_variables(index) if v.name.decode() == signal)
        observer.start_time_series(index, reference, CosimVariableType.REAL)
    execution.step(1)  # initialisation happens on the first step: leave it out of the timing
    start = time.perf_counter()
    execution.step(STEPS - 1)
    return (time.perf_counter() - start) / (STEPS - 1)


def fmpy_ssp(ssp: Path) -> float:
    from fmpy.ssp.simulation import simulate_ssp

    start = time.perf_counter()
    rows = simulate_ssp(str(ssp), stop_time=FMPY_STEPS * STEP, step_size=STEP)
    elapsed = time.perf_counter() - start  # includes its set-up (about 0.1 s, small beside 10^4 steps)
    return elapsed / len(rows)


def median_us(function, *args) -> float:
    return statistics.median(function(*args) for _ in range(REPEATS)) * 1e6


def main() -> None:
    with tempfile.TemporaryDirectory() as folder:
        ssp = Path(folder) / "bench_chain.ssp"
        export_ssp(diagram("jacobi", STEPS), ssp)
        figures = [
            ("spinexo, Jacobi", median_us(ours, "jacobi")),
            ("spinexo, Gauss-Seidel", median_us(ours, "gauss-seidel")),
            ("peer: libcosim 0.0.6 (C++, fixed-step Jacobi)", median_us(libcosim, ssp)),
            ("peer: fmpy.ssp simulate_ssp (Python)", median_us(fmpy_ssp, ssp)),
        ]
    libcosim_us = figures[2][1]
    fmpy_us = figures[3][1]
    lines = [
        heading("Co-simulation master", f"median of {REPEATS} runs"),
        "",
        f"Three FMUs (oscillator -> gain -> gain, closed loop) at 1 kHz, {STEPS} macro steps "
        f"(fmpy.ssp: {FMPY_STEPS}), four signals recorded to memory at every step.",
        "",
        "| master | us per macro step | us per FMU per step | target | ratio to libcosim | ratio to fmpy.ssp |",
        "|---|---|---|---|---|---|",
    ]
    for label, us in figures:
        target = "<= 5" if label.startswith("spinexo") else "-"
        lines.append(f"| {label} | {us:.2f} | {us / FMUS:.2f} | {target} | {us / libcosim_us:.2f} | "
                     f"{us / fmpy_us:.3f} |")
    append("\n".join(lines))


if __name__ == "__main__":
    main()
