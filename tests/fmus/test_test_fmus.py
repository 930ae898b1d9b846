"""The two test FMUs of the master: the gain (feedthrough) and the oscillator (RK4 state)."""

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException

from tests.fmus.slave import Slave


def test_gain_declares_and_has_direct_feedthrough(fmus):
    description = read_model_description(str(fmus["test_gain"]))
    (output,) = description.outputs
    assert [d.name for d in output.dependencies] == ["u"]
    with Slave(fmus["test_gain"]) as slave:
        slave.init({"k": -2.5}, {"u": 1.0})
        slave.set({"u": 3.0})                      # no step: the output follows at once
        assert slave.get(["y"]) == [-7.5]
        slave.step(1e-3)
        slave.set({"k": 4.0})                      # k is tunable
        assert slave.get(["y"]) == [12.0]


def _python_rk4(x, v, u, m, k, c, dt, n):
    def f(x, v):
        return v, (u - c * v - k * x) / m
    for _ in range(n):
        k1 = f(x, v)
        k2 = f(x + 0.5 * dt * k1[0], v + 0.5 * dt * k1[1])
        k3 = f(x + 0.5 * dt * k2[0], v + 0.5 * dt * k2[1])
        k4 = f(x + dt * k3[0], v + dt * k3[1])
        x += dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v += dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return x, v


def test_oscillator_is_rk4_with_the_internal_step(fmus):
    params = {"m": 0.7, "k": 250.0, "c": 3.0, "x0": 0.02, "v0": -0.1, "internal_step": 2.5e-4}
    with Slave(fmus["test_oscillator"]) as slave:
        slave.init(params, {"u": 1.5})
        x, v = slave.get(["x", "v"])
        assert (x, v) == (0.02, -0.1)              # outputs at t0 are the initial state
        for _ in range(200):
            slave.step(1e-3)                        # 4 substeps of 0.25 ms each
            x, v = _python_rk4(x, v, 1.5, 0.7, 250.0, 3.0, 2.5e-4, 4)
        assert slave.get(["x", "v"]) == pytest.approx([x, v], abs=1e-14, rel=1e-12)


def test_oscillator_converges_to_the_analytic_free_response(fmus):
    m, k, c, x0 = 1.0, 100.0, 1.0, 0.01
    with Slave(fmus["test_oscillator"]) as slave:
        slave.init({"m": m, "k": k, "c": c, "x0": x0})
        times, xs = [], []
        for _ in range(500):
            slave.step(2e-3)
            times.append(slave.time)
            xs.append(slave.get(["x"])[0])
    t = np.array(times)
    zeta_w, w_d = c / (2 * m), np.sqrt(k / m - (c / (2 * m)) ** 2)
    exact = x0 * np.exp(-zeta_w * t) * (np.cos(w_d * t) + zeta_w / w_d * np.sin(w_d * t))
    assert np.max(np.abs(np.array(xs) - exact)) < 1e-12     # RK4 at 0.1 ms: error ~ h^4


def test_oscillator_no_feedthrough_declared(fmus):
    description = read_model_description(str(fmus["test_oscillator"]))
    assert {o.variable.name: o.dependencies for o in description.outputs} == {"x": [], "v": []}


@pytest.mark.parametrize("name, value, message", [
    ("m", -1.0, "parameter m = -1 is outside its range"),
    ("m", 0.0, "parameter m = 0 must be positive"),
    ("internal_step", 0.0, "parameter internal_step = 0 must be positive"),
])
def test_bad_parameter_fails_initialisation_naming_it(fmus, name, value, message):
    with Slave(fmus["test_oscillator"]) as slave:
        slave.start({name: value})
        with pytest.raises(FMICallException, match="fmi2ExitInitializationMode"):
            slave.fmu.exitInitializationMode()
        assert message in slave.errors()
