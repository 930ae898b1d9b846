"""torso: the obstacle law, pad forces consistent with the wrench, the preloaded environments."""

import numpy as np
import pytest

from spinexo.fmus.pads import default_pads, pad_wrench
from spinexo.model import SGP
from tests.fmus.slave import Slave

WRENCH = [f"f_ext[{i}]" for i in range(1, 7)]
PADS = [f"f_pad[{i}]" for i in range(1, 7)]
HOME = SGP.default().home_pose


def _pose(x):
    return {f"x[{i}]": x[i - 1] for i in range(1, 7)}


def _twist(v):
    return {f"v[{i}]": v[i - 1] for i in range(1, 7)}


def test_obstacle_is_a_spring_damper_beyond_its_face(fmus):
    """Scripted push: the platform origin moves at constant speed from home towards (-5, -10) mm
    and beyond; the force is K_o d + C_o d_dot along the face normal once d > 0, else zero."""
    k_o, c_o = 14000.0, 100.0
    normal = np.array([1.0, 2.0, 0.0]) / np.sqrt(5.0)
    face = np.array([-0.005, -0.010, HOME[2]])
    velocity = -0.05 * normal                                   # 50 mm/s into the obstacle
    with Slave(fmus["torso"]) as slave:
        slave.init({"environment": 0})
        seen_contact = False
        for k in range(40):
            pose = HOME.copy()
            pose[:3] += velocity * k * 1e-2
            slave.set({**_pose(pose), **_twist(np.r_[velocity, 0, 0, 0])})
            depth = (face - pose[:3]) @ normal
            expected = max(0.0, k_o * depth + c_o * 0.05) * normal if depth > 0 else np.zeros(3)
            wrench = np.array(slave.get(WRENCH))
            np.testing.assert_allclose(wrench[:3], expected, atol=1e-9)
            np.testing.assert_array_equal(wrench[3:], 0.0)
            pads = np.array(slave.get(PADS))
            # the pads report the same horizontal force
            np.testing.assert_allclose(pad_wrench(*default_pads(), pads)[:2], expected[:2], atol=1e-9)
            assert slave.get(["obstacle_penetration"])[0] == pytest.approx(depth, abs=1e-15)
            seen_contact |= depth > 0
            slave.step(1e-2)
    assert seen_contact and depth > 5e-3


def test_obstacle_never_pulls(fmus):
    with Slave(fmus["torso"]) as slave:
        pose = HOME.copy()
        pose[:2] = [-0.0055, -0.011]                           # just inside the face
        slave.init({"environment": 0}, {**_pose(pose), **_twist([1.0, 2.0, 0, 0, 0, 0])})
        assert slave.get(WRENCH) == [0.0] * 6                  # leaving fast: no pull


@pytest.mark.parametrize("environment", [1, 2])
def test_pad_forces_make_up_the_wrench(fmus, environment):
    """f_ext is exactly the wrench of the pad forces at the pads (spinexo.fmus.pads), so the
    controller's estimator sees the truth through ideal sensors."""
    pose = HOME + [0.001, -0.0015, 0.0005, 0.004, -0.003, 0.02]
    with Slave(fmus["torso"]) as slave:
        slave.init({"environment": environment}, {**_pose(pose), **_twist([0.01, 0, 0, 0, 0, 0.1])})
        for _ in range(20):
            slave.step(1e-3)
        wrench, pads = np.array(slave.get(WRENCH)), np.array(slave.get(PADS))
    assert np.count_nonzero(pads) >= 3
    rotation = SGP.default().rotation(pose)
    np.testing.assert_allclose(wrench, pad_wrench(*default_pads(), pads, rotation), rtol=1e-12,
                               atol=1e-12)


def test_torso_segment_preload_and_stiffness_per_direction(fmus):
    stiffness = np.array([25000.0, 35000.0, 35000.0])
    _, normals = default_pads()
    k_pad = (normals ** 2) @ stiffness
    with Slave(fmus["torso"]) as slave:
        slave.init({"environment": 2})
        np.testing.assert_allclose(slave.get(PADS), k_pad * 4e-4, rtol=1e-12)
        pose = HOME.copy()
        pose[0] += 1e-3                                         # 1 mm along +x
        slave.set(_pose(pose))
        depth = 4e-4 + 1e-3 * normals[:, 0]
        np.testing.assert_allclose(slave.get(PADS), np.maximum(k_pad * depth, 0.0), rtol=1e-12)


def test_test_rig_starts_at_rest_in_contact(fmus):
    with Slave(fmus["torso"]) as slave:
        slave.init({"environment": 1})
        first = np.array(slave.get(PADS))
        for _ in range(200):
            slave.step(1e-3)
        assert np.all(first > 0)                                # in contact from t = 0
        np.testing.assert_allclose(slave.get(PADS), first, rtol=1e-9)   # already balanced


def test_default_pads_are_the_fmus_and_lie_on_the_ring(fmus):
    from fmpy import read_model_description

    starts = {v.name: v.start for v in read_model_description(str(fmus["torso"])).modelVariables}
    positions, normals = default_pads()
    for j in range(6):
        for k in range(3):
            assert float(starts[f"pad_position[{j + 1},{k + 1}]"]) == positions[j, k]
            assert float(starts[f"pad_normal[{j + 1},{k + 1}]"]) == normals[j, k]
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)
    np.testing.assert_allclose((positions[:, 0] / 0.065) ** 2 + (positions[:, 1] / 0.085) ** 2, 1.0)
    assert np.all(np.einsum("ij,ij->i", positions, normals) < 0)      # normals point inward
