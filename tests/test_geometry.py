"""The planar geometry the harness draws and scores with comes from the
core: checked against the formulas the harness once wrote itself."""

import math

import numpy as np
import pytest

from harness._core import displace_base, se2_moved, sole_corners, wrap_angles

RNG = np.random.default_rng(7)


def test_angles_wrap_into_minus_pi_to_pi_and_keep_their_value_on_the_circle():
    a = np.concatenate([RNG.uniform(-40, 40, 500), [math.pi, -math.pi, 0.0, 3 * math.pi]])
    w = wrap_angles(a)
    assert np.all(w > -math.pi) and np.all(w <= math.pi)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-12)
    assert wrap_angles([math.pi, -math.pi]).tolist() == [math.pi, math.pi]


def _yaw(q):
    w, x, y, z = q[3:7]
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def _base(x, y, yaw, z=0.6):
    q = np.zeros(37)
    q[:3] = x, y, z
    q[3], q[6] = math.cos(yaw / 2), math.sin(yaw / 2)
    return q


def test_a_plan_moves_with_the_drift_of_its_waist():
    steps = np.column_stack([RNG.integers(0, 2, 20), RNG.uniform(-3, 3, (20, 2)), RNG.uniform(-3, 3, 20)])
    own, waist = _base(0.4, -0.2, 0.3), (1.1, 0.5, -0.4)
    moved = se2_moved(steps, waist, own)
    d_yaw = waist[2] - _yaw(own)
    c, s = math.cos(d_yaw), math.sin(d_yaw)
    rot = np.array([[c, -s], [s, c]])
    t = np.array(waist[:2]) - rot @ own[:2]
    np.testing.assert_allclose(moved[:, 1:3], steps[:, 1:3] @ rot.T + t, atol=1e-12)
    np.testing.assert_allclose(np.cos(moved[:, 3]), np.cos(steps[:, 3] + d_yaw), atol=1e-12)
    assert np.array_equal(moved[:, 0], steps[:, 0])
    # The controller's own waist lands on the true one.
    np.testing.assert_allclose(se2_moved(np.array([[0.4, -0.2, 0.3]]), waist, own)[0], waist, atol=1e-12)
    with pytest.raises(ValueError, match="not finite"):
        se2_moved(steps, (math.nan, 0.0, 0.0), own)


def test_the_base_is_displaced_about_the_world_origin():
    q = _base(0.3, 0.1, 0.2)
    q[7:] = RNG.uniform(-1, 1, 30)
    out = displace_base(q, (0.5, -0.25, 0.7))
    c, s = math.cos(0.7), math.sin(0.7)
    np.testing.assert_allclose(out[:2], [c * 0.3 - s * 0.1 + 0.5, s * 0.3 + c * 0.1 - 0.25], atol=1e-15)
    assert out[2] == q[2] and np.array_equal(out[7:], q[7:])
    assert _yaw(out) == pytest.approx(0.9, abs=1e-12) and np.linalg.norm(out[3:7]) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="floating base"):
        displace_base(q[:5], (0.0, 0.0, 0.0))


@pytest.mark.parametrize("side", [0, 1])
def test_a_soles_corners_are_its_rectangle_at_its_pose(side):
    front, rear, inner, outer = 0.13, 0.10, 0.06, 0.075
    x, y, yaw = 0.5, -0.2, 0.4
    got = sole_corners((front, rear, inner, outer), side, (x, y, yaw))
    sign = 1.0 if side == 1 else -1.0  # a left foot has its outer edge at +y
    local = np.array([[front, sign * outer], [-rear, sign * outer], [-rear, -sign * inner], [front, -sign * inner]])
    c, s = math.cos(yaw), math.sin(yaw)
    want = local @ np.array([[c, s], [-s, c]]) + [x, y]
    assert sorted(map(tuple, np.round(got, 12))) == sorted(map(tuple, np.round(want, 12)))
    edges = np.roll(got, -1, axis=0) - got
    assert np.sum(edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1] - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]) > 0
    with pytest.raises(ValueError, match="side 2"):
        sole_corners((front, rear, inner, outer), 2, (x, y, yaw))
