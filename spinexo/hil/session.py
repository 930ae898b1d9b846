"""The host end of a cRIO session: the UDP socket, the handshake, filtered receive.

Everything that arrives goes through ``receive``: datagrams from any address but the peer's,
with another session id, that fail to decode, or of a type the host does not accept are dropped
and counted in ``LinkStatistics.rejected`` (docs/crio-protocol.md, "Receiving"). Only
measurements of this session come out.
"""

from __future__ import annotations

import dataclasses
import random
import select
import socket
import threading
import time
from dataclasses import dataclass
from urllib.parse import urlsplit

import numpy as np

from spinexo.errors import SpinexoError
from spinexo.hil import protocol as p
from spinexo.hil.stats import (REJECT_CORRUPT, REJECT_FOREIGN, REJECT_SESSION,
                               REJECT_UNEXPECTED, LinkStatistics)

RECEIVE_BYTES = 2048
READINGS_NOTE = "q_meas[1..6], f_meas[1..6] + "


def parse_url(url: str) -> tuple[str, int]:
    """``"udp://HOST:PORT"`` -> (numeric host, port); raises ``SpinexoError`` naming the url."""
    parts = urlsplit(url)
    try:
        port = parts.port
    except ValueError:
        port = None
    if parts.scheme != "udp" or not parts.hostname or port is None or parts.path not in ("", "/"):
        raise SpinexoError("expected udp://HOST:PORT", f"hardware url {url!r}")
    try:
        info = socket.getaddrinfo(parts.hostname, port, socket.AF_INET, socket.SOCK_DGRAM)
    except socket.gaierror as error:
        raise SpinexoError(f"cannot resolve host: {error}", f"hardware url {url!r}") from None
    return info[0][4][0], port


@dataclass(frozen=True)
class SessionConfig:
    """What HELLO asks for (docs/crio-protocol.md, "HELLO")."""

    step: float                     # s, the control period
    rt_mode: int                    # protocol.LOCKSTEP / SOFT / HARD
    miss_limit: int = 10            # consecutive missed cycles that end the run
    watchdog_ms: int = 100          # cRIO: no valid command this long -> duties zero
    session_timeout_ms: int = 2000  # cRIO: no packet at all this long -> session closed
    start_time: float = 0.0         # s
    aux_names: tuple[str, ...] = ()


