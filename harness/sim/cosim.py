"""The co-simulation loop: Rust controller ↔ Drake plant, one control
period per tick, read as

    sense → tick → actuate → step → probe, then the observers

The controller's only inputs are the sensor models' outputs (`sensors`,
`mocap`); the plant's true state (`truth`) goes to the observers
(`observers`), for scoring. The plant time step may be finer than the
control period (it must divide it).
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from harness import robots, scenarios
from harness._core import Controller, MocapSettings, Model, Plan, PlantSettings, Scenario, displace_base
from harness.sim.drift import PlantDrift
from harness.sim.mocap import MotionCapture
from harness.sim.observers import (
    ZMP_FILTER_TICKS,
    BodyPoses,
    Contacts,
    Landings,
    PlanHistory,
    TickLog,
    ZmpScore,
)
from harness.sim.plant import PlantOptions, build_robot_plant, set_configuration
from harness.sim.sensors import RobotSensors
from harness.sim.truth import Probe, fallen
from harness.spec import Mode, Plant, RunSpec, SpecError

__all__ = ["ZMP_FILTER_TICKS", "CoSimulation", "RunRecord", "SimOptions", "World", "prepare", "simulate"]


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
    mocap: MocapSettings
    #: The dotted-key overrides applied to the scenario.
    overrides: tuple = ()
    #: What was asked for.
    spec: RunSpec | None = None
    #: The robot that walks (`models/<robot>/robot.toml`).
    robot: str = robots.DEFAULT_ROBOT


@dataclass(frozen=True)
class SimOptions:
    """How to run: `initial_offset` (x, y, yaw) displaces the real robot
    from where the plan (and so the controller) believes it starts;
    `sensing=False` runs without the robot's own sensors (force/torque,
    IMU, encoders: the stabilizer has nothing to act on); `until_s` stops early; `keep_commands` keeps the joint
    targets for a replay; `on_bodies(t, names, poses)` sees each recorded
    set of body poses as it is taken (a live view)."""

    record_bodies: bool = True
    keep_commands: bool = False
    sensing: bool = True
    until_s: float | None = None
    initial_offset: tuple[float, float, float] | None = None
    progress: bool = False
    on_bodies: Callable[[float, list, np.ndarray], None] | None = None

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
    zmp_desired_window: np.ndarray  # (n, 2) zmp_desired averaged over the CoP filter's ticks; NaN in the air
    bush: (
        np.ndarray | None
    )  # (n, 2, 6) bush deflection per foot (plant.BUSH_JOINT_AXES: x, y, z m; yaw, roll, pitch rad); None when rigid
    soles: np.ndarray  # (n, 2, 3) each sole's x, y, yaw on the ground (the pads' under a bush)
    foot_shifts: np.ndarray  # (n, 2, 2) the shear feedforward's move of each ankle's target, x, y, world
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


def load_drift(settings: PlantSettings, plant: Plant, model: Model, seed: int = 0) -> PlantDrift:
    """The scenario's [plant] as seed `seed` runs it on `plant` with `model`'s
    robot: its drift set, none but the bush, or its drift set on rigid ankles."""
    drift = PlantDrift.from_settings(settings)
    if plant is Plant.NOMINAL:
        return drift.without_drift()
    if plant is Plant.RIGID:
        drift = drift.rigid()
    return drift.drawn(seed, model.robot)


@dataclass
class World:
    """A prepared run: the model, the scenario parsed once, the setup, and
    the plan as the controller filtered it (so that a run filters it once;
    None filters it again)."""

    model: Model
    scenario: Scenario
    setup: RunSetup
    plan: Plan | None = None


def prepare(spec: RunSpec, *, check_reach: bool = True) -> World:
    """Checks everything a run needs before any simulation; raises a
    ValueError naming the file, the key and the value.

    `check_reach` runs the inverse geometry over the whole plan first, so a
    walk the robot cannot do is refused (a study checks it once per walk).
    """
    if not isinstance(spec, RunSpec):
        raise TypeError(f"prepare takes a RunSpec, not {type(spec).__name__}")
    overrides = spec.settings
    path = scenarios.resolve(spec.scenario)
    robot = robots.of_scenario(path, spec.robot)
    model = robots.load(robot)
    sc = scenarios.load(path, model, overrides)
    drift = load_drift(sc.plant, spec.plant, model, spec.seed)
    if drift.ankle_compliance is None and model.robot.rigid_ankles:
        # Rigid ankles take the stabilizer as the robot file tunes it for
        # them; the caller's overrides still win.
        overrides = model.robot.rigid_ankles | overrides
        sc = scenarios.load(path, model, overrides)
    plan = sc.plan()  # an unplannable walk fails here, with the planner's reason
    try:
        sc.plant.check_pushes(spec.plant_dt, plan.duration)  # checked even when the plant drops them
    except ValueError as e:
        raise ValueError(f"scenario {path}: {e}") from None
    ctrl = Controller(model, sc, model.load_posture(model.robot.half_sitting), list(model.joint_names), spec.mode.value)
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
        sc.mocap,
        tuple(sorted(overrides.items())),
        spec,
        robot,
    )
    return World(model, sc, setup, ctrl.plan())


#: The stages of a loop tick, as `RunRecord.part_us` times them: the sensor
#: models and the motion capture; the Rust tick; the joint targets into the
#: plant; the physics step; reading the plant's true state; the observers'
#: scoring and recording of it.
LOOP_PARTS = ("sensors", "tick", "command", "step", "probe", "record")


class CoSimulation:
    """One walk, tick by tick: sense → tick → actuate → step → probe, then
    the observers. `run(until)` advances it (a bench may interleave other
    work between calls, off its clock); `record()` is what it measured."""

    def __init__(self, world: World, options: SimOptions = SimOptions()):
        model, sc, setup = world.model, world.scenario, world.setup
        self.world, self.options = world, options
        posture = model.load_posture(model.robot.half_sitting)
        rp = self.rp = build_robot_plant(model, PlantOptions(time_step=setup.plant_dt), setup.drift, sc.obstacles)
        ctrl = self.ctrl = Controller(model, sc, posture, rp.actuated_joints, setup.mode.value, world.plan)
        self.dt = dt = ctrl.dt
        self.mocap = MotionCapture(setup.mocap, setup.seed, dt) if setup.mode is not Mode.OPEN_LOOP else None
        plan = ctrl.plan()
        self.original, self.footsteps = plan.arrays(), plan.footsteps
        self.n = ctrl.n_ticks if options.until_s is None else min(ctrl.n_ticks, int(round(options.until_s / dt)))
        q0 = self.q0 = ctrl.configuration()
        if options.initial_offset is not None:
            q0 = self.q0 = displace_base(q0, tuple(options.initial_offset))
        set_configuration(rp.plant, rp.plant_context, q0, model)
        rp.command(ctrl.joint_targets(), np.zeros(len(rp.actuated_joints)))
        self.probe = Probe(rp)
        self.sensors = RobotSensors(setup.seed, dt, rp.offsets, rp.gains) if options.sensing else None
        self.substeps = int(round(dt / setup.plant_dt))
        self.truth = self.probe.read()
        n = self.n
        self.log = TickLog(n, len(rp.actuated_joints), options.keep_commands, rp.bush_q_index is not None)
        self.landings = Landings(self.footsteps, dt)
        self.bodies = BodyPoses(rp, dt, options.on_bodies)
        self.observers = [
            self.log,
            ZmpScore(n, ctrl.omega, ctrl.min_contact_force),
            Contacts(),
            self.landings,
            PlanHistory(ctrl, self.truth),
        ]
        if options.record_bodies:
            self.observers.append(self.bodies)
        # Each tick's clock reads at the stages' borders, ns: one row write
        # a tick, the parts' durations taken from them at the end.
        self.stamps = np.zeros((n, len(LOOP_PARTS) + 1), dtype=np.int64)
        self.k, self.wall_s = 0, 0.0
        self.fell, self.fall_time = False, None
        self.bar = _progress(n, setup, options.progress)

    @property
    def done(self) -> bool:
        return self.fell or self.k >= self.n

    def run(self, until: int | None = None) -> None:
        """Ticks up to `until` (the walk's end if None), or to a fall."""
        until = self.n if until is None else min(until, self.n)
        clock, stamps, dt, ctrl, probe = time.perf_counter_ns, self.stamps, self.dt, self.ctrl, self.probe
        mocap, sensors, bar, command = self.mocap, self.sensors, self.bar, self.rp.command
        observers = [o.observe for o in self.observers]
        advance = self.rp.simulator.AdvanceTo
        step = self._step if self.substeps > 1 else (lambda k: advance((k + 1) * dt))
        truth = self.truth
        start = clock()
        while self.k < until and not self.fell:
            k = self.k
            t = k * dt
            c0 = clock()
            # sense: the sensor models are the controller's only view of the plant
            estimate = mocap.observe(t, truth) if mocap is not None else None
            if sensors is not None:
                r = sensors.read_truth(truth)
                c1 = clock()
                out = ctrl.tick(r.force_torque, r.imu, r.encoders, estimate)
            else:
                c1 = clock()
                out = ctrl.tick(None, None, None, estimate)
            c2 = clock()
            command(out.targets, out.velocities)
            c3 = clock()
            step(k)
            c4 = clock()
            # the plant's true state, for scoring only
            truth = self.truth = probe.read()
            c5 = clock()
            for observe in observers:
                observe(k, t, out, truth)
            if bar is not None:
                bar.update(1)
            stamps[k] = c0, c1, c2, c3, c4, c5, clock()
            self.k = k + 1
            if fallen(truth):
                self.fell, self.fall_time = True, (k + 1) * dt
        self.wall_s += (clock() - start) / 1e9

    def _step(self, k: int) -> None:
        """The plant over one control period. With a finer plant step the
        ankle sensors read the mean over the period, as a sensor's
        anti-aliasing filter does, not the last plant step's: the probe
        reads the feet after each intermediate step for it."""
        sim, dt = self.rp.simulator, self.dt
        for j in range(1, self.substeps):
            sim.AdvanceTo(k * dt + j * self.world.setup.plant_dt)
            self.probe.substep()
        sim.AdvanceTo((k + 1) * dt)

    def record(self) -> RunRecord:
        """What the walk measured, up to where it stopped."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None
        if not self.fell:
            self.landings.read()
        last, sc, model = self.k, self.world.scenario, self.world.model
        fields = {}
        for o in (*self.observers, self.bodies):
            fields |= o.fields(last)
        cut = slice(0, last)
        return RunRecord(
            setup=self.world.setup,
            t=self.original["t"][cut] + self.dt,
            planned_waist=self.original["waist"][cut],
            fell=self.fell,
            fall_time=self.fall_time,
            wall_time_s=self.wall_s,
            footsteps=self.footsteps,
            obstacles=sc.obstacles,
            body_names=self.bodies.names,
            sole_outline=model.sole_outline,
            initial_q=np.asarray(self.q0),
            actuated_joints=list(self.rp.actuated_joints),
            corrections=[d.as_dict() for d in self.ctrl.decisions()],
            part_us=dict(zip(LOOP_PARTS, np.diff(self.stamps[cut], axis=1).T / 1e3)),
            **fields,
        )


def simulate(world: World, options: SimOptions = SimOptions()) -> RunRecord:
    """Runs one walk to the plan's end or a fall."""
    sim = CoSimulation(world, options)
    sim.run()
    return sim.record()


def _progress(n, setup, enabled):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=n, desc=f"{setup.scenario_name} {setup.mode}", unit="tick", mininterval=0.5)
