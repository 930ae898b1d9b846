"""Real-time sessions, packets that must be dropped, and the emulator's watchdog."""

import socket
import time

import numpy as np
import pytest

from spinexo.hil import make_link
from spinexo.hil import protocol as p
from spinexo.hil.link import DUTIES, READINGS
from spinexo.hil.session import HostSession, SessionConfig, parse_url
from spinexo.hil.standin import FirstOrderLegs
from spinexo.hil.stats import LinkStatistics

from .test_lockstep import OUTPUTS, STEP, in_process, link, run


def test_realtime_readings_follow_the_duties_the_cRIO_reports_applying(shared_emulator):
    """Replaying the applied duties of each tick in-process reproduces every reading."""
    process = shared_emulator
    url = parse_url(process.url)
    session = HostSession(url, LinkStatistics())
    try:
        session.open(SessionConfig(step=0.002, rt_mode=p.SOFT))
        readings = []
        for k in range(150):
            session.command(p.RUN, 0.0, np.full(6, 0.8 * np.sin(0.05 * k)))
            got = session.receive(time.monotonic_ns() + 50_000_000)
            if got is not None:
                readings.append(got[0].reading)
        deadline = time.monotonic_ns() + 20_000_000
        while (got := session.receive(deadline)) is not None:
            readings.append(got[0].reading)
    finally:
        session.command(p.STOP, 0.0, np.zeros(6))   # frees the shared emulator
        session.close()
    ticks = [r.tick for r in readings]
    assert ticks == list(range(1, len(ticks) + 1))       # loopback: nothing lost or reordered
    legs = FirstOrderLegs()
    legs.setup(0.0)
    for reading in readings:
        legs.set_inputs(reading.duty)
        legs.do_step(0.0, 0.002)
        assert np.array_equal(legs.get_outputs()[:6], reading.q)
    assert len({tuple(r.duty) for r in readings}) > 50    # the commands did get through


def test_soft_realtime_link_counts_what_happens(emulator):
    process = emulator("--loss", "0.05", "--fault-seed", "5")
    participant = make_link(process.url, DUTIES, OUTPUTS, 0.002, mode="soft", miss_limit=20)
    rows = run(participant, 300, step=0.002)
    stats = participant.metadata()["statistics"]
    assert len(rows) == 301 and participant.fault is None     # completed, losses counted
    assert stats["lost"] > 0 and stats["deadline_misses"] > 0
    assert stats["lost"] + stats["deadline_misses"] < 0.5 * 300


def test_foreign_packets_and_wrong_session_ids_are_dropped_and_counted(emulator):
    process = emulator()
    participant = link(process.url)
    intruder = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    intruder.bind(("127.0.0.1", 0))
    original = participant.do_step

    def attacked_step(time_, step):
        session = participant._session               # noqa: SLF001 -- the test plays intruder
        k = int(round(time_ / STEP))
        forged = p.Command(p.Header(session.session, k + 1000, 0), p.RUN, time_, np.ones(6))
        intruder.sendto(p.encode(forged), process_address)      # right session, foreign socket
        wrong = p.Command(p.Header(session.session ^ 1, k + 1000, 0), p.RUN, time_, np.ones(6))
        session.send(p.encode(wrong))                             # right socket, wrong session
        fake = p.Measurement(p.Header(session.session, k, 0),
                             p.Reading(k + 1, 0, k + 1, 0, np.zeros(6), np.zeros(6),
                                       np.zeros(6), np.zeros(2)))
        intruder.sendto(p.encode(fake), session.sock.getsockname())   # to the host
        original(time_, step)

    process_address = parse_url(process.url)
    participant.do_step = attacked_step
    try:
        remote = run(participant, 200)
    finally:
        intruder.close()
    stats = process.stop()
    assert np.array_equal(remote, in_process(200))           # never moved an actuator
    assert stats["rejected"]["foreign"] == 200
    assert stats["rejected"]["session"] >= 200
    assert participant.stats.rejected["foreign"] == 200


def test_watchdog_zeroes_the_duties_when_the_host_goes_silent(shared_emulator):
    process = shared_emulator
    session = HostSession(parse_url(process.url), LinkStatistics())
    watchdog = 0.05
    try:
        session.open(SessionConfig(step=0.002, rt_mode=p.SOFT, watchdog_ms=50))
        for _ in range(20):
            session.command(p.RUN, 0.0, np.full(6, 0.5))
            session.receive(time.monotonic_ns() + 20_000_000)
        _, last_command = session.command(p.RUN, 0.0, np.full(6, 0.5))
        zeroed = None                                      # the host now goes silent
        before = []
        end = time.monotonic_ns() + 2_000_000_000
        while zeroed is None and (got := session.receive(end)) is not None:
            reading, arrival = got[0].reading, got[1]
            if reading.status & p.STATUS_WATCHDOG:
                zeroed = (reading, arrival)
            else:
                before.append(reading)
    finally:
        session.command(p.STOP, 0.0, np.zeros(6))   # frees the shared emulator
        session.close()
    assert zeroed is not None
    reading, arrival = zeroed
    assert not np.any(reading.duty)
    assert all(np.all(r.duty == 0.5) for r in before[-5:])
    # not before the timeout (the emulator's own clock), and not much after it
    assert watchdog - 0.004 <= (arrival - last_command) * 1e-9 <= watchdog + 0.25


@pytest.mark.parametrize("mode", ["lockstep", "soft"])
def test_stop_is_sent_with_zero_duties_on_a_fault(emulator, mode):
    process = emulator()
    participant = make_link(process.url, DUTIES, READINGS, STEP, mode=mode)
    participant.setup(0.0)
    try:
        participant.set_inputs(np.full(6, 0.3))
        participant.do_step(0.0, STEP)
        participant.set_inputs(np.array([0.1, np.nan, 0, 0, 0, 0]))
        with pytest.raises(Exception, match="duty is not finite"):
            participant.do_step(STEP, STEP)
    finally:
        participant.terminate()
    stats = process.stop()
    closed = [line for line in process.lines if "closed" in line]
    assert len(closed) == 1 and "stopped by the host" in closed[0]
    assert stats["counts"]["commands"] == 2          # the run command and one stop
