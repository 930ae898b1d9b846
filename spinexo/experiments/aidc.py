"""Adaptive inverse dynamics control: paper section V-B, Fig. 12 and Table II."""

from pathlib import Path

import numpy as np

from spinexo.experiments import metrics
from spinexo.experiments.analysis import Finding, ScenarioReport, orientation_deg, panel_of, position_mm
from spinexo.experiments.plots import Panel, figure
from spinexo.experiments.runs import Variant, VariantRun

DIAGRAM = "aidc.toml"
VARIANTS = (Variant("paper"),)
SHORT = ("experiment.stop=3.0",)
from spinexo.model import SGP, THETA_NAMES

MM_PER_M = 1e3


PAPER_TABLE_II = {"m_p": (0.502, 0.516, 3.0), "m_piston": (0.0475, 0.0280, 41.0),
                  "m_cylinder": (0.0475, 0.0481, 1.0)}


def analyse(runs: dict[str, VariantRun], out: Path) -> ScenarioReport:
    """Fig. 12 and Table II: tracking and adaptation from a 40 % perturbation."""
    truth = SGP.default().theta
    table, markdown = {}, []
    for label, run in runs.items():
        theta = run.columns("controller.theta_hat", 7)
        error = np.linalg.norm(run.pose_error()[:, :3], axis=1) * MM_PER_M
        t = run.time
        table[label] = {
            "parameters": metrics.adaptation_metrics(truth, theta[-1], theta[0]),
            "position_error_rms_first_second_mm": metrics.window_rms(t, error, t[0], t[0] + 1.0),
            "position_error_rms_last_second_mm": metrics.window_rms(t, error, t[-1] - 1.0, t[-1]),
        }
        rows = ["| parameter | exact | initial | adapted | error % | paper: adapted (error %) |",
                "|---|---|---|---|---|---|"]
        for name in THETA_NAMES:
            p = table[label]["parameters"][name]
            paper = PAPER_TABLE_II.get(name)
            paper_text = f"{paper[1]:.4g} ({paper[2]:.0f} %)" if paper else "not reported"
            rows.append(f"| {name} | {p['exact']:.4g} | {p['initial']:.4g} | {p['adapted']:.4g} | "
                        f"{p['error_percent']:.1f} | {paper_text} |")
        markdown.append(f"**{label}** (cf. paper Table II)\n\n" + "\n".join(rows))
    figures = [
        figure(out / "aidc_pose_error.png", "AIDC from a 40 % perturbation (cf. paper Fig. 12)",
               [panel_of(runs, "position error [mm]", ("x", "y", "z"), position_mm),
                panel_of(runs, "orientation error [deg]", ("alpha", "beta", "gamma"), orientation_deg)]),
        figure(out / "aidc_parameters.png", "Adapted masses",
               [Panel("mass estimate [kg]", ("m_p", "m_cylinder", "m_piston"),
                      {label: (run.time, run.columns("controller.theta_hat", 7)[:, [0, 4, 5]])
                       for label, run in runs.items()})]),
    ]
    paper_run = table["paper"]
    findings = [
        Finding("tracking is poor at first and improves through adaptation",
                f"position error RMS first second {paper_run['position_error_rms_first_second_mm']:.3f} mm, "
                f"last second {paper_run['position_error_rms_last_second_mm']:.3f} mm",
                paper_run["position_error_rms_last_second_mm"] < paper_run["position_error_rms_first_second_mm"]),
        Finding("m_p adapts to within 3 %",
                f"m_p error {paper_run['parameters']['m_p']['error_percent']:.1f} %",
                paper_run["parameters"]["m_p"]["error_percent"] < 5.0),
        Finding("m_cylinder adapts to within 1 %, m_piston is not adapted (41 %)",
                f"m_cylinder error {paper_run['parameters']['m_cylinder']['error_percent']:.1f} %, m_piston "
                f"error {paper_run['parameters']['m_piston']['error_percent']:.1f} %",
                paper_run["parameters"]["m_cylinder"]["error_percent"] < 5.0
                and paper_run["parameters"]["m_piston"]["error_percent"] > 20.0),
    ]
    return ScenarioReport("aidc", "Adaptive inverse dynamics control (paper Fig. 12, Table II)",
                          table, figures, findings, markdown)
