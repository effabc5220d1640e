"""Type stub of the Rust extension `harness._core` (rust/humanoid-py).

Configurations q are (37,): base xyz, base quaternion (w, x, y, z), then the
30 joints in URDF order. Velocities v are (36,): base ω and v in world, then
joint rates. Bad input raises ValueError (FileNotFoundError for a missing
file) with a message naming the problem.
"""

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
F64 = npt.NDArray[np.float64]

SOLE_SHAPE: tuple[float, float, float, float]
"""The sole rectangle around its frame: front, rear, inner, outer (m)."""

class Model:
    def __init__(self, urdf_path: str) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def total_mass(self) -> float: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def body_names(self) -> list[str]: ...
    @property
    def lower_limits(self) -> F64: ...
    @property
    def upper_limits(self) -> F64: ...
    @property
    def velocity_limits(self) -> F64: ...
    @property
    def effort_limits(self) -> F64: ...
    def joint_index(self, name: str) -> int: ...
    def load_posture(self, path: str) -> F64: ...
    def frame_pose(self, q: ArrayLike, frame: str) -> F64: ...
    def body_poses(self, q: ArrayLike) -> F64: ...
    def frame_jacobian(self, q: ArrayLike, frame: str) -> F64: ...
    def com(self, q: ArrayLike) -> F64: ...
    def com_jacobian(self, q: ArrayLike) -> F64: ...

class Scenario:
    """A scenario TOML; the model and posture file give the stance geometry."""

    def __init__(self, path: str, model: Model, posture_path: str) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def start(self) -> tuple[float, float, float]: ...
    @property
    def footsteps(self) -> F64:
        """(n, 4): side (0 right, 1 left), x, y, yaw; the two initial feet first."""
    @property
    def obstacles(self) -> list[dict]: ...
    def plan(self) -> Plan: ...

class Plan:
    @property
    def duration(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def n_ticks(self) -> int: ...
    @property
    def com_height(self) -> float: ...
    @property
    def footsteps(self) -> F64: ...
    def zmp_knots(self) -> tuple[F64, F64]: ...
    def waist_pose(self, t: float) -> tuple[float, float, float]: ...
    def arrays(self) -> dict[str, np.ndarray]:
        """t, zmp, com, com_vel, com_acc, feet (n,2,4), feet_vel (n,2,6), waist, phase, support, step."""

class InverseGeometry:
    def __init__(self, model: Model, posture: ArrayLike, dt: float = 0.005, always_qp: bool = False) -> None: ...
    def solve(
        self,
        q: ArrayLike,
        com: ArrayLike,
        right_sole: ArrayLike,
        left_sole: ArrayLike,
        waist_yaw: float,
        support: str | None = None,
    ) -> dict:
        """status ('solved', 'solved-limits-active', 'unreachable', 'solver-failed'),
        q, joint_targets, joint_velocities, errors (6), active_limits, iterations, qp_solves."""

class Controller:
    """One control tick per call: plan sample, foot force control, the
    correction (corrected mode) and inverse geometry, in Rust.

    `actuated` lists joint names in the plant's actuator order; targets come
    back in that order. `mode`: "open-loop", "naive" or "corrected".
    `settings` overrides the defaults: naive_gain (0.5), naive_time_constant
    (0.5 s), max_forward (0.05 m), max_lateral (0.04 m), max_yaw (0.1 rad),
    outlier_distance (0.25 m), outlier_yaw (0.35 rad), period_steps (2),
    zmp_margin (0.02 m), window_steps (2), sample_gate_distance (0.1 m),
    sample_gate_yaw (0.1 rad), validator ("full" | "paper"). Unknown keys and bad
    values raise ValueError naming them.
    """

    def __init__(
        self, model: Model, scenario: Scenario, posture: ArrayLike, actuated: list[str], mode: str = "open-loop", settings: dict | None = None
    ) -> None: ...
    @property
    def mode(self) -> str: ...
    @property
    def dt(self) -> float: ...
    @property
    def n_ticks(self) -> int: ...
    @property
    def tick_index(self) -> int: ...
    @property
    def finished(self) -> bool: ...
    def plan(self) -> Plan:
        """The plan in force now (corrections included), a copy."""
    def configuration(self) -> F64:
        """The controller's own configuration q (nq): what it believes the robot does."""
    def joint_targets(self) -> F64: ...
    def decisions(self) -> list[dict]:
        """Every correction decision so far: t, step, raw, bounded ((x, y, yaw)
        in the waist frame, or None), verdict (applied, not-double-support,
        in-progress, no-estimate, outlier, rejected-by-validator), check, detail."""
    def tick(self, foot_forces: tuple[float, float] | None = None, waist_estimate: tuple[float, float, float, float] | None = None) -> dict:
        """foot_forces: ankle sensors' normal forces (right, left), N.
        waist_estimate: motion capture (t measured, x, y, yaw).
        Returns t, targets, velocities, status, errors (6), active_limits,
        qp_solves, phase, support, step, com (3), zmp (2), waist (planned
        x, y, yaw), foot_dz, naive_offset (3), decision (dict or None)."""

def contact_zmp(points: ArrayLike, forces: ArrayLike, min_force: float = 1.0) -> tuple[F64, float, F64] | None:
    """Centre of pressure on z = 0 of point contacts (n, 3) with forces (n, 3),
    its signed margin to the hull of the loaded points, and that hull (m, 2).
    None below min_force of total normal force."""

def polygon_margin(point: ArrayLike, hull: ArrayLike) -> float:
    """Signed distance from a point (2,) to a counter-clockwise convex polygon (m, 2), positive inside."""
