"""``spinexo crio-check``: conformance and latency check of whatever answers at udp://HOST:PORT.

Each requirement of docs/crio-protocol.md ("Conformance") gets a verdict. The check moves the
actuators: small duties (``duty``, default 0.02) of alternating sign, so a real rig barely
moves; a packet the cRIO must reject carries a distinct duty, and the check fails if that duty
ever shows up as applied in a measurement.
"""

from __future__ import annotations

import socket
import time
from dataclasses import dataclass

import numpy as np

from spinexo.errors import SpinexoError
from spinexo.hil import protocol as p
from spinexo.hil.session import HostSession, SessionConfig, parse_url
from spinexo.hil.stats import LinkStatistics

BAD_DUTY = 0.0371       # a value only the packets that must be rejected carry


@dataclass(frozen=True)
class Verdict:
    requirement: str
    passed: bool | None      # None: information only
    detail: str

    def line(self) -> str:
        mark = {True: "PASS", False: "FAIL", None: "INFO"}[self.passed]
        return f"{mark}  {self.requirement}: {self.detail}"


class _Probe:
    """Commands and readings of one check session; remembers every reading it received."""

    def __init__(self, session: HostSession, lockstep: bool, step: float):
        self.session = session
        self.lockstep = lockstep
        self.step = step
        self.timeout_ns = int((0.05 if lockstep else 3 * step) * 1e9)
        self.seen: list[p.Reading] = []
        self.tick = 0
        self.k = 0

    def receive(self, deadline_ns: int) -> tuple[p.Reading, int] | None:
        got = self.session.receive(deadline_ns)
        if got is None:
            return None
        self.seen.append(got[0].reading)
        return got[0].reading, got[1]

    def exchange(self, duty: np.ndarray, mode: int = p.RUN,
                 sequence: int | None = None) -> tuple[int, int, p.Reading | None, int]:
        """Send a command; (sequence, send time, its answer or None, arrival time)."""
        sequence, sent = self.session.command(mode, self.k * self.step, duty, sequence)
        self.k += 1
        deadline = sent + self.timeout_ns
        fresh, arrival = None, 0
        while (got := self.receive(deadline if fresh is None else 0)) is not None:
            reading, at = got
            if reading.status & p.STATUS_HEARTBEAT_REPLY:
                continue
            if self.lockstep and reading.echo_sequence == sequence:
                return sequence, sent, reading, at
            if not self.lockstep and reading.tick > self.tick:
                fresh, arrival, self.tick = reading, at, reading.tick
        return sequence, sent, fresh, arrival

    def wait_for(self, predicate, seconds: float, heartbeat: bool) -> tuple[p.Reading, float] | None:
        """The first reading for which ``predicate`` holds within ``seconds``, and when."""
        start = time.monotonic_ns()
        end = start + int(seconds * 1e9)
        while time.monotonic_ns() < end:
            if heartbeat:
                self.session.heartbeat()
            got = self.receive(min(end, time.monotonic_ns() + 5_000_000))
            if got is not None and predicate(got[0]):
                return got[0], (got[1] - start) * 1e-9
        return None


def _duty(k: int, amplitude: float) -> np.ndarray:
    return np.full(6, amplitude if k % 2 == 0 else -amplitude)


def _rejects(probe: _Probe, amplitude: float, send_bad) -> tuple[bool, str]:
    """Send a packet the cRIO must drop, then 10 valid commands; it must never be applied."""
    sequence, *_ = probe.exchange(_duty(0, amplitude))
    probe.seen.clear()
    bad_sequence = send_bad(sequence)
    answered = sum(probe.exchange(_duty(k, amplitude))[2] is not None for k in range(10))
    applied = [r for r in probe.seen if np.any(r.duty == BAD_DUTY)
               or r.echo_sequence == bad_sequence]
    if applied:
        return False, f"applied: measurement tick {applied[0].tick} shows it"
    return answered >= 9, f"never applied; {answered}/10 valid commands after it answered"


def _command_bytes(session: int, sequence: int, duty, *, crc_ok: bool = True) -> bytes:
    body = p.COMMAND_BODY.pack(p.RUN, bytes(3), 0.0, *duty)
    data = p.seal(p.COMMAND, p.Header(session, sequence, time.monotonic_ns()), body)
    return data if crc_ok else data[:-1] + bytes([data[-1] ^ 0xFF])


