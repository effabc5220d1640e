"""The co-simulation loop: Rust controller ↔ Drake plant, one control
period per tick, read as

    sense → tick → actuate → step → record

The controller's only inputs are the sensor models' outputs (`sensors`,
`mocap`); the plant's true state (`truth`) goes to the recorder, for
scoring. The plant time step may be finer than the control period (it must
divide it).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from harness import HRP2_HALF_SITTING, HRP2_URDF, scenarios
from harness._core import Controller, CopWindow, Model, Scenario
from harness.config import RIGID_STABILIZER, ScenarioConfigError
from harness.sim.drift import PlantDrift, check_pushes, parse_plant
from harness.sim.mocap import MocapConfig, MotionCapture, check_naive, check_supply, parse_mocap
from harness.sim.plant import BUSH_AXES, PlantOptions, build_robot_plant, set_configuration
from harness.sim.sensors import RobotSensors
from harness.sim.truth import Probe, Sample, fallen
from harness.spec import Mode, Plant, RunSpec, SpecError

#: The measured CoP is a moving average over this many ticks (`CopWindow`): impacts make it jumpy.
ZMP_FILTER_TICKS = 5
#: Ticks after a touchdown at which a footprint is read (mid double support).
LANDING_SETTLE_TICKS = 10
#: How often body poses are kept for the recording (ticks).
RECORD_EVERY = 10


@dataclass(frozen=True)
class RunSetup:
    """Everything a run is, checked before it starts."""

    scenario_path: Path
    scenario_name: str
    #: sha256 of the scenario file's text and the overrides: what a run's results depend on.
    scenario_hash: str
    mode: Mode
    seed: int
    plant_dt: float
    control_dt: float
    drift: PlantDrift
    plant_label: Plant
    mocap: MocapConfig
    #: The dotted-key overrides applied to the scenario.
    overrides: tuple = ()
    #: What was asked for.
    spec: RunSpec | None = None


@dataclass(frozen=True)
class SimOptions:
    """How to run: `initial_offset` (x, y, yaw) displaces the real robot
    from where the plan (and so the controller) believes it starts;
    `sensing=False` runs without the robot's own sensors (force/torque,
    IMU, encoders: the stabilizer has nothing to act on); `until_s` stops early; `keep_commands` keeps the joint
    targets for a replay; `on_bodies(t, names, poses)` sees each recorded
    set of body poses as it is taken (a live view); `between_ticks(k)` runs
    after tick k off the run's clock (a bench steps another plant in
    lockstep with the walk)."""

    record_bodies: bool = True
    keep_commands: bool = False
    sensing: bool = True
    until_s: float | None = None
    initial_offset: tuple[float, float, float] | None = None
    progress: bool = False
    on_bodies: Callable[[float, list, np.ndarray], None] | None = None
    between_ticks: Callable[[int], None] | None = None

    def __post_init__(self):
        u = self.until_s
        if u is not None and (isinstance(u, bool) or not isinstance(u, int | float) or not math.isfinite(u) or u <= 0):
            raise SpecError("until_s", u, "must be a positive finite number of seconds, or None for the whole walk")
        o = self.initial_offset
        if o is not None:
            ok = isinstance(o, list | tuple) and len(o) == 3
            ok = ok and all(not isinstance(x, bool) and isinstance(x, int | float) and math.isfinite(x) for x in o)
            if not ok:
                raise SpecError("initial_offset", o, "must be three finite numbers (x m, y m, yaw rad), or None")


@dataclass
class RunRecord:
    """Everything measured, tick by tick; metrics and recordings derive from it."""

    setup: RunSetup
    t: np.ndarray
    planned_waist: np.ndarray  # (n, 3) original plan
    waist: np.ndarray  # (n, 3) actual
    ref_zmp: np.ndarray  # (n, 2)
    ref_com: np.ndarray  # (n, 3)
    cop: np.ndarray  # (n, 2) filtered, NaN when airborne
    margin: np.ndarray  # (n,) filtered CoP to the hull it is scored against, NaN when airborne
    hulls: list  # per tick (m, 2) or None: the hull of the contacts loaded over the CoP filter's ticks
    support: np.ndarray  # (n,) −1 double, 0 right, 1 left
    ik_status: list
    ik_active_limits: np.ndarray
    foot_dz: np.ndarray  # (n,) foot force control's z_R − z_L offset
    zmp_desired: np.ndarray  # (n, 2) the stabilizer's desired ZMP
    zmp_measured: np.ndarray  # (n, 2) the ZMP of the ankle sensors, NaN in the air or without them
    dcm_ref: np.ndarray  # (n, 2)
    dcm_est: np.ndarray  # (n, 2) the estimator's, NaN without IMU and encoders
    dcm_true: np.ndarray  # (n, 2) the plant's, anchored at the planned soles as the estimate is
    zmp_anchored: np.ndarray  # (n, 2) the plant's filtered CoP, anchored the same way; NaN in the air
    bush: (
        np.ndarray | None
    )  # (n, 2, 6) bush deflection per foot (plant.BUSH_AXES: x, y, z m; yaw, roll, pitch rad); None when rigid
    landings: list  # (step index, side, planned (x,y,yaw), actual (x,y,yaw)), from touchdowns in the plant
    relandings: int  # touchdowns of a foot on the footstep it had already landed on
    swings_completed: int  # swing phases the controller finished
    obstacle_contacts: list  # (t, obstacle name) at each contact's start
    fell: bool
    fall_time: float | None
    wall_time_s: float
    footsteps: np.ndarray  # original plan (n, 4)
    obstacles: list
    body_names: list
    sole_outline: tuple  # the model's sole, (front, rear, inner, outer), for the plots
    body_poses: list = field(default_factory=list)  # (t, (nb, 4, 4)) every RECORD_EVERY ticks
    commands: np.ndarray | None = None  # (n, 2, n_joints) targets and velocities, when kept
    actuated_joints: list = field(default_factory=list)  # the commands' joint order
    initial_q: np.ndarray | None = None
    corrections: list = field(default_factory=list)  # the controller's decision log, as dicts
    landing_times: list = field(default_factory=list)  # s, when each of `landings` was read
    plan_footsteps: list = field(default_factory=list)  # (t, (n, 4)) the plan's footsteps after each applied correction
    naive_offset: np.ndarray | None = None  # (n, 3) naive mode's CoM/yaw offset
    #: µs per tick of each part of the loop (LOOP_PARTS), for `bench sim`.
    part_us: dict = field(default_factory=dict)

    @property
    def tick_us(self) -> np.ndarray:
        """µs of the Rust tick, per tick."""
        return self.part_us["tick"]


def scenario_hash(path: Path, overrides: dict) -> str:
    h = hashlib.sha256(path.read_bytes())
    h.update(json.dumps(sorted(overrides.items()), default=str).encode())
    return h.hexdigest()[:16]


def load_drift(table: dict, plant: Plant, model: Model, seed: int = 0) -> PlantDrift:
    """The scenario's [plant] as seed `seed` runs it on `plant`: its drift
    set, none but the bush, or its drift set on rigid ankles."""
    drift = parse_plant(table, model.joint_names, model.body_names)  # checked even when unused
    if plant is Plant.NOMINAL:
        return drift.without_drift()
    if plant is Plant.RIGID:
        drift = dataclasses.replace(drift, ankle_compliance=None)
    return drift.drawn(seed)


@dataclass
class World:
    """A prepared run: the model, the scenario parsed once, the setup."""

    model: Model
    scenario: Scenario
    setup: RunSetup


def prepare(spec: RunSpec, *, check_reach: bool = True) -> World:
    """Checks everything a run needs before any simulation; raises a
    ValueError naming the file, the key and the value.

    `check_reach` runs the inverse geometry over the whole plan first, so a
    walk the robot cannot do is refused (a study checks it once per walk).
    """
    if not isinstance(spec, RunSpec):
        raise TypeError(f"prepare takes a RunSpec, not {type(spec).__name__}")
    overrides = spec.settings
    model = Model(str(HRP2_URDF))
    path = scenarios.resolve(spec.scenario)
    sc = scenarios.load(path, model, overrides)
    try:
        drift = load_drift(sc.plant, spec.plant, model, spec.seed)
        mocap = parse_mocap(sc.mocap)
    except ScenarioConfigError as e:
        raise ScenarioConfigError(f"scenario {path}: {e}") from None
    if drift.ankle_compliance is None:
        # Rigid ankles take the stabilizer as tuned for them; the caller's
        # overrides still win.
        overrides = RIGID_STABILIZER | overrides
        sc = scenarios.load(path, model, overrides)
    plan = sc.plan()  # an unplannable walk fails here, with the planner's reason
    try:
        if spec.mode is Mode.CORRECTED:
            check_supply(mocap, sc.controller["correction"], plan.step_duration)
        elif spec.mode is Mode.NAIVE:
            check_naive(mocap, sc.controller["naive"])
        check_pushes(drift.pushes, spec.plant_dt, plan.duration)
    except ScenarioConfigError as e:
        raise ScenarioConfigError(f"scenario {path}: {e}") from None
    ctrl = Controller(model, sc, model.load_posture(str(HRP2_HALF_SITTING)), list(model.joint_names), spec.mode.value)
    if check_reach:
        try:
            ctrl.check_reachable()
        except ValueError as e:
            raise ValueError(f"scenario {path}: {e}") from None
    setup = RunSetup(
        path,
        sc.name,
        scenario_hash(path, overrides),
        spec.mode,
        spec.seed,
        spec.plant_dt,
        ctrl.dt,
        drift,
        spec.plant,
        mocap,
        tuple(sorted(overrides.items())),
        spec,
    )
    return World(model, sc, setup)


def _in_world(steps: np.ndarray, waist: np.ndarray, q_own: np.ndarray) -> np.ndarray:
    """The controller's footsteps (its own frame) where they fall in the
    world: moved by the drift, the true waist composed with the inverse of
    the controller's own waist (SE(2), for display)."""
    w, x, y, z = q_own[3:7]
    own_yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    d_yaw = waist[2] - own_yaw
    c, s = math.cos(d_yaw), math.sin(d_yaw)
    rot = np.array([[c, -s], [s, c]])
    t = waist[:2] - rot @ q_own[:2]
    out = steps.copy()
    out[:, 1:3] = steps[:, 1:3] @ rot.T + t
    out[:, 3] = steps[:, 3] + d_yaw
    return out


