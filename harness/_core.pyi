"""Type stub of the Rust extension `harness._core` (rust/humanoid-py),
checked against the module by `python -m mypy.stubtest harness._core`.

Configurations q are (37,): base xyz, base quaternion (w, x, y, z), then the
30 joints in URDF order. Velocities v are (36,): base ω and v in world, then
joint rates. Bad input raises ValueError (FileNotFoundError for a missing
file) with a message naming the problem.
"""

from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "BUSH_AXES", "CONTROL_PERIOD", "EXPECT_KEYS", "GRAVITY", "MODES", "VALIDATORS", "AnkleCompliance", "BodyReading", "BodyState", "Bound", "Controller", "CopScore", "CopWindow", "Decision", "FootContacts", "FootReading", "IkSolution", "InverseGeometry", "Landings", "MassError", "MocapDelivery", "MocapFrame", "MocapSettings", "Model", "Phase", "Plan", "PlantSample", "PlantSettings", "Push", "RandomDrift", "Robot", "Scenario", "SensorModels", "SensorReadings", "Side", "TaskErrors", "Tick", "TickLog", "TruthReader", "Verdict", "ZmpScore",
    "displace_base", "mode_reads", "polygon_margin", "scenario_robot", "se2_moved", "sole_corners", "support_hull", "wrap_angles",
]

_ArrayLike = npt.ArrayLike
_F64 = npt.NDArray[np.float64]

BUSH_AXES: list[str]
CONTROL_PERIOD: float
"""HRP-2's control period, s (0.005): the only one the controller runs at."""
GRAVITY: float
"""m/s², the value the controller plans with."""
EXPECT_KEYS: list[str]
"""The keys [expect] takes, units in their names."""
MODES: list[str]
"""The controller modes: open-loop, naive, corrected."""
VALIDATORS: list[str]
"""The corrected mode's step validators (`controller.correction.validator`): paper, full."""

def mode_reads(mode: str, key: str) -> bool:
    """Whether the mode named `mode` reads the scenario setting `key` (dotted).
    Raises ValueError for an unknown mode."""

def scenario_robot(path: str) -> str | None:
    """The robot a scenario file names (`robot = "jvrc1"`), or None."""

@final
class Model:
    """A robot file (`models/<robot>/robot.toml`), or a bare URDF for its kinematics alone."""

    def __new__(cls, path: str) -> Model: ...
    @property
    def robot(self) -> Robot:
        """The robot file's roles; ValueError for a model read from its URDF alone."""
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
    def lower_limits(self) -> _F64: ...
    @property
    def upper_limits(self) -> _F64: ...
    @property
    def velocity_limits(self) -> _F64: ...
    @property
    def effort_limits(self) -> _F64: ...
    @property
    def sole_shape(self) -> tuple[float, float, float, float]:
        """The sole's support rectangle, (front, rear, inner, outer) m: the hull of the contact-sphere centres."""
    @property
    def sole_outline(self) -> tuple[float, float, float, float]:
        """The sole's physical extent: the support rectangle grown by the contact radius."""
    def joint_index(self, name: str) -> int: ...
    def load_posture(self, path: str) -> _F64: ...
    def frame_pose(self, q: _ArrayLike, frame: str) -> _F64: ...
    def body_poses(self, q: _ArrayLike) -> _F64: ...
    def frame_jacobian(self, q: _ArrayLike, frame: str) -> _F64: ...
    def com(self, q: _ArrayLike) -> _F64: ...
    def com_jacobian(self, q: _ArrayLike) -> _F64: ...
    def visual_boxes(self) -> list[tuple[str, _F64, tuple[float, float, float]]]:
        """Every box visual: (link, 4x4 pose in the link frame, size)."""
    def visual_meshes(self) -> list[tuple[str, _F64, str, tuple[float, float, float]]]:
        """Every mesh visual with a file beside the URDF: (link, 4x4 pose in the link frame, path, scale)."""

@final
class Robot:
    """A model's robot file, every role by name (`rust/humanoid-core/src/robot.rs`)."""

    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def urdf(self) -> str: ...
    @property
    def half_sitting(self) -> str: ...
    @property
    def base(self) -> str: ...
    @property
    def leg_joints(self) -> list[list[str]]:
        """Each leg's joints (right, left), hip to ankle."""
    @property
    def ankles(self) -> list[str]: ...
    @property
    def soles(self) -> list[str]: ...
    @property
    def force_sensors(self) -> list[str]: ...
    @property
    def imu(self) -> str: ...
    @property
    def leg_gains(self) -> tuple[float, float]:
        """(kp, kd) of the legs' servos."""
    @property
    def upper_gains(self) -> tuple[float, float]:
        """(kp, kd) of every other joint's servo."""
    @property
    def contact_radius(self) -> float: ...
    @property
    def mass_links(self) -> list[str]:
        """The links a mass error falls on by default: the base, the torso, the legs."""
    @property
    def rigid_ankles(self) -> dict[str, Any]:
        """The controller's settings on a plant without the robot's bush, as dotted keys."""
    def frames(self) -> list[tuple[str, str, _F64]]:
        """The frames the robot file welds on the URDF's links: (name, parent, 4x4 pose in the parent)."""
    def contact_points(self, side_name: str, contact: str) -> _F64:
        """A side's contact-sphere centres in its sole frame, (n, 3), for the
        sole contact "corners" or "grid"."""
    def contact_weights(self, contact: str) -> list[float]:
        """The share of the sole's stiffness each of `contact_points` carries; they sum to 1."""
    @property
    def bush_presets(self) -> dict[str, AnkleCompliance]:
        """The robot's bush presets by name; empty on a robot without a bush."""
    @property
    def nominal_bush(self) -> str | None:
        """The preset a plant's bush is unless a scenario names another."""
    def joint_by_role(self, role: str) -> str:
        """The joint a role name (`right_hip_yaw`, `left_knee`, ...) stands for."""

