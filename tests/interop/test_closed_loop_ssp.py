"""The closed loop (plant, torso, sensors, exported controller) as an SSP file, run by libcosim
and fmpy.ssp: equal to our master (Jacobi) to 1e-9, and where not bit for bit, the exact
reason, checked by making our master do the same."""

import numpy as np
import pytest

from spinexo.cosim.diagram import diagram_from_dict
from spinexo.cosim.ssp import export_ssp
from spinexo.interop import matrix

STEPS = matrix.LOOP_STEPS


@pytest.fixture(scope="module")
def loop(controller_fmu, interop_dir):
    raw = matrix.closed_loop(controller_fmu)
    ssp = interop_dir / "closed_loop.ssp"
    assert export_ssp(diagram_from_dict(raw), ssp) == []  # every component is an FMU
    return raw, ssp, matrix.run_spinexo(raw, STEPS)


def test_the_loop_moves_and_the_ssp_round_trip_is_exact(loop):
    raw, ssp, ours = loop
    assert np.ptp(ours["plant.x[2]"]) > 1e-3  # the platform moves (m): a loop worth comparing
    assert matrix.compare(ours, matrix.run_spinexo_ssp(ssp, STEPS)).status == "equal"


def test_libcosim_equals_our_jacobi_and_bit_for_bit_with_its_step_sizes(loop, monkeypatch):
    from spinexo.cosim.fmu import Fmu2Participant

    raw, ssp, ours = loop
    theirs = matrix.run_libcosim_ssp(ssp, STEPS)
    assert set(theirs) == set(ours)  # every output of every FMU
    cell = matrix.compare(ours, theirs)
    assert cell.status == "close" and cell.error < 1e-12
    # The reason: libcosim's time is integer nanoseconds; it hands each doStep the step
    # t_{k+1} - t_k computed in doubles, which is off 1 ms by an ulp at some k, and the plant's
    # RK4 depends on the step. Handed the same step sizes, our master gives libcosim's run.
    do_step = Fmu2Participant.do_step

    def libcosim_step(self, time, step):
        k, n = round(time / matrix.STEP), round(step / matrix.STEP)
        start, end = (k * 1_000_000) / 1e9, ((k + n) * 1_000_000) / 1e9
        do_step(self, start, end - start)

    monkeypatch.setattr(Fmu2Participant, "do_step", libcosim_step)
    assert matrix.compare(matrix.run_spinexo(raw, STEPS), theirs).status == "equal"


def test_fmpy_ssp_differs_only_by_its_zero_start(loop):
    raw, ssp, ours = loop
    theirs = matrix.run_fmpy_ssp(ssp, raw, STEPS)
    # fmpy.ssp starts every connector at 0.0 instead of the initial outputs: in its first step
    # the controller reads q_meas = 0, forward kinematics fails and the supervisor latches
    # (fk_failure); the platform is left to gravity. Our master with every input held at 0
    # over the first step is the same run.
    assert np.all(theirs["controller.supervisor_tripped"] == 1.0)
    assert int(theirs["controller.supervisor_reason"][0]) & 16
    assert matrix.compare(matrix.run_spinexo(matrix.zero_first_step(raw), STEPS), theirs).status == "equal"
    # and the reason is needed: without it the runs are far apart
    assert not np.any(ours["controller.supervisor_tripped"][:150])
    assert matrix.compare(ours, theirs).status == "differs"
