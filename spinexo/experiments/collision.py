"""Collision with a stiff obstacle: paper section V-A, Figs. 7-9 (impedance vs LQR)."""

from pathlib import Path

import numpy as np

from spinexo.experiments import metrics
from spinexo.experiments.analysis import (Finding, ScenarioReport, contact_force, interaction_metrics,
                                          orientation_deg, panel_of, position_mm)
from spinexo.experiments.plots import figure
from spinexo.blocks.core import DEFAULT_DT as CONTROL_PERIOD
from spinexo.blocks.lqr import PAPER_K_D
from spinexo.experiments.runs import Variant, VariantRun
from spinexo.model import SGP

DIAGRAM = "collision.toml"
PAPER_GAINS = "lqr, paper's experiment gains"
VARIANTS = (Variant("impedance"),
            Variant("lqr", ("controller.controller=lqr", "controller.law={}")),
            Variant(PAPER_GAINS, ("controller.controller=lqr", 'controller.law={gains = "fixed"}')))
# The tests' short version: the same line traversed in 1 s from t = 0 (face crossed at 0.5 s).
SHORT = ("experiment.stop=2.5",
         "controller.trajectory={delta_x_mm_deg = [-10.0, -20.0, 0.0, 0.0, 0.0, 0.0], t_start = 0.0, t_f = 1.0}")


def analyse(runs: dict[str, VariantRun], out: Path, paper_contact_time: float = 7.5) -> ScenarioReport:
    """Figs. 7-9: position and orientation error and task-space forces, impedance vs LQR."""
    table = {}
    for label, run in runs.items():
        start = metrics.contact_start(run.time, np.linalg.norm(contact_force(run), axis=1))
        table[label] = interaction_metrics(run, start)
    contact = table["impedance"]["contact_start_s"]
    shown = {label: run for label, run in runs.items() if label != PAPER_GAINS}  # unstable: in the table only
    figures = [
        figure(out / "collision_position_error.png", "Position error (cf. paper Fig. 7)",
               [panel_of(shown, "position error [mm]", ("x", "y", "z"), position_mm, contact)]),
        figure(out / "collision_orientation_error.png", "Orientation error (cf. paper Fig. 8)",
               [panel_of(shown, "orientation error [deg]", ("alpha", "beta", "gamma"), orientation_deg, contact)]),
        figure(out / "collision_forces.png", "Task-space forces (cf. paper Fig. 9)",
               [panel_of(shown, "controller wrench F [N]", ("F_x", "F_y", "F_z"),
                           lambda r: r.columns("controller.F", 3), contact),
                panel_of(shown, "contact force on the platform [N]", ("x", "y", "z"), contact_force, contact)]),
    ]
    findings = _findings(table, paper_contact_time)
    return ScenarioReport("collision", "Collision with a stiff obstacle (paper Figs. 7-9)", table, figures, findings)


def _findings(table: dict, paper_contact_time: float) -> list[Finding]:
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
    findings.append(Finding(
        "impedance applies a smooth, continuous force",
        f"contact-force chatter (RMS of dF/dt) {imp['contact_force_chatter_n_per_s']:.1f} N/s for a steady "
        f"{imp['contact_force_steady_n']:.1f} N (K_d and K_o in series)",
        imp["contact_force_chatter_n_per_s"] < imp["contact_force_steady_n"]))
    impulses = lqr["contact_force_chatter_n_per_s"] > 2 * imp["contact_force_chatter_n_per_s"]
    findings.append(Finding(
        "LQR applies rapid impulses to the patient",
        f"LQR contact-force chatter {lqr['contact_force_chatter_n_per_s']:.1f} N/s "
        f"({lqr['contact_force_chatter_n_per_s'] / imp['contact_force_chatter_n_per_s']:.1f} x impedance's), "
        f"peak force {lqr['contact_force_peak_n']:.1f} N against impedance's {imp['contact_force_peak_n']:.1f} N",
        impulses, "" if impulses else "impulses come with the instability of the next line, which our LQR does not show"))
    settled = lqr["contact_force_std_last_second_n"] < 0.01 * max(lqr["contact_force_steady_n"], 1e-9)
    findings.append(Finding(
        "LQR becomes unstable after the collision",
        f"LQR (gains from control.lqr) after contact: position error RMS "
        f"{lqr['position_error_rms_after_contact_mm']:.2f} mm, max {lqr['position_error_max_after_contact_mm']:.2f} mm; "
        f"contact force {lqr['contact_force_steady_n']:.1f} N with a spread of "
        f"{lqr['contact_force_std_last_second_n']:.3g} N over the last second",
        not settled,
        "" if not settled else _why_lqr_settles(table)))
    return findings


def _why_lqr_settles(table: dict) -> str:
    """The evidence for why our LQR does not go unstable, from the runs and the model."""
    paper = table[PAPER_GAINS]
    smallest_inertia = float(np.linalg.eigvalsh(SGP.default().dynamics(SGP.default().home_pose, np.zeros(6))[0])[0])
    ratio = PAPER_K_D * CONTROL_PERIOD / smallest_inertia
    return (
        "a linear state feedback on the rigid-body plant is a spring-damper in parallel with the obstacle's, "
        "and with gains from control.lqr on the design model the sampled loop stays stable in contact. The "
        "paper gives the LQR gains only for the experiment (K_p 7244.69, K_d 1106.22); with those on every axis "
        f"and ideal force actuators the loop is already unstable before the collision (position error "
        f"{paper['position_error_max_before_contact_mm']:.1f} mm before contact, the supervisor trips): a "
        "derivative gain sampled every dt is stable on an inertia m only if K_d dt / m < 2, and here "
        f"K_d dt / m = {ratio:.0f} for the smallest eigenvalue of M ({smallest_inertia:.2g}, a rotation). In the "
        "test rig the DC motors' reflected rotor inertia makes the same gains stable. So neither gain set gives "
        "the paper's stable-then-unstable LQR; the paper's simulation gains, sample time and actuator model "
        "are not given, and we do not guess them.")
