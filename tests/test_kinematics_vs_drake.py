"""Rust kinematics against Drake's MultibodyPlant on the same URDF file,
for each shipped robot (its robot file's frames added to both)."""

import numpy as np
import pytest
from pydrake.all import JacobianWrtVariable

from harness import robots
from harness.sim.plant import kinematic_plant, set_configuration, velocity_permutation
from tests.conftest import random_configuration

TOL = 1e-9
N_CONFIGS = 100


@pytest.mark.parametrize("robot", robots.names())
def test_rust_matches_drake_on_random_configurations(robot):
    model = robots.load(robot)
    plant, _ = kinematic_plant(model)
    ctx = plant.CreateDefaultContext()
    perm = velocity_permutation(plant, model)
    world = plant.world_frame()
    rng = np.random.default_rng(20261213)
    worst = {"fk": 0.0, "jac": 0.0, "com": 0.0, "com_jac": 0.0}
    for _ in range(N_CONFIGS):
        q = random_configuration(model, rng)
        set_configuration(plant, ctx, q, model)
        poses = model.body_poses(q)
        for k, name in enumerate(model.body_names):
            frame = plant.GetBodyByName(name).body_frame()
            x = frame.CalcPose(ctx, world).GetAsMatrix4()
            worst["fk"] = max(worst["fk"], np.abs(x - poses[k]).max())
            j_drake = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, frame, np.zeros(3), world, world)
            j_rust = model.frame_jacobian(q, name)
            worst["jac"] = max(worst["jac"], np.abs(j_drake[:, perm] - j_rust).max())
        worst["com"] = max(worst["com"], np.abs(plant.CalcCenterOfMassPositionInWorld(ctx) - model.com(q)).max())
        jc = plant.CalcJacobianCenterOfMassTranslationalVelocity(ctx, JacobianWrtVariable.kV, world, world)
        worst["com_jac"] = max(worst["com_jac"], np.abs(jc[:, perm] - model.com_jacobian(q)).max())
    print("largest Rust-vs-Drake discrepancy:", {k: f"{v:.1e}" for k, v in worst.items()})
    for key, value in worst.items():
        assert value < TOL, f"{key} differs by {value:.2e}"
