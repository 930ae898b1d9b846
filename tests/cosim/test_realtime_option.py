"""``spinexo run --rt-priority``: the run's process gets SCHED_FIFO (a subprocess, so the test
session's own scheduling is untouched), and a priority the OS refuses is one clear error."""

import subprocess
import sys
from pathlib import Path

DATA = Path(__file__).with_name("data")
PROBE = ("import os, sys; from spinexo.cli import main; code = main(sys.argv[1:]); "
         "print('policy', os.sched_getscheduler(0)); sys.exit(code)")


def _run(tmp_path, priority):
    return subprocess.run([sys.executable, "-c", PROBE, "run", str(DATA / "chain.toml"), "--no-progress",
                           "--out", str(tmp_path), "--rt-priority", str(priority)],
                          capture_output=True, text=True, timeout=120)


def test_run_under_sched_fifo(tmp_path):
    import os

    run = _run(tmp_path, 10)
    if "Operation not permitted" in run.stderr:  # an unprivileged machine: the message is the check
        assert "run --rt-priority: cannot set SCHED_FIFO priority 10" in run.stderr
        return
    assert run.returncode == 0, run.stderr
    assert f"policy {os.SCHED_FIFO}" in run.stdout


def test_a_priority_out_of_range_is_one_clear_error(tmp_path):
    run = _run(tmp_path, 1000)
    assert run.returncode == 2
    assert "run --rt-priority: cannot set SCHED_FIFO priority 1000" in run.stderr
    assert "Traceback" not in run.stderr