class LandingDetector:
    """Touchdowns in the plant, from each foot's true normal force with
    hysteresis: a foot that has carried less than `off` newtons for `air`
    ticks in a row is in the air (a bounce at landing is shorter), and it
    lands when it carries more than `on`. Each touchdown is paired with the
    footstep that foot was last swinging to in the controller's plan, and
    its footprint read `settle` ticks later; a foot that lifts and lands
    again on the same footstep is counted apart, as a re-landing."""

    def __init__(
        self,
        footsteps: np.ndarray,
        on: float = 100.0,
        off: float = 20.0,
        air: int = 20,
        settle: int = LANDING_SETTLE_TICKS,
    ):
        self.footsteps = footsteps
        self.on, self.off, self.air, self.settle = on, off, air, settle
        self.airborne = [False, False]
        self.unloaded = [0, 0]  # consecutive ticks under `off`
        self.target = [None, None]  # footstep each side is swinging to
        self.landed = [None, None]  # footstep each side last landed on
        self.pending: list = []  # (tick to read, step, side)
        self.landings: list = []
        self.landing_ticks: list = []
        self.relandings = 0

    def update(self, k: int, phase: int, step: int, foot_forces: np.ndarray, probe: Probe) -> None:
        if phase == 2:
            self.target[int(self.footsteps[step, 0])] = step
        for side in (0, 1):
            fz = foot_forces[side, 2]
            self.unloaded[side] = self.unloaded[side] + 1 if fz < self.off else 0
            if not self.airborne[side] and self.unloaded[side] >= self.air:
                self.airborne[side] = True
            elif self.airborne[side] and fz > self.on:
                self.airborne[side] = False
                if self.target[side] is None:
                    continue
                if self.target[side] == self.landed[side]:
                    self.relandings += 1
                    continue
                self.landed[side] = self.target[side]
                self.pending.append((k + self.settle, self.target[side], side))
        if self.pending and self.pending[0][0] <= k:
            self.read(probe, until=k)

    def read(self, probe: Probe, until: int | None = None) -> None:
        soles = probe.soles()
        while self.pending and (until is None or self.pending[0][0] <= until):
            k, i, side = self.pending.pop(0)
            self.landings.append((i, side, self.footsteps[i, 1:].copy(), soles[side].copy()))
            self.landing_ticks.append(k)


