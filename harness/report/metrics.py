"""Run metrics: what `metrics.json` reports, derived from a RunRecord.
Figures that do not exist (a margin after an early fall, say) are None,
written as JSON null: the file is strict JSON."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from harness import REPO_ROOT
from harness._core import wrap_angles

if TYPE_CHECKING:
    from harness.sim.cosim import RunRecord


def _shown(path: Path) -> str:
    """A shipped scenario relative to the repository, so that a committed
    report names no machine's directories; a user's file as given."""
    try:
        return str(Path(path).relative_to(REPO_ROOT))
    except ValueError:
        return str(path)


#: Margins are scored after the robot has settled on its soles.
STARTUP_S = 0.5


def drift(record: RunRecord) -> np.ndarray:
    """(n, 3): actual minus planned waist pose in the world frame (x, y, wrapped yaw)."""
    d = record.waist - record.planned_waist
    d[:, 2] = wrap_angles(d[:, 2])
    return d


def _f(x) -> float | None:
    """A float, or None where the figure does not exist (NaN)."""
    x = float(x)
    return x if math.isfinite(x) else None


def write_json(path: Path, obj) -> None:
    """Strict JSON: a NaN or infinity left anywhere is a bug, not a value."""
    Path(path).write_text(json.dumps(obj, indent=2, allow_nan=False) + "\n")


def compute(record: RunRecord) -> dict:
    from harness.sim.cosim import ZMP_FILTER_TICKS

    s = record.setup
    d = drift(record)
    sim_time = float(record.t[-1]) if len(record.t) else 0.0
    final = d[-1]
    foot_err = [math.hypot(*(actual[:2] - planned[:2])) for _, _, planned, actual in record.landings]
    scored = record.margin[(record.t >= STARTUP_S) & np.isfinite(record.margin)]
    n_scored = int((record.t >= STARTUP_S).sum())
    outside = int((scored < 0).sum()) + (n_scored - len(scored))  # airborne ticks count as outside
    steps_planned = int(len(record.footsteps) - 2)
    statuses = record.ik_status
    return {
        "scenario": s.scenario_name,
        "scenario_file": _shown(s.scenario_path),
        "robot": s.robot,
        "mode": s.mode.value,
        "seed": s.seed,
        "plant": s.plant_label.value,
        "drift_sources": record.setup.drift.values(),
        "ankle": record.setup.drift.ankle(),
        "bush": record.setup.drift.bush(),
        "sole_contact": record.setup.drift.sole_contact,
        "plant_dt_s": s.plant_dt,
        "control_dt_s": s.control_dt,
        "scenario_hash": s.scenario_hash,
        "overrides": dict(s.overrides),
        "sim_time_s": sim_time,
        "wall_time_s": record.wall_time_s,
        "real_time_factor": _f(sim_time / record.wall_time_s) if record.wall_time_s > 0 else None,
        "fell": bool(record.fell),
        "fall_time_s": record.fall_time,
        "steps_planned": steps_planned,
        # Touchdowns detected in the plant from the feet's true forces; the
        # controller's count of finished swings is beside it.
        "landings_measured": len(record.landings),
        "relandings": record.relandings,
        "swings_completed": record.swings_completed,
        "final_error": {
            "x_m": float(final[0]),
            "y_m": float(final[1]),
            "yaw_rad": float(final[2]),
            "xy_m": float(math.hypot(final[0], final[1])),
        },
        "max_error_xy_m": float(np.max(np.hypot(d[:, 0], d[:, 1]))),
        "footstep_error_m": {
            "mean": _f(np.mean(foot_err)) if foot_err else None,
            "max": _f(np.max(foot_err)) if foot_err else None,
        },
        "zmp": {
            "min_margin_m": _f(np.min(scored)) if len(scored) else None,
            "p01_margin_m": _f(np.percentile(scored, 1)) if len(scored) else None,
            "median_margin_m": _f(np.median(scored)) if len(scored) else None,
            "frac_ticks_outside": outside / n_scored if n_scored else None,
            "filter": f"moving average of the raw centre of pressure over {ZMP_FILTER_TICKS} control ticks "
            f"({ZMP_FILTER_TICKS * s.control_dt * 1000:g} ms); margin to the support polygon of those same ticks "
            "(the hull of every sole contact point loaded in them, on the soles' corners); ticks "
            f"before {STARTUP_S} s are not scored",
        },
        "obstacle_contacts": len(record.obstacle_contacts),
        "obstacle_contact_events": [{"t_s": t, "obstacle": name} for t, name in record.obstacle_contacts],
        "tick_us": {"median": _f(np.median(record.tick_us)), "p99": _f(np.percentile(record.tick_us, 99))}
        if len(record.tick_us)
        else {"median": None, "p99": None},
        "inverse_geometry": {
            "ticks": len(statuses),
            "unreachable": statuses.count("unreachable"),
            "solver_failed": statuses.count("solver-failed"),
            "limits_active_ticks": int((record.ik_active_limits > 0).sum()),
        },
        "corrections": corrections(record.corrections),
        "stabilizer": stabilizer(record),
        "compliance": compliance(record),
        "naive": {
            "max_com_offset_m": float(np.max(np.hypot(record.naive_offset[:, 0], record.naive_offset[:, 1])))
            if record.naive_offset is not None and len(record.naive_offset)
            else 0.0,
            "max_yaw_offset_rad": float(np.max(np.abs(record.naive_offset[:, 2])))
            if record.naive_offset is not None and len(record.naive_offset)
            else 0.0,
        },
    }


def _rms(a: np.ndarray) -> float | None:
    ok = np.isfinite(a).all(axis=1)
    return _f(np.sqrt(np.mean(np.sum(a[ok] ** 2, axis=1)))) if ok.any() else None


def _max(a: np.ndarray) -> float | None:
    ok = np.isfinite(a).all(axis=1)
    return _f(np.max(np.linalg.norm(a[ok], axis=1))) if ok.any() else None


def stabilizer(record: RunRecord) -> dict:
    """How well the stabilizer tracks, scored after the start-up like the ZMP:
    the plant's measured ZMP (filtered as in `zmp`) against the desired ZMP
    through the same moving average (`zmp_score.rs`), and the DCM's error from the
    reference, as the controller estimated it and as it truly was; the
    plant's are moved into the plan's frame as the estimator anchors its
    own (at the planned soles, by load), so the drift of the whole walk does
    not count as a tracking error. Against the raw desired ZMP, a CoP that
    tracked it exactly would score the average's lag, two ticks (10 ms), at
    the speed the ZMP crosses a double support: 1 m/s and more."""
    keep = record.t >= STARTUP_S
    est, true = (record.dcm_est - record.dcm_ref)[keep], (record.dcm_true - record.dcm_ref)[keep]
    bush = record.bush[keep] if record.bush is not None else None
    return {
        "zmp_tracking_rms_m": _rms((record.zmp_anchored - record.zmp_desired_window)[keep]),
        "dcm_error_estimated_rms_m": _rms(est),
        "dcm_error_estimated_max_m": _max(est),
        "dcm_error_true_rms_m": _rms(true),
        "dcm_error_true_max_m": _max(true),
        **_bush_extremes(bush),
    }


_BUSH_KINDS = {
    "bush_max_shear_m": ("X", "Y"),
    "bush_max_z_m": ("Z",),
    "bush_max_torsion_rad": ("YAW",),
    "bush_max_tilt_rad": ("ROLL", "PITCH"),
}


def _bush_extremes(bush) -> dict:
    """The bush's largest deflection on each kind of axis, both feet (its
    columns are `plant.BUSH_JOINT_AXES`)."""
    from harness.sim.plant import BUSH_JOINT_AXES

    if bush is None or not len(bush):
        return dict.fromkeys(_BUSH_KINDS)
    return {
        key: _f(np.nanmax(np.abs(bush[:, :, [BUSH_JOINT_AXES.index(a) for a in axes]])))
        for key, axes in _BUSH_KINDS.items()
    }


#: A footstep turned from the one before it by more than this (rad) is a turning step.
TURN_STEP_RAD = 1e-3


def compliance(record: RunRecord) -> dict:
    """What the bush and the soles let the feet do: at each touchdown the
    stance bush's fore-aft shear (the pad's x in its mount, m; the swing
    foot lands where the sheared stance leg puts it), and over each turning
    step the yaw the stance sole slips on the ground, from the touchdown
    it was read at to its lift-off (the first tick of the other foot's
    single support after it)."""
    from harness.sim.plant import BUSH_JOINT_AXES

    times, t, soles, support = record.landing_times, record.t, record.soles, record.support
    ticks = [int(np.searchsorted(t, tl)) for tl in times]
    shear = []
    if record.bush is not None:
        x = BUSH_JOINT_AXES.index("X")
        shear = [record.bush[k, 1 - side, x] for k, (_, side, _, _) in zip(ticks, record.landings) if k < len(t)]
    turn = np.abs(wrap_angles(np.diff(record.footsteps[:, 3]))) > TURN_STEP_RAD  # step j + 1 turns from j
    slips = []
    for k, (step, side, _, _) in zip(ticks, record.landings):
        swing = np.flatnonzero(support[k:] == 1 - side) if k < len(t) else []
        if step >= len(turn) or not turn[step] or not len(swing):
            continue
        lift = k + int(swing[0]) - 1
        slips.append(abs(float(wrap_angles([soles[lift, side, 2] - soles[k, side, 2]])[0])))
    return {
        "touchdown_shear_x_mean_m": _f(np.mean(shear)) if shear else None,
        "touchdowns": len(shear),
        "turn_yaw_slip_mean_rad": _f(np.mean(slips)) if slips else None,
        "turning_steps": len(slips),
    }


def corrections(log: list) -> dict:
    """Counts of the correction decisions: applied, rejected by a validator
    (and by which check), and every other reason (`within-deadband` among
    them)."""
    by_reason, by_check = {}, {}
    for d in log:
        by_reason[d["verdict"]] = by_reason.get(d["verdict"], 0) + 1
        if d["verdict"] == "rejected-by-validator":
            by_check[d["check"]] = by_check.get(d["check"], 0) + 1
    return {
        "applied": by_reason.get("applied", 0),
        "rejected": by_reason.get("rejected-by-validator", 0),
        "rejected_by_check": by_check,
        "by_reason": by_reason,
    }
