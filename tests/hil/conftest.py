"""Emulator processes on loopback, always killed at the end of the test (or the session) that
started them."""

import pytest

from .processes import EmulatorProcess


@pytest.fixture
def emulator():
    """``emulator(*cli_options)`` starts one; every one started is killed at teardown."""
    started = []

    def start(*options: str) -> EmulatorProcess:
        process = EmulatorProcess(*options)
        started.append(process)
        return process

    yield start
    for process in started:
        process.kill()


@pytest.fixture(scope="session")
def shared_emulator():
    """One stand-in emulator for the tests that need no options and read no counters (each
    ends its sessions with a stop, so the next test's HELLO is not refused as busy)."""
    process = EmulatorProcess()
    yield process
    process.kill()