#: The parts of a loop tick, as `RunRecord.part_us` times them: the sensor
#: models and the motion capture; the Rust tick; the joint targets into the
#: plant; the physics step; reading the plant's true state; the scoring and
#: recording of it (CoP filter, support margin, landings, body poses).
LOOP_PARTS = ("sensors", "tick", "command", "step", "probe", "record")


class Recorder:
    """Preallocated per-tick arrays of what the run measured."""

    def __init__(self, n: int, n_joints: int, keep_commands: bool):
        self.waist = np.full((n, 3), np.nan)
        self.ref_zmp = np.empty((n, 2))
        self.ref_com = np.empty((n, 3))
        self.cop = np.full((n, 2), np.nan)
        self.margin = np.full(n, np.nan)
        self.hulls: list = [None] * n
        self.support = np.empty(n, dtype=int)
        self.status: list = []
        self.active = np.zeros(n, dtype=int)
        self.foot_dz = np.zeros(n)
        self.zmp_desired = np.full((n, 2), np.nan)
        self.zmp_measured = np.full((n, 2), np.nan)
        self.dcm_ref = np.full((n, 2), np.nan)
        self.dcm_est = np.full((n, 2), np.nan)
        self.dcm_true = np.full((n, 2), np.nan)
        self.zmp_anchored = np.full((n, 2), np.nan)
        self.bush = np.full((n, 2, len(BUSH_AXES)), np.nan)
        self.naive = np.zeros((n, 3))
        self.part_us = {p: np.empty(n) for p in LOOP_PARTS}
        self.commands = np.zeros((n, 2, n_joints)) if keep_commands else None
        self.contacts: list = []
        self._touching: frozenset = frozenset()
        self.swings = 0
        self._prev = (0, 0)

    def record(self, k: int, t: float, out, s: Sample, zmp, soles: np.ndarray, omega: float) -> None:
        """`zmp`: the CoP window's mean, hull and margin, None in the air."""
        cop, hull, margin = zmp if zmp is not None else (None, None, None)
        self.waist[k] = s.waist
        self.zmp_desired[k] = out.zmp_desired
        self.dcm_ref[k] = out.dcm_ref
        if out.dcm_est is not None:
            self.dcm_est[k] = out.dcm_est
        if out.zmp_measured is not None:
            self.zmp_measured[k] = out.zmp_measured
        shift = anchoring(s, soles, out.feet_xy)
        self.dcm_true[k] = s.com[:2] + s.com_velocity[:2] / omega + shift
        if cop is not None:
            self.zmp_anchored[k] = np.asarray(cop) + shift
        if s.bush is not None:
            self.bush[k] = s.bush
        self.ref_zmp[k] = out.zmp
        self.ref_com[k] = out.com
        self.support[k] = out.support
        self.status.append(out.status)
        self.active[k] = out.active_limits
        self.foot_dz[k] = out.foot_dz
        self.naive[k] = out.naive_offset
        if self.commands is not None:
            self.commands[k] = out.targets, out.velocities
        if cop is not None:
            self.cop[k] = cop
            self.hulls[k] = hull
            self.margin[k] = margin
        for name in s.obstacle_contacts - self._touching:
            self.contacts.append((t, name))
        self._touching = s.obstacle_contacts
        prev_phase, prev_step = self._prev
        if prev_phase == 2 and (out.phase != 2 or out.step != prev_step):
            self.swings += 1
        self._prev = (out.phase, out.step)


