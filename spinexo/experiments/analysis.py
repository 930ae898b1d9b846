"""What each scenario of the paper's section V measures, draws and compares with the paper.

Each ``analyse_*`` takes the runs of one scenario (``VariantRun`` by label) and the folder for
its figures, and returns a ``ScenarioReport``: the metrics, the figures, and the findings -- one
line per claim of the paper, saying whether our run agrees, with the numbers as evidence.
"""

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spinexo.experiments import metrics
from spinexo.experiments.plots import Panel, figure
from spinexo.experiments.runs import VariantRun
from spinexo.model import SGP, THETA_NAMES

MM_PER_M = 1e3


@dataclass
class Finding:
    claim: str          # what the paper says
    ours: str           # what our run shows, with numbers
    agrees: bool
    reason: str = ""    # where it differs: the reason found


@dataclass
class ScenarioReport:
    name: str
    title: str
    metrics: dict
    figures: list[Path] = field(default_factory=list)
    findings: list[Finding] = field(default_factory=list)
    tables: list[str] = field(default_factory=list)   # markdown tables


def _contact_force(run: VariantRun) -> np.ndarray:
    return run.columns("torso.f_ext", 3)


def _panels_of(runs: dict[str, VariantRun], ylabel, components, extract, marker=None) -> Panel:
    return Panel(ylabel, components, {label: (run.time, extract(run)) for label, run in runs.items()},
                 marker_time=marker)


def _position_mm(run):
    return run.pose_error()[:, :3] * MM_PER_M


def _orientation_deg(run):
    return np.degrees(run.pose_error()[:, 3:])


def _interaction_metrics(run: VariantRun, split_time: float | None) -> dict:
    error = run.pose_error()
    values = metrics.tracking_metrics(run.time, error[:, :3], error[:, 3:], split_time)
    values.update(metrics.contact_metrics(run.time, _contact_force(run), run.columns("plant.f_act", 6)))
    values["task_force_chatter_n_per_s"] = metrics.chatter(run.time, run.columns("controller.F", 6))
    return values


def analyse_collision(runs: dict[str, VariantRun], out: Path, paper_contact_time: float = 7.5) -> ScenarioReport:
    """Figs. 7-9: position and orientation error and task-space forces, impedance vs LQR."""
    table = {}
    for label, run in runs.items():
        start = metrics.contact_start(run.time, np.linalg.norm(_contact_force(run), axis=1))
        table[label] = _interaction_metrics(run, start)
    contact = table["impedance"]["contact_start_s"]
    figures = [
        figure(out / "collision_position_error.png", "Position error (cf. paper Fig. 7)",
               [_panels_of(runs, "position error [mm]", ("x", "y", "z"), _position_mm, contact)]),
        figure(out / "collision_orientation_error.png", "Orientation error (cf. paper Fig. 8)",
               [_panels_of(runs, "orientation error [deg]", ("alpha", "beta", "gamma"), _orientation_deg, contact)]),
        figure(out / "collision_forces.png", "Task-space forces (cf. paper Fig. 9)",
               [_panels_of(runs, "controller wrench F [N]", ("F_x", "F_y", "F_z"),
                           lambda r: r.columns("controller.F", 3), contact),
                _panels_of(runs, "contact force on the platform [N]", ("x", "y", "z"), _contact_force, contact)]),
    ]
    findings = _collision_findings(table, paper_contact_time)
    return ScenarioReport("collision", "Collision with a stiff obstacle (paper Figs. 7-9)", table, figures, findings)


