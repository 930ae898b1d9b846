"""The decoder, fed random and mutated bytes, only returns a packet or raises ProtocolError."""

import numpy as np

from spinexo.hil import protocol as p
from .samples import packets

PACKET_TYPES = (p.Hello, p.Welcome, p.Command, p.Measurement, p.Heartbeat)


def mutate(rng, data: bytes) -> bytes:
    raw = bytearray(data)
    choice = rng.integers(6)
    if choice == 0:                                   # flip some bits
        for _ in range(rng.integers(1, 5)):
            raw[rng.integers(len(raw))] ^= 1 << rng.integers(8)
    elif choice == 1:                                 # overwrite a run of bytes
        start = rng.integers(len(raw))
        raw[start:start + rng.integers(1, 9)] = rng.bytes(8)
    elif choice == 2:                                 # truncate
        raw = raw[:rng.integers(len(raw))]
    elif choice == 3:                                 # extend
        raw += rng.bytes(int(rng.integers(1, 40)))
    elif choice == 4:                                 # change type or aux count
        raw[min(3 if rng.random() < 0.5 else 20 + rng.integers(12), len(raw) - 1)] = \
            rng.integers(256)
    else:                                             # splice two packets
        other = p.encode(packets()[rng.integers(len(packets()))])
        cut = rng.integers(len(raw))
        raw = raw[:cut] + other[cut:]
    if rng.random() < 0.6:                            # re-seal: exercise the field checks
        body = bytes(raw[:-4]) if len(raw) >= 4 else bytes(raw)
        raw = bytearray(body + p.crc32(body).to_bytes(4, "big"))
    return bytes(raw)


def outcome(data: bytes):
    try:
        packet = p.decode(data)
    except p.ProtocolError:
        return None
    assert isinstance(packet, PACKET_TYPES)
    return packet


def test_random_bytes():
    rng = np.random.default_rng(20240607)
    accepted = 0
    for _ in range(5000):
        accepted += outcome(rng.bytes(int(rng.integers(0, 300)))) is not None
    assert accepted == 0        # a random datagram passing magic + CRC would be a 2^-48 event


def test_random_bytes_behind_a_valid_header_and_crc():
    rng = np.random.default_rng(7)
    for _ in range(5000):
        kind = int(rng.integers(0, 8))
        body = rng.bytes(int(rng.integers(0, 300)))
        header = p.Header(*(int(v) for v in rng.integers(0, 2**32, 3)))
        outcome(p.seal(kind, header, body))


def test_mutated_valid_packets_decode_canonically_or_fail():
    rng = np.random.default_rng(1234)
    valid = [p.encode(packet) for packet in packets()]
    decoded = 0
    for _ in range(20000):
        data = mutate(rng, valid[rng.integers(len(valid))])
        packet = outcome(data)
        if packet is not None:
            decoded += 1
            assert p.encode(packet) == data       # a packet has exactly one encoding
    assert decoded > 1000                         # the field checks were reached, not only CRC
