"""`[plant.random]`: drift sources drawn per seed, reproducibly, from the
spreads the scenario states, and each source's draw independent of the
others' spreads (so a one-source-at-a-time run sees the full run's error)."""

from __future__ import annotations

import numpy as np
import pytest

from harness import robots, scenarios
from harness._core import PlantSettings
from harness.robots import leg_joints
from harness.sim import cosim
from harness.sim.drift import MassError, PlantDrift
from harness.spec import RunSpec

ROBOT = robots.load("hrp2").robot
LEG_JOINTS = leg_joints(ROBOT)
MASS_LINKS = tuple(ROBOT.mass_links)


def test_hrp2s_drawn_joints_and_links_are_the_torso_and_the_legs_in_order():
    # The order is the draws': a seed's plant stays the one it was.
    assert tuple(f"{s}LEG_JOINT{i}" for s in "RL" for i in range(6)) == LEG_JOINTS
    legs = tuple(f"{s}LEG_LINK{i}" for s in "RL" for i in range(6))
    assert ("WAIST", "CHEST_LINK0", "CHEST_LINK1", *legs) == MASS_LINKS
    jvrc = robots.load("jvrc1").robot
    assert leg_joints(jvrc)[:6] == ("R_HIP_P", "R_HIP_R", "R_HIP_Y", "R_KNEE", "R_ANKLE_R", "R_ANKLE_P")
    assert jvrc.mass_links[0] == "base_link" and "PELVIS_S" in jvrc.mass_links


FULL = {
    "joint_offset_sigma": 0.002,
    "mass_scale_sigma": 0.05,
    "com_shift_sigma": 0.01,
    "friction": [0.5, 0.9],
    "slope_sigma_deg": 0.1,
}


def plant(random, **fixed) -> PlantDrift:
    return PlantDrift.from_settings(PlantSettings(random=random, **fixed))


def test_a_seed_draws_the_same_plant_and_another_seed_another():
    p = plant(FULL)
    a, b, c = p.drawn(3, ROBOT), p.drawn(3, ROBOT), p.drawn(4, ROBOT)
    assert a == b
    assert a.joint_offsets != c.joint_offsets and a.friction != c.friction and a.slope_deg != c.slope_deg
    assert a.random is None and not a.is_nominal
    assert set(a.joint_offsets) == set(LEG_JOINTS) and set(a.mass_errors) == set(MASS_LINKS)


def test_each_source_draws_the_same_value_whatever_the_others_spreads():
    full = plant(FULL).drawn(7, ROBOT)
    alone = {
        "joint_offset_sigma": lambda d: d.joint_offsets,
        "friction": lambda d: d.friction,
        "slope_sigma_deg": lambda d: d.slope_deg,
    }
    for key, get in alone.items():
        one = plant({key: FULL[key]}).drawn(7, ROBOT)
        assert get(one) == get(full), key
    masses = plant({"mass_scale_sigma": 0.05, "com_shift_sigma": 0.01}).drawn(7, ROBOT)
    assert masses.mass_errors == full.mass_errors
    assert masses.joint_offsets == {} and masses.friction == PlantSettings().friction and masses.slope_deg == (0.0, 0.0)
    # A link's mass and its CoM are drawn apart: either spread alone draws
    # its own half of the full run's error, and leaves the other at zero.
    scale_only = plant({"mass_scale_sigma": 0.05}).drawn(7, ROBOT).mass_errors
    shift_only = plant({"com_shift_sigma": 0.01}).drawn(7, ROBOT).mass_errors
    assert set(scale_only) == set(shift_only) == set(MASS_LINKS)
    for b in MASS_LINKS:
        assert scale_only[b] == MassError(full.mass_errors[b].scale, (0.0, 0.0, 0.0)), b
        assert shift_only[b] == MassError(1.0, full.mass_errors[b].com_shift), b


def test_the_draws_have_the_stated_spreads():
    p = plant(FULL)
    draws = [p.drawn(s, ROBOT) for s in range(400)]
    offsets = np.array([[d.joint_offsets[j] for j in LEG_JOINTS] for d in draws])
    scales = np.array([[d.mass_errors[b].scale for b in MASS_LINKS] for d in draws])
    shifts = np.array([[d.mass_errors[b].com_shift for b in MASS_LINKS] for d in draws])
    friction = np.array([d.friction for d in draws])
    slope = np.array([d.slope_deg for d in draws])
    # 400 × 12 draws: the sample σ is within 5 % of the stated one (3σ of its
    # own spread is 3 %); a mean 0.1σ off would also show.
    assert offsets.std() == pytest.approx(0.002, rel=0.05) and abs(offsets.mean()) < 2e-4
    assert scales.std() == pytest.approx(0.05, rel=0.05) and scales.mean() == pytest.approx(1.0, abs=5e-3)
    assert shifts.std() == pytest.approx(0.01, rel=0.05)
    assert slope.std() == pytest.approx(0.1, rel=0.1)
    assert (
        friction.min() >= 0.5 and friction.max() <= 0.9 and friction.std() == pytest.approx(0.4 / np.sqrt(12), rel=0.1)
    )
    # Different joints and links draw independently.
    assert abs(np.corrcoef(offsets[:, 0], offsets[:, 6])[0, 1]) < 0.15


