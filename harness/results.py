"""What a run measured, typed: the fields of `metrics.json` as frozen
dataclasses, with their units in their names (m, rad, s). `Metrics.from_json`
reads a `metrics.json` (or the dict `report.metrics.compute` writes), so a
notebook can load a finished run without Drake. A figure that does not exist
(a margin after an early fall) is None.
"""

from __future__ import annotations

import dataclasses
import json
import types
import typing
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class FinalError:
    """The waist's pose error from the plan at the walk's end, world frame."""

    x_m: float
    y_m: float
    yaw_rad: float
    xy_m: float


@dataclass(frozen=True)
class FootstepError:
    """Each landed footprint against its planned footstep (xy), m."""

    mean: float | None
    max: float | None


@dataclass(frozen=True)
class ZmpMargins:
    """The measured ZMP's signed margin to the support polygon, m (negative
    outside), scored after the start-up; `frac_ticks_outside` counts the
    ticks outside or in the air."""

    min_margin_m: float | None
    p01_margin_m: float | None
    median_margin_m: float | None
    frac_ticks_outside: float | None
    filter: str


@dataclass(frozen=True)
class InverseGeometryStats:
    """Ticks of the inverse geometry and those that missed their targets."""

    ticks: int
    unreachable: int
    solver_failed: int
    limits_active_ticks: int


@dataclass(frozen=True)
class Corrections:
    """The correction decisions: applied, refused by a validator (by
    check), and every verdict's count (`within-deadband`: the estimated
    drift within k·σ)."""

    applied: int
    rejected: int
    rejected_by_check: dict[str, int]
    by_reason: dict[str, int]


@dataclass(frozen=True)
class StabilizerTracking:
    """How well the stabilizer tracked, m and rad; the bush's extremes are
    None on rigid ankles."""

    zmp_tracking_rms_m: float | None
    dcm_error_estimated_rms_m: float | None
    dcm_error_estimated_max_m: float | None
    dcm_error_true_rms_m: float | None
    dcm_error_true_max_m: float | None
    bush_max_shear_m: float | None
    bush_max_z_m: float | None
    bush_max_torsion_rad: float | None
    bush_max_tilt_rad: float | None


@dataclass(frozen=True)
class Compliance:
    """What the bush and the soles let the feet do (`report.metrics.compliance`)."""

    touchdown_shear_x_mean_m: float | None
    touchdowns: int
    turn_yaw_slip_mean_rad: float | None
    turning_steps: int


@dataclass(frozen=True)
class TickTime:
    """µs of the Rust tick, from one run: a run's own figure, not a benchmark."""

    median: float | None
    p99: float | None


@dataclass(frozen=True)
class ObstacleContact:
    t_s: float
    obstacle: str


@dataclass(frozen=True)
class NaiveOffsets:
    max_com_offset_m: float
    max_yaw_offset_rad: float


@dataclass(frozen=True)
class Metrics:
    """One run's `metrics.json`, typed."""

    scenario: str
    scenario_file: str
    #: The robot that walked (`models/<robot>/robot.toml`).
    robot: str
    mode: str
    seed: int
    plant: str
    drift_sources: dict
    ankle: str
    #: The bush's preset and its twelve figures; None on rigid ankles.
    bush: dict | None
    #: How the soles touched the ground: "corners" or "grid".
    sole_contact: str
    plant_dt_s: float
    control_dt_s: float
    scenario_hash: str
    overrides: dict
    sim_time_s: float
    wall_time_s: float
    real_time_factor: float | None
    fell: bool
    fall_time_s: float | None
    steps_planned: int
    landings_measured: int
    relandings: int
    swings_completed: int
    final_error: FinalError
    max_error_xy_m: float
    footstep_error_m: FootstepError
    zmp: ZmpMargins
    obstacle_contacts: int
    obstacle_contact_events: list[ObstacleContact]
    tick_us: TickTime
    inverse_geometry: InverseGeometryStats
    corrections: Corrections
    stabilizer: StabilizerTracking
    compliance: Compliance
    naive: NaiveOffsets

    @classmethod
    def from_json(cls, data: dict | str | Path) -> Metrics:
        """From the dict `metrics.json` holds, or from the file itself."""
        if isinstance(data, str | Path):
            data = json.loads(Path(data).read_text())
        return _build(cls, data, "metrics")

    def to_json(self) -> dict:
        """The dict `metrics.json` holds."""
        return dataclasses.asdict(self)


def _build(tp, value, where: str):
    """`value` (parsed JSON) as the type `tp`, checked field by field."""
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise ValueError(f"{where} must be a table, not {value!r}")
        hints = typing.get_type_hints(tp)
        names = [f.name for f in dataclasses.fields(tp)]
        missing = [n for n in names if n not in value]
        extra = [k for k in value if k not in names]
        if missing or extra:
            raise ValueError(f"{where}: missing {missing}, unknown {extra}")
        return tp(**{n: _build(hints[n], value[n], f"{where}.{n}") for n in names})
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        (inner,) = [a for a in args if a is not type(None)]
        return _build(inner, value, where)
    if origin is list:
        (inner,) = typing.get_args(tp)
        return [_build(inner, v, f"{where}[{i}]") for i, v in enumerate(value)]
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"{where} = {value!r} must be a number")
        return float(value)
    if tp in (int, bool, str) or origin is dict or tp is dict:
        want = origin or tp
        if not isinstance(value, want) or (want is int and isinstance(value, bool)):
            raise ValueError(f"{where} = {value!r} must be {want.__name__}")
        return value
    raise TypeError(f"{where}: no reader for {tp}")
