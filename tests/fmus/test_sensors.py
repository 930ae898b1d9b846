"""sensors: quantisation step, offsets and gains, noise spread, seeds, FSR curve and hysteresis."""

import numpy as np
import pytest

from tests.fmus.slave import Slave

QUIET = {"noise": False, "pot_offset_spread": 0.0, "pot_gain_spread": 0.0, "fsr_gain_spread": 0.0}
LSB_VOLTS = 20.0 / 4096
LSB_METRES = LSB_VOLTS * 0.05 / 5.0          # stroke 50 mm over a 5 V potentiometer


def _sweep(slave, inputs):
    out = []
    for values in inputs:
        slave.set(values)
        out.append(slave.get(["q_meas[1]", "f_meas[1]"]))
        slave.step(1e-3)
    return np.array(out)


def test_quantisation_step_and_error(fmus):
    lengths = 0.16 + np.linspace(0.0, 1e-3, 400)
    with Slave(fmus["sensors"]) as slave:
        slave.init(QUIET)
        measured = _sweep(slave, [{"q[1]": q} for q in lengths])[:, 0]
    steps = np.diff(np.unique(measured))
    np.testing.assert_allclose(steps, LSB_METRES, rtol=1e-6)
    assert np.max(np.abs(measured - lengths)) <= LSB_METRES / 2 * (1 + 1e-9)


def test_offset_and_gain_errors_give_their_mean_error(fmus):
    params = {**QUIET, "pot_offset[1]": 0.02, "pot_gain_error[1]": 0.01}
    lengths = np.random.default_rng(0).uniform(0.152, 0.198, 500)
    with Slave(fmus["sensors"]) as slave:
        slave.init(params)
        measured = _sweep(slave, [{"q[1]": q} for q in lengths])[:, 0]
    expected = 0.02 * 0.05 / 5.0 + 0.01 * (lengths - 0.15)     # offset in metres + gain error
    assert np.mean(measured - lengths - expected) == pytest.approx(0.0, abs=LSB_METRES / 10)


def test_noise_spread_matches_its_parameter_and_the_seed_reproduces_it(fmus):
    runs = {}
    for seed in (1, 1, 2):
        with Slave(fmus["sensors"]) as slave:
            slave.init({**QUIET, "noise": True, "pot_noise": 0.02, "seed": seed})
            runs.setdefault(seed, []).append(_sweep(slave, [{"q[1]": 0.175}] * 2000)[:, 0])
    first, again = runs[1]
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, runs[2][0])
    spread = 0.02 * 0.05 / 5.0                                  # 0.02 V rms in metres
    assert np.std(first) == pytest.approx(np.hypot(spread, LSB_METRES / np.sqrt(12)), rel=0.06)
    assert np.mean(first) == pytest.approx(0.175, abs=3 * spread / np.sqrt(2000) + LSB_METRES / 2)


def test_part_to_part_spread_is_seeded(fmus):
    offsets = []
    for seed in range(40):
        with Slave(fmus["sensors"]) as slave:
            slave.init({"noise": False, "pot_gain_spread": 0.0, "pot_offset_spread": 0.01,
                        "seed": seed}, {"q[1]": 0.175})
            offsets.append(slave.get(["q_meas[1]"])[0] - 0.175)
    assert np.std(offsets) == pytest.approx(0.01 * 0.05 / 5.0, rel=0.35)


def test_fsr_follows_the_nominal_curve_and_saturates(fmus):
    forces = [0.5, 2.0, 10.0, 20.0, 60.0, 500.0]
    with Slave(fmus["sensors"]) as slave:
        slave.init({**QUIET, "fsr_hysteresis": 0.0})
        measured = _sweep(slave, [{"f_pad[1]": f} for f in forces])[:, 1]
    # quantisation of the divider voltage limits the resolution, more so at high force
    np.testing.assert_allclose(measured[:3], forces[:3], rtol=0.02)
    assert measured[4] == pytest.approx(60.0, rel=0.25)
    assert measured[-1] == 100.0                                  # clipped at fsr_max_force
    with Slave(fmus["sensors"]) as slave:
        slave.init(QUIET, {"f_pad[1]": 0.0})
        assert slave.get(["f_meas[1]"]) == [0.0]                  # unloaded: 10 MOhm -> 0 N


def test_fsr_hysteresis_reads_high_while_unloading(fmus):
    loading = [{"f_pad[1]": f} for f in np.linspace(0.0, 10.0, 50)]
    unloading = [{"f_pad[1]": f} for f in np.linspace(10.0, 8.0, 20)]
    with Slave(fmus["sensors"]) as slave:
        slave.init(QUIET)
        up = _sweep(slave, loading)[-1, 1]
        down = _sweep(slave, unloading)[-1, 1]
    assert up == pytest.approx(10.0, rel=0.02)
    assert down == pytest.approx(8.8, rel=0.02)                   # remembers 10 N, capped at 1.1 x 8
