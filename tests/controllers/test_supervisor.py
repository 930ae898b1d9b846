"""The supervisor trips within one control period and no duty grows after it."""

import numpy as np
import pytest

from spinexo.blocks.supervisor import describe
from spinexo.controllers import make_controller
from spinexo.controllers.fast import compile

from .closed_loop import simulate

MOVE = {"delta_x_mm_deg": [10, 10, 0, 0, 0, 2], "t_f": 2.0}
FAULT_AT = 800   # control period of the fault


def fault_run(sgp, hardware, supervisor=None):
    controller = make_controller("idc", trajectory=MOVE, law={"K_p": 400, "K_d": 40},
                                 supervisor=supervisor or {})
    return simulate(compile(controller), sgp, 1.5, hardware=hardware)


def spike(k, q, f):
    return q, (np.array([0, 0, 150.0, 0, 0, 0]) if k >= FAULT_AT else f)


def outside(sgp):
    far = sgp.home_pose + np.array([0.03, 0, 0, 0, 0, 0])   # x = 30 mm > 25 mm (Table I)
    return lambda k, q, f: (sgp.leg_lengths(far) if k >= FAULT_AT else q, f)


def frozen():
    held = {}

    def hardware(k, q, f):
        if k == FAULT_AT:
            held["q"] = q.copy()
        return (held["q"] if k >= FAULT_AT else q), f
    return hardware


@pytest.mark.parametrize("case", ["pad_force", "workspace", "frozen_sensor"])
def test_supervisor_trips_and_ramps_down(sgp, case):
    if case == "pad_force":
        run = fault_run(sgp, spike)
    elif case == "workspace":
        run = fault_run(sgp, outside(sgp))
    else:   # the legs hold the platform's weight with duties of a few per cent
        run = fault_run(sgp, frozen(), supervisor={"frozen_min_duty": 0.005})
    tripped = run.signal("supervisor_tripped")
    first = int(np.argmax(tripped > 0))
    assert tripped[:FAULT_AT].max() == 0
    # a frozen reading first repeats at FAULT_AT + 1; the 100th repetition (default) trips
    expected = FAULT_AT if case != "frozen_sensor" else FAULT_AT + 100
    assert first <= expected, (first, expected)
    assert tripped[first:].min() == 1
    assert case in describe(run.signal("supervisor_reason")[-1])
    duty = np.abs(run.signal("duty"))
    assert np.all(np.diff(duty[first - 1:], axis=0) <= 1e-15)
    assert duty[-1].max() == 0.0
