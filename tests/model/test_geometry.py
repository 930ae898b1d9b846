import numpy as np
import pytest

from spinexo.errors import SpinexoError
from spinexo.model import SGP
from spinexo.model.design import DesignChoice, joint_layout
from spinexo.model.parameters import MM, default_path
from spinexo.model.workspace import check_workspace, table_i_poses


def test_default_geometry_covers_table_i_inside_stroke(sgp):
    corners = check_workspace(sgp, points_per_axis=3)
    grid = check_workspace(sgp, points_per_axis=9)
    assert len(corners.poses) == 27 and len(grid.poses) == 729
    assert corners.worst_stroke_margin > 3 * MM
    assert grid.worst_stroke_margin > 3 * MM
    assert grid.worst_condition < 5


def test_home_pose_is_at_mid_stroke(sgp):
    low, high = sgp.stroke_limits
    assert np.allclose(sgp.leg_lengths(sgp.home_pose), (low + high) / 2, atol=2e-6)


def test_table_i_poses_include_every_combination_of_extremes(sgp):
    poses = table_i_poses(sgp, 3) - sgp.home_pose
    extremes = {tuple(np.sign(np.round(p[[0, 1, 5]], 9))) for p in poses}
    assert len(extremes) == 27


def test_shipped_joints_follow_the_documented_design(sgp):
    p = sgp.params
    base, platform = joint_layout(DesignChoice(), p.retracted_length + p.stroke / 2)
    assert np.allclose(base, p.base_joints, atol=0.002 * MM)
    assert np.allclose(platform, p.platform_joints, atol=0.002 * MM)


def _write_variant(tmp_path, old, new):
    text = default_path().read_text()
    assert old in text
    path = tmp_path / "robot.toml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("old, new, message", [
    ("mass = 0.502", "", r"robot.toml: platform.mass: missing field"),
    ("mass_piston = 0.0475", "mass_piston = -0.0475", r"robot.toml: legs.mass_piston: must be positive"),
    ("pose = [0.0, 0.0, 128.54", "pose = [0.0, 0.0, 228.54", r"robot.toml: home.pose: leg 1 .* unreachable"),
    ("stroke_mm = [50.0,", "stroke_mm = [0.0,", r"robot.toml: legs.stroke_mm: must be positive"),
    ("inertia = [2.566e-3, 1.663e-3, 4.229e-3]", "inertia = [2.566e-3, 1.663e-3]",
     r"robot.toml: platform.inertia: expected shape \(3,\)"),
])
def test_bad_robot_file_names_the_field(tmp_path, old, new, message):
    with pytest.raises(SpinexoError, match=message):
        SGP.from_file(_write_variant(tmp_path, old, new))


def test_singular_home_pose_is_rejected(tmp_path):
    """All platform joints at one point: the Jacobian's rotation columns vanish."""
    text = default_path().read_text()
    start = text.index("joints_mm = [", text.index("[platform]"))
    end = text.index("],\n]", start) + 4
    path = tmp_path / "robot.toml"
    path.write_text(text[:start] + "joints_mm = " + str([[0.0, 0.0, 0.0]] * 6) + text[end:])
    with pytest.raises(SpinexoError, match="home.pose: .*singular"):
        SGP.from_file(path)


def test_missing_file_and_bad_toml(tmp_path):
    with pytest.raises(SpinexoError, match="file not found"):
        SGP.from_file(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = ")
    with pytest.raises(SpinexoError, match="bad.toml: not valid TOML"):
        SGP.from_file(bad)


def test_shipped_design_is_the_documented_optimum(sgp):
    """Re-running the design's optimisation from the shipped numbers finds nothing better than
    a 1 % lower worst condition number, and keeps the 3.5 mm stroke margin."""
    from spinexo.model.design import STROKE_MARGIN, evaluate, optimise

    p = sgp.params
    mid, half = p.retracted_length + p.stroke / 2, p.stroke / 2
    shipped_margin, shipped_condition = evaluate(DesignChoice(), mid, half)
    margin, condition = evaluate(optimise(mid, half, DesignChoice()), mid, half)
    assert shipped_margin > STROKE_MARGIN - 1e-6 and margin > STROKE_MARGIN - 1e-6
    assert 0.99 * shipped_condition <= condition <= shipped_condition
