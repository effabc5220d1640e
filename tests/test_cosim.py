"""Co-simulation in Drake: the CI stability assertions of the open-loop walk,
and the loop's inputs, outputs and refusals.

Every run here is a real Drake plant driven by the Rust controller through
`harness.sim.cosim`, the same path `harness run` takes.
"""

from __future__ import annotations

import dataclasses
import json
import logging

import numpy as np
import pytest

from harness import scenarios
from harness._core import CONTROL_PERIOD, CopWindow, polygon_margin, support_hull
from harness.cli import main as cli_main
from harness.report import metrics
from harness.sim import cosim
from harness.sim.drift import MassError, PlantDrift, Push
from harness.spec import RunSpec

REQUIRED_KEYS = [
    "scenario",
    "mode",
    "seed",
    "sim_time_s",
    "wall_time_s",
    "real_time_factor",
    "fell",
    "steps_planned",
    "landings_measured",
    "swings_completed",
    "final_error",
    "max_error_xy_m",
    "footstep_error_m",
    "zmp",
    "obstacle_contacts",
    "tick_us",
    "corrections",
    "control_dt_s",
    "scenario_hash",
]


def run(scenario, plant="nominal", dt=0.005, mode="open-loop", overrides=None, **kw):
    world = cosim.prepare(RunSpec(scenario, mode, plant, 0, dt, None, overrides))
    rec = cosim.simulate(world, cosim.SimOptions(record_bodies=False, **kw))
    return rec, metrics.compute(rec)


def strict_json(text: str):
    def bad(c):
        raise AssertionError(f"non-standard JSON constant {c}")

    return json.loads(text, parse_constant=bad)


@pytest.fixture(scope="module")
def nominal_runs():
    return {name: run(name) for name in scenarios.shipped_names()}


@pytest.mark.walk
@pytest.mark.parametrize("name", scenarios.shipped_names())
def test_nominal_open_loop_walks_every_scenario(nominal_runs, name):
    _, m = nominal_runs[name]
    assert not m["fell"]
    # Touchdowns counted in the plant from the feet's forces, not the controller's phases.
    assert m["landings_measured"] == m["steps_planned"], m
    assert m["zmp"]["p01_margin_m"] >= 0.01, m["zmp"]
    # A foot's impact may throw the measured CoP out for a tick or two
    # (0 to 0.08 % of the ticks when it was scored against the current
    # tick's hull; none at this commit, the least margin 4.2 cm).
    assert m["zmp"]["frac_ticks_outside"] <= 0.002, m["zmp"]
    # No drift source, but the bush shears and twists under the walk's
    # forces and the controller models only its compression and tilt: the
    # walk drifts by centimetres (measured 1.1 to 2.6 cm at the goal, the
    # most on `turn`), against 23 cm with the `paper` drift set.
    assert m["final_error"]["xy_m"] <= 0.04, m["final_error"]
    assert m["footstep_error_m"]["max"] <= 0.04, m["footstep_error_m"]
    assert m["obstacle_contacts"] == 0
    # Every tick's targets within the joints' limits and velocity bounds.
    # (While the force split stepped at each lift-off, the feet's height
    # difference moved 5 mm in one tick, past a velocity bound, on 2 ticks
    # of `straight` and 2 of `turn`.)
    ig = m["inverse_geometry"]
    assert ig["unreachable"] == 0 and ig["solver_failed"] == 0, ig


def test_a_walk_cut_short_lands_fewer_steps_than_planned():
    """The landing count comes from the plant: stopping half-way shows it."""
    _, m = run("straight", until_s=6.0)
    assert 0 < m["landings_measured"] < m["steps_planned"], m


def test_every_part_of_every_tick_is_timed():
    """`bench sim`'s per-part table is only as good as this accounting (the
    chunked-walk test below checks, on a fake clock, that the parts add up
    to the walk's clock; how long each takes is the bench's to print)."""
    rec, _ = run("straight", until_s=3.0)
    assert set(rec.part_us) == set(cosim.LOOP_PARTS)
    n = len(rec.t)
    assert all(len(a) == n and np.all(a > 0) for a in rec.part_us.values())