def _collision_findings(table: dict, paper_contact_time: float) -> list[Finding]:
    imp, lqr = table["impedance"], table["lqr"]
    findings = []
    contact = imp["contact_start_s"]
    findings.append(Finding(
        f"collision happens at t = {paper_contact_time} s",
        f"first contact force at t = {contact:.3f} s (impedance), {lqr['contact_start_s']:.3f} s (LQR)"
        if contact is not None and lqr["contact_start_s"] is not None else "no contact in a run",
        contact is not None and abs(contact - paper_contact_time) < 0.1))
    before = max(imp["position_error_max_before_contact_mm"], lqr["position_error_max_before_contact_mm"])
    findings.append(Finding(
        "no position and orientation error before the collision",
        f"largest position error before contact {before:.4f} mm", before < 0.1))
    smoother = imp["contact_force_chatter_n_per_s"] < lqr["contact_force_chatter_n_per_s"]
    findings.append(Finding(
        "impedance applies a smooth, continuous force; LQR applies rapid impulses",
        f"contact-force chatter (RMS of dF/dt): impedance {imp['contact_force_chatter_n_per_s']:.1f} N/s, "
        f"LQR {lqr['contact_force_chatter_n_per_s']:.1f} N/s; peak contact force impedance "
        f"{imp['contact_force_peak_n']:.1f} N, LQR {lqr['contact_force_peak_n']:.1f} N", smoother))
    settled = lqr["position_error_max_after_contact_mm"] < 3 * max(lqr["position_error_rms_after_contact_mm"], 1e-9) \
        and np.isfinite(lqr["contact_force_steady_n"])
    findings.append(Finding(
        "LQR becomes unstable after the collision",
        f"LQR after contact: position error RMS {lqr['position_error_rms_after_contact_mm']:.2f} mm, max "
        f"{lqr['position_error_max_after_contact_mm']:.2f} mm, steady contact force "
        f"{lqr['contact_force_steady_n']:.1f} N",
        not settled,
        "" if not settled else
        "our LQR pushes into the obstacle with the stiffness of its position gains and settles: a "
        "linear state feedback on a feedback-linearised plant stays stable against a passive "
        "spring-damper (the closed loop is a stiffer spring in parallel); the paper's instability "
        "needs an effect our model does not have (see the report's notes)"))
    return findings


def analyse_testrig(runs: dict[str, VariantRun], out: Path) -> ScenarioReport:
    """Figs. 10-11: pose error and actuator / task-space forces against the test rig."""
    table = {label: _interaction_metrics(run, None) for label, run in runs.items()}
    figures = [
        figure(out / "testrig_pose_error.png", "Pose error against the test rig (cf. paper Fig. 10)",
               [_panels_of(runs, "position error [mm]", ("x", "y", "z"), _position_mm),
                _panels_of(runs, "orientation error [deg]", ("alpha", "beta", "gamma"), _orientation_deg)]),
        figure(out / "testrig_forces.png", "Actuator and task-space forces (cf. paper Fig. 11)",
               [_panels_of(runs, "actuator force [N]", tuple(f"leg {i}" for i in range(1, 7)),
                           lambda r: r.columns("plant.f_act", 6)),
                _panels_of(runs, "controller wrench F [N]", ("F_x", "F_y", "F_z"),
                           lambda r: r.columns("controller.F", 3))]),
    ]
    imp, lqr = table["impedance"], table["lqr"]
    findings = [
        Finding("LQR tracks the trajectory best",
                f"position error RMS: LQR {lqr['position_error_rms_after_contact_mm']:.3f} mm, impedance "
                f"{imp['position_error_rms_after_contact_mm']:.3f} mm",
                lqr["position_error_rms_after_contact_mm"] <= imp["position_error_rms_after_contact_mm"]),
        Finding("LQR's actuator forces chatter and change rapidly; impedance's do not",
                f"actuator-force chatter: LQR {lqr['actuator_force_chatter_n_per_s']:.1f} N/s, impedance "
                f"{imp['actuator_force_chatter_n_per_s']:.1f} N/s",
                lqr["actuator_force_chatter_n_per_s"] > imp["actuator_force_chatter_n_per_s"]),
    ]
    return ScenarioReport("testrig", "Test rig on springs with foam (paper Figs. 10-11)", table, figures, findings)


PAPER_TABLE_II = {"m_p": (0.502, 0.516, 3.0), "m_piston": (0.0475, 0.0280, 41.0),
                  "m_cylinder": (0.0475, 0.0481, 1.0)}


def analyse_aidc(runs: dict[str, VariantRun], out: Path) -> ScenarioReport:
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
               [_panels_of(runs, "position error [mm]", ("x", "y", "z"), _position_mm),
                _panels_of(runs, "orientation error [deg]", ("alpha", "beta", "gamma"), _orientation_deg)]),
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
