"""The host <-> cRIO UDP protocol: packet layouts, encoding and a total decoder.

The normative description is ``docs/crio-protocol.md``; this module is its executable form.
Every packet is big-endian (LabVIEW's Flatten To String default), starts with the same 20-byte
header and ends with a CRC-32 (IEEE 802.3, as ``zlib.crc32``) of all bytes before it::

    magic "SX" | version u8 | type u8 | session u32 | sequence u32 | time_ns u64 | body | crc u32

``decode`` either returns one of the packet dataclasses or raises ``ProtocolError``; it never
raises anything else, whatever the bytes (see the fuzz test).
"""

from __future__ import annotations

import math
import struct
import zlib
from dataclasses import dataclass, field

import numpy as np

from spinexo.errors import SpinexoError

MAGIC = b"SX"
VERSION = 1
N_LEGS = 6
MAX_AUX = 32
AUX_NAME_BYTES = 16

# Packet types.
HELLO, WELCOME, COMMAND, MEASUREMENT, HEARTBEAT = 1, 2, 3, 4, 5
TYPE_NAMES = {HELLO: "hello", WELCOME: "welcome", COMMAND: "command",
              MEASUREMENT: "measurement", HEARTBEAT: "heartbeat"}

# Real-time modes requested in HELLO (after DCP's non-real-time / soft / hard real-time).
LOCKSTEP, SOFT, HARD = 0, 1, 2
RT_MODE_NAMES = {LOCKSTEP: "lockstep", SOFT: "soft", HARD: "hard"}

# Command modes.
STOP, RUN, HOLD = 0, 1, 2
COMMAND_MODE_NAMES = {STOP: "stop", RUN: "run", HOLD: "hold"}

# WELCOME results.
ACCEPTED, BUSY, UNSUPPORTED = 0, 1, 2
RESULT_NAMES = {ACCEPTED: "accepted", BUSY: "busy", UNSUPPORTED: "unsupported configuration"}

# Status bits of a measurement.
STATUS_END_STOP_MASK = 0x003F          # bit i-1: leg i at an end of its stroke
STATUS_WATCHDOG = 1 << 8               # no valid command within the watchdog time: duties zero
STATUS_HOLDING = 1 << 9                # mode hold, or no command yet: duties zero
STATUS_STOPPED = 1 << 10               # a stop command ended the session (final measurement)
STATUS_FAULT = 1 << 11                 # the hardware failed (the duties are zero)
STATUS_OVERRUN = 1 << 12               # the cRIO's loop missed its own period at least once
STATUS_HEARTBEAT_REPLY = 1 << 13       # this measurement answers a heartbeat (no new tick)

_HEADER = struct.Struct(">2sBBIIQ")                    # 20 bytes
_CRC = struct.Struct(">I")
_HELLO = struct.Struct(">IIBBHHHd")                    # 24 bytes (+ 16 per aux name)
_WELCOME = struct.Struct(">IBBHI")                     # 12 bytes (+ measurement body)
COMMAND_BODY = struct.Struct(">B3sd6d")                    # 60 bytes
_MEASUREMENT = struct.Struct(">IQQHH18d")              # 168 bytes (+ 8 per aux value)
_U32 = 1 << 32


class ProtocolError(SpinexoError):
    """A packet that does not follow docs/crio-protocol.md (the only error ``decode`` raises)."""

    def __init__(self, problem: str):
        super().__init__(problem, "cRIO protocol")


@dataclass(frozen=True)
class Header:
    """The fields every packet starts with; ``time_ns`` is the sender's monotonic clock."""

    session: int
    sequence: int
    time_ns: int


@dataclass(frozen=True)
class Hello:
    """Host -> cRIO: open a session (header session 0)."""

    header: Header
    nonce: int
    step_ns: int
    rt_mode: int
    miss_limit: int
    watchdog_ms: int
    session_timeout_ms: int
    start_time: float           # s, the host's simulation start (lock-step uses it)
    aux_names: tuple[str, ...] = ()
    kind: int = field(default=HELLO, init=False)


@dataclass(frozen=True)
class Reading:
    """The measurement body (in MEASUREMENT and WELCOME); SI units (m, N)."""

    echo_sequence: int          # sequence of the command whose duties these readings follow
    echo_time_ns: int           # that command's header time (the host's clock), for the RTT
    tick: int                   # the cRIO loop's iteration count (lock-step: plant steps)
    status: int
    q: np.ndarray               # (6,) potentiometer leg lengths, m
    f: np.ndarray               # (6,) FSR normal forces, N
    duty: np.ndarray            # (6,) duties applied over the interval these readings close
    aux: np.ndarray             # (n_aux,) extra channels granted in WELCOME