def test_a_walk_run_in_chunks_is_the_same_walk_and_its_clock_counts_the_chunks_only(monkeypatch):
    """`bench sim` runs the walk in chunks and a replay between them: the
    walk must not feel it, nor its clock count it. A fake clock that
    advances 1 µs a read, and 1 s between chunks, makes the count exact."""
    world = cosim.prepare(RunSpec("straight", "open-loop", "nominal", 0))
    plain = cosim.simulate(world, cosim.SimOptions(record_bodies=False, until_s=1.0))
    now = [0]

    def fake_ns():
        now[0] += 1000
        return now[0]

    monkeypatch.setattr(cosim.time, "perf_counter_ns", fake_ns)
    sim = cosim.CoSimulation(world, cosim.SimOptions(record_bodies=False, until_s=1.0))
    chunks = 0
    while not sim.done:
        sim.run(sim.k + 7)
        chunks += 1
        now[0] += 10**9  # work between chunks, off the walk's clock
    chunked = sim.record()
    np.testing.assert_array_equal(chunked.waist, plain.waist)
    np.testing.assert_array_equal(chunked.cop, plain.cop)
    reads_per_tick = len(cosim.LOOP_PARTS) + 1
    assert chunked.wall_time_s == pytest.approx((len(plain.t) * reads_per_tick + chunks) * 1e-6)
    assert all(np.all(a == 1.0) for a in chunked.part_us.values())


def test_bench_sim_replays_the_same_walk_in_lockstep():
    """The bench's pair: the loop walks as far as the record did, and the
    bare plant replays every one of its ticks, each timed."""
    from harness.bench import sim as bench_sim

    world = cosim.prepare(RunSpec("straight", "open-loop", "nominal", 0))
    record = cosim.simulate(world, cosim.SimOptions(record_bodies=False, keep_commands=True, until_s=1.5))
    rec, bare = bench_sim.paired(world, record)
    assert len(rec.t) == len(record.t) == bare.k == 300
    assert np.all(bare.step_us > 0) and bare.wall >= bare.step_us.sum() / 1e6


@pytest.mark.walk
def test_paper_drift_set_drifts_without_falling():
    _, m = run("paper", plant="scenario")
    assert not m["fell"]
    assert m["final_error"]["xy_m"] >= 0.20, m["final_error"]
    assert m["zmp"]["p01_margin_m"] >= 0.005, m["zmp"]
    assert m["drift_sources"]["joint_scale_errors"] == {"RLEG_JOINT0": -0.12, "LLEG_JOINT0": -0.12}


@pytest.mark.walk
def test_metrics_json_and_outputs(tmp_path):
    out = tmp_path / "run"
    assert cli_main(["run", "--scenario", "lateral", "--plant", "nominal", "--out", str(out), "--quiet"]) == 0
    m = strict_json((out / "metrics.json").read_text())
    for k in REQUIRED_KEYS:
        assert k in m, k
    assert m["mode"] == "open-loop" and m["seed"] == 0 and m["scenario"] == "lateral"
    assert m["corrections"]["applied"] == 0 and m["corrections"]["rejected"] == 0
    assert m["real_time_factor"] == pytest.approx(m["sim_time_s"] / m["wall_time_s"])
    for f in ("drift.png", "path.png", "run.rrd"):
        assert (out / f).stat().st_size > 1000, f
    assert (out / "drift.png").read_bytes()[:4] == b"\x89PNG"
    _check_recording(out / "run.rrd")


def test_figures_that_do_not_exist_are_null_not_nan(tmp_path):
    """A run with no landing has no footstep error: JSON null, strict file."""
    rec, m = run("straight", until_s=1.0)
    assert m["footstep_error_m"] == {"mean": None, "max": None}
    metrics.write_json(tmp_path / "m.json", m)
    assert strict_json((tmp_path / "m.json").read_text())["footstep_error_m"]["max"] is None
    with pytest.raises(ValueError):
        metrics.write_json(tmp_path / "bad.json", {"x": float("nan")})


