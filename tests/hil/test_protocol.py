"""The packet layouts of docs/crio-protocol.md, byte for byte, and the decoder's strictness."""

import struct

import numpy as np
import pytest

from spinexo.hil import protocol as p

from .samples import HEADER, packets


def same(a, b):
    if isinstance(a, np.ndarray):
        return np.array_equal(a, b)
    if hasattr(a, "__dataclass_fields__"):
        return type(a) is type(b) and all(same(getattr(a, f), getattr(b, f))
                                          for f in a.__dataclass_fields__)
    return a == b


@pytest.mark.parametrize("packet", packets(), ids=lambda x: type(x).__name__)
def test_round_trip_and_canonical_bytes(packet):
    data = p.encode(packet)
    decoded = p.decode(data)
    assert same(decoded, packet)
    assert p.encode(decoded) == data


def test_sizes_match_the_document():
    sizes = [len(p.encode(x)) for x in packets()]
    assert sizes == [48 + 16 * 2, 204 + 8 * 2, 84, 192, 192 + 8 * 3, 24]


def test_command_layout_is_big_endian_at_the_documented_offsets():
    duty = np.array([0.125, -0.5, 0.0, 1.0, -1.0, 0.75])
    data = p.encode(p.Command(HEADER, p.HOLD, 2.5, duty))
    assert data[0:2] == b"SX" and data[2] == p.VERSION and data[3] == p.COMMAND
    assert data[4:8] == bytes([1, 2, 3, 4])
    assert struct.unpack(">I", data[8:12])[0] == 0xFFFFFFFE
    assert struct.unpack(">Q", data[12:20])[0] == 123456789012345
    assert data[20] == p.HOLD and data[21:24] == bytes(3)
    assert struct.unpack(">d", data[24:32])[0] == 2.5
    assert struct.unpack(">6d", data[32:80]) == tuple(duty)
    assert struct.unpack(">I", data[80:84])[0] == p.crc32(data[:80])


def test_crc_is_crc32_iso_hdlc():
    assert p.crc32(b"123456789") == 0xCBF43926


def test_every_single_bit_error_is_rejected():
    data = p.encode(packets()[2])
    for bit in range(len(data) * 8):
        broken = bytearray(data)
        broken[bit // 8] ^= 1 << (bit % 8)
        with pytest.raises(p.ProtocolError):
            p.decode(bytes(broken))


@pytest.mark.parametrize("duty", [1.0000001, -1.5, np.nan, np.inf])
def test_duty_outside_the_range_is_neither_encoded_nor_decoded(duty):
    values = np.array([0.0, 0.0, duty, 0.0, 0.0, 0.0])
    with pytest.raises(p.ProtocolError, match="duty outside"):
        p.encode(p.Command(HEADER, p.RUN, 0.0, values))
    body = p.COMMAND_BODY.pack(p.RUN, bytes(3), 0.0, *values)
    with pytest.raises(p.ProtocolError, match="duty outside"):
        p.decode(p.seal(p.COMMAND, HEADER, body))


@pytest.mark.parametrize("body, match", [
    (p.COMMAND_BODY.pack(7, bytes(3), 0.0, *[0.0] * 6), "unknown command mode"),
    (p.COMMAND_BODY.pack(p.RUN, b"\0\1\0", 0.0, *[0.0] * 6), "reserved"),
    (p.COMMAND_BODY.pack(p.RUN, bytes(3), 0.0, *[0.0] * 6)[:-8], "command body of 52"),
])
def test_malformed_commands_name_the_problem(body, match):
    with pytest.raises(p.ProtocolError, match=match):
        p.decode(p.seal(p.COMMAND, HEADER, body))


def test_wrong_version_and_magic():
    data = bytearray(p.encode(p.Heartbeat(HEADER))[:-4])
    data[2] = 2
    with pytest.raises(p.ProtocolError, match="version 2"):
        p.decode(bytes(data) + struct.pack(">I", p.crc32(bytes(data))))
    data[2], data[0] = p.VERSION, ord("Z")
    with pytest.raises(p.ProtocolError, match="magic"):
        p.decode(bytes(data) + struct.pack(">I", p.crc32(bytes(data))))


def test_sequence_numbers_wrap_around():
    assert p.sequence_newer(1, 0xFFFFFFFF)
    assert p.sequence_newer(5, 4) and not p.sequence_newer(4, 5)
    assert not p.sequence_newer(7, 7)
    assert not p.sequence_newer(0xFFFFFFFF, 1)
