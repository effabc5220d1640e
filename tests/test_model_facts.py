"""Facts the HRP-2-class model must satisfy (models/hrp2/README.md)."""

import numpy as np
import pytest

from harness.sim.plant import kinematic_plant

HRP2_ORDER = (
    [f"RLEG_JOINT{i}" for i in range(6)]
    + [f"LLEG_JOINT{i}" for i in range(6)]
    + ["CHEST_JOINT0", "CHEST_JOINT1", "HEAD_JOINT0", "HEAD_JOINT1"]
    + [f"RARM_JOINT{i}" for i in range(7)]
    + [f"LARM_JOINT{i}" for i in range(7)]
)


def test_thirty_actuators_in_hrp2_order(model):
    plant, _ = kinematic_plant(model)
    assert plant.num_actuators() == 30
    assert model.joint_names == HRP2_ORDER


def test_total_mass_in_range(model):
    # The 56.9-58 kg: 56.9 is the URDF model's 56.868 kg rounded
    # (models/hrp2/README.md, [S6]), 58 kg the nominal robot. The link masses sum to
    # 56.868 kg exactly, so the lower bound is that figure to the gram.
    assert model.total_mass == pytest.approx(56.868, abs=1e-3)
    assert 56.867 <= model.total_mass <= 58.0


def test_half_sitting_heights(model, half_sitting):
    sole_z = model.frame_pose(half_sitting, "RLEG_SOLE")[2, 3]
    assert abs(model.frame_pose(half_sitting, "LLEG_SOLE")[2, 3] - sole_z) < 1e-9
    assert half_sitting[2] - sole_z == pytest.approx(0.6487, abs=1e-3)
    assert model.com(half_sitting)[2] - sole_z == pytest.approx(0.81, abs=0.01)


def test_half_sitting_within_limits(model, half_sitting):
    joints = half_sitting[7:]
    assert np.all(joints > model.lower_limits) and np.all(joints < model.upper_limits)


def test_inertias_physical(model):
    from pydrake.all import BodyIndex

    plant, _ = kinematic_plant(model)
    ctx = plant.CreateDefaultContext()
    for i in range(1, plant.num_bodies()):  # 0 is the world
        body = plant.get_body(BodyIndex(i))
        if body.default_mass() == 0:
            continue
        inertia = body.CalcSpatialInertiaInBodyFrame(ctx).CalcRotationalInertia()
        assert inertia.CouldBePhysicallyValid(), body.name()
        evals = np.linalg.eigvalsh(inertia.CopyToFullMatrix3())
        assert evals.min() > 0, body.name()
        a, b, c = sorted(evals)
        assert a + b >= c - 1e-12, f"{body.name()} breaks the triangle inequality"


def sole_corners_in_world(robot_plant, q, model):
    """World centres of each sole's contact spheres, from Drake's SceneGraph."""
    from harness.sim.plant import set_configuration

    plant, ctx = robot_plant.plant, robot_plant.plant_context
    set_configuration(plant, ctx, q, model)
    query = plant.get_geometry_query_input_port().Eval(ctx)
    inspector = query.inspector()
    corners = {}
    for side, body in zip("RL", robot_plant.contact_bodies):
        pts = []
        for gid in plant.GetCollisionGeometriesForBody(body):
            pts.append(query.GetPoseInWorld(gid).translation())
            radius = inspector.GetShape(gid).radius()
        corners[side] = (np.array(pts), radius)
    return corners


def test_soles_do_not_overlap(model, half_sitting):
    from harness.sim.plant import build_robot_plant

    corners = sole_corners_in_world(build_robot_plant(model), half_sitting, model)
    (right, r), (left, _) = corners["R"], corners["L"]
    assert len(right) == 4 and len(left) == 4, "each sole carries four contact spheres"
    assert np.allclose(right[:, 2], r, atol=1e-6) and np.allclose(left[:, 2], r, atol=1e-6), (
        "spheres rest on the ground"
    )
    gap = (left[:, 1].min() - r) - (right[:, 1].max() + r)
    assert gap > 0.03, f"inner sole edges only {gap:.3f} m apart"
