"""How much twist a sole holds before it slips: HRP-2 stands on its right
foot, and a yaw torque on its waist rises at 20 N·m/s until the sole
turns. It stands on rigid ankles: on one foot and with no stabilizer, its
bush (tilt 502-707 N·m/rad, against the m·g·h of 450 N·m/rad it must
hold) lets it topple within 2 s, and the grip is the contact's, not the
bush's. A uniformly pressed sole holds μ·N times the mean distance
of its area from its centre (0.0739 m on HRP-2's 0.24 x 0.138 m sole);
the grid contact must come within 20 % of that, at μ 0.5 and 0.9. Four
loaded corners hold μ·N·0.132 m, 78 % more: the same measurement tells
them apart, so it can fail."""

import numpy as np
import pytest

from harness._core import InverseGeometry
from harness.sim.drift import PlantDrift, Push
from harness.sim.plant import build_robot_plant, set_configuration

pytestmark = pytest.mark.walk

RATE = 20.0  # N·m/s
STEP = 0.025  # s: the torque rises in steps this long
SETTLE = 1.0  # s on one foot before the twist
SLIP = 0.05  # rad/s


def _uniform_arm(model) -> float:
    """The mean distance from the centre of the sole (the contact spheres'
    rectangle grown by their radius), pressed uniformly."""
    front, rear, inner, outer = model.sole_outline
    r = model.robot.contact_radius
    a, b = front + rear + 2 * r, inner + outer + 2 * r
    n = 400
    x = (np.arange(n) + 0.5) / n * a - a / 2
    y = (np.arange(n) + 0.5) / n * b - b / 2
    return float(np.hypot(*np.meshgrid(x, y)).mean())


def _on_right_foot(model, half_sitting):
    """The half-sitting moved by the inverse geometry onto the right foot:
    the CoM over its sole's centre, the left sole 3 cm up."""
    robot = model.robot
    front, rear, inner, outer = model.sole_outline
    right = model.frame_pose(half_sitting, robot.soles[0])
    left = model.frame_pose(half_sitting, robot.soles[1]).copy()
    left[2, 3] += 0.03
    centre = right[:3, :3] @ np.array([(front - rear) / 2, (inner - outer) / 2, 0.0]) + right[:3, 3]
    com = np.array([centre[0], centre[1], model.com(half_sitting)[2]])
    ik, q = InverseGeometry(model, half_sitting), half_sitting
    for _ in range(400):
        q = ik.solve(q, com, right, left, 0.0, support="right").q
    assert np.linalg.norm(model.com(q)[:2] - centre[:2]) < 1e-4
    return q


def _slip_torque(model, q, contact: str, mu: float) -> tuple[float, float]:
    """The torque at which the right sole turns faster than SLIP, and the
    normal force on it then. Drake's regularized friction lets a held sole
    creep, at up to 15 mrad/s near its limit; a slipping one accelerates
    past that within a step."""
    top = 2.5 * mu * model.total_mass * 9.81 * 0.132
    n = int(np.ceil(top / (RATE * STEP)))
    pushes = tuple(
        Push(SETTLE + k * STEP, STEP, (0.0, 0.0, 0.0), model.body_names[0], (0.0, 0.0, RATE * STEP * (k + 1)))
        for k in range(n)
    )
    drift = PlantDrift(friction=mu, sole_contact=contact, pushes=pushes)
    rp = build_robot_plant(model, drift=drift)
    plant, ctx = rp.plant, rp.plant_context
    set_configuration(plant, ctx, q, model)
    order = [model.joint_index(j) for j in rp.actuated_joints]
    rp.command(q[7:][order], np.zeros(len(order)))
    sole = rp.sole_frames[0]

    def yaw() -> float:
        r = sole.CalcPoseInWorld(ctx).rotation().matrix()
        return float(np.arctan2(r[1, 0], r[0, 0]))

    rp.simulator.AdvanceTo(SETTLE)
    last = yaw()
    for k in range(n):
        rp.simulator.AdvanceTo(SETTLE + (k + 1) * STEP)
        now, last = last, yaw()
        if abs(last - now) > SLIP * STEP:
            contacts = plant.get_contact_results_output_port().Eval(ctx)
            normal = sum(
                abs(contacts.point_pair_contact_info(i).contact_force()[2])
                for i in range(contacts.num_point_pair_contacts())
            )
            return RATE * STEP * k, normal
    raise AssertionError(f"{contact} sole at μ {mu} held {top:.1f} N·m")


@pytest.mark.parametrize("mu", [0.5, 0.9])
def test_a_grid_sole_slips_in_torsion_as_a_uniform_pad_does(model, half_sitting, mu):
    q = _on_right_foot(model, half_sitting)
    arm = _uniform_arm(model)
    grid, normal = _slip_torque(model, q, "grid", mu)
    corners, _ = _slip_torque(model, q, "corners", mu)
    want = mu * normal * arm
    print(f"μ {mu}, N {normal:.0f} N: grid slips at {grid:.1f} N·m, corners at {corners:.1f}, uniform pad {want:.1f}")
    assert grid == pytest.approx(want, rel=0.2)
    assert corners > 1.5 * want