def run_check(url: str, mode: str = "soft", step: float = 0.001, cycles: int = 1000,
              amplitude: float = 0.02, watchdog_ms: int = 100,
              handshake_timeout: float = 2.0) -> list[Verdict]:
    """All verdicts, in the order of docs/crio-protocol.md's conformance list."""
    rt_mode = {"lockstep": p.LOCKSTEP, "soft": p.SOFT, "hard": p.SOFT}.get(mode)
    if rt_mode is None:
        raise SpinexoError(f"mode {mode!r} is not lockstep, soft or hard", "crio-check: --mode")
    address = parse_url(url)
    session = HostSession(address, LinkStatistics())
    verdicts = []
    try:
        try:
            first = session.open(SessionConfig(step=step, rt_mode=rt_mode,
                                               watchdog_ms=watchdog_ms),
                                 timeout=handshake_timeout)
        except SpinexoError as error:
            return [Verdict("handshake", False, str(error))]
        sane = (np.all(np.isfinite(first.q)) and np.all(np.isfinite(first.f))
                and np.all(first.duty == 0.0) and session.session != 0)
        verdicts.append(Verdict("handshake", bool(sane),
                                f"session {session.session:#010x}, first readings q = "
                                f"{np.round(first.q * 1e3, 2).tolist()} mm, duties "
                                f"{first.duty.tolist()}"))
        probe = _Probe(session, rt_mode == p.LOCKSTEP, step)
        verdicts += _echo_and_latency(probe, cycles, amplitude)
        verdicts += _rejections(probe, address, amplitude)
        verdicts += _duplicates(probe, amplitude)
        verdicts += _watchdog(probe, amplitude, watchdog_ms)
        verdicts += _stop(probe, amplitude)
    finally:
        session.close()
    return verdicts


def _echo_and_latency(probe: _Probe, cycles: int, amplitude: float) -> list[Verdict]:
    rtt, on_time, echoed, wrong_duty = [], 0, 0, 0
    for k in range(cycles):
        duty = _duty(k, amplitude)
        previous_tick = probe.tick
        sequence, sent, reading, arrival = probe.exchange(duty)
        if reading is None:
            continue
        if reading.echo_sequence == sequence:
            echoed += 1
            rtt.append((arrival - reading.echo_time_ns) * 1e-3)
            wrong_duty += int(not np.array_equal(reading.duty, duty))
            on_time += int(probe.lockstep or reading.tick == previous_tick + 1)
    rtt = np.array(rtt)
    share = on_time / cycles
    latency = (f"RTT p50 {np.percentile(rtt, 50):.0f} us, p99 {np.percentile(rtt, 99):.0f} us, "
               f"max {rtt.max():.0f} us" if rtt.size else "no RTT measured")
    return [
        Verdict("echo", echoed >= 0.99 * cycles,
                f"{echoed}/{cycles} commands echoed by a measurement"),
        Verdict("applied duty", echoed > 0 and wrong_duty == 0,
                f"{wrong_duty} of {echoed} echoed measurements report other duties than sent"),
        Verdict("deadline", share >= 0.999 if not probe.lockstep else None,
                f"{100 * share:.2f} % of {cycles} cycles on time at {probe.step * 1e3:g} ms "
                "(target 99.9 %)" if not probe.lockstep else "lock-step: no deadline"),
        Verdict("latency", None, latency),
    ]


