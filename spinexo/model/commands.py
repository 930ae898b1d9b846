"""``spinexo model``: the robot model's workspace and timing figures."""

import time

import numpy as np

from spinexo.model.parameters import MM, default_path
from spinexo.model.sgp import SGP
from spinexo.model.workspace import check_workspace


def register(subparsers) -> None:
    parser = subparsers.add_parser("model", help="workspace and timing figures of a robot model")
    parser.add_argument("--file", default=None, help="robot data file (default: the shipped one)")
    parser.add_argument("--calls", type=int, default=20000, help="calls per timing figure")
    parser.set_defaults(handler=run)


def _median_us(function, calls: int, repeats: int = 5) -> float:
    function()  # compile / warm up
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            function()
        samples.append((time.perf_counter() - start) / calls * 1e6)
    return float(np.median(samples))


def run(args) -> int:
    sgp = SGP.from_file(args.file or default_path())
    report = check_workspace(sgp, points_per_axis=5)
    print(f"robot: {sgp.params.name}")
    print(f"home pose: {np.round(sgp.home_pose[:3] / MM, 2)} mm, legs at "
          f"{np.round(sgp.leg_lengths(sgp.home_pose) / MM, 2)} mm")
    print(f"Table I workspace ({len(report.poses)} poses): worst stroke margin "
          f"{report.worst_stroke_margin / MM:.2f} mm, worst Jacobian condition {report.worst_condition:.2f}")
    pose = sgp.home_pose + np.array([0.01, -0.02, 0.0, 0.0, 0.0, 0.05])
    twist = np.array([0.01, 0.02, 0.0, 0.1, 0.0, 0.2])
    acc = np.ones(6)
    lengths = sgp.leg_lengths(pose)
    previous = pose + 1e-4
    print("median time per call (us):")
    for label, function in (
        ("M, C, G", lambda: sgp.dynamics(pose, twist)),
        ("forward kinematics from the previous pose", lambda: sgp.forward_kinematics(lengths, previous)),
        ("regressor", lambda: sgp.regressor(pose, twist, acc)),
        ("inverse kinematics", lambda: sgp.leg_lengths(pose)),
    ):
        print(f"  {label:<44s} {_median_us(function, args.calls):8.2f}")
    return 0