def anchoring(s: Sample, soles: np.ndarray, planned) -> np.ndarray:
    """What moves a point of the plant into the plan's frame as the
    estimator anchors its own: each foot's error from its planned place,
    weighted by the load it carries. The plant's DCM and ZMP plus this are
    comparable with the stabilizer's references whatever the drift.
    `planned`: the planned soles' (x, y), right then left, flat."""
    right, left = max(float(s.foot_forces[0, 2]), 0.0), max(float(s.foot_forces[1, 2]), 0.0)
    total = right + left
    wr, wl = (right / total, left / total) if total > 1.0 else (0.5, 0.5)
    (rx, ry, _), (lx, ly, _) = soles.tolist()
    return np.array([wr * (planned[0] - rx) + wl * (planned[2] - lx), wr * (planned[1] - ry) + wl * (planned[3] - ly)])


def simulate(world: World, options: SimOptions = SimOptions()) -> RunRecord:
    """Runs one walk to the plan's end or a fall."""
    model, sc, setup = world.model, world.scenario, world.setup
    posture = model.load_posture(str(HRP2_HALF_SITTING))
    rp = build_robot_plant(model, HRP2_URDF, PlantOptions(time_step=setup.plant_dt), setup.drift, sc.obstacles)
    ctrl = Controller(model, sc, posture, rp.actuated_joints, setup.mode.value)
    dt = ctrl.dt
    mocap = MotionCapture(setup.mocap, setup.seed, dt)
    uses_mocap = setup.mode is not Mode.OPEN_LOOP
    plan = ctrl.plan()
    original, footsteps = plan.arrays(), plan.footsteps
    n = ctrl.n_ticks if options.until_s is None else min(ctrl.n_ticks, int(round(options.until_s / dt)))

    q0 = ctrl.configuration()
    if options.initial_offset is not None:
        q0 = _displace(q0, options.initial_offset)
    set_configuration(rp.plant, rp.plant_context, q0, model.joint_names)
    rp.command(ctrl.joint_targets(), np.zeros(len(rp.actuated_joints)))
    probe = Probe(rp)
    sensors = RobotSensors(setup.seed, dt, rp.offsets, rp.gains)
    omega = ctrl.omega
    substeps = int(round(dt / setup.plant_dt))
    bodies = [rp.plant.get_body(i) for i in rp.plant.GetBodyIndices(rp.robot)]
    names = [b.name() for b in bodies]
    rec = Recorder(n, len(rp.actuated_joints), options.keep_commands)
    cops = CopWindow(ZMP_FILTER_TICKS)
    landings = LandingDetector(footsteps)
    body_poses, plan_footsteps = [], []
    fell, fall_time, last = False, None, n
    bar = _progress(n, setup, options.progress)
    truth = probe.read()
    wall0 = time.perf_counter()
    paused = 0  # ns spent in between_ticks
    us = rec.part_us
    clock = time.perf_counter_ns
    for k in range(n):
        t = k * dt
        c0 = clock()
        # sense: the sensor models are the controller's only view of the plant
        if options.sensing:
            wrenches, gyro_acc, angles = sensors.read(truth.wrenches, truth.imu, truth.joints)
        else:
            wrenches = gyro_acc = angles = None
        estimate = mocap.observe(t, truth.waist) if uses_mocap else None
        c1 = clock()
        # tick
        out = ctrl.tick(wrenches, gyro_acc, angles, estimate)
        c2 = clock()
        if out.decision is not None and out.decision.verdict == "applied":
            plan_footsteps.append(((k + 1) * dt, _in_world(ctrl.plan().footsteps, truth.waist, ctrl.configuration())))
        # actuate, step
        rp.command(out.targets, out.velocities)
        c3 = clock()
        if substeps == 1:
            rp.simulator.AdvanceTo((k + 1) * dt)
        else:
            # The ankle sensors read the mean over the control period, as a
            # sensor's anti-aliasing filter does, not the last plant step's.
            wrench_sum = np.zeros((2, 6))
            for j in range(1, substeps):
                rp.simulator.AdvanceTo(k * dt + j * setup.plant_dt)
                wrench_sum += probe.foot_wrenches()
            rp.simulator.AdvanceTo((k + 1) * dt)
        c4 = clock()
        # record: the plant's true state, for scoring only
        truth = probe.read()
        if substeps > 1:
            truth.wrenches = (wrench_sum + truth.wrenches) / substeps
        c5 = clock()
        rec.record(k, t, out, truth, cops.update(truth.cop, truth.hull), probe.soles(), omega)
        landings.update(k, out.phase, out.step, truth.foot_forces, probe)
        if options.record_bodies and k % RECORD_EVERY == 0:
            body_poses.append(
                (
                    (k + 1) * dt,
                    np.array([rp.plant.EvalBodyPoseInWorld(rp.plant_context, b).GetAsMatrix4() for b in bodies]),
                )
            )
            if options.on_bodies is not None:
                options.on_bodies(body_poses[-1][0], names, body_poses[-1][1])
        if bar is not None:
            bar.update(1)
        c6 = clock()
        us["sensors"][k], us["tick"][k], us["command"][k] = (c1 - c0) / 1e3, (c2 - c1) / 1e3, (c3 - c2) / 1e3
        us["step"][k], us["probe"][k], us["record"][k] = (c4 - c3) / 1e3, (c5 - c4) / 1e3, (c6 - c5) / 1e3
        if fallen(truth):
            fell, fall_time, last = True, (k + 1) * dt, k + 1
            break
        if options.between_ticks is not None:
            p0 = clock()
            options.between_ticks(k)
            paused += clock() - p0
    wall = time.perf_counter() - wall0 - paused / 1e9
    if bar is not None:
        bar.close()
    if not fell:
        landings.read(probe)
    cut = slice(0, last)
    return RunRecord(
        setup=setup,
        t=original["t"][cut] + dt,
        planned_waist=original["waist"][cut],
        waist=rec.waist[cut],
        ref_zmp=rec.ref_zmp[cut],
        ref_com=rec.ref_com[cut],
        cop=rec.cop[cut],
        margin=rec.margin[cut],
        hulls=rec.hulls[:last],
        support=rec.support[cut],
        ik_status=rec.status,
        ik_active_limits=rec.active[cut],
        foot_dz=rec.foot_dz[cut],
        zmp_desired=rec.zmp_desired[cut],
        zmp_measured=rec.zmp_measured[cut],
        dcm_ref=rec.dcm_ref[cut],
        dcm_est=rec.dcm_est[cut],
        dcm_true=rec.dcm_true[cut],
        zmp_anchored=rec.zmp_anchored[cut],
        bush=rec.bush[cut] if rp.bush_q_index is not None else None,
        landings=landings.landings,
        relandings=landings.relandings,
        swings_completed=rec.swings,
        obstacle_contacts=rec.contacts,
        fell=fell,
        fall_time=fall_time,
        wall_time_s=wall,
        footsteps=footsteps,
        obstacles=sc.obstacles,
        body_names=names,
        sole_outline=model.sole_outline,
        body_poses=body_poses,
        commands=rec.commands[cut] if rec.commands is not None else None,
        initial_q=np.asarray(q0),
        actuated_joints=list(rp.actuated_joints),
        corrections=[d.as_dict() for d in ctrl.decisions()],
        naive_offset=rec.naive[cut],
        landing_times=[(k + 1) * dt for k in landings.landing_ticks],
        plan_footsteps=plan_footsteps,
        part_us={p: a[cut] for p, a in rec.part_us.items()},
    )


def _displace(q, offset):
    """q with its base moved by the SE(2) offset (x, y, yaw) about the world origin."""
    x, y, yaw = offset
    c, s = math.cos(yaw), math.sin(yaw)
    out = np.array(q, dtype=float)
    px, py = out[0], out[1]
    out[0], out[1] = c * px - s * py + x, s * px + c * py + y
    w, qx, qy, qz = out[3:7]
    hw, hz = math.cos(yaw / 2), math.sin(yaw / 2)
    # (hw + hz k) ⊗ (w + qx i + qy j + qz k)
    out[3:7] = [hw * w - hz * qz, hw * qx - hz * qy, hw * qy + hz * qx, hw * qz + hz * w]
    return out


def _progress(n, setup, enabled):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=n, desc=f"{setup.scenario_name} {setup.mode}", unit="tick", mininterval=0.5)
