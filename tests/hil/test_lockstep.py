"""Lock-step runs through UDP against the emulator process equal the in-process hardware."""

import numpy as np
import pytest

from spinexo.cosim import StepError
from spinexo.errors import SpinexoError
from spinexo.hil import make_link
from spinexo.hil.link import DUTIES, READINGS
from spinexo.hil.standin import FirstOrderLegs

STEP = 0.001
OUTPUTS = READINGS + ["q_dot[1]", "q[6]"]


def controller(k: int, y: np.ndarray) -> np.ndarray:
    """A feedback law on the measurements (so any wrong reading changes the trajectory)."""
    target = 0.18 + 0.01 * np.sin(2 * np.pi * k * STEP + np.arange(6))
    return 40.0 * (target - y[:6]) - 0.002 * y[6:12]


def run(participant, steps: int, duty_scale: float = 1.0, step: float = STEP) -> np.ndarray:
    """Master-style loop; returns the outputs after each step (rows), also after a fault."""
    rows = []
    participant.setup(0.0)
    try:
        participant.set_inputs(np.zeros(6))
        y = participant.get_outputs().copy()
        participant.exit_initialization()
        rows.append(y)
        for k in range(steps):
            participant.set_inputs(duty_scale * controller(k, y))
            participant.do_step(k * step, step)
            y = participant.get_outputs().copy()
            rows.append(y)
    finally:
        participant.terminate()
        run.rows = np.array(rows)
    return run.rows


def in_process(steps: int, duty_scale: float = 1.0) -> np.ndarray:
    legs = FirstOrderLegs()
    index = [legs.outputs.index(name) for name in OUTPUTS]

    class Selected(FirstOrderLegs):
        outputs = OUTPUTS

        def get_outputs(self):
            return super().get_outputs()[index]

    return run(Selected(), steps, duty_scale)


def link(url, **options):
    return make_link(url, DUTIES, OUTPUTS, STEP, mode="lockstep", **options)


def test_lockstep_equals_in_process(shared_emulator):
    process = shared_emulator
    reference = in_process(600)
    remote = run(link(process.url), 600)
    assert np.max(np.abs(remote - reference)) <= 1e-12
    assert np.ptp(reference[:, 0]) > 1e-3          # the legs moved: the comparison means something


@pytest.mark.parametrize("faults, counted", [
    (("--loss", "0.1"), "lost"),
    (("--duplicate", "0.2", "--reorder", "0.2", "--reorder-ms", "3"), "duplicate"),
    (("--corrupt", "0.15"), "rejected"),
])
def test_faulty_channel_still_equals_in_process(emulator, faults, counted):
    process = emulator(*faults, "--fault-seed", "3")
    reference = in_process(400)
    participant = link(process.url, reply_timeout=0.01)
    remote = run(participant, 400)
    stats = participant.metadata()["statistics"]
    emulator_stats = process.stop()
    assert np.max(np.abs(remote - reference)) <= 1e-12  # nothing corrupted was taken as data
    assert stats[counted] > 0
    assert emulator_stats["counts"]["commands"] == 400 + 1        # + the final stop
    if counted == "rejected":
        assert emulator_stats["rejected"]["corrupt"] > 0


def test_saturated_duties_are_clipped_before_sending(shared_emulator):
    process = shared_emulator
    participant = link(process.url)
    participant.setup(0.0)
    try:
        participant.set_inputs(np.array([3.0, -2.0, 0.5, 1.0, -1.0, 0.0]))
        participant.do_step(0.0, STEP)
        applied = participant._channels     # noqa: SLF001 -- q, f, aux; duty is in the packet
    finally:
        participant.terminate()
    assert participant.stats.saturated_duties == 2
    reference = FirstOrderLegs()
    reference.setup(0.0)
    reference.set_inputs(np.array([1.0, -1.0, 0.5, 1.0, -1.0, 0.0]))
    reference.do_step(0.0, STEP)
    assert np.array_equal(applied[:12], reference.get_outputs()[:12])


def test_burst_longer_than_the_miss_limit_stops_the_run_safely(emulator):
    process = emulator("--burst-rate", "0.01", "--burst-length", "40", "--fault-seed", "1")
    participant = link(process.url, miss_limit=3, reply_timeout=0.005)
    with pytest.raises(StepError, match="after 4 attempts"):
        run(participant, 2000)
    rows = run.rows
    assert 1 < len(rows) < 2001
    assert np.array_equal(rows, in_process(len(rows) - 1))   # all recorded so far is right
    assert participant.fault and "attempts" in participant.fault
    stats = process.stop()
    assert stats["counts"]["commands"] < 2000      # the final stop may be lost in the burst


def test_killed_emulator_is_noticed_within_the_miss_limit(emulator):
    process = emulator()
    participant = link(process.url, miss_limit=2, reply_timeout=0.01)
    participant.setup(0.0)
    steps = 0
    try:
        for k in range(200):
            if k == 100:
                process.kill()
            participant.set_inputs(np.full(6, 0.1))
            participant.do_step(k * STEP, STEP)
            steps += 1
    except StepError as error:
        assert "after 3 attempts of 10 ms" in str(error)
    finally:
        participant.terminate()
    assert steps == 100
    assert participant.stats.lost == 3


def test_refusals_name_the_problem(shared_emulator):
    process = shared_emulator
    with pytest.raises(SpinexoError, match=r"unsupported configuration.*\['x\[1\]'\]"):
        make_link(process.url, DUTIES, READINGS + ["x[1]"], STEP, mode="lockstep").setup(0.0)
    with pytest.raises(SpinexoError, match="expected udp://HOST:PORT"):
        make_link("tcp://127.0.0.1:1", DUTIES, READINGS, STEP)
    with pytest.raises(SpinexoError, match="inputs are"):
        make_link(process.url, DUTIES[:5], READINGS, STEP)
    with pytest.raises(SpinexoError, match="unknown option"):
        make_link(process.url, DUTIES, READINGS, STEP, speed=2)
    first = link(process.url)
    first.setup(0.0)
    try:
        with pytest.raises(SpinexoError, match="session refused: busy"):
            link(process.url).setup(0.0)
    finally:
        first.terminate()
