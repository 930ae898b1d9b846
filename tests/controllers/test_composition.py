"""Registry, composition and the fast evaluator (identical to python-control's evaluation)."""

import control
import numpy as np
import pytest

from spinexo.blocks import ModelTerms, make_block, names
from spinexo.blocks.core import MM
from spinexo.controllers import CONTROLLERS, OUTPUTS, make_controller
from spinexo.controllers.fast import compile
from spinexo.errors import SpinexoError

from .closed_loop import simulate


@pytest.mark.parametrize("name", CONTROLLERS)
def test_compiled_equals_python_control_along_a_closed_loop(sgp, name):
    controller = make_controller(name, trajectory={"delta_x_mm_deg": [5, -5, 2, 0, 0, 1],
                                                   "t_f": 0.5})
    fast = compile(controller)
    assert (fast.input_labels, fast.output_labels, fast.state_labels, fast.dt) == \
        (controller.input_labels, controller.output_labels, controller.state_labels,
         controller.dt)
    run = simulate(fast, sgp, 0.06, push=lambda t: np.full(6, 2.0))
    x = np.zeros(fast.nstates)
    for k, t in enumerate(run.time):
        u = np.concatenate((sgp.leg_lengths(run.state[k, :6]), np.full(6, 2.0)))
        assert np.array_equal(controller.output(t, x, u), fast.output(t, x, u))
        x_next = controller.dynamics(t, x, u)
        assert np.array_equal(x_next, fast.dynamics(t, x, u))
        x = x_next


def test_the_zero_state_starts_at_home(sgp):
    fast = compile(make_controller("impedance"))
    u = np.concatenate((sgp.leg_lengths(sgp.home_pose), np.zeros(6)))
    y = fast.output(0.0, np.zeros(fast.nstates), u)
    assert fast.output_labels == OUTPUTS
    np.testing.assert_allclose(y[OUTPUTS.index("X_hat[1]"):][:6], sgp.home_pose, atol=1e-12)
    assert y[OUTPUTS.index("fk_ok")] == 1.0


def gain(name, inputs, outputs):
    return make_block(name, inputs=inputs, outputs=outputs, states=[],
                      output_fn=lambda t, x, u: 2.0 * u)


def test_an_algebraic_loop_is_reported_with_its_path():
    a, b = gain("a", ["p"], ["r"]), gain("b", ["r"], ["p"])
    loop = control.interconnect([a, b], inputs=[], outputs=["r"], dt=1e-3, check_unused=False)
    with pytest.raises(SpinexoError, match=r"algebraic loop: (a -> b -> a|b -> a -> b)"):
        compile(loop)
    delay = make_block("b", inputs=["r"], outputs=["p"], states=["m"],
                       output_fn=lambda t, x, u: x, update_fn=lambda t, x, u: u,
                       direct_feedthrough=False)
    fine = compile(control.interconnect([a, delay], inputs=[], outputs=["r"], dt=1e-3,
                                        check_unused=False))
    assert fine.output(0.0, [3.0], []).tolist() == [6.0]


def test_a_block_can_be_swapped_by_dotted_path(sgp):
    swapped = make_controller("idc", trajectory={"factory": "spinexo.blocks:trajectory",
                                                 "kind": "multisine", "amplitude": 0.001})
    assert swapped.syslist[0].profile.amplitude.tolist() == [0.001] * 6


@pytest.mark.parametrize("call, where, text", [
    (lambda: make_controller("impedence"), "controller", "did you mean 'impedance'"),
    (lambda: make_controller("idc", law={"K_pp": 3}), "controller idc.law.K_pp",
     "did you mean 'K_p'"),
    (lambda: make_controller("idc", lawz={}), "controller idc.lawz", "did you mean 'law'"),
    (lambda: make_controller("lqr", law={"R": -1}), "controller lqr.law.R", "positive definite"),
    (lambda: make_controller("aidc", law={"K_p": -1}), "controller aidc.law.K_p", "Hurwitz"),
    (lambda: make_controller("idc", dt=0), "controller idc.dt", "positive"),
    (lambda: make_controller("idc", trajectory={"factory": "nowhere:thing"}),
     "controller idc.trajectory.factory", "cannot import"),
])
def test_parameter_errors_name_the_field(call, where, text):
    with pytest.raises(SpinexoError) as info:
        call()
    assert info.value.where == where and text in info.value.problem


def test_units_in_names_convert_once(sgp):
    model = ModelTerms(sgp)
    from spinexo.blocks import supervisor, trajectory
    a = trajectory(model, start_pose_mm_deg=[1, 2, 128.54, 3, 4, 5])
    b = trajectory(model, start_pose=[1 * MM, 2 * MM, 128.54 * MM] + np.deg2rad([3, 4, 5]).tolist())
    np.testing.assert_allclose(a.output(0, [], []), b.output(0, [], []), rtol=1e-15)
    with pytest.raises(SpinexoError, match="not both"):
        supervisor(model, velocity_limit=0.05, velocity_limit_mm_s=50)
    assert names("q_meas", 2) == ["q_meas[1]", "q_meas[2]"]
