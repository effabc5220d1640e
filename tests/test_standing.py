"""The model stands in Drake under PD position control at half-sitting, on
rigid ankles and on HRP-2's bush."""

import numpy as np
import pytest

from harness.sim.drift import AnkleCompliance, PlantDrift
from harness.sim.plant import build_robot_plant, set_configuration


@pytest.mark.parametrize("drift", [PlantDrift(ankle_compliance=None), PlantDrift()], ids=["rigid", "bush"])
def test_stands_five_seconds(model, half_sitting, drift):
    rp = build_robot_plant(model, drift=drift)
    plant, ctx = rp.plant, rp.plant_context
    set_configuration(plant, ctx, half_sitting, model.joint_names)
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
        sink = model.total_mass * 9.81 / (2 * AnkleCompliance().stiffness_z)
        assert drop == pytest.approx(sink, abs=1e-3)