def _rejections(probe: _Probe, address: tuple, amplitude: float) -> list[Verdict]:
    session = probe.session
    bad = np.full(6, BAD_DUTY)
    foreign = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    foreign.bind((session.sock.getsockname()[0], 0))
    foreign.settimeout(0.05)

    def sent(data: bytes, sequence: int, sender=session.send) -> int:
        sender(data)
        return sequence

    def bad_crc(last: int) -> int:
        n = session.reserve_sequence()
        return sent(_command_bytes(session.session, n, bad, crc_ok=False), n)

    def wrong_session(last: int) -> int:
        n = session.reserve_sequence()
        return sent(_command_bytes(session.session ^ 0x5A5A5A5A, n, bad), n)

    def from_foreign(last: int) -> int:
        n = session.reserve_sequence()
        return sent(_command_bytes(session.session, n, bad), n,
                    lambda data: foreign.sendto(data, address))

    def out_of_range(last: int) -> int:
        n = session.reserve_sequence()
        sent(_command_bytes(session.session, n, np.full(6, 1.5)), n)
        return sent(_command_bytes(session.session, n, [BAD_DUTY] * 5 + [np.nan]), n)

    def stale(last: int) -> int:
        n = (last - 3) % (1 << 32)
        return sent(_command_bytes(session.session, n, bad), n)

    cases = {"bad CRC": bad_crc, "wrong session id": wrong_session,
             "foreign address": from_foreign, "duty out of range": out_of_range,
             "stale sequence": stale}
    verdicts = []
    try:
        for name, send_bad in cases.items():
            passed, detail = _rejects(probe, amplitude, send_bad)
            if name == "foreign address":
                try:
                    foreign.recvfrom(2048)
                    passed, detail = False, "the cRIO answered the foreign socket"
                except OSError:
                    pass
            verdicts.append(Verdict(f"rejects {name}", passed, detail))
    finally:
        foreign.close()
    return verdicts


def _duplicates(probe: _Probe, amplitude: float) -> list[Verdict]:
    if not probe.lockstep:
        return [Verdict("duplicate command", None, "real time: the loop's clock steps, n/a")]
    sequence, _, first, _ = probe.exchange(_duty(0, amplitude))
    _, _, second, _ = probe.exchange(_duty(0, amplitude), sequence=sequence)
    same = first is not None and second is not None and first.tick == second.tick
    return [Verdict("duplicate command", same,
                    "answered again without a second step" if same else
                    f"ticks {getattr(first, 'tick', None)} / {getattr(second, 'tick', None)}")]


def _watchdog(probe: _Probe, amplitude: float, watchdog_ms: int) -> list[Verdict]:
    probe.exchange(_duty(0, amplitude))
    margin = max(0.02, 5 * probe.step)
    got = probe.wait_for(lambda r: bool(r.status & p.STATUS_WATCHDOG) and not np.any(r.duty),
                         watchdog_ms * 1e-3 + 0.2, heartbeat=probe.lockstep)
    if got is None:
        return [Verdict("watchdog", False, f"no WATCHDOG status within {watchdog_ms + 200} ms "
                                           "without commands")]
    _, after = got
    _, _, reading, _ = probe.exchange(_duty(1, amplitude))
    recovered = reading is not None and not reading.status & p.STATUS_WATCHDOG
    return [Verdict("watchdog", after <= watchdog_ms * 1e-3 + margin,
                    f"duties zero and WATCHDOG set {after * 1e3:.1f} ms after the last command "
                    f"(limit {watchdog_ms} ms + {margin * 1e3:.0f} ms)"),
            Verdict("watchdog recovery", recovered, "a new command clears WATCHDOG"
                    if recovered else "WATCHDOG still set after a new command")]


def _stop(probe: _Probe, amplitude: float) -> list[Verdict]:
    probe.exchange(_duty(0, amplitude))
    probe.session.command(p.STOP, 0.0, np.zeros(6))
    got = probe.wait_for(lambda r: bool(r.status & p.STATUS_STOPPED), 0.2, heartbeat=False)
    stopped = got is not None and not np.any(got[0].duty)
    probe.seen.clear()
    _, _, after, _ = probe.exchange(_duty(1, amplitude))
    closed = after is None and probe.wait_for(lambda r: True, 0.05, heartbeat=False) is None
    return [Verdict("stop", stopped, "final STOPPED measurement with zero duties" if stopped
                    else "no STOPPED measurement with zero duties within 200 ms"),
            Verdict("session closed", closed, "no answer to commands after stop" if closed
                    else "still answers commands after stop")]


def report(verdicts: list[Verdict]) -> str:
    failed = sum(v.passed is False for v in verdicts)
    lines = [v.line() for v in verdicts]
    lines.append(f"verdict: {'FAIL' if failed else 'PASS'} ({failed} requirement(s) failed)")
    return "\n".join(lines)