@final
class Scenario:
    """A scenario TOML parsed once, as the model's robot walks it (its
    half-sitting, its robot file's defaults under the file's tables);
    `overrides` maps dotted keys under plant., mocap., controller. or
    expect. to values, applied before the checks."""

    def __new__(cls, path: str, model: Model, overrides: dict[str, Any] | None = None) -> Scenario: ...
    @property
    def robot(self) -> str | None:
        """The robot the file names, if it names one."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def start(self) -> tuple[float, float, float]: ...
    @property
    def footsteps(self) -> _F64:
        """(n, 4): side (0 right, 1 left), x, y, yaw; the two initial feet first."""
    @property
    def obstacles(self) -> list[dict[str, Any]]:
        """name, center (x, y), size (x, y, z), yaw, step_over."""
    @property
    def plant(self) -> PlantSettings:
        """The [plant] settings (overrides applied), checked against the model."""
    @property
    def mocap(self) -> MocapSettings:
        """The [mocap] settings (overrides applied), checked."""
    def expect(self, mode: str) -> list[Bound]:
        """The [expect] bounds `mode` is held to: the common ones, each replaced by [expect.MODE]'s."""
    @property
    def expect_modes(self) -> list[str]:
        """The modes [expect] has a table of their own for."""
    @property
    def controller(self) -> dict[str, dict[str, Any]]:
        """The controller settings in force: {"naive": {...}, "correction": {...}}."""
    def plan(self) -> Plan: ...

@final
class PlantSettings:
    """A scenario's [plant]: how the simulated robot and its world differ
    from what the controller believes. Built from [plant]'s keys, as its
    table would hold them, checked (names only when a scenario is loaded)."""

    def __new__(cls, **changes: Any) -> PlantSettings: ...
    @property
    def friction(self) -> float:
        """Sole-ground Coulomb friction (combined)."""
    @property
    def slope_deg(self) -> tuple[float, float]:
        """Ground tilt, degrees: rising along +x, rising along +y."""
    @property
    def ankle_compliance(self) -> AnkleCompliance | None:
        """The bush under each sole; None on rigid ankles, or before a
        scenario's robot gave the figures the table leaves to its preset."""
    @property
    def bush_preset(self) -> str | None:
        """The robot's preset the bush's figures start from; None on rigid
        ankles or where the scenario gives every figure itself."""
    @property
    def sole_contact(self) -> str:
        """How the soles touch the ground: "corners" or "grid"."""
    @property
    def joint_offsets(self) -> dict[str, float]:
        """Encoder zero errors per joint, rad."""
    @property
    def joint_scale_errors(self) -> dict[str, float]:
        """Transmission gain errors per joint."""
    @property
    def mass_errors(self) -> dict[str, MassError]: ...
    @property
    def pushes(self) -> list[Push]: ...
    @property
    def random(self) -> RandomDrift | None:
        """Still to be drawn per seed; None when there is none."""
    def check_pushes(self, plant_dt: float, walk_end: float) -> None:
        """Raises ValueError for a push the plant cannot apply as written on
        a plant_dt s step in a walk that ends at walk_end s."""

@final
class AnkleCompliance:
    """The bush under each sole, per foot, every figure: stiffness (N/m along
    x, y, z; N·m/rad about roll, pitch, yaw) and damping (N·s/m; N·m·s/rad)
    per axis of `BUSH_AXES`. A robot's presets are `Robot.bush_presets`."""

    def __new__(cls, **figures: float) -> AnkleCompliance: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], dict[str, Any]]: ...
    def stiffness(self, axis: str) -> float:
        """N/m along x, y, z; N·m/rad about roll, pitch, yaw."""
    def damping(self, axis: str) -> float:
        """N·s/m along x, y, z; N·m·s/rad about roll, pitch, yaw."""
    def figures(self) -> dict[str, float]:
        """Every figure by its key, as `[plant.ankle_compliance]` writes it."""