class HostSession:
    """A UDP socket talking to one cRIO (or emulator) at ``address``."""

    def __init__(self, address: tuple[str, int], stats: LinkStatistics, seed: int = 0):
        self.address = address
        self.stats = stats
        self.session = 0
        self.n_aux = 0
        self._rng = random.Random(seed)
        self._sequence = 0
        self._heartbeat_sequence = 0
        self._send_lock = threading.Lock()
        self.last_send_ns = time.monotonic_ns()
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1" if address[0].startswith("127.") else "0.0.0.0", 0))
        self.sock.setblocking(False)

    # -- sending ---------------------------------------------------------------------------
    def send(self, data: bytes) -> None:
        with self._send_lock:
            try:
                self.sock.sendto(data, self.address)
            except OSError:
                pass        # an ICMP error from an earlier datagram; UDP loss is expected
            self.last_send_ns = time.monotonic_ns()

    def reserve_sequence(self) -> int:
        """Take the next command sequence number without sending (for hand-built packets)."""
        self._sequence = (self._sequence + 1) % (1 << 32)
        return self._sequence

    def command(self, mode: int, sim_time: float, duty: np.ndarray,
                sequence: int | None = None) -> tuple[int, int]:
        """Send a command (a new sequence number unless ``sequence`` is given for a resend)."""
        if sequence is None:
            sequence = self.reserve_sequence()
        now = time.monotonic_ns()
        header = p.Header(self.session, sequence, now)
        self.send(p.encode(p.Command(header, mode, sim_time, duty)))
        return sequence, now

    def heartbeat(self) -> None:
        self._heartbeat_sequence = (self._heartbeat_sequence + 1) % (1 << 32)
        header = p.Header(self.session, self._heartbeat_sequence, time.monotonic_ns())
        self.send(p.encode(p.Heartbeat(header)))

    # -- receiving -------------------------------------------------------------------------
    def _datagram(self, deadline_ns: int) -> tuple[bytes, tuple] | None:
        while True:
            try:
                return self.sock.recvfrom(RECEIVE_BYTES)
            except BlockingIOError:
                pass
            except OSError:
                continue    # ICMP port unreachable surfaces here on Linux
            remaining = (deadline_ns - time.monotonic_ns()) * 1e-9
            if remaining <= 0:
                return None
            select.select([self.sock], [], [], remaining)

    def _accept(self, data: bytes, sender: tuple) -> p.Packet | None:
        if sender[:2] != self.address:
            self.stats.rejected[REJECT_FOREIGN] += 1
            return None
        try:
            packet = p.decode(data)
        except p.ProtocolError:
            self.stats.rejected[REJECT_CORRUPT] += 1
            return None
        return packet

    def receive(self, deadline_ns: int) -> tuple[p.Measurement, int] | None:
        """The next measurement of this session and its arrival time, or None at the deadline."""
        while (item := self._datagram(deadline_ns)) is not None:
            arrival = time.monotonic_ns()
            packet = self._accept(*item)
            if packet is None:
                continue
            if packet.header.session != self.session:
                self.stats.rejected[REJECT_SESSION] += 1
            elif not isinstance(packet, p.Measurement):
                self.stats.rejected[REJECT_UNEXPECTED] += 1
            elif len(packet.reading.aux) != self.n_aux:
                self.stats.rejected[REJECT_CORRUPT] += 1
            else:
                return packet, arrival
        return None

    # -- handshake -------------------------------------------------------------------------
    def open(self, config: SessionConfig, timeout: float = 2.0,
             resend: float = 0.2) -> p.Reading:
        """HELLO until a WELCOME answers it; return the first readings (raises if refused)."""
        nonce = self._rng.randrange(1, 1 << 32)
        hello = p.Hello(p.Header(0, 0, 0), nonce, step_ns_of(config.step), config.rt_mode,
                        config.miss_limit, config.watchdog_ms, config.session_timeout_ms,
                        config.start_time, tuple(config.aux_names))
        where = f"cRIO at udp://{self.address[0]}:{self.address[1]}"
        end = time.monotonic_ns() + int(timeout * 1e9)
        while time.monotonic_ns() < end:
            stamped = dataclasses.replace(hello, header=p.Header(0, 0, time.monotonic_ns()))
            self.send(p.encode(stamped))
            resend_at = min(end, time.monotonic_ns() + int(resend * 1e9))
            while (item := self._datagram(resend_at)) is not None:
                packet = self._accept(*item)
                if not isinstance(packet, p.Welcome) or packet.nonce != nonce:
                    if packet is not None:
                        self.stats.rejected[REJECT_UNEXPECTED] += 1
                    continue
                if packet.result != p.ACCEPTED:
                    asked = (f" (asked for a {p.RT_MODE_NAMES[config.rt_mode]} session at "
                             f"{config.step:g} s with the signals "
                             f"{READINGS_NOTE}{list(config.aux_names)})"
                             if packet.result == p.UNSUPPORTED else "")
                    raise SpinexoError(f"session refused: {p.RESULT_NAMES[packet.result]}"
                                       f"{asked}", where)
                if packet.step_ns != hello.step_ns:
                    raise SpinexoError(f"session opened with a step of {packet.step_ns} ns, "
                                       f"asked for {hello.step_ns} ns", where)
                if len(packet.reading.aux) != len(config.aux_names):
                    raise SpinexoError(f"does not provide the signals {list(config.aux_names)} "
                                       "(only q_meas and f_meas)", where)
                self.session = packet.header.session
                self.n_aux = len(config.aux_names)
                return packet.reading
        raise SpinexoError(f"no answer to HELLO within {timeout:g} s", where)

    def close(self) -> None:
        self.sock.close()


def step_ns_of(step: float) -> int:
    """The control step in ns, refusing one that is not a whole number of nanoseconds."""
    step_ns = p.seconds_to_ns(step)
    if step_ns / 1e9 != step:
        raise SpinexoError(f"control step {step!r} s is not a whole number of nanoseconds",
                           "hil link: control_step")
    return step_ns