@dataclass(frozen=True)
class Welcome:
    """cRIO -> host: the answer to HELLO, with the session id and the first readings."""

    header: Header
    nonce: int
    result: int
    step_ns: int
    reading: Reading
    kind: int = field(default=WELCOME, init=False)


@dataclass(frozen=True)
class Command:
    """Host -> cRIO: mode, the host's simulation time of the step, six duties in [-1, 1]."""

    header: Header
    mode: int
    sim_time: float             # s, start of the step these duties are for (lock-step uses it)
    duty: np.ndarray
    kind: int = field(default=COMMAND, init=False)


@dataclass(frozen=True)
class Measurement:
    """cRIO -> host: one set of readings."""

    header: Header
    reading: Reading
    kind: int = field(default=MEASUREMENT, init=False)


@dataclass(frozen=True)
class Heartbeat:
    """Host -> cRIO: keeps an idle session open (lock-step: answered with a measurement)."""

    header: Header
    kind: int = field(default=HEARTBEAT, init=False)


Packet = Hello | Welcome | Command | Measurement | Heartbeat


def sequence_newer(a: int, b: int) -> bool:
    """True if sequence ``a`` is after ``b`` in u32 serial-number arithmetic (RFC 1982)."""
    return 0 < (a - b) % _U32 < (1 << 31)


def crc32(data: bytes) -> int:
    """CRC-32/ISO-HDLC (poly 0x04C11DB7 reflected, init and xor-out 0xFFFFFFFF)."""
    return zlib.crc32(data) & 0xFFFFFFFF


def seal(kind: int, header: Header, body: bytes) -> bytes:
    """Header + body + CRC; ``encode`` is the checked way (``seal`` lets tests break rules)."""
    head = _HEADER.pack(MAGIC, VERSION, kind, header.session, header.sequence, header.time_ns)
    data = head + body
    return data + _CRC.pack(crc32(data))


def _reading_body(reading: Reading) -> bytes:
    values = np.concatenate([reading.q, reading.f, reading.duty]).astype(">f8")
    return (_MEASUREMENT.pack(reading.echo_sequence, reading.echo_time_ns, reading.tick,
                              reading.status, 0, *values)
            + np.asarray(reading.aux, dtype=">f8").tobytes())


def _check_duty(duty: np.ndarray) -> np.ndarray:
    duty = np.asarray(duty, dtype=np.float64)
    if duty.shape != (N_LEGS,):
        raise ProtocolError(f"a command carries {N_LEGS} duties, not shape {duty.shape}")
    if not np.all(np.abs(duty) <= 1.0):       # also rejects NaN
        raise ProtocolError(f"duty outside [-1, 1]: {duty.tolist()}")
    return duty


def encode(packet: Packet) -> bytes:
    """Bytes on the wire for ``packet`` (raises ``ProtocolError`` for out-of-range fields)."""
    header = packet.header
    if isinstance(packet, Hello):
        if len(packet.aux_names) > MAX_AUX:
            raise ProtocolError(f"at most {MAX_AUX} auxiliary channels")
        names = b""
        for name in packet.aux_names:
            raw = name.encode("ascii")
            if not raw or len(raw) > AUX_NAME_BYTES or not _printable(raw):
                raise ProtocolError(f"auxiliary channel name {name!r} is not 1-16 printable ASCII")
            names += raw.ljust(AUX_NAME_BYTES, b"\0")
        body = _HELLO.pack(packet.nonce, packet.step_ns, packet.rt_mode, len(packet.aux_names),
                           packet.miss_limit, packet.watchdog_ms, packet.session_timeout_ms,
                           packet.start_time)
        return seal(HELLO, header, body + names)
    if isinstance(packet, Welcome):
        body = _WELCOME.pack(packet.nonce, packet.result, len(packet.reading.aux), 0,
                             packet.step_ns)
        return seal(WELCOME, header, body + _reading_body(packet.reading))
    if isinstance(packet, Command):
        duty = _check_duty(packet.duty)
        body = COMMAND_BODY.pack(packet.mode, bytes(3), packet.sim_time, *duty)
        return seal(COMMAND, header, body)
    if isinstance(packet, Measurement):
        return seal(MEASUREMENT, header, _reading_body(packet.reading))
    if isinstance(packet, Heartbeat):
        return seal(HEARTBEAT, header, b"")
    raise ProtocolError(f"not a packet: {type(packet).__name__}")


def _printable(raw: bytes) -> bool:
    return all(0x21 <= byte <= 0x7E for byte in raw)


