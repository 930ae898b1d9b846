"""``reproduce(names, out_dir)``: run the paper's scenarios, write figures, metrics and report."""

from pathlib import Path

from spinexo.errors import SpinexoError
from spinexo.experiments.analysis import ScenarioReport
from spinexo.experiments.report import write_metrics, write_report
from spinexo.experiments.runs import run_variant
from spinexo.experiments.scenarios import SCENARIOS


def _slug(label: str) -> str:
    return label.replace(" ", "_")


def run_scenario(name: str, out_dir: Path, short: bool = False, progress=None) -> tuple[ScenarioReport, dict]:
    """Run every variant of one scenario into ``out_dir/NAME/LABEL`` and analyse them."""
    if name not in SCENARIOS:
        raise SpinexoError(f"unknown scenario {name!r} (known: {', '.join(SCENARIOS)}, all)", "reproduce")
    scenario = SCENARIOS[name]
    extra = scenario.short if short else ()
    runs, timing = {}, {}
    for variant in scenario.variants:
        run = run_variant(scenario.diagram, variant, extra, out_dir / name / _slug(variant.label),
                          progress=progress(f"{name}/{variant.label}") if progress else None)
        if run.result.status != "completed":
            raise SpinexoError(f"the run stopped: {run.result.reason} (results so far in "
                               f"{out_dir / name / _slug(variant.label)})", f"scenario {name}, {variant.label}")
        runs[variant.label] = run
        timing[variant.label] = {"wall_time_s": run.result.wall_time,
                                 "simulated_s": float(run.time[-1] - run.time[0]),
                                 "us_per_macro_step": run.result.time_per_step * 1e6}
    return scenario.analyse(runs, out_dir), timing


def reproduce(names: list[str], out_dir: Path, short: bool = False, progress=None) -> list[Path]:
    """Run the named scenarios ("all" for every one); returns the report and metrics paths."""
    selected = list(SCENARIOS) if names == ["all"] else names
    out_dir.mkdir(parents=True, exist_ok=True)
    reports, timing = [], {}
    for name in selected:
        report, timing[name] = run_scenario(name, out_dir, short, progress)
        reports.append(report)
    return [write_report(out_dir / "report.md", reports, timing),
            write_metrics(out_dir / "metrics.json", reports, timing)]