def test_draws_add_to_the_fixed_sources():
    fixed = {"joint_offsets": {"RLEG_JOINT3": 0.01}, "mass_errors": {"WAIST": {"scale": 1.2}}, "slope_deg": [1.0, 0.0]}
    base = plant(FULL)
    both = plant(FULL, **fixed)
    a, b = base.drawn(2, ROBOT), both.drawn(2, ROBOT)
    assert b.joint_offsets["RLEG_JOINT3"] == pytest.approx(a.joint_offsets["RLEG_JOINT3"] + 0.01)
    assert b.mass_errors["WAIST"].scale == pytest.approx(1.2 * a.mass_errors["WAIST"].scale)
    assert b.slope_deg[0] == pytest.approx(a.slope_deg[0] + 1.0)
    assert b.mass_errors["WAIST"] != MassError()


def test_the_run_carries_its_draws_and_nominal_drops_them(tmp_path):
    text = (
        scenarios.resolve("straight").read_text()
        + "\n[plant.random]\njoint_offset_sigma = 0.002\nfriction = [0.5, 0.9]\n"
    )
    path = tmp_path / "random.toml"
    path.write_text(text)
    a = cosim.prepare(RunSpec(str(path), "open-loop", "scenario", 5), check_reach=False).setup.drift
    b = cosim.prepare(RunSpec(str(path), "open-loop", "scenario", 6), check_reach=False).setup.drift
    assert a != b and a.random is None
    values = a.values()
    assert values["friction"] == a.friction and values["joint_offsets"] == a.joint_offsets
    nominal = cosim.prepare(RunSpec(str(path), "open-loop", "nominal", 5), check_reach=False).setup.drift
    assert nominal.is_nominal and nominal.joint_offsets == {}
    rigid = cosim.prepare(RunSpec(str(path), "open-loop", "rigid", 5), check_reach=False).setup.drift
    assert rigid.ankle_compliance is None and rigid.joint_offsets == a.joint_offsets


@pytest.mark.walk
@pytest.mark.parametrize("mu, slips", [(0.9, False), (0.2, True)])
def test_a_twist_turns_the_soles_only_past_their_torsional_friction(stand_scenario, mu, slips):
    """Slip is the plant's own: a 25 N·m yaw twist on the waist for 0.5 s,
    standing on both feet. The corner contacts hold about μ·m·g·0.16 m
    (0.163 m is the soles' corners' mean distance from their centre in
    half-sitting): 82 N·m at μ = 0.9, 18 N·m at 0.2. Measured: 2 mrad left
    after the twist at 0.9 (creep), 0.88 rad at 0.2."""
    twist = {
        "plant.friction": mu,
        "plant.pushes": [
            {"time": 2.0, "duration": 0.5, "force": [0.0, 0.0, 0.0], "torque": [0.0, 0.0, 25.0], "link": "WAIST"}
        ],
    }
    world = cosim.prepare(RunSpec(str(stand_scenario), "open-loop", "scenario", 0, overrides=twist))
    rec = cosim.simulate(world, cosim.SimOptions(record_bodies=False, until_s=4.0))
    assert not rec.fell
    turned = rec.waist[-1, 2] - rec.waist[rec.t < 2.0][-1, 2]
    if slips:
        assert turned > 0.2, turned
    else:
        assert abs(turned) < 0.005, turned


def test_a_plant_reaches_a_pool_worker_as_it_was():
    """A run's setup is pickled to the pool's workers: every part of the
    plant, the core's settings types included, comes back equal."""
    import pickle

    settings = PlantSettings(
        random=FULL,
        ankle_compliance=ROBOT.bush_presets["laas-2017"].figures() | {"stiffness_z": 5e4},
        mass_errors={"WAIST": {"scale": 1.1, "com_shift": [0.01, 0.0, 0.0]}},
        pushes=[{"time": 1.0, "duration": 0.1, "force": [0.0, 30.0, 0.0], "link": "WAIST"}],
    )
    for drift in (PlantDrift.from_settings(settings), PlantDrift.from_settings(settings).drawn(4, ROBOT)):
        back = pickle.loads(pickle.dumps(drift))
        assert back == drift
        assert back.ankle_compliance.stiffness("z") == 5e4 and back.pushes[0].force == (0.0, 30.0, 0.0)
    assert pickle.loads(pickle.dumps(settings.random)) == settings.random
    with pytest.raises(ValueError, match="plant.random.joint_offset_sigma = 0.5 must be in"):
        PlantSettings(random={"joint_offset_sigma": 0.5})
    with pytest.raises(ValueError, match="MassError: scale = -1"):
        MassError(-1.0)
