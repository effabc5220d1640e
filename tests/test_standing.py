"""The model stands in Drake under PD position control at half-sitting."""

import numpy as np

from harness.sim.plant import build_robot_plant, set_configuration


def test_stands_five_seconds(model, half_sitting):
    rp = build_robot_plant(model)
    plant, ctx = rp.plant, rp.plant_context
    set_configuration(plant, ctx, half_sitting, model.joint_names)
    order = [model.joint_index(n) for n in rp.actuated_joints]
    x_d = np.concatenate([half_sitting[7:][order], np.zeros(len(order))])
    plant.get_desired_state_input_port(rp.robot).FixValue(ctx, x_d)
    plant.get_actuation_input_port(rp.robot).FixValue(ctx, np.zeros(plant.num_actuated_dofs(rp.robot)))
    waist = plant.GetBodyByName("WAIST")
    start = waist.EvalPoseInWorld(ctx).translation().copy()
    worst = 0.0
    t = 0.0
    while t < 5.0 - 1e-9:
        t += 0.05
        rp.simulator.AdvanceTo(t)
        pose = waist.EvalPoseInWorld(ctx)
        worst = max(worst, np.linalg.norm(pose.translation() - start))
        assert pose.translation()[2] > 0.5, f"fell at t={t:.2f}"
    print(f"waist moved at most {worst * 1000:.2f} mm over 5 s")
    assert worst < 0.005
