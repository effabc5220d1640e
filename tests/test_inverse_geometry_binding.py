"""The Rust inverse geometry through the binding: one call per tick, clear errors."""

import numpy as np
import pytest

from harness._core import InverseGeometry


@pytest.fixture()
def ik(model, half_sitting):
    return InverseGeometry(model, half_sitting)


def standing(model, q):
    return model.com(q), model.frame_pose(q, "RLEG_SOLE"), model.frame_pose(q, "LLEG_SOLE")


def test_standing_targets_solve_and_move_the_com(model, half_sitting, ik):
    com, rs, ls = standing(model, half_sitting)
    r = ik.solve(half_sitting, com, rs, ls, 0.0)
    e = r.errors
    assert (
        r.status == "solved"
        and max(e.com, e.right_position, e.left_position, e.right_rotation, e.left_rotation, e.waist_rotation) < 1e-5
    )
    target = com + np.array([0.01, 0.0, -0.02])
    q = half_sitting
    for _ in range(50):
        r = ik.solve(q, target, rs, ls, 0.0)
        q = r.q
    assert r.status == "solved"
    assert np.linalg.norm(model.com(q) - target) < 1e-5
    assert np.all(r.joint_targets >= model.lower_limits) and np.all(r.joint_targets <= model.upper_limits)
    assert r.joint_targets.shape == (30,) and r.joint_velocities.shape == (30,)


def test_bad_input_raises_named_errors(model, half_sitting, ik):
    com, rs, ls = standing(model, half_sitting)
    with pytest.raises(ValueError, match="IK target CoM is not finite"):
        ik.solve(half_sitting, [np.nan, 0, 0.8], rs, ls, 0.0)
    with pytest.raises(ValueError, match="com has length 2"):
        ik.solve(half_sitting, com[:2], rs, ls, 0.0)
    with pytest.raises(ValueError, match="length 36, expected 37"):
        ik.solve(half_sitting[:-1], com, rs, ls, 0.0)
    with pytest.raises(ValueError, match="right_sole must be a 4x4"):
        ik.solve(half_sitting, com, rs[:3], ls, 0.0)
    bad = ls.copy()
    bad[0, 3] = np.inf
    with pytest.raises(ValueError, match="left_sole is not finite"):
        ik.solve(half_sitting, com, rs, bad, 0.0)
    with pytest.raises(ValueError, match="waist yaw"):
        ik.solve(half_sitting, com, rs, ls, float("nan"))
    with pytest.raises(ValueError, match="support 'both'"):
        ik.solve(half_sitting, com, rs, ls, 0.0, "both")
    with pytest.raises(ValueError, match="dt = 0"):
        InverseGeometry(model, half_sitting, 0.0)


def test_the_binding_names_the_joint_and_the_limit_that_binds(model, half_sitting, ik):
    """A CoM 10 cm lower in one tick needs the knees to bend faster than
    their velocity limit; the right sole yawed 1.4 rad outward turns the
    right hip yaw to its lower position limit (-0.785 rad)."""
    com, rs, ls = standing(model, half_sitting)
    r = ik.solve(half_sitting, com + np.array([0.0, 0.0, -0.1]), rs, ls, 0.0)
    assert set(r.active_limits) == {("RLEG_JOINT3", "velocity-upper"), ("LLEG_JOINT3", "velocity-upper")}
    c, s = np.cos(-1.4), np.sin(-1.4)
    yawed = rs.copy()
    yawed[:3, :3] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ rs[:3, :3]
    q = half_sitting
    for _ in range(400):
        r = ik.solve(q, com, yawed, ls, 0.0)
        q = r.q
    assert r.status == "unreachable" and r.active_limits == [("RLEG_JOINT0", "position-lower")]
    j = model.joint_names.index("RLEG_JOINT0")
    assert abs(r.joint_targets[j] - (model.lower_limits[j] + 0.01)) < 1e-6  # the 0.01 rad margin