@final
class MassError:
    """A link's mass scale and its centre of mass's shift (m, link frame)."""

    def __new__(cls, scale: float = 1.0, com_shift: tuple[float, float, float] = ...) -> MassError: ...
    def __getnewargs__(self) -> tuple[float, tuple[float, float, float]]: ...
    @property
    def scale(self) -> float: ...
    @property
    def com_shift(self) -> tuple[float, float, float]: ...

@final
class Push:
    """An external force (N) and torque (N·m, about the link's origin) on a
    link, world frame, from `time` for `duration` s."""

    def __new__(
        cls,
        time: float,
        duration: float,
        force: tuple[float, float, float],
        link: str,
        torque: tuple[float, float, float] = ...,
    ) -> Push: ...
    def __getnewargs__(
        self,
    ) -> tuple[float, float, tuple[float, float, float], str, tuple[float, float, float]]: ...
    @property
    def time(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def force(self) -> tuple[float, float, float]: ...
    @property
    def torque(self) -> tuple[float, float, float]: ...
    @property
    def link(self) -> str: ...
    def as_dict(self) -> dict[str, Any]:
        """Every key and its value, as [[plant.pushes]] would hold them."""

@final
class RandomDrift:
    """[plant.random]: the spreads of the drift sources drawn per seed."""

    def __new__(cls, **changes: Any) -> RandomDrift: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], dict[str, Any]]: ...
    @property
    def joint_offset_sigma(self) -> float:
        """rad, N(0, σ) on each leg joint's zero."""
    @property
    def mass_scale_sigma(self) -> float:
        """N(1, σ) on each link's mass."""
    @property
    def com_shift_sigma(self) -> float:
        """m, N(0, σ) per axis on each link's centre of mass."""
    @property
    def mass_links(self) -> list[str] | None:
        """The links drawn, or None for the harness's default."""
    @property
    def friction(self) -> tuple[float, float] | None:
        """Uniform on [low, high] in place of the fixed friction, or None."""
    @property
    def slope_sigma_deg(self) -> float:
        """Degrees, N(0, σ) per axis on the slope."""