def _check_recording(path):
    """The recording loads in rerun's own reader and holds every entity the issue lists."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    exe = shutil.which("rerun", path=str(Path(sys.executable).parent))
    assert exe, "the rerun CLI ships with rerun-sdk"
    assert subprocess.run([exe, "rrd", "verify", str(path)], capture_output=True, timeout=120).returncode == 0
    dump = subprocess.run([exe, "rrd", "print", str(path)], capture_output=True, text=True, timeout=120).stdout
    for entity in [
        "/robot/WAIST",
        "/robot/LLEG_LINK5",
        "/plan/footsteps",
        "/actual/footprints",
        "/reference/com",
        "/reference/zmp",
        "/measured/zmp",
        "/measured/support_polygon",
        "/series/drift_xy_m",
        "/series/zmp_margin_m",
    ]:
        assert entity in dump, entity


def test_the_averaged_cop_is_scored_against_the_support_of_its_own_ticks():
    """A CoP that moves from between the feet onto the left sole as the
    right foot lifts: the average over the filter's ticks still lies
    towards the right foot, outside the left sole alone, but inside the
    hull of every contact those ticks loaded, which is what it is scored
    against."""
    right = np.array([[0.1, -0.2], [0.1, -0.1], [-0.1, -0.1], [-0.1, -0.2]])
    left = right + [0.0, 0.3]
    both = np.vstack([right, left])
    filt = CopWindow(5)
    for cop, hull in [((0.0, 0.0), both)] * 3 + [((0.0, 0.15), left)] * 2:
        score = filt.update(cop, hull)
        mean, window, margin = score.cop, score.hull, score.margin
    assert mean == pytest.approx((0.0, 0.06))
    assert polygon_margin(mean, left) < 0.0, "outside the current sole: the lag of the average"
    assert margin == pytest.approx(0.1) == polygon_margin(mean, window), (
        "inside the soles its ticks stood on, 10 cm from their sides"
    )
    for _ in range(5):
        margin = filt.update((0.0, 0.15), left).margin
    assert margin == pytest.approx(0.05), "once the window is all single support, the left sole alone"
    assert filt.update(None, None) is None and filt.update((0.0, 0.15), left).cop == (0.0, 0.15), (
        "the air clears the window"
    )
    with pytest.raises(ValueError, match="both"):
        filt.update((0.0, 0.0), None)


def test_measured_zmp_of_a_standing_robot_is_its_com_projection(model, half_sitting):
    """Standing still there is no acceleration, so the centre of pressure
    from the contact forces must sit under the plant's own CoM; and the
    measured support polygon is the model's sole, which the planner and the
    validator use."""
    from harness.sim.plant import build_robot_plant, set_configuration
    from harness.sim.truth import Probe

    rp = build_robot_plant(model)
    set_configuration(rp.plant, rp.plant_context, half_sitting, model)
    order = [model.joint_index(n) for n in rp.actuated_joints]
    rp.command(half_sitting[7:][order], np.zeros(len(order)))
    rp.simulator.AdvanceTo(2.0)  # the bush rings for a second
    s = Probe(rp).read()
    com = rp.plant.CalcCenterOfMassPositionInWorld(rp.plant_context)
    assert np.linalg.norm(s.cop - com[:2]) < 1e-3
    assert s.foot_forces[:, 2].sum() == pytest.approx(model.total_mass * 9.81, rel=1e-3)
    front, rear, inner, outer = model.sole_shape
    half = model.frame_pose(half_sitting, "LLEG_SOLE")[1, 3]
    span = s.hull.max(axis=0) - s.hull.min(axis=0)
    np.testing.assert_allclose(span, [front + rear, 2 * (half + outer)], atol=1e-3)
    # The ankle sensors' wrenches, taken back to the world origin, put the
    # centre of pressure where the contact points do: the moments are
    # about each foot's own sensor, in its frame.
    total_f, total_m = np.zeros(3), np.zeros(3)
    for side, frame in enumerate(rp.force_sensor_frames):
        x = frame.CalcPoseInWorld(rp.plant_context)
        rot, o = x.rotation().matrix(), x.translation()
        f, m = rot @ s.wrenches[side, :3], rot @ s.wrenches[side, 3:]
        np.testing.assert_allclose(f, s.foot_forces[side], atol=1e-9)
        total_f += f
        total_m += m + np.cross(o, f)
    np.testing.assert_allclose([-total_m[1] / total_f[2], total_m[0] / total_f[2]], s.cop, atol=1e-9)


def _contact_by_contact(rp):
    """What Drake's point contacts add up to, one pair at a time: each
    foot's wrench in its sensor's frame, the centre of pressure on the
    ground plane and the hull of the points that pushed."""
    plant, ctx = rp.plant, rp.plant_context
    world = int(plant.world_body().index())
    foot_of = {int(b.index()): s for s, b in enumerate(rp.contact_bodies)}
    sensors = [f.CalcPoseInWorld(ctx) for f in rp.force_sensor_frames]
    n = rp.ground_normal
    force, moment, pts, loaded = np.zeros((2, 3)), np.zeros((2, 3)), [], []
    results = plant.get_contact_results_output_port().Eval(ctx)
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        a, b = int(info.bodyA_index()), int(info.bodyB_index())
        if world not in (a, b):
            continue
        f, body = (-info.contact_force(), a) if b == world else (info.contact_force(), b)
        p, s = info.contact_point(), foot_of[body]
        force[s] += f
        moment[s] += np.cross(p - sensors[s].translation(), f)
        pts.append((p, f))
        if n @ f > 0.0:
            loaded.append(p[:2])
    wrenches = np.array(
        [np.r_[x.rotation().matrix().T @ force[s], x.rotation().matrix().T @ moment[s]] for s, x in enumerate(sensors)]
    )
    if not pts:
        return wrenches, None, None
    f_all = sum(f for _, f in pts)
    m_all = sum(np.cross(p, f) for p, f in pts)
    cop = np.cross(n, m_all)[:2] / (n @ f_all)
    return wrenches, cop, support_hull(np.array(loaded))


def _drakes_body(rp):
    """The waist, IMU and centre of mass as Drake computes them."""
    plant, ctx = rp.plant, rp.plant_context
    waist = plant.EvalBodyPoseInWorld(ctx, plant.GetBodyByName("WAIST", rp.robot))
    imu, twist = rp.imu_frame.CalcPoseInWorld(ctx), rp.imu_frame.CalcSpatialVelocityInWorld(ctx)
    r = waist.rotation().matrix()
    return {
        "waist": np.r_[waist.translation()[:2], np.arctan2(r[1, 0], r[0, 0])],
        "waist_height": waist.translation()[2],
        "tilt": np.arccos(np.clip(r[2, 2], -1.0, 1.0)),
        "imu": np.c_[imu.rotation().matrix(), twist.rotational(), twist.translational()],
        "com": plant.CalcCenterOfMassPositionInWorld(ctx, [rp.robot]),
        "com_velocity": plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx, [rp.robot]),
    }


#: Mass errors for the body check: the plant's masses, not the URDF's.
_MASS_ERRORS = {
    "WAIST": MassError(1.08, (0.01, -0.005, 0.0)),
    "CHEST_LINK1": MassError(0.9, (0.0, 0.01, 0.02)),
    "RLEG_LINK2": MassError(1.1, (0.0, 0.0, -0.01)),
}


@pytest.mark.walk
@pytest.mark.parametrize("plant_label", ["scenario", "rigid"])
def test_the_probe_reads_the_plant_as_drakes_contacts_and_kinematics_have_it(plant_label):
    """The probe takes each foot's wrench from the plant's generalized
    contact forces on the six joints above it, not from the contacts one by
    one, and the waist, IMU and centre of mass from the plant's positions
    and velocities in Rust: on a walk with lift-offs and touchdowns (the
    bush, and the rigid ankles on a sloped floor), with link masses off the
    URDF's, every step's wrenches, centre of pressure and support hull must
    be what the contacts add up to, and the body's state what Drake's
    kinematics give."""
    from harness.sim.plant import PlantOptions, build_robot_plant, set_configuration
    from harness.sim.truth import Probe

    world = cosim.prepare(RunSpec("paper", "open-loop", plant_label))
    drift = dataclasses.replace(world.setup.drift, mass_errors=_MASS_ERRORS)
    if plant_label == "rigid":
        drift = dataclasses.replace(drift, slope_deg=(1.0, -0.5))
    walk = cosim.simulate(
        cosim.World(world.model, world.scenario, dataclasses.replace(world.setup, drift=drift)),
        cosim.SimOptions(record_bodies=False, keep_commands=True, until_s=4.5),
    )
    rp = build_robot_plant(world.model, PlantOptions(), drift, world.scenario.obstacles)
    set_configuration(rp.plant, rp.plant_context, walk.initial_q, world.model)
    probe = Probe(rp)
    lifts = compared = 0
    for k, (targets, velocities) in enumerate(walk.commands):
        rp.command(targets, velocities)
        rp.simulator.AdvanceTo((k + 1) * CONTROL_PERIOD)
        s = probe.read()
        for key, value in _drakes_body(rp).items():
            if key == "imu":
                mine = np.c_[s.imu_rotation, s.imu_angular_velocity, s.imu_linear_velocity]
            else:
                mine = getattr(s, key)
            # acos near 1 turns the rotation's rounding into 1e-10 rad of tilt.
            np.testing.assert_allclose(
                mine, value, rtol=0, atol=1e-9 if key == "tilt" else 1e-12, err_msg=f"tick {k}: {key}"
            )
        wrenches, cop, hull = _contact_by_contact(rp)
        np.testing.assert_allclose(s.wrenches, wrenches, atol=1e-8, err_msg=f"tick {k}")
        if cop is None:
            assert s.cop is None, f"tick {k}"
            continue
        np.testing.assert_allclose(s.cop, cop, atol=1e-12, err_msg=f"tick {k}")
        assert s.hull.shape == hull.shape and np.allclose(s.hull, hull, atol=1e-12), (
            f"tick {k}: {s.hull} against {hull}"
        )
        compared += 1
        lifts += min(s.foot_forces[:, 2]) < 1.0
    assert compared > 850 and lifts > 50, (compared, lifts)
    assert abs(s.com_velocity[0]) > 0.05, "the robot walks: the velocities are not all zero"


def test_a_sample_on_a_finer_plant_step_holds_the_mean_wrench_of_its_period(model, half_sitting):
    """On a 1 ms plant step the ankle sensors read the mean over the 5 ms
    control period, as an anti-aliasing filter does: the probe reads the
    feet after each intermediate step, and the sample's wrenches are the
    mean of what Drake's contacts add up to at each of the period's steps."""
    from harness.sim.plant import PlantOptions, build_robot_plant, set_configuration
    from harness.sim.truth import Probe

    rp = build_robot_plant(model, options=PlantOptions(time_step=0.001))
    set_configuration(rp.plant, rp.plant_context, half_sitting, model)
    order = [model.joint_index(n) for n in rp.actuated_joints]
    rp.command(half_sitting[7:][order], np.zeros(len(order)))
    probe = Probe(rp)
    for period in range(3):  # the robot settles onto its bushes: no two steps alike
        seen = []
        for j in range(1, 6):
            rp.simulator.AdvanceTo(period * CONTROL_PERIOD + j * 0.001)
            seen.append(_contact_by_contact(rp)[0])
            if j < 5:
                probe.substep()
        s = probe.read()
        np.testing.assert_allclose(s.wrenches, np.mean(seen, axis=0), rtol=0, atol=1e-8)
        assert np.abs(seen[-1] - np.mean(seen, axis=0)).max() > 1.0, "the period's steps differ by newtons"


def test_bad_truth_reader_input_is_an_error_naming_it(model):
    """The reader refuses a state that would index past the plant's or make
    the kinematics meaningless, naming it; the observers refuse a tick past
    the walk they were sized for."""
    from harness._core import TickLog, TruthReader, ZmpScore
    from harness.sim.plant import build_robot_plant
    from harness.sim.truth import _body_state, _foot_contacts

    rp = build_robot_plant(model)
    nq = rp.plant.num_positions()
    feet, body = _foot_contacts(rp), _body_state(rp)
    with pytest.raises(ValueError, match=f"below nq = {nq}"):
        TruthReader(feet, body, nq, np.r_[rp.joint_q_index[:-1], nq])
    reader = TruthReader(feet, body, nq, rp.joint_q_index, rp.bush_q_index)
    x, tau = rp.plant.GetPositionsAndVelocities(rp.plant_context), np.zeros(rp.plant.num_velocities())
    assert reader.read(x, tau).joints.shape == (len(rp.actuated_joints),)
    with pytest.raises(ValueError, match=f"plant's {nq} positions"):
        reader.read(x[:nq], tau)
    with pytest.raises(ValueError, match="not finite"):
        reader.substep(np.full_like(x, np.nan), tau)
    with pytest.raises(ValueError, match="base quaternion is zero"):
        reader.read(np.zeros_like(x), tau)
    with pytest.raises(ValueError, match="past the 0 ticks"):
        TickLog(0, 3, False, False).fields(1)
    with pytest.raises(ValueError, match="omega = 0 positive"):
        ZmpScore(10, 5, 0.0, 30.0)


def test_bad_body_state_input_is_an_error_naming_it(model):
    """The binding refuses what would index out of the plant's state or
    make the centre of mass meaningless, naming the argument."""
    from harness._core import BodyState

    n = len(model.body_names)
    q_map, v_map, masses, coms = np.arange(model.nq), np.arange(model.nv), np.ones(n), np.zeros((n, 3))
    body = BodyState.rigid(model, q_map, v_map, masses, coms, "CHEST_IMU")
    assert body.total_mass == n
    with pytest.raises(ValueError, match="q_map and v_map have"):
        BodyState.rigid(model, q_map[:-1], v_map, masses, coms, "CHEST_IMU")
    with pytest.raises(ValueError, match="v_map holds -1"):
        BodyState.rigid(model, q_map, np.r_[v_map[:-1], -1], masses, coms, "CHEST_IMU")
    with pytest.raises(ValueError, match="masses must be finite and non-negative"):
        BodyState.rigid(model, q_map, v_map, np.r_[masses[:-1], -1.0], coms, "CHEST_IMU")
    with pytest.raises(ValueError, match="sum to zero"):
        BodyState.rigid(model, q_map, v_map, np.zeros(n), coms, "CHEST_IMU")
    with pytest.raises(ValueError, match="imu: .*NO_SUCH_LINK"):
        BodyState.rigid(model, q_map, v_map, masses, coms, "NO_SUCH_LINK")
    with pytest.raises(ValueError, match=f"at least {model.nq} and {model.nv}"):
        body.read(np.zeros(3), np.zeros(model.nv))
    with pytest.raises(ValueError, match="base quaternion is zero"):
        body.read(np.zeros(model.nq), np.zeros(model.nv))
    q = np.zeros(model.nq)
    q[3] = 1.0
    with pytest.raises(ValueError, match="not finite"):
        body.read(q, np.full(model.nv, np.nan))


def test_bad_foot_contacts_input_is_an_error_naming_it(model):
    """A zero base quaternion is no configuration: the feet's poses would be
    NaN, and the next step's geometry with them."""
    from harness.sim.plant import build_robot_plant
    from harness.sim.truth import _foot_contacts

    rp = build_robot_plant(model)
    feet = _foot_contacts(rp)
    q, tau = rp.plant.GetPositions(rp.plant_context), np.zeros(rp.plant.num_velocities())
    assert np.isfinite(feet.update(tau, q).wrench).all()
    with pytest.raises(ValueError, match="base quaternion is zero"):
        feet.update(tau, np.zeros_like(q))
    with pytest.raises(ValueError, match="at least"):
        feet.update(tau[:3], q)
    with pytest.raises(ValueError, match="not finite"):
        feet.update(np.full_like(tau, np.inf), q)


