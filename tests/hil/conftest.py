"""An emulator process on loopback, always killed at the end of the test that started it."""

import json
import selectors
import subprocess
import sys

import pytest


class EmulatorProcess:
    def __init__(self, *options: str):
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "spinexo.cli", "crio-emulator", "--port", "0",
             "--hardware", "standin", *options],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        line = self._line(timeout=60.0)
        if not line.startswith("listening on "):
            self.kill()
            raise RuntimeError(f"emulator did not start: {line!r}")
        self.url = line.split()[2]
        self.lines: list[str] = []

    def _line(self, timeout: float) -> str:
        with selectors.DefaultSelector() as selector:
            selector.register(self.proc.stdout, selectors.EVENT_READ)
            if not selector.select(timeout):
                return ""
        return self.proc.stdout.readline().strip()

    def stop(self) -> dict:
        """SIGTERM; return the statistics it prints on the way out."""
        self.proc.terminate()
        out, _ = self.proc.communicate(timeout=10)
        self.lines = out.splitlines()
        stats = [line for line in self.lines if line.startswith("statistics ")]
        return json.loads(stats[-1][len("statistics "):])

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(timeout=10)
        self.proc.stdout.close()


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
