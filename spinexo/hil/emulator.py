"""The cRIO emulator: a UDP server that runs simulated hardware behind the protocol.

The "hardware" is any ``Participant`` with inputs ``duty[1..6]`` and outputs including
``q_meas[1..6]`` and ``f_meas[1..6]`` (its other outputs can be granted as auxiliary channels):
a diagram's hardware group (``spinexo.hil.hardware``) or a stand-in (``spinexo.hil.standin``).
Given ``step`` (a diagram's), a HELLO asking for another period is refused. One session at a
time, opened by HELLO; the session's mode decides how the hardware is stepped:

- lock-step: one hardware step per new command, from the command's simulation time; the
  measurement answers it. A repeated command is answered again from the cache (not stepped).
- real time: the emulator's own clock at the control period, started by the first command, as
  the cRIO's timed loop. Each tick takes the newest command, steps the hardware and sends a
  measurement (lock-step semantics per tick: the readings follow the duties just applied).

Watchdog: no valid command within ``watchdog_ms`` -> duties zero and the WATCHDOG status bit.
Session timeout: no packet at all from the peer -> session closed. A stop command zeroes the
duties, sends a final STOPPED measurement and closes the session. Datagrams from other
addresses, with another session id, or that fail to decode are dropped and counted; they never
reach the hardware. Everything is in docs/crio-protocol.md.
"""

from __future__ import annotations

import dataclasses
import heapq
import itertools
import random
import select
import socket
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from spinexo.cosim import Participant
from spinexo.hil import protocol as p
from spinexo.hil.faults import FaultConfig, FaultInjector
from spinexo.hil.stats import REJECT_CORRUPT, REJECT_FOREIGN, REJECT_SESSION, REJECT_UNEXPECTED

DUTIES = [f"duty[{i}]" for i in range(1, 7)]
READINGS = [f"q_meas[{i}]" for i in range(1, 7)] + [f"f_meas[{i}]" for i in range(1, 7)]
END_STOP_TOLERANCE = 1e-4           # m: a leg this close to an end of its stroke is "at" it


@dataclass
class _Session:
    peer: tuple
    ident: int
    hello: p.Hello
    hardware: Participant
    channels: np.ndarray            # hardware output index of q_meas, f_meas, aux
    duty_index: np.ndarray          # hardware input index of duty[1..6]
    step: float
    welcome: bytes = b""
    tick: int = 0
    last_sequence: int = 0
    last_echo_time: int = 0
    duty: np.ndarray = field(default_factory=lambda: np.zeros(6))
    outputs: np.ndarray | None = None
    holding: bool = True
    watchdog: bool = False
    fault: bool = False
    overrun: bool = False
    started_ns: int | None = None   # real time: the clock's origin (first command)
    slot: int = 0                   # real time: index of the next tick on the clock
    pending: p.Command | None = None
    last_command_ns: int = 0
    last_packet_ns: int = 0

    @property
    def lockstep(self) -> bool:
        return self.hello.rt_mode == p.LOCKSTEP


