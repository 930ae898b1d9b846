"""``run_diagram(diagram, options) -> RunResult``: build, simulate, record and write files."""

from __future__ import annotations

import datetime
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spinexo.cosim.build import build_system
from spinexo.cosim.diagram import Diagram
from spinexo.cosim.master import simulate
from spinexo.cosim.results import package_versions, structured, write_csv, write_json, write_mat


@dataclass(frozen=True)
class RunOptions:
    """How to run a diagram; every field has a neutral default."""

    out_dir: Path | None = None  # write results.csv / results.mat / run.json here
    algorithm: str | None = None  # "gauss-seidel" | "jacobi"; None: the diagram's
    hardware: str | None = None  # udp://HOST:PORT replaces the diagram's hardware group
    overrides: tuple[str, ...] = ()  # the --set strings already applied (for the JSON)
    progress: object = None  # progress(tick, total) called now and then
    formats: tuple[str, ...] = ("csv", "mat", "json")


@dataclass
class RunResult:
    signals: np.ndarray  # structured: "time" and one float64 field per recorded signal
    status: str  # "completed" | "stopped"
    reason: str  # empty when completed
    files: dict[str, Path] = field(default_factory=dict)
    fault: dict | None = None  # component, signal, time, reason
    notes: list[str] = field(default_factory=list)
    metadata: dict = field(default_factory=dict)
    ticks: int = 0  # macro steps done
    wall_time: float = 0.0  # s, everything from setup to terminate
    loop_time: float = 0.0  # s, the stepping loop alone

    @property
    def time_per_step(self) -> float:
        """Seconds per macro step in the stepping loop."""
        return self.loop_time / self.ticks if self.ticks else float("nan")


def run_diagram(diagram: Diagram, options: RunOptions = RunOptions()) -> RunResult:
    """Run ``diagram``; on a fault the run stops and what was recorded is kept and written."""
    system = build_system(diagram, hardware=options.hardware, algorithm=options.algorithm)
    total = system.stop_tick
    progress = None
    every = 0
    if options.progress is not None:
        every = max(1000, total // 200)  # short runs show no progress

        def progress(tick):
            options.progress(tick, total)

    outcome = simulate(system, progress=progress, progress_every=every)
    signals = structured(outcome.names, outcome.rows)
    metadata = {
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "diagram": {"name": diagram.name, "path": str(diagram.path) if diagram.path else None,
                    "content": diagram.raw},
        "overrides": list(options.overrides),
        "algorithm": system.algorithm,
        "hardware": options.hardware,
        "experiment": {"start": system.start, "stop": diagram.experiment.stop, "step": system.step,
                       "output_interval": diagram.experiment.output_interval},
        "seeds": _seeds(diagram, system.component_specs),
        "participants": {p.name: {**p.metadata(), "rate": rate, "inputs": p.inputs, "outputs": p.outputs}
                         for p, rate in zip(system.participants, system.rates)},
        "status": outcome.status,
        "reason": outcome.reason,
        "fault": outcome.fault,
        "macro_steps": outcome.ticks,
        "initialisation_sweeps": outcome.init_sweeps,
        "wall_time_s": outcome.wall_time,
        "loop_time_s": outcome.loop_time,
        "notes": system.notes,
        "versions": package_versions(),
    }
    result = RunResult(signals, outcome.status, outcome.reason, fault=outcome.fault, notes=system.notes,
                       metadata=metadata, ticks=outcome.ticks, wall_time=outcome.wall_time,
                       loop_time=outcome.loop_time)
    if options.out_dir is not None:
        out = Path(options.out_dir)
        out.mkdir(parents=True, exist_ok=True)
        if "csv" in options.formats:
            result.files["csv"] = write_csv(out / "results.csv", signals)
        if "mat" in options.formats:
            result.files["mat"] = write_mat(out / "results.mat", signals)
        if "json" in options.formats:
            metadata["files"] = {kind: path.name for kind, path in result.files.items()} | {"json": "run.json"}
            result.files["json"] = write_json(out / "run.json", metadata)
    return result


def _seeds(diagram: Diagram, specs: dict) -> dict:
    """Every seed the run used: the experiment's and each component's (given or passed on)."""
    seeds = {"experiment": diagram.experiment.seed}
    for name, spec in specs.items():
        for key, value in spec.parameters.items():
            if "seed" in key.lower():
                seeds[f"{name}.{key}"] = value
    return seeds
