"""Sample packets of every type, shared by the protocol and fuzz tests."""

import numpy as np

from spinexo.hil import protocol as p

HEADER = p.Header(session=0x01020304, sequence=0xFFFFFFFE, time_ns=123456789012345)


def reading(n_aux=0):
    return p.Reading(7, 99, 8, p.STATUS_HOLDING | 0b101, np.linspace(0.15, 0.2, 6),
                     np.arange(6) * 1.5, np.full(6, -0.25), np.arange(n_aux) * 0.5)


def packets():
    return [
        p.Hello(HEADER, 42, 1_000_000, p.SOFT, 10, 100, 2000, 0.25, ("x[1]", "q_dot[6]")),
        p.Welcome(HEADER, 42, p.ACCEPTED, 1_000_000, reading(2)),
        p.Command(HEADER, p.RUN, 1.5, np.array([1.0, -1.0, 0.0, 0.5, -0.5, 1e-3])),
        p.Measurement(HEADER, reading()),
        p.Measurement(HEADER, reading(3)),
        p.Heartbeat(HEADER),
    ]
