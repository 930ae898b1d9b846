"""HIL benchmark: loopback round trip through the cRIO protocol, and a 30 s real-time run.

1. Lock-step round trips (command -> measurement) against the emulator process, p50 / p99,
   median of several runs; the peer is a bare UDP ping-pong of the same sizes with a trivial
   echo process, measured in the same process, so the ratio is the protocol's own cost.
2. A soft real-time run at 1 kHz for 30 s with a feedback controller on the measurements:
   the share of cycles that meet their deadline (target >= 99.9 %), RTT, misses, losses.
3. The same for a scenario diagram (default diagrams/collision.toml: the impedance controller,
   the plant and torso FMUs served by ``crio-emulator --diagram``) through ``run_diagram``,
   beside the in-process step cost of the same diagram (its share of the period).

Run: .venv/bin/python bench/bench_hil.py [--seconds 30] [--runs 5] [--hardware standin|fmus]
     [--diagram diagrams/collision.toml]
Appends a section to bench/RESULTS.md under "HIL".
"""

from __future__ import annotations

from results_file import append, heading  # bench/results_file.py

import argparse
import os
import selectors
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from spinexo.hil import make_link
from spinexo.hil.link import DUTIES, READINGS

ECHO = """
import socket, sys
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0))
print(s.getsockname()[1], flush=True)
while True:
    data, peer = s.recvfrom(2048)
    s.sendto(data[:192].ljust(192, b"\\0"), peer)
"""


def start(argv: list[str]) -> tuple[subprocess.Popen, str]:
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, text=True)
    with selectors.DefaultSelector() as selector:
        selector.register(proc.stdout, selectors.EVENT_READ)
        if not selector.select(60):
            proc.kill()
            raise RuntimeError(f"{argv} did not start")
    return proc, proc.stdout.readline().strip()


def controller(k: int, y: np.ndarray, step: float) -> np.ndarray:
    target = 0.18 + 0.01 * np.sin(2 * np.pi * 0.5 * k * step + np.arange(6))
    return np.clip(40.0 * (target - y[:6]), -1, 1)


def run_link(url: str, mode: str, cycles: int, step: float) -> dict:
    link = make_link(url, DUTIES, READINGS, step, mode=mode, miss_limit=1000)
    link.setup(0.0)
    try:
        y = link.get_outputs()
        link.exit_initialization()
        for k in range(cycles):
            link.set_inputs(controller(k, y, step))
            link.do_step(k * step, step)
            y = link.get_outputs()
    finally:
        link.terminate()
    return link.metadata()["statistics"]


def run_scenario(diagram: str, seconds: float) -> tuple[dict, str, float]:
    """(link statistics, run status, in-process s per step) of ``diagram`` in soft real time."""
    from spinexo.cosim import RunOptions, load_diagram, run_diagram

    overrides = [f"experiment.stop={seconds}"]
    emulator, line = start([sys.executable, "-m", "spinexo.cli", "crio-emulator", "--port", "0",
                            "--diagram", diagram, "--set", overrides[0]])
    try:
        hil = load_diagram(diagram, overrides + ["hardware.mode=soft", "hardware.miss_limit=1000"])
        result = run_diagram(hil, RunOptions(hardware=line.split()[2]))
    finally:
        emulator.terminate()
        emulator.wait(timeout=10)
    in_process = run_diagram(load_diagram(diagram, overrides))
    return (result.metadata["participants"]["hardware"]["statistics"], result.status,
            in_process.time_per_step)


