"""The co-simulation loop: Rust controller ↔ Drake plant at the control period.

Per tick: the controller (one Rust call: plan sample + inverse geometry)
gives joint targets; the plant's PD servos track them for one control period;
the probe reads the true state for the metrics only. The plant time step may
be finer than the 5 ms control period (it must divide it).
"""

from __future__ import annotations

import math
import time
from collections import deque
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from harness import HRP2_HALF_SITTING, HRP2_URDF
from harness._core import Controller, Model, polygon_margin
from harness.config import MODES, VALIDATORS, ScenarioConfigError
from harness.disturbances import PlantDrift, parse_plant
from harness.mocap import MocapConfig, MotionCapture, parse_mocap
from harness.measure import Probe, fallen
from harness.sensors import AnkleForceSensors
from harness.plant import PlantOptions, build_robot_plant, set_configuration
from harness import scenarios

#: The measured CoP is a moving average over this many ticks: impacts make it jumpy.
ZMP_FILTER_TICKS = 5
#: Ticks after landing at which a footprint is read (mid double support).
LANDING_SETTLE_TICKS = 10
#: How often body poses are kept for the recording (ticks).
RECORD_EVERY = 10


@dataclass
class RunSetup:
    scenario_path: Path
    scenario_name: str
    mode: str
    seed: int
    plant_dt: float
    drift: PlantDrift
    plant_label: str
    mocap: MocapConfig = field(default_factory=MocapConfig)
    #: The scenario's [controller] table (checked by the Rust controller).
    controller: dict = field(default_factory=dict)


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
    margin: np.ndarray  # (n,) filtered CoP to current hull, NaN when airborne
    hulls: list  # per tick (m, 2) or None
    support: np.ndarray  # (n,) −1 double, 0 right, 1 left
    ik_status: list
    ik_active_limits: np.ndarray
    foot_dz: np.ndarray  # (n,) foot force control's z_R − z_L offset
    tick_us: np.ndarray
    step_us: np.ndarray
    landings: list  # (step index, side, planned (x,y,yaw), actual (x,y,yaw))
    obstacle_contacts: list  # (t, obstacle name) at each contact's start
    fell: bool
    fall_time: float | None
    wall_time_s: float
    footsteps: np.ndarray  # original plan (n, 4)
    obstacles: list
    body_names: list
    body_poses: list = field(default_factory=list)  # (t, (nb, 4, 4)) every RECORD_EVERY ticks
    commands: np.ndarray | None = None  # (n, 2, n_joints) targets and velocities, when kept
    actuated_joints: list = field(default_factory=list)  # the commands' joint order
    initial_q: np.ndarray | None = None
    corrections: list = field(default_factory=list)  # the controller's decision log
    naive_offset: np.ndarray | None = None  # (n, 3) naive mode's CoM/yaw offset


def load_drift(tables: dict, plant_label: str, model: Model) -> PlantDrift:
    """The scenario's [plant] drift set, or none with plant_label 'nominal'."""
    if plant_label == "nominal":
        return PlantDrift()
    if plant_label != "scenario":
        raise ScenarioConfigError(f"--plant {plant_label!r}: expected 'scenario' or 'nominal'")
    return parse_plant(tables.get("plant", {}), model.joint_names, model.body_names)