@final
class Plan:
    @property
    def duration(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def step_duration(self) -> float: ...
    @property
    def n_ticks(self) -> int: ...
    @property
    def com_height(self) -> float: ...
    @property
    def footsteps(self) -> _F64: ...
    def zmp_knots(self) -> tuple[_F64, _F64]: ...
    def waist_pose(self, t: float) -> tuple[float, float, float]: ...
    def arrays(self) -> dict[str, Any]:
        """t, zmp, com, com_vel, com_acc, feet (n,2,4), feet_vel (n,2,6), waist, phase, support, step."""

@final
class TaskErrors:
    """The achieved residual of each walking task: m for positions, rad for rotations."""

    @property
    def com(self) -> float: ...
    @property
    def right_position(self) -> float: ...
    @property
    def left_position(self) -> float: ...
    @property
    def right_rotation(self) -> float: ...
    @property
    def left_rotation(self) -> float: ...
    @property
    def waist_rotation(self) -> float: ...

@final
class InverseGeometry:
    def __new__(cls, model: Model, posture: _ArrayLike, dt: float = 0.005, always_qp: bool = False) -> InverseGeometry: ...
    def solve(
        self,
        q: _ArrayLike,
        com: _ArrayLike,
        right_sole: _ArrayLike,
        left_sole: _ArrayLike,
        waist_yaw: float,
        support: str | None = None,
    ) -> IkSolution:
        """One tick toward the targets; support None (double support), "right" or "left"."""

@final
class IkSolution:
    """One tick of the inverse geometry."""

    @property
    def status(self) -> str:
        """solved, solved-limits-active, unreachable, solver-failed."""
    @property
    def q(self) -> _F64:
        """The next configuration (nq)."""
    @property
    def joint_targets(self) -> _F64: ...
    @property
    def joint_velocities(self) -> _F64: ...
    @property
    def errors(self) -> TaskErrors: ...
    @property
    def active_limits(self) -> list[tuple[str, str]]:
        """(joint name, kind) of each bound that binds: position-lower, velocity-upper, ..."""
    @property
    def iterations(self) -> int: ...
    @property
    def qp_solves(self) -> int: ...

@final
class Phase:
    """Where the walk is at a tick."""

    STANDING: Phase
    DOUBLE_SUPPORT: Phase
    SINGLE_SUPPORT: Phase
    def __int__(self) -> int: ...

@final
class Side:
    """A foot."""

    RIGHT: Side
    LEFT: Side
    def __int__(self) -> int: ...

@final
class Decision:
    """One correction decision."""

    @property
    def t(self) -> float: ...
    @property
    def step(self) -> int: ...
    @property
    def raw(self) -> tuple[float, float, float] | None:
        """The error e in the waist frame (x, y, yaw)."""
    @property
    def bounded(self) -> tuple[float, float, float] | None:
        """What this correction moves: the drift beyond its deadband, less the
        corrections in force, bounded by the paper's limits."""
    @property
    def drift(self) -> tuple[float, float, float] | None:
        """The estimated error of the uncorrected plan, its waist frame (x, y, yaw)."""
    @property
    def sigma(self) -> tuple[float, float, float] | None:
        """The 1σ of the estimate (x m, y m, yaw rad)."""
    @property
    def deadband(self) -> tuple[float, float, float] | None:
        """The band of `drift` on each axis that is not corrected: k·σ, or zero."""
    @property
    def verdict(self) -> Verdict: ...
    @property
    def reason(self) -> str:
        """The verdict's word in corrections.jsonl: applied, not-double-support,
        in-progress, no-estimate, within-deadband, withdrawn, rejected-by-validator."""
    @property
    def check(self) -> str | None:
        """The validator check that refused it: paper-inward, reach, sole-clearance, obstacle, zmp, ..."""
    @property
    def detail(self) -> str | None: ...
    def as_dict(self) -> dict[str, Any]: ...

@final
class Bound:
    """One bound of [expect]: `key` (its unit in its name), `at_least` (a
    floor; otherwise a ceiling) and `value`."""

    @property
    def key(self) -> str: ...
    @property
    def at_least(self) -> bool: ...
    @property
    def value(self) -> float: ...

@final
class MocapSettings:
    """A scenario's [mocap] (the core's MocapSettings): the motion capture the
    harness simulates and whose figures the controller is told. Keyword
    arguments change the defaults; every value is checked."""

    def __new__(cls, **changes: Any) -> MocapSettings: ...
    def replace(self, **changes: Any) -> MocapSettings: ...
    def as_dict(self) -> dict[str, Any]:
        """Every key and its value, as the [mocap] table would hold them."""
    def __getnewargs_ex__(self) -> tuple[tuple[()], dict[str, Any]]: ...
    @property
    def rate(self) -> float:
        """Frames per second, on the cameras' own clock."""
    @property
    def synchronized(self) -> bool:
        """Frames at tick times (otherwise a free-running clock, its phase drawn per seed)."""
    @property
    def latency(self) -> float:
        """Nominal capture-to-controller delay, s."""
    @property
    def latency_jitter(self) -> float:
        """The real delay is latency ± this (uniform), s."""
    @property
    def sigma_xy(self) -> float:
        """White noise per frame, m (1σ)."""
    @property
    def sigma_yaw(self) -> float:
        """White noise per frame, rad (1σ)."""
    @property
    def correlated_sigma_xy(self) -> float:
        """Gauss-Markov error, m (stationary 1σ)."""
    @property
    def correlated_sigma_yaw(self) -> float:
        """Gauss-Markov error, rad (stationary 1σ)."""
    @property
    def correlation_time(self) -> float:
        """Of the Gauss-Markov error, s."""
    @property
    def bias_xy(self) -> float:
        """Per-run marker offset, m (1σ per axis, waist frame)."""
    @property
    def bias_yaw(self) -> float:
        """Per-run marker offset, rad (1σ)."""
    @property
    def dropout(self) -> float:
        """Probability that a frame is missing."""
    @property
    def outlier_rate(self) -> float:
        """Probability that a frame is aberrant."""
    @property
    def outlier_magnitude(self) -> float:
        """An aberrant frame's error, m in a random direction and ± rad."""
    @property
    def blackout(self) -> tuple[float, float] | None:
        """No frame over [start, end), s."""
    @property
    def enabled(self) -> bool: ...
    def __eq__(self, value: object, /) -> bool: ...

@final
class MocapFrame:
    """A frame the motion capture delivered."""

    @property
    def t(self) -> float:
        """Its stamp, s: the tick's time less the nominal latency."""
    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def yaw(self) -> float: ...

@final
class MocapDelivery:
    """The frames' delivery to the controller: from t_first s every period
    s, stamped latency s before their tick, through the marker offset bias
    (x, y m, yaw rad, waist frame), the waist of the last capacity ticks
    kept. Each frame's errors are queued ahead by the harness."""

    def __new__(
        cls, t_first: float, period: float, latency: float, bias: tuple[float, float, float], capacity: int
    ) -> MocapDelivery: ...
    def queue(
        self,
        lost: list[bool],
        drift: list[list[float]],
        white: list[list[float]],
        outlier: list[list[float]],
        has_outlier: list[bool],
        arrival: list[float],
    ) -> None:
        """The next frames' errors, one row each: lost, drift and white (x, y
        m, yaw rad), outlier where has_outlier, and arrival (s)."""
    @property
    def queued(self) -> int:
        """Frames whose errors are queued and not yet taken."""
    def observe(self, t: float, waist: PlantSample | tuple[float, float, float] | _ArrayLike) -> MocapFrame | None:
        """The tick at t s with the true waist: the newest frame landed since the last tick, or None."""

@final
class Verdict:
    """What became of a correction at a double support."""

    APPLIED: Verdict
    NOT_DOUBLE_SUPPORT: Verdict
    IN_PROGRESS: Verdict
    NO_ESTIMATE: Verdict
    WITHIN_DEADBAND: Verdict
    WITHDRAWN: Verdict
    REJECTED_BY_VALIDATOR: Verdict
    def __int__(self) -> int: ...

@final
class Tick:
    """What one control tick returns."""

    @property
    def t(self) -> float: ...
    @property
    def targets(self) -> _F64:
        """Joint targets in the controller's actuator order."""
    @property
    def velocities(self) -> _F64: ...
    @property
    def status(self) -> str:
        """The inverse geometry's: solved, solved-limits-active, unreachable, solver-failed."""
    @property
    def errors(self) -> TaskErrors: ...
    @property
    def active_limits(self) -> int: ...
    @property
    def qp_solves(self) -> int: ...
    @property
    def phase(self) -> Phase: ...
    @property
    def support(self) -> Side | None:
        """The support foot; None in double support and standing."""
    @property
    def step(self) -> int: ...
    @property
    def com(self) -> tuple[float, float, float]:
        """The plan's CoM target (without the naive offset)."""
    @property
    def zmp(self) -> tuple[float, float]: ...
    @property
    def planned_waist(self) -> tuple[float, float, float]:
        """The plan in force's waist (x, y, yaw): corrections included, the naive offset not."""
    @property
    def foot_dz(self) -> float:
        """The foot force control's z_R − z_L, m."""
    @property
    def naive_offset(self) -> tuple[float, float, float]: ...
    @property
    def decision(self) -> Decision | None: ...
    @property
    def zmp_desired(self) -> tuple[float, float]:
        """The stabilizer's desired ZMP, inside the support polygon."""
    @property
    def dcm_ref(self) -> tuple[float, float]: ...
    @property
    def dcm_est(self) -> tuple[float, float] | None:
        """The estimated DCM; None without IMU and encoders."""
    @property
    def com_est(self) -> tuple[float, float, float] | None: ...
    @property
    def tilt_est(self) -> tuple[float, float] | None:
        """The estimated roll and pitch of the base, rad."""
    @property
    def zmp_measured(self) -> tuple[float, float] | None:
        """The ZMP of the ankle sensors; None without them or in the air."""
    @property
    def foot_tilts(self) -> tuple[float, float, float, float]:
        """The CoP control's (roll, pitch) of the right then the left sole target, rad."""
    @property
    def com_offset(self) -> tuple[float, float]: ...
    @property
    def foot_shifts(self) -> tuple[float, float, float, float]:
        """The shear feedforward's move of the right then the left ankle's target (x, y), m, world axes."""
    @property
    def feet_xy(self) -> tuple[float, float, float, float]:
        """The planned soles (right x, y, left x, y) the estimate is anchored at."""

@final
class Controller:
    """One control tick per call, in Rust. `actuated` lists every joint
    name once, in the plant's actuator order; targets come back in that
    order. `mode`: "open-loop", "naive" or "corrected", with the
    scenario's [controller] settings. `plan`: another controller's plan of
    this scenario (`Controller.plan()`), whose dynamics filter is then not
    run again."""

    def __new__(
        cls,
        model: Model,
        scenario: Scenario,
        posture: _ArrayLike,
        actuated: list[str],
        mode: str = "open-loop",
        plan: Plan | None = None,
    ) -> Controller: ...
    @property
    def mode(self) -> str: ...
    @property
    def dt(self) -> float: ...
    @property
    def omega(self) -> float:
        """The plan's LIPM ω = √(g / z_c), 1/s."""
    @property
    def min_contact_force(self) -> float:
        """The estimator's minimum normal force of a support, N: below it in
        both feet, the plan's support anchors the estimate."""
    @property
    def n_ticks(self) -> int: ...
    @property
    def tick_index(self) -> int: ...
    @property
    def finished(self) -> bool: ...
    def check_reachable(self) -> None:
        """Raises ValueError if the inverse geometry cannot track the plan as planned."""
    def plan(self) -> Plan:
        """The plan in force now (corrections included), a copy."""
    def configuration(self) -> _F64:
        """The controller's own configuration q (nq): what it believes the robot does."""
    def joint_targets(self) -> _F64: ...
    def decisions(self) -> list[Decision]: ...
    def tick(
        self,
        foot_wrenches: _ArrayLike | None = None,
        imu: _ArrayLike | None = None,
        encoders: _ArrayLike | None = None,
        waist_estimate: MocapFrame | tuple[float, float, float, float] | None = None,
    ) -> Tick:
        """foot_wrenches (12): right force, moment, left force, moment in the
        ankle sensor frames, N and N·m. imu (6): gyro rad/s, accelerometer
        m/s², IMU frame. encoders: joint angles in actuator order. Each None
        for a robot without it. waist_estimate: motion capture, a MocapFrame or (t measured, x, y, yaw)."""

@final
class CopWindow:
    """The measured centre of pressure averaged over the last ticks, scored
    against the hull of every contact point those same ticks loaded: each
    tick's CoP lies in its own hull, so their mean lies in the hull of them
    all. Cleared when the robot leaves the ground."""

    def __new__(cls, ticks: int) -> CopWindow: ...
    def update(self, cop: _ArrayLike | None, hull: _ArrayLike | None) -> CopScore | None:
        """This tick's CoP (2) and hull (m, 2), both None in the air: the
        window's score (mean CoP, the window's hull and the mean's signed margin to it)
        (positive inside); None in the air, which clears the window."""

@final
class CopScore:
    """The CoP window's score at one tick."""

    @property
    def cop(self) -> tuple[float, float]:
        """The mean CoP over the window's ticks."""
    @property
    def hull(self) -> _F64:
        """(m, 2): every contact those ticks loaded."""
    @property
    def margin(self) -> float:
        """The mean's signed margin to the hull, m (positive inside)."""

@final
class BodyState:
    """The robot's true waist, IMU frame and centre of mass from the
    plant's positions and velocities, with the plant's masses (the bush's
    links included): the model's kinematics, one call per read."""

    @staticmethod
    def rigid(model: Model, q_map: _ArrayLike, v_map: _ArrayLike, masses: _ArrayLike, coms: _ArrayLike, imu: str) -> BodyState:
        """q_map (nq,), v_map (nv,): each model position's and velocity's
        index in the plant's; masses (bodies,) and coms (bodies, 3): the
        plant's mass and centre of mass (body frame) of each model body, in
        body_names order; imu: the model body that is the IMU's frame."""

    @staticmethod
    def on_bushes(
        model: Model,
        q_map: _ArrayLike,
        v_map: _ArrayLike,
        masses: _ArrayLike,
        coms: _ArrayLike,
        imu: str,
        ankles: list[str],
        mounts: _ArrayLike,
        q_index: _ArrayLike,
        v_index: _ArrayLike,
        link_masses: _ArrayLike,
        link_coms: _ArrayLike,
    ) -> BodyState:
        """On bushes below the ankle links `ankles`, the rest as rigid:
        mounts (2, 4, 4) each bush's mount in its ankle link; q_index,
        v_index (2, 6) the bush joints (x, y, z, yaw, roll, pitch) in the
        plant's positions and velocities; link_masses (2, 6) and link_coms
        (2, 6, 3) each joint's child link's mass and centre of mass in its
        frame, mount to pad."""

    @property
    def total_mass(self) -> float:
        """The plant's total mass, bush links included."""

    def read(self, q: _ArrayLike, v: _ArrayLike, feet: FootContacts | None = None) -> BodyReading:
        """At the plant's positions q and velocities v. feet: a FootContacts
        of the same model, whose kinematics are reused if its last update
        was at this q."""

@final
class BodyReading:
    """The body at one instant, world frame."""

    @property
    def waist(self) -> _F64:
        """The waist's pose (4, 4)."""
    @property
    def imu(self) -> _F64:
        """The IMU frame's pose (4, 4)."""
    @property
    def imu_angular_velocity(self) -> _F64:
        """(3,), rad/s."""
    @property
    def imu_linear_velocity(self) -> _F64:
        """(3,) of the IMU frame's origin, m/s."""
    @property
    def com(self) -> _F64:
        """The centre of mass (3,), m, the plant's masses."""
    @property
    def com_velocity(self) -> _F64: ...

@final
class FootContacts:
    """Each foot's contact wrench from the plant's generalized contact
    forces on the six joints above it (the bush's, or the leg's on rigid
    ankles), at the configuration the step started from (the previous
    update's): the sum of the step's contact forces on the foot, to
    rounding, without a call per contact. Call update after every plant
    step."""

    @staticmethod
    def on_bushes(
        model: Model,
        q_map: _ArrayLike,
        ankles: list[str],
        sensors: _ArrayLike,
        mounts: _ArrayLike,
        q_index: _ArrayLike,
        tau_index: _ArrayLike,
        spheres: list[_ArrayLike],
        soles: _ArrayLike,
        ground_normal: tuple[float, float, float] = ...,
        ground_point: tuple[float, float, float] = ...,
        min_force: float = 1.0,
        rise: float = 1e-4,
    ) -> FootContacts:
        """Feet on bushes under the ankle links `ankles` of `model`: q_map
        (nq,) each model position's index in the plant's positions; sensors
        (2, 4, 4) each ankle sensor's frame and mounts each bush's mount, in
        the ankle link; q_index, tau_index (2, 6): the bush joints (x, y, z,
        yaw, roll, pitch) in the plant's positions and velocities; spheres:
        each pad's (n, 4) contact spheres (centre, radius) and soles (2, 4,
        4) its sole frame, in the pad's frame."""

    @staticmethod
    def on_legs(
        model: Model,
        q_map: _ArrayLike,
        ankles: list[str],
        sensors: _ArrayLike,
        joints: list[list[str]],
        tau_index: _ArrayLike,
        spheres: list[_ArrayLike],
        soles: _ArrayLike,
        ground_normal: tuple[float, float, float] = ...,
        ground_point: tuple[float, float, float] = ...,
        min_force: float = 1.0,
        rise: float = 1e-4,
    ) -> FootContacts:
        """Feet that are the ankle links of model's legs: joints each leg's
        six hinges hip to ankle, tau_index (2, 6) their indices in the
        plant's velocities; the rest as on_bushes, spheres and soles in the
        ankle links' frames."""

    def update(self, tau: _ArrayLike, q: _ArrayLike) -> FootReading:
        """tau: the plant's generalized contact forces; q: its positions."""

@final
class FootReading:
    """One read of the feet after a plant step."""

    @property
    def force(self) -> _F64:
        """Each foot's ground force (2, 3), world, N."""
    @property
    def wrench(self) -> _F64:
        """(2, 6) at each ankle sensor, its frame: force then moment about its origin."""
    @property
    def cop(self) -> _F64 | None:
        """The centre of pressure on the ground plane (2,); None below min_force."""
    @property
    def margin(self) -> float | None:
        """The CoP's margin to `hull`, m (positive inside)."""
    @property
    def hull(self) -> _F64 | None:
        """(m, 2): the hull of the sole points in the ground at both ends of the step."""
    @property
    def soles(self) -> _F64:
        """The soles' (x, y, yaw) (2, 3)."""
    @property
    def ground_contacts(self) -> int:
        """Sole points in the ground when the step began."""
    @property
    def uncertain(self) -> bool:
        """A sole point entered or left the ground, or rose by `rise` or more, in the step."""

@final
class SensorModels:
    """The robot's sensors from the plant's truth (harness/sim/sensors.py
    holds the figures and draws the noise)."""

    def __new__(
        cls,
        period: float,
        ft_bias: _ArrayLike,
        ft_white: _ArrayLike,
        imu_bias: _ArrayLike,
        imu_white: _ArrayLike,
        offsets: _ArrayLike | None = None,
        gains: _ArrayLike | None = None,
        encoder_step: float = 1e-5,
    ) -> SensorModels:
        """period s; the force/torque sensors' bias and white noise (12:
        right force, moment, left force, moment), the IMU's (6: gyro, then
        accelerometer); the joints' calibration offsets and gains (actuator
        order); the encoders' resolution, rad."""

    def read(
        self,
        wrenches: _ArrayLike,
        rotation: _ArrayLike,
        omega: _ArrayLike,
        velocity: _ArrayLike,
        joints: _ArrayLike,
        n_ft: _ArrayLike,
        n_imu: _ArrayLike,
    ) -> SensorReadings:
        """From the true ankle wrenches ((2, 6), sensor frames), the IMU
        frame's rotation (3, 3), angular and linear velocity (world), the
        joints' true angles and standard normal samples n_ft (12) and n_imu
        (6). Once per control period."""
    def read_truth(self, truth: PlantSample, n_ft: _ArrayLike, n_imu: _ArrayLike) -> SensorReadings:
        """`read` from the plant's true state as the probe sampled it."""

@final
class SensorReadings:
    """One control period's sensor readings."""

    @property
    def force_torque(self) -> _F64:
        """(12): right force, moment, left force, moment, N and N·m, each sensor's frame."""
    @property
    def imu(self) -> _F64:
        """(6): the period's mean gyro rate (rad/s) and specific force (m/s²), IMU frame."""
    @property
    def encoders(self) -> _F64:
        """The angles the servos believe their joints at, rad, actuator order."""

@final
class TruthReader:
    """Reads a PlantSample after each control period, in one call, from the
    plant's positions and velocities x (nq + nv) and its generalized
    contact forces tau: the feet as `feet` finds them, the body as `body`
    does, the actuated joints at joint_q_index and the bushes' at
    bush_q_index (2, 6) of the plant's positions."""

    def __new__(
        cls, feet: FootContacts, body: BodyState, nq: int, joint_q_index: _ArrayLike, bush_q_index: _ArrayLike | None = None
    ) -> TruthReader: ...
    def substep(self, x: _ArrayLike, tau: _ArrayLike) -> None:
        """After a plant step within the control period: the feet's wrenches
        go into the period's mean, which the next `read` gives."""
    def read(self, x: _ArrayLike, tau: _ArrayLike) -> PlantSample:
        """After the control period's last plant step."""

@final
class PlantSample:
    """The plant's true state after a step, world frame unless said, for
    the sensor models and the scoring only."""

    @property
    def waist(self) -> _F64:
        """(3,): the waist's x, y (m) and yaw (rad)."""
    @property
    def waist_height(self) -> float: ...
    @property
    def tilt(self) -> float:
        """The waist's tilt from upright, rad."""
    @property
    def foot_forces(self) -> _F64:
        """(2, 3): the ground's force on each foot (right, left), N."""
    @property
    def wrenches(self) -> _F64:
        """(2, 6): each foot's force and moment at its ankle sensor, sensor
        frame, the mean over the control period's plant steps."""
    @property
    def cop(self) -> _F64 | None:
        """(2,): the centre of pressure on the ground plane; None in the air."""
    @property
    def hull(self) -> _F64 | None:
        """(m, 2): the support the CoP is scored against, counter-clockwise; None in the air."""
    @hull.setter
    def hull(self, hull: _ArrayLike) -> None: ...
    @property
    def obstacle_contacts(self) -> frozenset[str]:
        """The obstacles touched now."""
    @obstacle_contacts.setter
    def obstacle_contacts(self, names: frozenset[str]) -> None: ...
    @property
    def imu_rotation(self) -> _F64:
        """(3, 3): the IMU frame's orientation."""
    @property
    def imu_angular_velocity(self) -> _F64: ...
    @property
    def imu_linear_velocity(self) -> _F64:
        """(3,): the IMU frame origin's velocity, m/s."""
    @property
    def joints(self) -> _F64:
        """The actuated joints' true angles, rad, actuator order."""
    @property
    def com(self) -> _F64: ...
    @property
    def com_velocity(self) -> _F64: ...
    @property
    def bush(self) -> _F64 | None:
        """(2, 6): each bush's deflection (x, y, z m; yaw, roll, pitch rad); None on rigid ankles."""
    @property
    def soles(self) -> _F64:
        """(2, 3): each sole frame's x, y, yaw on the ground."""
    @property
    def ground_contacts(self) -> int:
        """Sole points in the ground as the step began."""
    @property
    def uncertain(self) -> bool:
        """A sole point entered or left the ground, or rose fast, in the step."""

@final
class TickLog:
    """The controller's references and the plant's waist, tick by tick, kept
    in Rust: fields(last) gives the RunRecord fields waist, ref_zmp, ref_com,
    support (−1 double support, 0 right, 1 left), ik_status,
    ik_active_limits, foot_dz, zmp_desired, zmp_measured, dcm_ref, dcm_est,
    bush (None on rigid ankles), soles (each sole's x, y, yaw), foot_shifts
    (the shear feedforward's, each ankle's x, y), naive_offset, commands
    (None unless kept) and swings_completed."""

    def __new__(cls, n: int, n_joints: int, keep_commands: bool, bush: bool) -> TickLog: ...
    def observe(self, k: int, t: float, out: Tick, s: PlantSample) -> None: ...
    def fields(self, last: int) -> dict[str, Any]: ...

@final
class Landings:
    """Touchdowns in the plant, from each foot's true normal force with
    hysteresis (in the air below 20 N for 20 ticks, landed above 100 N),
    each paired with the footstep of the plan's footsteps (n, 4: side, x, y,
    yaw) that foot was swinging to, its footprint read 10 ticks later.
    fields(last) gives landings ((step, side, planned (3,), actual (3,))),
    relandings and landing_times (s)."""

    def __new__(cls, footsteps: _ArrayLike, dt: float) -> Landings: ...
    def observe(self, k: int, t: float, out: Tick, s: PlantSample) -> None: ...
    def read(self) -> None:
        """The footprints still due, read where the soles are now (at the walk's end)."""
    def fields(self, last: int) -> dict[str, Any]: ...

@final
class ZmpScore:
    """The measured CoP averaged over `ticks` and scored against the support
    of those ticks; it and the plant's DCM moved into the plan's frame as
    the estimator anchors its own (omega 1/s and min_contact_force N are
    the controller's). fields(last) gives cop, margin, hulls, dcm_true,
    zmp_anchored and zmp_desired_window, the stabilizer's desired ZMP
    averaged over the same ticks as the CoP (NaN, or a None hull, in the
    air)."""

    def __new__(cls, n: int, ticks: int, omega: float, min_contact_force: float) -> ZmpScore: ...
    def observe(self, k: int, t: float, out: Tick, s: PlantSample) -> None: ...
    def fields(self, last: int) -> dict[str, Any]: ...

def wrap_angles(angles: _ArrayLike) -> _F64:
    """Each angle wrapped to (−π, π]."""

def se2_moved(poses: _ArrayLike, waist: tuple[float, float, float], q_own: _ArrayLike) -> _F64:
    """poses (n, k ≥ 3, x y yaw last) moved as q_own's base ground pose is moved onto waist (x, y, yaw)."""

def displace_base(q: _ArrayLike, offset: tuple[float, float, float]) -> _F64:
    """q with its base moved by the SE(2) offset (x, y, yaw) about the world origin."""

def sole_corners(shape: tuple[float, float, float, float], side: int, pose: tuple[float, float, float]) -> _F64:
    """The corners (4, 2), counter-clockwise, of a sole (front, rear, inner, outer) on side 0 (right) or 1 (left) at pose."""

def polygon_margin(point: _ArrayLike, hull: _ArrayLike) -> float:
    """Signed distance from a point (2,) to a convex polygon (m, 2) of either orientation, positive inside."""

def support_hull(points: _ArrayLike) -> _F64:
    """The convex hull (m, 2), counter-clockwise, of points (n, 2)."""