def test_the_probe_takes_the_centre_of_pressure_on_the_sloped_ground(model):
    """The CoP is taken on the ground plane (the Rust unit test checks the
    formula): the plant hands the probe its ground's normal, rising along +x
    tilting it towards −x."""
    from harness.sim.plant import build_robot_plant

    rp = build_robot_plant(model, drift=PlantDrift(slope_deg=(3.0, -2.0)))
    a, b = np.radians(3.0), np.radians(-2.0)
    n = rp.ground_normal
    assert n[0] == pytest.approx(-np.sin(a), abs=1e-3) and n[1] == pytest.approx(-np.sin(b), abs=2e-3) and n[2] > 0.99


@pytest.mark.walk
def test_controller_gets_no_true_state():
    """A push moves the plant but not the controller: without force sensors
    the commands are bit-identical, open loop and in corrected mode with the
    motion capture off; with force sensors only the legs' targets change,
    through the foot force control's offset."""
    kw = dict(record_bodies=False, keep_commands=True, until_s=6.0)
    push = (Push(time=3.5, duration=0.2, force=(0.0, 60.0, 0.0), link="WAIST"),)
    for mode, overrides in [("open-loop", None), ("corrected", {"mocap.enabled": False})]:
        world = cosim.prepare(RunSpec("straight", mode, "nominal", 0, 0.005, None, overrides))
        pushed = cosim.World(
            world.model,
            world.scenario,
            cosim.RunSetup(**{**world.setup.__dict__, "drift": dataclasses.replace(world.setup.drift, pushes=push)}),
        )
        base = cosim.simulate(world, cosim.SimOptions(sensing=False, **kw))
        hit = cosim.simulate(pushed, cosim.SimOptions(sensing=False, **kw))
        assert np.max(np.abs(hit.waist[:, 1] - base.waist[:, 1])) > 2e-3, "the push must move the plant"
        np.testing.assert_array_equal(hit.commands, base.commands)
        if mode == "corrected":
            assert {d["verdict"] for d in hit.corrections} <= {"not-double-support", "no-estimate"}, (
                "no estimate, no correction"
            )

    world = cosim.prepare(RunSpec("straight", "open-loop", "nominal", 0, 0.005))
    pushed = cosim.World(
        world.model,
        world.scenario,
        cosim.RunSetup(**{**world.setup.__dict__, "drift": dataclasses.replace(world.setup.drift, pushes=push)}),
    )
    base_f = cosim.simulate(world, cosim.SimOptions(**kw))
    hit_f = cosim.simulate(pushed, cosim.SimOptions(**kw))
    legs = np.array(["LEG" in n for n in base_f.actuated_joints])
    np.testing.assert_array_equal(hit_f.commands[:, :, ~legs], base_f.commands[:, :, ~legs])
    assert np.max(np.abs(hit_f.foot_dz - base_f.foot_dz)) > 1e-5
    assert np.max(np.abs(hit_f.commands[:, 0, legs] - base_f.commands[:, 0, legs])) > 1e-6