def prepare(scenario: str, mode: str = "open-loop", plant_label: str = "scenario", seed: int = 0, plant_dt: float = 0.005, validator: str | None = None, overrides: dict | None = None):
    """Validates everything before any simulation; raises ValueError subclasses naming the problem.

    `overrides` replaces keys of the scenario's tables by dotted key
    (e.g. {"mocap.dropout": 0.3}); `validator` overrides controller.validator.
    """
    if mode not in MODES:
        raise ValueError(f"mode {mode!r} is not one of {', '.join(MODES)}")
    if not (math.isfinite(plant_dt) and 0 < plant_dt <= 0.005):
        raise ValueError(f"--dt {plant_dt} must be in (0, 0.005] s")
    if abs(round(0.005 / plant_dt) * plant_dt - 0.005) > 1e-12:
        raise ValueError(f"--dt {plant_dt} must divide the 5 ms control period")
    if seed < 0:
        raise ValueError(f"--seed {seed} must be non-negative")
    model = Model(str(HRP2_URDF))
    path = scenarios.resolve(scenario)
    sc = scenarios.load(str(path), model)
    sc.plan()  # an unplannable walk fails here, with the planner's reason
    with open(path, "rb") as f:
        tables = tomllib.load(f)
    for key, value in (overrides or {}).items():
        _set_dotted(tables, key, value)
    drift = load_drift(tables, plant_label, model)
    mocap = parse_mocap(tables.get("mocap", {}))
    controller = dict(tables.get("controller", {}))
    if validator is not None:
        if validator not in VALIDATORS:
            raise ValueError(f"--validator {validator!r} is not one of {', '.join(VALIDATORS)}")
        controller["validator"] = validator
    # The Rust controller checks the [controller] keys; build one now so a
    # bad key fails before any simulation.
    Controller(model, sc, model.load_posture(str(HRP2_HALF_SITTING)), list(model.joint_names), mode, controller)
    return model, sc, RunSetup(path, sc.name, mode, seed, plant_dt, drift, plant_label, mocap, controller)


def _set_dotted(tables: dict, key: str, value) -> None:
    parts = key.split(".")
    if len(parts) < 2 or parts[0] not in ("plant", "mocap", "controller"):
        raise ScenarioConfigError(f"override key {key!r} must start with plant., mocap. or controller.")
    node = tables
    for part in parts[:-1]:
        node = node.setdefault(part, {})
        if not isinstance(node, dict):
            raise ScenarioConfigError(f"override key {key!r}: {part} is not a table")
    node[parts[-1]] = value