class Emulator:
    """Serve ``make_hardware()`` at a UDP address until ``stop`` returns True."""

    def __init__(self, make_hardware: Callable[[], Participant],
                 stroke_limits: tuple[np.ndarray, np.ndarray],
                 faults: FaultConfig = FaultConfig(), seed: int = 0,
                 log: Callable[[str], None] = lambda line: None, step: float | None = None):
        self.make_hardware = make_hardware
        self.step_ns = None if step is None else p.seconds_to_ns(step)
        self.l_min, self.l_max = (np.asarray(v, dtype=np.float64) for v in stroke_limits)
        self.faults = FaultInjector(faults)
        self.fault_config = faults
        self._rng = random.Random(seed)
        self._log = log
        self.counts = Counter()
        self.rejected = Counter()
        self.session: _Session | None = None
        self.sock: socket.socket | None = None
        self._queue: list[tuple[int, int, bytes, tuple]] = []
        self._order = itertools.count()

    # -- socket ----------------------------------------------------------------------------
    def bind(self, host: str = "127.0.0.1", port: int = 0) -> tuple[str, int]:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind((host, port))
        self.sock.setblocking(False)
        return self.sock.getsockname()

    def _send(self, data: bytes, address: tuple) -> None:
        now = time.monotonic_ns()
        for due, copy in (self.faults.outgoing(data, now) if self.fault_config.active
                          else [(now, data)]):
            heapq.heappush(self._queue, (due, next(self._order), copy, address))
        self._flush(now)

    def _flush(self, now: int) -> None:
        while self._queue and self._queue[0][0] <= now:
            _, _, data, address = heapq.heappop(self._queue)
            try:
                self.sock.sendto(data, address)
            except OSError:
                self.counts["send_errors"] += 1

    # -- the loop --------------------------------------------------------------------------
    def serve(self, stop: Callable[[], bool] = lambda: False) -> None:
        """Run until ``stop()`` is true (checked at least every 50 ms); closes any session."""
        try:
            while not stop():
                select.select([self.sock], [], [], self._wait_seconds())
                now = time.monotonic_ns()
                self._receive_all()
                self._housekeeping(time.monotonic_ns())
                self._flush(now)
        finally:
            self._receive_all()         # what already arrived (e.g. the host's stop) counts
            if self.session is not None:
                self._close("emulator shut down")
            self._flush(time.monotonic_ns() + 10**12)

    def _wait_seconds(self) -> float:
        now = time.monotonic_ns()
        wake = now + 50_000_000
        if self._queue:
            wake = min(wake, self._queue[0][0])
        session = self.session
        if session is not None:
            if session.started_ns is not None and not session.fault:
                wake = min(wake, self._slot_ns(session))
            if session.last_command_ns and not session.watchdog:
                wake = min(wake, session.last_command_ns + session.hello.watchdog_ms * 1_000_000)
        return max(wake - now, 0) * 1e-9

    def _receive_all(self) -> None:
        while True:
            try:
                data, sender = self.sock.recvfrom(2048)
            except BlockingIOError:
                return
            except OSError:
                continue
            self.counts["received"] += 1
            for copy in (self.faults.incoming(data) if self.fault_config.active else [data]):
                self._handle(copy, sender)

    def _housekeeping(self, now: int) -> None:
        session = self.session
        if session is None:
            return
        if now - session.last_packet_ns > session.hello.session_timeout_ms * 1_000_000:
            self._close("session timeout")
            return
        if (session.last_command_ns and not session.watchdog
                and now - session.last_command_ns > session.hello.watchdog_ms * 1_000_000):
            session.watchdog = True
            session.duty = np.zeros(6)
            self.counts["watchdog_trips"] += 1
            self._log(f"session {session.ident}: watchdog tripped, duties zero")
        if session.started_ns is not None and now >= self._slot_ns(session):
            behind = (now - self._slot_ns(session)) // (session.hello.step_ns)
            if behind >= 1:
                session.overrun = True
                self.counts["overruns"] += 1
                session.slot += behind
            session.slot += 1
            self._tick(session)

    @staticmethod
    def _slot_ns(session: _Session) -> int:
        return session.started_ns + session.slot * session.hello.step_ns

    # -- packets ---------------------------------------------------------------------------
    def _handle(self, data: bytes, sender: tuple) -> None:
        try:
            packet = p.decode(data)
        except p.ProtocolError:
            self.rejected[REJECT_CORRUPT] += 1
            return
        session = self.session
        if isinstance(packet, p.Hello):
            self._hello(packet, sender)
        elif session is None:
            self.rejected[REJECT_SESSION] += 1      # no session open: nothing is accepted
        elif sender != session.peer:
            self.rejected[REJECT_FOREIGN] += 1
        elif packet.header.session != session.ident:
            self.rejected[REJECT_SESSION] += 1
        elif isinstance(packet, p.Command):
            session.last_packet_ns = time.monotonic_ns()
            self._command(session, packet)
        elif isinstance(packet, p.Heartbeat):
            session.last_packet_ns = time.monotonic_ns()
            self.counts["heartbeats"] += 1
            if session.started_ns is None:
                self._measure(session, p.STATUS_HEARTBEAT_REPLY, packet.header.time_ns)
        else:
            self.rejected[REJECT_UNEXPECTED] += 1

    def _hello(self, hello: p.Hello, sender: tuple) -> None:
        session = self.session
        if session is not None and sender == session.peer and hello.nonce == session.hello.nonce:
            self.counts["duplicate_hello"] += 1
            self._send(session.welcome, sender)
            return
        if session is not None and sender != session.peer:
            self.rejected[REJECT_FOREIGN] += 1
            self._refuse(hello, sender, p.BUSY)
            return
        if session is not None:
            self._close("the peer opened a new session")
        if self.step_ns is not None and hello.step_ns != self.step_ns:
            self._log(f"refused hello from {sender}: step {hello.step_ns} ns, the hardware "
                      f"runs at {self.step_ns} ns")
            self._refuse(hello, sender, p.UNSUPPORTED)
            return
        hardware = self.make_hardware()
        missing = [name for name in READINGS + list(hello.aux_names)
                   if name not in hardware.outputs]
        if missing or sorted(hardware.inputs) != sorted(DUTIES):
            self._log(f"refused hello from {sender}: hardware lacks {missing}")
            self._refuse(hello, sender, p.UNSUPPORTED)
            return
        ident = self._rng.randrange(1, 1 << 32)
        channels = [hardware.outputs.index(name) for name in READINGS + list(hello.aux_names)]
        now = time.monotonic_ns()
        session = _Session(sender, ident, hello, hardware, np.array(channels),
                           np.array([hardware.inputs.index(name) for name in DUTIES]),
                           hello.step_ns / 1e9, last_echo_time=hello.header.time_ns,
                           last_packet_ns=now)
        try:
            hardware.setup(hello.start_time)
            hardware.set_inputs(np.zeros(len(hardware.inputs)))
            hardware.exit_initialization()
            session.outputs = np.array(hardware.get_outputs(), dtype=np.float64)
        except Exception as error:   # noqa: BLE001 -- any hardware failure refuses the session
            self._log(f"refused hello from {sender}: hardware setup failed: {error}")
            hardware.terminate()
            self._refuse(hello, sender, p.UNSUPPORTED)
            return
        self.session = session
        self.counts["sessions"] += 1
        header = p.Header(ident, 0, now)
        session.welcome = p.encode(p.Welcome(header, hello.nonce, p.ACCEPTED, hello.step_ns,
                                             self._reading(session, p.STATUS_HOLDING)))
        self._log(f"session {ident} opened by {sender[0]}:{sender[1]} "
                  f"({p.RT_MODE_NAMES[hello.rt_mode]}, step {hello.step_ns} ns)")
        self._send(session.welcome, sender)

    def _refuse(self, hello: p.Hello, sender: tuple, result: int) -> None:
        reading = p.Reading(0, hello.header.time_ns, 0, p.STATUS_HOLDING, np.zeros(6),
                            np.zeros(6), np.zeros(6), np.zeros(0))
        header = p.Header(0, 0, time.monotonic_ns())
        self._send(p.encode(p.Welcome(header, hello.nonce, result, hello.step_ns, reading)),
                   sender)

    def _command(self, session: _Session, command: p.Command) -> None:
        sequence = command.header.sequence
        pending = session.pending
        if ((sequence == session.last_sequence and session.last_command_ns)
                or (pending is not None and sequence == pending.header.sequence)):
            self.counts["duplicate"] += 1
            if session.lockstep:     # the answer was lost: answer again, do not step again
                session.last_echo_time = command.header.time_ns
                self._measure(session, 0)
            return
        if not p.sequence_newer(sequence, session.last_sequence):
            self.counts["stale"] += 1
            return
        self.counts["commands"] += 1
        now = time.monotonic_ns()
        session.last_command_ns = now
        if command.mode == p.STOP:
            session.duty = np.zeros(6)
            session.last_sequence, session.last_echo_time = sequence, command.header.time_ns
            self._measure(session, p.STATUS_STOPPED)
            self._close("stopped by the host")
            return
        if session.lockstep:
            self._apply(session, command)
            self._step(session, command.sim_time)
            self._measure(session, 0)
        else:
            if pending is None or p.sequence_newer(sequence, pending.header.sequence):
                session.pending = command
            if session.started_ns is None:
                session.started_ns = now
                session.slot = 0

    def _apply(self, session: _Session, command: p.Command) -> None:
        session.last_sequence = command.header.sequence
        session.last_echo_time = command.header.time_ns
        session.holding = command.mode == p.HOLD
        session.watchdog = False
        session.duty = np.zeros(6) if session.holding else command.duty.copy()

    def _tick(self, session: _Session) -> None:
        """One iteration of the real-time loop."""
        if session.pending is not None:
            self._apply(session, session.pending)
            session.pending = None
        self._step(session, session.hello.start_time + session.tick * session.step)
        self._measure(session, 0)

    def _step(self, session: _Session, sim_time: float) -> None:
        if session.fault:
            return
        hardware = session.hardware
        inputs = np.zeros(len(hardware.inputs))
        inputs[session.duty_index] = session.duty
        try:
            hardware.set_inputs(inputs)
            hardware.do_step(sim_time, session.step)
            session.outputs = np.array(hardware.get_outputs(), dtype=np.float64)
        except Exception as error:   # noqa: BLE001 -- a failed step is reported, not raised
            session.fault = True
            session.duty = np.zeros(6)
            self._log(f"session {session.ident}: hardware step failed: {error}")
            return
        session.tick += 1

    def _reading(self, session: _Session, status: int) -> p.Reading:
        values = session.outputs[session.channels]
        q = values[:6]
        at_end = (q <= self.l_min + END_STOP_TOLERANCE) | (q >= self.l_max - END_STOP_TOLERANCE)
        status |= int(np.dot(at_end, 1 << np.arange(6)))
        status |= ((p.STATUS_WATCHDOG if session.watchdog else 0)
                   | (p.STATUS_HOLDING if session.holding else 0)
                   | (p.STATUS_FAULT if session.fault else 0)
                   | (p.STATUS_OVERRUN if session.overrun else 0))
        return p.Reading(session.last_sequence, session.last_echo_time, session.tick, status,
                         q, values[6:12], session.duty, values[12:])

    def _measure(self, session: _Session, status: int, echo_time: int | None = None) -> None:
        reading = self._reading(session, status)
        if echo_time is not None:
            reading = dataclasses.replace(reading, echo_time_ns=echo_time)
        header = p.Header(session.ident, session.tick % (1 << 32), time.monotonic_ns())
        self.counts["measurements"] += 1
        self._send(p.encode(p.Measurement(header, reading)), session.peer)

    def _close(self, reason: str) -> None:
        session = self.session
        self.session = None
        try:
            session.hardware.terminate()
        finally:
            self._log(f"session {session.ident} closed: {reason} after {session.tick} ticks")

    def statistics(self) -> dict:
        return {"counts": dict(self.counts), "rejected": dict(self.rejected),
                "faults": dict(self.faults.counts)}
