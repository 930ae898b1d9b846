"""``spinexo model``: a robot data file's home pose and Table I workspace figures.

(Timing figures of the model: bench/bench_model.py and bench/RESULTS.md.)
"""

import numpy as np

from spinexo.model.parameters import MM, default_path
from spinexo.model.sgp import SGP
from spinexo.model.workspace import check_workspace


def register(subparsers) -> None:
    parser = subparsers.add_parser("model", help="home pose and workspace figures of a robot data file")
    parser.add_argument("--file", default=None, help="robot data file (default: the shipped one)")
    parser.add_argument("--grid", type=int, default=5, help="points per axis of Table I's box (default 5)")
    parser.add_argument("--design", action="store_true",
                        help="rerun the default geometry's design optimisation (docs/geometry.md)")
    parser.set_defaults(handler=run)


def run(args) -> int:
    sgp = SGP.from_file(args.file or default_path())
    report = check_workspace(sgp, points_per_axis=args.grid)
    print(f"robot: {sgp.params.name}")
    print(f"home pose: {np.round(sgp.home_pose[:3] / MM, 2)} mm, legs at "
          f"{np.round(sgp.leg_lengths(sgp.home_pose) / MM, 2)} mm")
    print(f"Table I workspace ({len(report.poses)} poses): worst stroke margin "
          f"{report.worst_stroke_margin / MM:.2f} mm, worst Jacobian condition {report.worst_condition:.2f}")
    if args.design:
        _redesign(sgp)
    return 0


def _redesign(sgp: SGP) -> None:
    from spinexo.model.design import DesignChoice, evaluate, optimise

    p = sgp.params
    mid, half = p.retracted_length + p.stroke / 2, p.stroke / 2
    choice = optimise(mid, half, DesignChoice())
    margin, condition = evaluate(choice, mid, half)
    print(f"design optimum from the shipped choice: height {choice.height / MM:.2f} mm, pair half-angles "
          f"{np.degrees(choice.base_pair_half_angle):.2f} / {np.degrees(choice.platform_pair_half_angle):.2f} deg, "
          f"base semi-axes {np.round(np.array(choice.base_semi_axes) / MM, 2)} mm, platform semi-axes "
          f"{np.round(np.array(choice.platform_semi_axes) / MM, 2)} mm; corner margin {margin / MM:.2f} mm, "
          f"condition {condition:.3f}")