def test_pushes_last_exactly_their_duration_on_the_plant_clock(model):
    """The push source is read at every plant step: a 3 ms push at a 1 ms
    step is on for exactly 3 steps, so its impulse is force × duration."""
    from harness.sim.plant import build_robot_plant
    from harness.sim.pushes import PushSchedule

    rp = build_robot_plant(model)
    sched = PushSchedule(rp.plant, [Push(time=0.010, duration=0.003, force=(10.0, 0.0, 0.0), link="WAIST")], 0.001)
    ctx = sched.CreateDefaultContext()
    on = []
    for k in range(30):
        ctx.SetTime(k * 0.001)
        on.append(len(sched.get_output_port().Eval(ctx)))
    assert on == [0] * 10 + [1] * 3 + [0] * 17


def _scenario_with(tmp_path, extra: str, base: str = "lateral"):
    text = (scenarios.resolve(base)).read_text() + "\n" + extra
    p = tmp_path / "bad.toml"
    p.write_text(text)
    return p


#: The line `_scenario_with` puts its extra's first line on.
_EXTRA_LINE = len(scenarios.resolve("lateral").read_text().split("\n")) + 1


@pytest.mark.parametrize(
    "extra, expected",
    [
        ("[plant]\nfrobnicate = 1\n", "unknown field `frobnicate`, expected one of `friction`"),
        ("[plant]\nfriction = -0.3\n", "plant.friction"),
        ("[plant.joint_offsets]\nNOT_A_JOINT = 0.01\n", "NOT_A_JOINT"),
        (
            "[plant]\nslope_deg = [1.0]\n",
            f"expected an array of length 2 (line {_EXTRA_LINE + 1} in [plant]: `slope_deg = [1.0]`)",
        ),
        (
            "[[plant.pushes]]\ntime = 1.0\nforce = [0, 1, 0]\n",
            f"missing field `duration` (line {_EXTRA_LINE} in [[plant.pushes]]",
        ),
        ("[plant.mass_errors.NOWHERE]\nscale = 1.1\n", "NOWHERE"),
        (
            "[[plant.pushes]]\ntime = 1.0\nduration = 0.003\nforce = [0, 1, 0]\n",
            "not a whole number of plant steps of 0.005 s",
        ),
        ("[[plant.pushes]]\ntime = 100.0\nduration = 0.1\nforce = [0, 1, 0]\n", "after the walk's end"),
        ("[mocap]\nlatency_jitter = 0.03\n", "mocap.latency_jitter = 0.03 s exceeds mocap.latency = 0.02 s"),
        ("[controller.correction]\nmax_forward = true\n", "max_forward = true"),
        (
            "[[obstacles]]\nname = 'box'\ncenter = [3, 3]\nsize = [0.1, 0.1, 0.1]\n[[obstacles]]\nname "
            "= 'box'\ncenter = [4, 3]\nsize = [0.1, 0.1, 0.1]\n",
            "two obstacles are named 'box'",
        ),
    ],
)
def test_bad_scenario_tables_exit_2_naming_the_key(tmp_path, capsys, extra, expected):
    p = _scenario_with(tmp_path, extra)
    assert cli_main(["run", "--scenario", str(p), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert expected in err and err.count("\n") == 1, err
    assert not (tmp_path / "o").exists(), "nothing is written before the checks pass"


def test_a_wall_across_the_path_is_refused_at_planning(tmp_path, capsys):
    p = _scenario_with(
        tmp_path, "[[obstacles]]\nname = 'wall'\ncenter = [0.5, 0.0]\nsize = [0.05, 1.0, 0.5]\n", base="straight"
    )
    assert cli_main(["run", "--scenario", str(p), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "obstacle 'wall'" in err and ("lands on" in err or "passes through" in err), err


@pytest.mark.parametrize(
    "gait, expected",
    [
        ("com_height = 0.95", "the plan cannot be tracked"),
        ("swing_height = 2.0", "the plan cannot be tracked"),
    ],
)
def test_walks_the_robot_cannot_do_are_refused_before_simulating(tmp_path, capsys, gait, expected):
    p = tmp_path / "w.toml"
    p.write_text(f"name = 'w'\n[gait]\n{gait}\n[path]\nwaypoints = [[0, 0], [1, 0]]\nstep_length = 0.2\n")
    assert cli_main(["run", "--scenario", str(p), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert expected in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, expected",
    [
        (["--scenario", "no_such_scenario"], "unknown scenario 'no_such_scenario'"),
        (["--scenario", "straight", "--dt", "0.003"], "--dt 0.003"),
        (["--scenario", "straight", "--dt", "0"], "--dt 0.0"),
        (["--scenario", "straight", "--dt", "1e-9"], "--dt 1e-09: must be in [0.0001"),
        (["--scenario", "straight", "--seed", "-1"], "--seed -1"),
        (["--scenario", "/nonexistent/x.toml"], "does not exist"),
        (["--scenario", "straight", "--validator", "paper"], "applies to the corrected mode only"),
    ],
)
def test_bad_arguments_exit_2(tmp_path, capsys, args, expected):
    assert cli_main(["run", *args, "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert expected in capsys.readouterr().err


def test_bad_out_is_refused_before_simulating(tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    for out, expected in [(f, "is a file"), (f / "sub", "is a file, not a directory")]:
        assert cli_main(["run", "--scenario", "straight", "--out", str(out), "--quiet"]) == 2
        err = capsys.readouterr().err
        assert expected in err, err


def test_far_waypoint_is_refused_without_allocating(tmp_path, capsys):
    p = tmp_path / "far.toml"
    p.write_text("name = 'far'\n[path]\nwaypoints = [[0, 0], [1e9, 0]]\nstep_length = 0.2\n")
    assert cli_main(["run", "--scenario", str(p), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "more than the 2250 a scenario may have" in capsys.readouterr().err


def test_malformed_scenario_exits_2(tmp_path, capsys):
    p = tmp_path / "broken.toml"
    p.write_text('name = "x"\n[gait\n')
    assert cli_main(["run", "--scenario", str(p), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "broken.toml" in err and "line 2" in err and err.count("\n") == 1, err


def test_model_check_fails_on_a_mismatch(monkeypatch, capsys):
    from harness import model_check

    s = model_check.summary()
    assert model_check.mismatches(s) == [], "Rust and Drake agree on the shipped model"
    assert model_check.main() == 0
    monkeypatch.setattr(model_check, "summary", lambda *a: {**s, "max_rust_drake_diff": 1e-6})
    assert model_check.main() == 1
    assert "MISMATCH" in capsys.readouterr().out


@pytest.mark.walk
def test_every_drift_source_builds_and_stands(tmp_path):
    """Each [plant] source on its own, and the bush: the plant builds, and
    2 s of standing and shifting neither crashes nor falls."""
    extras = [
        "[plant]\nfriction = 0.5\nslope_deg = [0.5, -0.5]\n",
        "[plant.ankle_compliance]\nstiffness_z = 1.0e5\nstiffness_pitch = 5000.0\n",
        '[plant.ankle_compliance]\npreset = "benallegue-2014"\n',
        '[plant]\nsole_contact = "grid"\n',
        "[plant.joint_offsets]\nRLEG_JOINT2 = 0.005\n[plant.joint_scale_errors]\nLLEG_JOINT0 = -0.1\n",
        "[plant.mass_errors.CHEST_LINK1]\nscale = 1.1\ncom_shift = [0.01, 0.0, 0.0]\n",
        "[[plant.pushes]]\ntime = 1.0\nduration = 0.1\nforce = [20.0, 0.0, 0.0]\n",
        "[plant]\nrigid_ankles = true\n",
        "[plant.random]\njoint_offset_sigma = 0.002\nmass_scale_sigma = 0.05\ncom_shift_sigma "
        "= 0.01\nfriction = [0.5, 0.9]\nslope_sigma_deg = 0.1\n",
    ]
    plain = cosim.prepare(RunSpec("lateral", "open-loop", "scenario", 0, 0.005)).setup.drift
    for extra in extras:
        p = _scenario_with(tmp_path, extra)
        world = cosim.prepare(RunSpec(str(p), "open-loop", "scenario", 0, 0.005))
        assert world.setup.drift != plain, extra
        robot_only = any(k in extra for k in ("ankle_compliance", "rigid_ankles", "sole_contact"))
        assert world.setup.drift.is_nominal == robot_only, "the bush and the soles are the robot's, not drift sources"
        rec = cosim.simulate(world, cosim.SimOptions(record_bodies=False, until_s=2.0))
        assert not rec.fell, extra


def test_no_drake_warning_on_a_build(model, caplog):
    from harness.sim.plant import build_robot_plant

    with caplog.at_level(logging.WARNING, logger="drake"):
        build_robot_plant(model)
    assert not [r for r in caplog.records if "deformable" in r.getMessage()]
