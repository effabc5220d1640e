"""Bad input reaches Python as an exception naming the problem, never a crash."""

import numpy as np
import pytest

from harness._core import Model


def test_missing_file():
    with pytest.raises(FileNotFoundError, match="no_such.urdf"):
        Model("/tmp/no_such.urdf")


@pytest.mark.parametrize(
    "text, message",
    [
        ("<robot", "XML error"),
        ("<robot name='r'><link name='a'><inertial><mass value='x'/></inertial></link></robot>", "link 'a' mass"),
        (
            "<robot><link name='a'/><joint name='j' type='fixed'><parent link='a'/><child link='b'/></joint></robot>",
            "child link 'b' is not defined",
        ),
        ("<robot><link name='a'/><link name='b'/></robot>", "exactly one root"),
    ],
)
def test_malformed_urdf(tmp_path, text, message):
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        Model(str(path))


def test_unknown_frame_and_joint(model, half_sitting):
    with pytest.raises(ValueError, match="unknown frame 'NOSE'"):
        model.frame_pose(half_sitting, "NOSE")
    with pytest.raises(ValueError, match="unknown joint 'TAIL_JOINT0'"):
        model.joint_index("TAIL_JOINT0")


def test_wrong_length_and_nan(model, half_sitting):
    with pytest.raises(ValueError, match="length 36, expected 37"):
        model.com(half_sitting[:-1])
    q = half_sitting.copy()
    q[12] = np.nan
    with pytest.raises(ValueError, match="non-finite value .* index 12"):
        model.com_jacobian(q)
    q = half_sitting.copy()
    q[3:7] = 0.0
    with pytest.raises(ValueError, match="quaternion has zero norm"):
        model.frame_jacobian(q, "WAIST")
    with pytest.raises(ValueError, match="'q'"):
        model.com("not an array")


def test_bad_posture_file(model, tmp_path):
    path = tmp_path / "p.toml"
    path.write_text("[waist]\nxyz=[0,0,0.6]\nrpy=[0,0,0]\n[joints]\nRLEG_JOINT0 = 0.0\n")
    with pytest.raises(ValueError, match="joint 'RLEG_JOINT1' is missing"):
        model.load_posture(str(path))
    path.write_text("[waist]\nxyz=[0,0,0.6]\nrpy=[0,0,0]\n[joints]\nWING = 0.0\n")
    with pytest.raises(ValueError, match="joint 'WING' is not in the model"):
        model.load_posture(str(path))


def test_controller_refuses_duplicate_or_missing_joints(model, half_sitting):
    from harness import scenarios
    from harness._core import Controller

    sc = scenarios.load(scenarios.resolve("straight"), model)
    names = list(model.joint_names)
    with pytest.raises(ValueError, match="'RLEG_JOINT0' is listed twice"):
        Controller(model, sc, half_sitting, names + ["RLEG_JOINT0"])
    with pytest.raises(ValueError, match="leave out .*LARM_JOINT6"):
        Controller(model, sc, half_sitting, names[:-1])
    with pytest.raises(ValueError, match="mode 'sideways' must be one of open-loop, naive, corrected"):
        Controller(model, sc, half_sitting, names, "sideways")


def test_a_controller_takes_another_controllers_plan_of_its_scenario_only(model, half_sitting):
    """A run builds its controller on the plan `prepare` filtered: the same
    references as filtering it again, and another scenario's plan refused."""
    import numpy as np

    from harness import scenarios
    from harness._core import Controller

    names = list(model.joint_names)
    sc = scenarios.load(scenarios.resolve("straight"), model)
    first = Controller(model, sc, half_sitting, names)
    again = Controller(model, sc, half_sitting, names[::-1], plan=first.plan())
    a, b = first.plan().arrays(), again.plan().arrays()
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
    unfiltered = sc.plan().arrays()
    assert any(not np.array_equal(a[k], unfiltered[k]) for k in a), "the plan carries the filter's CoM"
    other = scenarios.load(scenarios.resolve("turn"), model)
    with pytest.raises(ValueError, match="plan: not this scenario's plan"):
        Controller(model, other, half_sitting, names, plan=first.plan())


def test_polygon_margin_is_signed_the_same_for_either_orientation():
    from harness._core import polygon_margin

    ccw = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    for hull in (ccw, ccw[::-1]):
        assert polygon_margin([0.5, 0.4], hull) == pytest.approx(0.4)
        assert polygon_margin([1.5, 0.5], hull) == pytest.approx(-0.5)


def test_support_hull_is_the_counter_clockwise_hull_and_refuses_bad_points():
    from harness._core import polygon_margin, support_hull

    # Two soles' corners and a point between them: the hull is the four outer corners.
    pts = np.array(
        [
            [0.1, -0.2],
            [-0.1, -0.1],
            [0.1, 0.2],
            [-0.1, 0.1],
            [0.0, 0.0],
            [0.1, -0.1],
            [-0.1, -0.2],
            [0.1, 0.1],
            [-0.1, 0.2],
        ]
    )
    hull = support_hull(pts)
    assert sorted(map(tuple, hull)) == [(-0.1, -0.2), (-0.1, 0.2), (0.1, -0.2), (0.1, 0.2)]
    area2 = sum(hull[i, 0] * hull[(i + 1) % 4, 1] - hull[(i + 1) % 4, 0] * hull[i, 1] for i in range(4))
    assert area2 == pytest.approx(2 * 0.2 * 0.4), "counter-clockwise"
    assert polygon_margin([0.0, 0.0], hull) == pytest.approx(0.1)
    with pytest.raises(ValueError, match=r"must be \(n, 2\)"):
        support_hull(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="not finite"):
        support_hull([[0.0, 0.0], [np.nan, 1.0], [1.0, 0.0]])


def test_scenario_overrides_are_checked(model):
    from harness import scenarios
    from harness._core import Scenario

    path = str(scenarios.resolve("straight"))
    sc = Scenario(path, model, {"controller.correction.max_yaw": 0.05, "mocap.blackout": [1.0, 2.0]})
    assert sc.controller["correction"]["max_yaw"] == 0.05 and sc.mocap.blackout == (1.0, 2.0)
    with pytest.raises(ValueError, match='max_yaw = "fast"'):
        Scenario(path, model, {"controller.correction.max_yaw": "fast"})
    with pytest.raises(ValueError, match="must be a dotted key under plant., mocap., controller."):
        Scenario(path, model, {"gait.dt": 0.01})
    with pytest.raises(ValueError, match="a scenario value must be"):
        Scenario(path, model, {"mocap.sigma_xy": object()})