def udp_peer(port: int, rounds: int) -> np.ndarray:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.connect(("127.0.0.1", port))
    payload = bytes(84)
    rtt = np.empty(rounds)
    for i in range(rounds):
        start_ns = time.monotonic_ns()
        sock.send(payload)
        sock.recv(2048)
        rtt[i] = (time.monotonic_ns() - start_ns) * 1e-3
    sock.close()
    return rtt


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--rounds", type=int, default=2000)
    parser.add_argument("--hardware", default="standin")
    parser.add_argument("--diagram", default=str(Path(__file__).resolve().parents[1] / "diagrams" / "collision.toml"))
    parser.add_argument("--rt-priority", type=int, default=50,
                        help="SCHED_FIFO priority of this process and the emulator (0: none)")
    args = parser.parse_args()
    scheduling = "normal scheduling"
    if args.rt_priority:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(args.rt_priority))
            scheduling = f"SCHED_FIFO {args.rt_priority} (host and emulator)"
        except (AttributeError, OSError) as error:
            print(f"no real-time scheduling ({error}); measuring with normal scheduling")

    emulator, line = start([sys.executable, "-m", "spinexo.cli", "crio-emulator", "--port", "0",
                            "--hardware", args.hardware])
    echo, port = start([sys.executable, "-c", ECHO])
    url = line.split()[2]
    try:
        p50, p99, peer50, peer99 = [], [], [], []
        for _ in range(args.runs):
            stats = run_link(url, "lockstep", args.rounds, 0.001)
            p50.append(stats["rtt_us_p50"])
            p99.append(stats["rtt_us_p99"])
            peer = udp_peer(int(port), args.rounds)
            peer50.append(np.percentile(peer, 50))
            peer99.append(np.percentile(peer, 99))
        realtime = run_link(url, "soft", int(round(args.seconds * 1000)), 0.001)
    finally:
        for proc in (emulator, echo):
            proc.terminate()
            proc.wait(timeout=10)
    scenario, status, step_cost = run_scenario(args.diagram, args.seconds)
    rtt = (np.median(p50), np.median(p99), np.median(peer50), np.median(peer99))
    share = realtime["deadline_share"]
    lines = [
        "",
        heading("HIL", f"{args.hardware} hardware, loopback, {scheduling}"),
        "",
        f"Lock-step round trip, median of {args.runs} runs x {args.rounds} commands:",
        "",
        "| | p50 us | p99 us | ratio p50 to the peer |",
        "|---|---|---|---|",
        f"| link -> emulator -> link (command 84 B, measurement 192 B) | {rtt[0]:.0f} | "
        f"{rtt[1]:.0f} | {rtt[0] / rtt[2]:.1f} |",
        f"| peer: bare UDP ping-pong, same sizes, trivial echo process | {rtt[2]:.0f} | "
        f"{rtt[3]:.0f} | 1.0 |",
        "",
        f"Soft real-time run, 1 kHz, {args.seconds:g} s, PD controller on q_meas (one run):",
        "",
        "| cycles | deadline met | target | misses | lost | late | duplicate | rejected | "
        "RTT p50 / p99 / max us |",
        "|---|---|---|---|---|---|---|---|---|",
        f"| {realtime['cycles']} | {100 * share:.3f} % | 99.9 % | "
        f"{realtime['deadline_misses']} | {realtime['lost']} | {realtime['late']} | "
        f"{realtime['duplicate']} | {realtime['rejected']} | {realtime['rtt_us_p50']:.0f} / "
        f"{realtime['rtt_us_p99']:.0f} / {realtime['rtt_us_max']:.0f} |",
        "",
        "In real time the RTT runs from sending a command to the measurement of the tick that "
        "applied it, so it includes the wait for the cRIO loop's next tick (up to one period).",
    ]
    lines += [
        "",
        f"Soft real-time run of {Path(args.diagram).name}, 1 kHz, {args.seconds:g} s, its own "
        "controller, its hardware group served by `crio-emulator --diagram` (one run):",
        "",
        "| status | cycles | deadline met | target | misses | lost | late | RTT p50 / p99 / max us "
        "| in-process step / period |",
        "|---|---|---|---|---|---|---|---|---|",
        f"| {status} | {scenario['cycles']} | {100 * scenario['deadline_share']:.3f} % | 99.9 % | "
        f"{scenario['deadline_misses']} | {scenario['lost']} | {scenario['late']} | "
        f"{scenario['rtt_us_p50']:.0f} / {scenario['rtt_us_p99']:.0f} / "
        f"{scenario['rtt_us_max']:.0f} | {step_cost * 1e6:.0f} us / 1000 us |",
    ]
    append("\n".join(lines))


if __name__ == "__main__":
    main()
