"""An emulator process on loopback (the fixtures kill every one they start)."""

import json
import selectors
import subprocess
import sys


# The crio-emulator command alone (its own register/handler): the full ``spinexo`` CLI imports
# every area's commands, which costs about 2 s more per process.
ALONE = ("import argparse, sys; from spinexo.hil.commands import register; "
         "parser = argparse.ArgumentParser(); register(parser.add_subparsers()); "
         "args = parser.parse_args(); sys.exit(args.handler(args))")


class EmulatorProcess:
    """The stand-in hardware unless the options name a ``--diagram``; ``full_cli``: started as
    ``python -m spinexo.cli crio-emulator ...``."""

    def __init__(self, *options: str, full_cli: bool = False):
        hardware = () if "--diagram" in options else ("--hardware", "standin")
        launch = ["-m", "spinexo.cli"] if full_cli else ["-c", ALONE]
        self.proc = subprocess.Popen(
            [sys.executable, *launch, "crio-emulator", "--port", "0", *hardware, *options],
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
