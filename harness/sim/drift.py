"""Drift sources: how the simulated robot differs from what the controller believes.

They come from a scenario's `[plant]` table, which the Rust core reads and
checks (`_core.PlantSettings`, `rust/humanoid-core/src/sim/plant.rs`), and
act on the Drake plant only; the controller never sees them.

A rubber bush under each sole is not a drift source but part of the robot:
the robot file's `[ankle_compliance]` gives its presets and the nominal one
(HRP-2's; JVRC-1 has none and runs on rigid ankles), and a scenario's
`[plant.ankle_compliance]` or `rigid_ankles = true` changes it. So is the
way the soles touch the ground, `sole_contact`.
The nominal plant (`Plant.NOMINAL`) removes the drift sources and keeps
the bush, and the rigid plant takes the bush away and keeps the drift sources. A rigid
ankle runs with the stabilizer as tuned for it
(the robot file's `[rigid_ankles]`).

`[plant.random]` draws drift sources per seed, from the distributions it
states, and adds them to the fixed ones. The draws come in a fixed order
from a stream of their own, so a seed draws the same value of a source
whatever the other sources' spreads are: a one-source-at-a-time run sees the
very error the full run had.

    [plant]
    friction = 0.9                  # sole-ground Coulomb friction (combined)
    slope_deg = [0.0, 0.0]          # ground tilt, degrees: rising along +x, rising along +y
    rigid_ankles = false            # true: no bush (regression, speed)
    sole_contact = "corners"        # a sphere at each sole corner, or "grid": spread as a pad
    [plant.ankle_compliance]        # the bush under each sole, per foot (models/<robot>/robot.toml)
    preset = "benallegue-2014"      # one of the robot's presets; its nominal one unless named
    stiffness_x = 4034.0            # N/m along x, y, z (stiffness_y, stiffness_z) ...
    stiffness_pitch = 502.0         # ... N·m/rad about roll, pitch, yaw
    damping_x = 600.0               # N·s/m, N·m·s/rad: damping_ per axis likewise
    [plant.joint_offsets]           # encoder zero errors, rad: the joint sits at target + offset
    right_hip_yaw = 0.005           # a joint by its name, or a leg joint by its role (any robot)
    [plant.joint_scale_errors]      # transmission/encoder gain errors: the joint sits at (1 + e)·target
    right_hip_yaw = -0.1
    [plant.mass_errors.LINK]        # per link, by name: mass scale and CoM shift (m, link frame)
    scale = 1.05
    com_shift = [0.01, 0.0, 0.0]
    [plant.random]                  # drawn per seed, added to the above
    joint_offset_sigma = 0.002      # rad, N(0, σ) on each leg joint's zero
    mass_scale_sigma = 0.05         # N(1, σ) on each link of `mass_links`
    com_shift_sigma = 0.01          # m, N(0, σ) per axis on each of them
    mass_links = ["LINK", ...]      # default: the base, the torso and the legs
    friction = [0.5, 0.9]           # uniform on the range (replaces `friction`)
    slope_sigma_deg = 0.1           # N(0, σ) per axis, added to `slope_deg`
    [[plant.pushes]]                # external force on a link, world frame
    time = 10.0                     # s, a whole number of plant steps
    duration = 0.1                  # s, a whole number of plant steps
    force = [0.0, 40.0, 0.0]        # N
    torque = [0.0, 0.0, 0.0]        # N·m, about the link's origin (a twist)
    link = "LINK"                   # default: the robot's base link
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from harness._core import BUSH_AXES, AnkleCompliance, MassError, PlantSettings, Push, RandomDrift, Robot
from harness.robots import leg_joints

__all__ = ["AnkleCompliance", "MassError", "PlantDrift", "Push", "RandomDrift"]

_DEFAULT = PlantSettings()


def draw(random: RandomDrift, seed: int, fixed: PlantDrift, robot: Robot) -> PlantDrift:
    """`fixed` with seed `seed`'s draws of `random` added, on `robot`'s legs
    and (unless named) its default mass links: the base, the torso and the
    legs. Every number is drawn, whatever its spread, so each source's draw
    depends on the seed (and the links drawn) alone."""
    links = tuple(robot.mass_links) if random.mass_links is None else tuple(random.mass_links)
    joints = leg_joints(robot)  # their zeros, in this order
    rng = np.random.default_rng([seed, 3])
    unit_offsets = rng.standard_normal(len(joints))
    unit_mass = {b: (rng.standard_normal(), rng.standard_normal(3)) for b in links}
    unit_friction = rng.uniform()
    unit_slope = rng.standard_normal(2)
    offsets = dict(fixed.joint_offsets)
    if random.joint_offset_sigma > 0:
        for j, u in zip(joints, unit_offsets):
            offsets[j] = offsets.get(j, 0.0) + random.joint_offset_sigma * float(u)
    masses = dict(fixed.mass_errors)
    if random.mass_scale_sigma > 0 or random.com_shift_sigma > 0:
        for b, (us, uc) in unit_mass.items():
            m = masses.get(b, MassError())
            # A mass cannot go negative: a 5σ draw at σ = 0.2 is clipped at 0.1.
            scale = max(0.1, m.scale * (1.0 + random.mass_scale_sigma * float(us)))
            shift = tuple(float(c + random.com_shift_sigma * u) for c, u in zip(m.com_shift, uc))
            masses[b] = MassError(scale, shift)
    friction = fixed.friction
    if random.friction is not None:
        lo, hi = random.friction
        friction = lo + (hi - lo) * float(unit_friction)
    slope = fixed.slope_deg
    if random.slope_sigma_deg > 0:
        slope = tuple(float(a + random.slope_sigma_deg * u) for a, u in zip(fixed.slope_deg, unit_slope))
    return dataclasses.replace(
        fixed, joint_offsets=offsets, mass_errors=masses, friction=friction, slope_deg=slope, random=None
    )


@dataclass(frozen=True)
class PlantDrift:
    """The plant a run builds: `[plant]`'s settings, with its random
    sources drawn once a seed is known (`drawn`)."""

    friction: float = _DEFAULT.friction
    slope_deg: tuple[float, float] = _DEFAULT.slope_deg
    #: The bush; None is a rigid ankle.
    ankle_compliance: AnkleCompliance | None = None
    #: The robot's preset the bush starts from (None: rigid, or every figure given).
    bush_preset: str | None = None
    #: "corners" or "grid" (`[plant] sole_contact`).
    sole_contact: str = _DEFAULT.sole_contact
    joint_offsets: dict[str, float] = field(default_factory=dict)
    joint_scale_errors: dict[str, float] = field(default_factory=dict)
    mass_errors: dict[str, MassError] = field(default_factory=dict)
    pushes: tuple[Push, ...] = ()
    #: Still to be drawn (`drawn`); None once drawn or when there is none.
    random: RandomDrift | None = None

    @classmethod
    def from_settings(cls, s: PlantSettings) -> PlantDrift:
        return cls(
            friction=s.friction,
            slope_deg=s.slope_deg,
            ankle_compliance=s.ankle_compliance,
            bush_preset=s.bush_preset,
            sole_contact=s.sole_contact,
            joint_offsets=s.joint_offsets,
            joint_scale_errors=s.joint_scale_errors,
            mass_errors=s.mass_errors,
            pushes=tuple(s.pushes),
            random=s.random,
        )

    def drawn(self, seed: int, robot: Robot) -> PlantDrift:
        """The plant this seed runs on `robot`: `[plant.random]` drawn and added."""
        return self if self.random is None else draw(self.random, seed, self, robot)

    @property
    def is_nominal(self) -> bool:
        return self.without_drift() == self

    def without_drift(self) -> PlantDrift:
        """The same robot (its bush and soles as they are) with no drift source."""
        return PlantDrift(
            ankle_compliance=self.ankle_compliance, bush_preset=self.bush_preset, sole_contact=self.sole_contact
        )

    def rigid(self) -> PlantDrift:
        """The same drift on rigid ankles."""
        return dataclasses.replace(self, ankle_compliance=None, bush_preset=None)

    def ankle(self) -> str:
        """The bush and the soles' contact in a line."""
        a = self.ankle_compliance
        if a is None:
            return f"rigid, {self.sole_contact} soles"
        k, d = (" ".join(f"{f(axis):g}" for axis in BUSH_AXES) for f in (a.stiffness, a.damping))
        name = self.bush_preset or "custom"
        return f"bush {name} (stiffness {k}, damping {d}; x y z roll pitch yaw), {self.sole_contact} soles"

    def bush(self) -> dict | None:
        """The bush's preset and figures (`metrics.json`'s `bush`); None when rigid."""
        if self.ankle_compliance is None:
            return None
        return {"preset": self.bush_preset, **self.ankle_compliance.figures()}

    def values(self) -> dict:
        """The drift sources as numbers (`metrics.json`'s `drift_sources`),
        enough to write the same plant as a fixed `[plant]` table."""
        return {
            "friction": self.friction,
            "slope_deg": list(self.slope_deg),
            "joint_offsets": dict(self.joint_offsets),
            "joint_scale_errors": dict(self.joint_scale_errors),
            "mass_errors": {b: {"scale": m.scale, "com_shift": list(m.com_shift)} for b, m in self.mass_errors.items()},
            "pushes": [_push_values(p) for p in self.pushes],
        }


def _push_values(p: Push) -> dict:
    return {"time": p.time, "duration": p.duration, "force": p.force, "link": p.link, "torque": p.torque}
