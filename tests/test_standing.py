"""The model stands in Drake under PD position control at half-sitting, on
rigid ankles and on HRP-2's bush (its nominal preset)."""

import numpy as np
import pytest

from harness import robots
from harness.sim.drift import PlantDrift, Push
from harness.sim.plant import BUSH_JOINT_AXES, build_robot_plant, set_configuration

_HRP2 = robots.load("hrp2").robot
BUSH = _HRP2.bush_presets[_HRP2.nominal_bush]


@pytest.mark.walk
@pytest.mark.parametrize("drift", [PlantDrift(), PlantDrift(ankle_compliance=BUSH)], ids=["rigid", "bush"])
def test_stands_five_seconds(model, half_sitting, drift):
    rp = build_robot_plant(model, drift=drift)
    plant, ctx = rp.plant, rp.plant_context
    set_configuration(plant, ctx, half_sitting, model)
    order = [model.joint_index(n) for n in rp.actuated_joints]
    rp.command(half_sitting[7:][order], np.zeros(len(order)))
    waist = plant.GetBodyByName("WAIST")
    start = waist.EvalPoseInWorld(ctx).translation().copy()
    worst = 0.0
    t = 0.0
    while t < 5.0 - 1e-9:
        t += 0.05
        rp.simulator.AdvanceTo(t)
        pose = waist.EvalPoseInWorld(ctx)
        worst = max(worst, np.linalg.norm(pose.translation()[:2] - start[:2]))
        assert pose.translation()[2] > 0.5, f"fell at t={t:.2f}"
    drop = start[2] - waist.EvalPoseInWorld(ctx).translation()[2]
    print(f"waist moved at most {worst * 1000:.2f} mm sideways, and sank {drop * 1000:.2f} mm, over 5 s")
    assert worst < 0.005
    if drift.ankle_compliance is None:
        assert abs(drop) < 0.005
    else:
        # The two bushes carry the weight: each compresses by m·g / (2·k_z),
        # 7 mm at 4e4 N/m (the point contacts' own sinking is a tenth of a
        # millimetre).
        sink = model.total_mass * 9.81 / (2 * BUSH.stiffness("z"))
        assert drop == pytest.approx(sink, abs=1e-3)


def test_a_yaw_twist_turns_the_robot_on_its_bushes_as_their_springs_predict(model, half_sitting):
    """A steady 6 N·m twist about the vertical on the standing robot: the
    ground holds it (no slip at μ 0.9), so the robot turns by what its two
    bushes give, each a torsion spring plus a shear spring at its sole's
    lever arm from the midpoint between the feet; the stiff leg servos add
    a little. The sole pads stay put and the bushes twist the same way."""
    torque = 6.0
    drift = PlantDrift(
        ankle_compliance=BUSH,
        pushes=(Push(time=0.5, duration=2.0, force=(0.0, 0.0, 0.0), link="WAIST", torque=(0.0, 0.0, torque)),),
    )
    rp = build_robot_plant(model, drift=drift)
    plant, ctx = rp.plant, rp.plant_context
    set_configuration(plant, ctx, half_sitting, model)
    order = [model.joint_index(n) for n in rp.actuated_joints]
    rp.command(half_sitting[7:][order], np.zeros(len(order)))
    rp.simulator.AdvanceTo(0.5)
    q0 = plant.GetPositions(ctx).copy()
    rp.simulator.AdvanceTo(2.0)  # 1.5 s into the twist: the bushes have settled
    q = plant.GetPositions(ctx)
    yaw = rp.bush_q_index[:, BUSH_JOINT_AXES.index("YAW")]
    shear = rp.bush_q_index[:, [BUSH_JOINT_AXES.index("X"), BUSH_JOINT_AXES.index("Y")]]
    twist = q[yaw] - q0[yaw]
    bush = BUSH
    half_width = (
        abs(
            float(model.frame_pose(half_sitting, "LLEG_SOLE")[1, 3] - model.frame_pose(half_sitting, "RLEG_SOLE")[1, 3])
        )
        / 2
    )
    springs = 2 * (bush.stiffness("yaw") + bush.stiffness("x") * half_width**2)
    print(f"bush twist {twist} rad, predicted {-torque / springs:.5f}; shear {q[shear] - q0[shear]} m")
    # The pads hold the ground, so the bush turns the ankle against them:
    # each bush twists opposite to the applied torque's sense (pad in ankle).
    assert twist == pytest.approx([-torque / springs] * 2, rel=0.25)
    # ... and the feet shear apart along x, the right foot one way, the left the other.
    dx = (q[shear] - q0[shear])[:, 0]
    assert dx[0] * dx[1] < 0 and abs(dx).min() > 0.5 * half_width * torque / springs