def simulate(model: Model, sc, setup: RunSetup, progress: bool = False, record_bodies: bool = True, initial_offset=None, keep_commands: bool = False, force_sensing: bool = True, until_s: float | None = None) -> RunRecord:
    """Runs one walk to the plan's end or a fall.

    `initial_offset` (x, y, yaw) displaces the real robot from where the plan
    (and so the controller) believes it starts. `force_sensing=False` runs
    without the ankle force sensors (no foot force control); `until_s` stops
    early.
    """
    posture = model.load_posture(str(HRP2_HALF_SITTING))
    rp = build_robot_plant(HRP2_URDF, PlantOptions(time_step=setup.plant_dt), setup.drift, sc.obstacles)
    ctrl = Controller(model, sc, posture, rp.actuated_joints, setup.mode, setup.controller)
    mocap = MotionCapture(setup.mocap, setup.seed, 0.005)
    uses_mocap = setup.mode != "open-loop"
    plan = ctrl.plan()
    original = plan.arrays()
    dt = ctrl.dt
    n = ctrl.n_ticks if until_s is None else min(ctrl.n_ticks, int(round(until_s / dt)))

    q0 = ctrl.configuration()
    if initial_offset is not None:
        q0 = _displace(q0, initial_offset)
    set_configuration(rp.plant, rp.plant_context, q0, model.joint_names)
    rp.command(ctrl.joint_targets(), np.zeros(len(rp.actuated_joints)))
    probe = Probe(rp)
    force_sensors = AnkleForceSensors(setup.seed)
    sample = probe.read()
    bodies = [rp.plant.get_body(i) for i in rp.plant.GetBodyIndices(rp.robot)]
    body_names = [b.name() for b in bodies]

    waist = np.full((n, 3), np.nan)
    ref_zmp = np.empty((n, 2))
    ref_com = np.empty((n, 3))
    cop = np.full((n, 2), np.nan)
    margin = np.full(n, np.nan)
    hulls = [None] * n
    support = np.empty(n, dtype=int)
    status, active = [], np.zeros(n, dtype=int)
    foot_dz = np.zeros(n)
    naive = np.zeros((n, 3))
    tick_us = np.empty(n)
    step_us = np.empty(n)  # the plant's AdvanceTo per tick
    landings, contacts, body_poses = [], [], []
    recent = deque(maxlen=ZMP_FILTER_TICKS)  # raw CoPs of the last ticks
    commands = np.zeros((n, 2, len(rp.actuated_joints))) if keep_commands else None
    touching = frozenset()
    pending = []  # (tick to read, step index, side)
    prev_phase, prev_step = 0, 0
    fell, fall_time, last = False, None, n
    bar = _progress(n, setup, progress)
    wall0 = time.perf_counter()
    for k in range(n):
        estimate = mocap.observe(k * dt, sample.waist)
        forces = force_sensors.read(sample.foot_forces) if force_sensing else None
        t0 = time.perf_counter_ns()
        out = ctrl.tick(forces, estimate if uses_mocap else None)
        tick_us[k] = (time.perf_counter_ns() - t0) / 1e3
        rp.command(out["targets"], out["velocities"])
        if commands is not None:
            commands[k] = out["targets"], out["velocities"]
        rp.apply_pushes(k * dt)
        t1 = time.perf_counter_ns()
        rp.simulator.AdvanceTo((k + 1) * dt)
        step_us[k] = (time.perf_counter_ns() - t1) / 1e3

        s = sample = probe.read()
        waist[k] = s.waist
        ref_zmp[k] = out["zmp"]
        ref_com[k] = out["com"]
        support[k] = out["support"]
        status.append(out["status"])
        active[k] = out["active_limits"]
        foot_dz[k] = out["foot_dz"]
        naive[k] = out["naive_offset"]
        if s.cop is not None:
            recent.append(s.cop)
            c = cop[k] = (sum(x[0] for x in recent) / len(recent), sum(x[1] for x in recent) / len(recent))
            hulls[k] = s.hull
            margin[k] = polygon_margin(c, s.hull)
        else:
            recent.clear()
        for name in s.obstacle_contacts - touching:
            contacts.append((k * dt, name))
        touching = s.obstacle_contacts
        phase, step = out["phase"], out["step"]
        if prev_phase == 2 and (phase != 2 or step != prev_step):
            side = int(plan.footsteps[prev_step, 0])
            pending.append((k + LANDING_SETTLE_TICKS, prev_step, side))
        prev_phase, prev_step = phase, step
        if pending and pending[0][0] <= k:
            soles = probe.soles()
            while pending and pending[0][0] <= k:
                _, i, side = pending.pop(0)
                landings.append((i, side, plan.footsteps[i, 1:].copy(), soles[side].copy()))
        if record_bodies and k % RECORD_EVERY == 0:
            body_poses.append(((k + 1) * dt, np.array([rp.plant.EvalBodyPoseInWorld(rp.plant_context, b).GetAsMatrix4() for b in bodies])))
        if bar is not None:
            bar.update(1)
        if fallen(s):
            fell, fall_time, last = True, (k + 1) * dt, k + 1
            break
    wall = time.perf_counter() - wall0
    if bar is not None:
        bar.close()
    if pending and not fell:
        soles = probe.soles()
        for _, i, side in pending:
            landings.append((i, side, plan.footsteps[i, 1:].copy(), soles[side].copy()))
    cut = slice(0, last)
    return RunRecord(
        setup=setup,
        t=original["t"][cut] + dt,
        planned_waist=original["waist"][cut],
        waist=waist[cut],
        ref_zmp=ref_zmp[cut],
        ref_com=ref_com[cut],
        cop=cop[cut],
        margin=margin[cut],
        hulls=hulls[:last],
        support=support[cut],
        ik_status=status,
        ik_active_limits=active[cut],
        foot_dz=foot_dz[cut],
        tick_us=tick_us[cut],
        step_us=step_us[cut],
        landings=landings,
        obstacle_contacts=contacts,
        fell=fell,
        fall_time=fall_time,
        wall_time_s=wall,
        footsteps=plan.footsteps,
        obstacles=sc.obstacles,
        body_names=body_names,
        body_poses=body_poses,
        commands=commands[cut] if commands is not None else None,
        initial_q=np.asarray(q0),
        actuated_joints=list(rp.actuated_joints),
        corrections=ctrl.decisions(),
        naive_offset=naive[cut],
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
