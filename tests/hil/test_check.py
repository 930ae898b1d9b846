"""crio-check passes against the emulator and fails against a cRIO that breaks a rule."""

import threading

import pytest

from spinexo.cli import main
from spinexo.hil.check import run_check
from spinexo.hil.emulator import Emulator
from spinexo.hil.standin import FirstOrderLegs
from spinexo.model import SGP


class CarelessEmulator(Emulator):
    """Takes commands from any address (the rule it breaks)."""

    def _handle(self, data, sender):
        if self.session is not None:
            sender = self.session.peer
        super()._handle(data, sender)


@pytest.fixture
def served():
    """``served(EmulatorClass)`` -> url of it, serving in a thread until the test ends."""
    stops, threads = [], []

    def start(kind=Emulator):
        emulator = kind(FirstOrderLegs, SGP.default().stroke_limits)
        host, port = emulator.bind()
        stop = threading.Event()
        thread = threading.Thread(target=emulator.serve, args=(stop.is_set,), daemon=True)
        thread.start()
        stops.append(stop)
        threads.append(thread)
        return f"udp://{host}:{port}"

    yield start
    for stop, thread in zip(stops, threads):
        stop.set()
        thread.join(timeout=5)


def test_check_passes_against_the_emulator(emulator, capsys):
    process = emulator()
    code = main(["crio-check", process.url, "--mode", "lockstep", "--cycles", "200",
                 "--watchdog-ms", "50"])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "FAIL" not in out and out.count("PASS") == 14
    assert "verdict: PASS" in out


def test_check_fails_a_cRIO_that_takes_foreign_commands(served):
    verdicts = {v.requirement: v for v in run_check(served(CarelessEmulator), mode="lockstep",
                                                    cycles=50, watchdog_ms=50)}
    assert verdicts["rejects foreign address"].passed is False
    assert verdicts["rejects bad CRC"].passed is True


def test_check_reports_nobody_answering():
    verdicts = run_check("udp://127.0.0.1:9", mode="lockstep", cycles=10, handshake_timeout=0.3)
    assert [(v.requirement, v.passed) for v in verdicts] == [("handshake", False)]
    assert "no answer to HELLO within 0.3 s" in verdicts[0].detail