def _decode_reading(body: bytes) -> Reading:
    extra = len(body) - _MEASUREMENT.size
    if extra < 0 or extra % 8 or extra // 8 > MAX_AUX:
        raise ProtocolError(f"measurement body of {len(body)} bytes (168 + 8 per aux value)")
    fields = _MEASUREMENT.unpack_from(body)
    echo_sequence, echo_time_ns, tick, status, reserved = fields[:5]
    if reserved:
        raise ProtocolError("reserved measurement field is not zero")
    values = np.array(fields[5:], dtype=np.float64)
    aux = np.frombuffer(body, dtype=">f8", offset=_MEASUREMENT.size).astype(np.float64)
    return Reading(echo_sequence, echo_time_ns, tick, status, values[:6], values[6:12],
                   values[12:], aux)


def _decode_hello(header: Header, body: bytes) -> Hello:
    if len(body) < _HELLO.size:
        raise ProtocolError(f"hello body of {len(body)} bytes, shorter than {_HELLO.size}")
    (nonce, step_ns, rt_mode, n_aux, miss_limit, watchdog_ms, timeout_ms,
     start_time) = _HELLO.unpack_from(body)
    if len(body) != _HELLO.size + AUX_NAME_BYTES * n_aux or n_aux > MAX_AUX:
        raise ProtocolError(f"hello body of {len(body)} bytes does not hold {n_aux} aux names")
    if rt_mode not in RT_MODE_NAMES:
        raise ProtocolError(f"unknown real-time mode {rt_mode}")
    if step_ns == 0:
        raise ProtocolError("control step of 0 ns")
    if not math.isfinite(start_time):
        raise ProtocolError(f"start time {start_time}")
    names = []
    for i in range(n_aux):
        raw = body[_HELLO.size + AUX_NAME_BYTES * i:_HELLO.size + AUX_NAME_BYTES * (i + 1)]
        text = raw.rstrip(b"\0")
        if not text or not _printable(text):
            raise ProtocolError(f"aux name {i + 1} is not 1-16 printable ASCII, NUL-padded")
        names.append(text.decode("ascii"))
    return Hello(header, nonce, step_ns, rt_mode, miss_limit, watchdog_ms, timeout_ms,
                 start_time, tuple(names))


def decode(data: bytes) -> Packet:
    """Parse one datagram; raise ``ProtocolError`` if it is not a valid packet."""
    data = bytes(data)
    if len(data) < _HEADER.size + _CRC.size:
        raise ProtocolError(f"datagram of {len(data)} bytes, shorter than a header and CRC")
    (crc,) = _CRC.unpack_from(data, len(data) - _CRC.size)
    if crc != crc32(data[:-_CRC.size]):
        raise ProtocolError("CRC mismatch")
    magic, version, kind, session, sequence, time_ns = _HEADER.unpack_from(data)
    if magic != MAGIC:
        raise ProtocolError(f"bad magic {magic!r}")
    if version != VERSION:
        raise ProtocolError(f"protocol version {version}, expected {VERSION}")
    header = Header(session, sequence, time_ns)
    body = data[_HEADER.size:-_CRC.size]
    if kind == HELLO:
        return _decode_hello(header, body)
    if kind == WELCOME:
        if len(body) < _WELCOME.size:
            raise ProtocolError(f"welcome body of {len(body)} bytes")
        nonce, result, n_aux, reserved, step_ns = _WELCOME.unpack_from(body)
        if reserved or result not in RESULT_NAMES:
            raise ProtocolError(f"welcome with result {result}, reserved {reserved}")
        reading = _decode_reading(body[_WELCOME.size:])
        if len(reading.aux) != n_aux:
            raise ProtocolError(f"welcome grants {n_aux} aux channels but carries "
                                f"{len(reading.aux)}")
        return Welcome(header, nonce, result, step_ns, reading)
    if kind == COMMAND:
        if len(body) != COMMAND_BODY.size:
            raise ProtocolError(f"command body of {len(body)} bytes, not {COMMAND_BODY.size}")
        mode, reserved, sim_time, *duty = COMMAND_BODY.unpack(body)
        if reserved != bytes(3):
            raise ProtocolError("reserved command bytes are not zero")
        if mode not in COMMAND_MODE_NAMES:
            raise ProtocolError(f"unknown command mode {mode}")
        if not math.isfinite(sim_time):
            raise ProtocolError(f"command simulation time {sim_time}")
        return Command(header, mode, sim_time, _check_duty(np.array(duty)))
    if kind == MEASUREMENT:
        return Measurement(header, _decode_reading(body))
    if kind == HEARTBEAT:
        if body:
            raise ProtocolError(f"heartbeat with a body of {len(body)} bytes")
        return Heartbeat(header)
    raise ProtocolError(f"unknown packet type {kind}")


def seconds_to_ns(seconds: float) -> int:
    """A duration in whole nanoseconds (the control step on the wire)."""
    if not (math.isfinite(seconds) and 0 < seconds < 4.294967295):
        raise ProtocolError(f"control step {seconds!r} s is not in (0, 4.29) s")
    return int(round(seconds * 1e9))
