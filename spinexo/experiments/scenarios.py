"""The paper's section V as scenarios: a diagram, the controller variants, the analysis."""

from dataclasses import dataclass
from typing import Callable

from spinexo.experiments import analysis
from spinexo.experiments.runs import Variant

LQR_LAW = 'controller.law={}'


@dataclass(frozen=True)
class Scenario:
    name: str
    diagram: str                      # file in diagrams/
    variants: tuple[Variant, ...]
    analyse: Callable
    short: tuple[str, ...]            # overrides of the short version the tests run


SCENARIOS = {
    "collision": Scenario(
        "collision", "collision.toml",
        (Variant("impedance"),
         Variant("lqr", ("controller.controller=lqr", LQR_LAW))),
        analysis.analyse_collision,
        # The same line traversed in 1 s from t = 0 (face crossed at 0.5 s), then held.
        short=("experiment.stop=2.5",
               "controller.trajectory={delta_x_mm_deg = [-10.0, -20.0, 0.0, 0.0, 0.0, 0.0], t_start = 0.0, t_f = 1.0}"),
    ),
    "testrig": Scenario(
        "testrig", "testrig.toml",
        (Variant("impedance"),
         Variant("lqr", ("controller.controller=lqr", 'controller.law={gains = "fixed"}'))),
        analysis.analyse_testrig,
        short=("experiment.stop=2.0",),
    ),
    "aidc": Scenario(
        "aidc", "aidc.toml",
        (Variant("paper"),
         Variant("desired regressor", ('controller.law.regressor=desired',)),
         Variant("exciting", ("controller.trajectory={}",))),
        analysis.analyse_aidc,
        short=("experiment.stop=3.0",),
    ),
}
