"""The ``spinexo crio-emulator`` and ``spinexo crio-check`` commands."""

from __future__ import annotations

import gc
import json
import os
import signal
import sys
import threading

from spinexo.errors import SpinexoError
from spinexo.hil.faults import FaultConfig

DEFAULT_PORT = 61500


def register(subparsers) -> None:
    emulator = subparsers.add_parser(
        "crio-emulator", help="serve simulated hardware behind the cRIO UDP protocol",
        description="A UDP server that behaves like the lab's cRIO (docs/crio-protocol.md), "
                    "running simulated hardware. Runs until Ctrl-C / SIGTERM (or --duration).")
    emulator.add_argument("--host", default="127.0.0.1", help="address to bind (default %(default)s)")
    emulator.add_argument("--port", type=int, default=DEFAULT_PORT,
                          help="UDP port (0: any free one; default %(default)s)")
    emulator.add_argument("--hardware", choices=["fmus", "standin"], default="fmus",
                          help="the plant + torso + sensors FMUs, or the Python stand-in "
                               "(first-order legs); default %(default)s")
    emulator.add_argument("--diagram", default=None, metavar="DIAGRAM.toml",
                          help="serve this diagram's hardware group (its components with group = "
                               "\"hardware\", their connections and parameters, the experiment's "
                               "step); default: the builtin FMUs with their defaults, any step")
    emulator.add_argument("--set", action="append", default=[], metavar="COMPONENT.FIELD=VALUE",
                          help="override a field of the --diagram (repeatable), as for spinexo run")
    emulator.add_argument("--seed", type=int, default=0, help="session ids")
    emulator.add_argument("--duration", type=float, default=None,
                          help="exit after this many seconds")
    emulator.add_argument("--rt-priority", type=int, default=0,
                          help="run under SCHED_FIFO at this priority (1-99; needs the right; "
                               "0: normal scheduling)")
    faults = emulator.add_argument_group("fault injection")
    faults.add_argument("--loss", type=float, default=0.0, help="packet loss rate (both ways)")
    faults.add_argument("--burst-rate", type=float, default=0.0,
                        help="probability that a loss burst starts at a packet")
    faults.add_argument("--burst-length", type=int, default=5, help="packets per loss burst")
    faults.add_argument("--delay-ms", type=float, default=0.0, help="delay of sent packets")
    faults.add_argument("--jitter-ms", type=float, default=0.0, help="+- uniform jitter")
    faults.add_argument("--duplicate", type=float, default=0.0, help="duplicate rate")
    faults.add_argument("--reorder", type=float, default=0.0,
                        help="rate of sent packets held back by --reorder-ms")
    faults.add_argument("--reorder-ms", type=float, default=2.0)
    faults.add_argument("--corrupt", type=float, default=0.0, help="corrupted packet rate")
    faults.add_argument("--fault-seed", type=int, default=0)
    emulator.set_defaults(handler=run_emulator)

    check = subparsers.add_parser(
        "crio-check", help="conformance and latency check of a cRIO (or emulator)",
        description="Runs the requirements of docs/crio-protocol.md against whatever answers "
                    "at the address and prints a verdict per requirement. MOVES THE ACTUATORS "
                    "a little (--duty).")
    check.add_argument("url", help="udp://HOST:PORT")
    check.add_argument("--mode", choices=["soft", "lockstep"], default="soft")
    check.add_argument("--step-ms", type=float, default=1.0, help="control period")
    check.add_argument("--cycles", type=int, default=1000, help="round trips for the latency")
    check.add_argument("--duty", type=float, default=0.02, help="duty amplitude of the check")
    check.add_argument("--watchdog-ms", type=int, default=100)
    check.set_defaults(handler=run_check_command)


def _hardware(args):
    """(make_hardware, step or None, description, notes) for the emulator's options."""
    if args.hardware == "standin":
        if args.diagram or args.set:
            raise SpinexoError("the stand-in takes no diagram", "crio-emulator --diagram")
        from spinexo.hil.standin import FirstOrderLegs
        return FirstOrderLegs, None, "standin hardware", ()
    from spinexo.hil.hardware import hardware_factory
    if args.diagram is None:
        if args.set:
            raise SpinexoError("--set needs a --diagram", "crio-emulator --set")
        make, spec = hardware_factory()
        return make, None, "fmus hardware", spec.notes
    from spinexo.cosim.diagram import load_diagram
    make, spec = hardware_factory(load_diagram(args.diagram, args.set))
    members = ", ".join(spec.diagram.components)
    return make, spec.step, f"hardware of {args.diagram}: {members}, step {spec.step:g} s", spec.notes


def run_emulator(args) -> int:
    from spinexo.hil.emulator import Emulator
    from spinexo.model import SGP

    faults = FaultConfig(loss=args.loss, burst_rate=args.burst_rate,
                         burst_length=args.burst_length, delay=args.delay_ms * 1e-3,
                         jitter=args.jitter_ms * 1e-3, duplicate=args.duplicate,
                         reorder=args.reorder, reorder_delay=args.reorder_ms * 1e-3,
                         corrupt=args.corrupt, seed=args.fault_seed)
    make_hardware, step, description, notes = _hardware(args)
    emulator = Emulator(make_hardware, SGP.default().stroke_limits, faults=faults,
                        seed=args.seed, log=lambda line: print(line, flush=True), step=step)
    try:
        host, port = emulator.bind(args.host, args.port)
    except OSError as error:
        raise SpinexoError(f"cannot bind: {error}", f"crio-emulator --port {args.port}") from None
    if args.rt_priority:
        set_realtime_priority(args.rt_priority)
    gc.freeze()             # the loop allocates little; keep collections from walking numpy
    done = threading.Event()
    for signum in (signal.SIGTERM, signal.SIGINT):
        signal.signal(signum, lambda *_: done.set())
    if args.duration is not None:
        timer = threading.Timer(args.duration, done.set)
        timer.daemon = True
        timer.start()
    print(f"listening on udp://{host}:{port} ({description})", flush=True)
    for note in notes:
        print(f"note: {note}", flush=True)
    emulator.serve(done.is_set)
    print("statistics " + json.dumps(emulator.statistics()), flush=True)
    return 0


def set_realtime_priority(priority: int, where: str = "crio-emulator --rt-priority") -> None:
    """SCHED_FIFO for this process (Linux), as a lab host or the cRIO's timed loop would run."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (AttributeError, OSError, ValueError) as error:
        raise SpinexoError(f"cannot set SCHED_FIFO priority {priority}: {error}", where) from None


def run_check_command(args) -> int:
    from spinexo.hil.check import report, run_check

    verdicts = run_check(args.url, mode=args.mode, step=args.step_ms * 1e-3,
                         cycles=args.cycles, amplitude=args.duty, watchdog_ms=args.watchdog_ms)
    print(report(verdicts))
    sys.stdout.flush()
    return 0 if all(v.passed is not False for v in verdicts) else 1
