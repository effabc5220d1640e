"""Drift sources: how the simulated robot differs from what the controller believes.

They come from a scenario's `[plant]` table and act on the Drake plant only;
the controller never sees them. Every key is checked, and a bad one raises
`ScenarioConfigError` naming it.

The rubber bush under each sole is not a drift source but part of HRP-2:
every plant carries it unless the scenario says `rigid_ankles = true`
(`[plant.ankle_compliance]` changes its figures, which are HRP-2's).
The nominal plant (`Plant.NOMINAL`) removes the drift sources and keeps
the bush, and the rigid plant takes the bush away and keeps the drift sources. A rigid
ankle runs with the stabilizer as tuned for it
(`harness.config.RIGID_STABILIZER`).

`[plant.random]` draws drift sources per seed, from the distributions it
states, and adds them to the fixed ones. The draws come in a fixed order
from a stream of their own, so a seed draws the same value of a source
whatever the other sources' spreads are: a one-source-at-a-time run sees the
very error the full run had.

    [plant]
    friction = 0.9                  # sole-ground Coulomb friction (combined)
    slope_deg = [0.0, 0.0]          # ground tilt, degrees: rising along +x, rising along +y
    rigid_ankles = false            # true: no bush (regression, speed)
    [plant.ankle_compliance]        # HRP-2's bush under each sole, per foot (models/hrp2/README.md)
    stiffness_z = 4.0e4             # N/m, the LAAS flexibility estimator's
    damping_z = 600.0               # N·s/m, idem
    stiffness_tilt = 600.0          # N·m/rad, roll and pitch, idem
    damping_tilt = 30.0             # N·m·s/rad, within its 10–60
    stiffness_shear = 4.0e4         # N/m, x and y: its linear stiffness is the same on all three axes
    damping_shear = 600.0           # N·s/m, idem
    stiffness_torsion = 600.0       # N·m/rad, yaw: its angular stiffness is the same about all three
    damping_torsion = 30.0          # N·m·s/rad, as the tilt's
    [plant.joint_offsets]           # encoder zero errors, rad: the joint sits at target + offset
    RLEG_JOINT0 = 0.005
    [plant.joint_scale_errors]      # transmission/encoder gain errors: the joint sits at (1 + e)·target
    RLEG_JOINT0 = -0.1
    [plant.mass_errors.WAIST]       # per link: mass scale and CoM shift (m, link frame)
    scale = 1.05
    com_shift = [0.01, 0.0, 0.0]
    [plant.random]                  # drawn per seed, added to the above
    joint_offset_sigma = 0.002      # rad, N(0, σ) on each leg joint's zero
    mass_scale_sigma = 0.05         # N(1, σ) on each link of `mass_links`
    com_shift_sigma = 0.01          # m, N(0, σ) per axis on each of them
    mass_links = ["WAIST", ...]     # default: the torso and the legs
    friction = [0.5, 0.9]           # uniform on the range (replaces `friction`)
    slope_sigma_deg = 0.1           # N(0, σ) per axis, added to `slope_deg`
    [[plant.pushes]]                # external force on a link, world frame
    time = 10.0                     # s, a whole number of plant steps
    duration = 0.1                  # s, a whole number of plant steps
    force = [0.0, 40.0, 0.0]        # N
    torque = [0.0, 0.0, 0.0]        # N·m, about the link's origin (a twist)
    link = "WAIST"
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from harness.config import ScenarioConfigError, number, only, table, vector


@dataclass(frozen=True)
class AnkleCompliance:
    stiffness_z: float = 4.0e4
    damping_z: float = 600.0
    stiffness_tilt: float = 600.0
    damping_tilt: float = 30.0
    stiffness_shear: float = 4.0e4
    damping_shear: float = 600.0
    stiffness_torsion: float = 600.0
    damping_torsion: float = 30.0


@dataclass(frozen=True)
class MassError:
    scale: float = 1.0
    com_shift: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Push:
    time: float
    duration: float
    force: tuple[float, float, float]
    link: str = "WAIST"
    torque: tuple[float, float, float] = (0.0, 0.0, 0.0)


#: The legs' joints, whose zeros `[plant.random]` perturbs (in this order).
LEG_JOINTS = tuple(f"{s}LEG_JOINT{i}" for s in "RL" for i in range(6))
#: The links whose mass and CoM `[plant.random]` perturbs by default: the
#: torso and the legs, 49 of the model's 57 kg.
MASS_LINKS = ("WAIST", "CHEST_LINK0", "CHEST_LINK1") + tuple(f"{s}LEG_LINK{i}" for s in "RL" for i in range(6))


@dataclass(frozen=True)
class RandomDrift:
    """`[plant.random]`: the spreads of the drift sources drawn per seed."""

    joint_offset_sigma: float = 0.0
    mass_scale_sigma: float = 0.0
    com_shift_sigma: float = 0.0
    mass_links: tuple[str, ...] = MASS_LINKS
    friction: tuple[float, float] | None = None
    slope_sigma_deg: float = 0.0

    def draw(self, seed: int, fixed: PlantDrift) -> PlantDrift:
        """`fixed` with this seed's draws added. Every number is drawn,
        whatever its spread, so each source's draw depends on the seed (and
        `mass_links`) alone."""
        rng = np.random.default_rng([seed, 3])
        unit_offsets = rng.standard_normal(len(LEG_JOINTS))
        unit_mass = {b: (rng.standard_normal(), rng.standard_normal(3)) for b in self.mass_links}
        unit_friction = rng.uniform()
        unit_slope = rng.standard_normal(2)
        offsets = dict(fixed.joint_offsets)
        if self.joint_offset_sigma > 0:
            for j, u in zip(LEG_JOINTS, unit_offsets):
                offsets[j] = offsets.get(j, 0.0) + self.joint_offset_sigma * float(u)
        masses = dict(fixed.mass_errors)
        if self.mass_scale_sigma > 0 or self.com_shift_sigma > 0:
            for b, (us, uc) in unit_mass.items():
                m = masses.get(b, MassError())
                # A mass cannot go negative: a 5σ draw at σ = 0.2 is clipped at 0.1.
                scale = max(0.1, m.scale * (1.0 + self.mass_scale_sigma * float(us)))
                shift = tuple(float(c + self.com_shift_sigma * u) for c, u in zip(m.com_shift, uc))
                masses[b] = MassError(scale, shift)
        friction = fixed.friction
        if self.friction is not None:
            lo, hi = self.friction
            friction = lo + (hi - lo) * float(unit_friction)
        slope = fixed.slope_deg
        if self.slope_sigma_deg > 0:
            slope = tuple(float(a + self.slope_sigma_deg * u) for a, u in zip(fixed.slope_deg, unit_slope))
        return dataclasses.replace(
            fixed, joint_offsets=offsets, mass_errors=masses, friction=friction, slope_deg=slope, random=None
        )


@dataclass(frozen=True)
class PlantDrift:
    friction: float = 0.9
    slope_deg: tuple[float, float] = (0.0, 0.0)
    #: The bush; None is a rigid ankle.
    ankle_compliance: AnkleCompliance | None = AnkleCompliance()
    joint_offsets: dict[str, float] = field(default_factory=dict)
    joint_scale_errors: dict[str, float] = field(default_factory=dict)
    mass_errors: dict[str, MassError] = field(default_factory=dict)
    pushes: tuple[Push, ...] = ()
    #: Still to be drawn (`drawn`); None once drawn or when there is none.
    random: RandomDrift | None = None

    def drawn(self, seed: int) -> PlantDrift:
        """The plant this seed runs: `[plant.random]` drawn and added."""
        return self if self.random is None else self.random.draw(seed, self)

    @property
    def is_nominal(self) -> bool:
        return self.without_drift() == self

    def without_drift(self) -> PlantDrift:
        """The same robot (its bush as it is) with no drift source."""
        return PlantDrift(ankle_compliance=self.ankle_compliance)

    def ankle(self) -> str:
        a = self.ankle_compliance
        if a is None:
            return "rigid"
        return (
            f"bush kz {a.stiffness_z:g}, k_shear {a.stiffness_shear:g} N/m, k_tilt {a.stiffness_tilt:g}, "
            f"k_torsion {a.stiffness_torsion:g} N·m/rad, "
            f"damping {a.damping_z:g}, {a.damping_shear:g} N·s/m, {a.damping_tilt:g}, {a.damping_torsion:g} N·m·s/rad"
        )

    def values(self) -> dict:
        """The drift sources as numbers (`metrics.json`'s `drift_sources`),
        enough to write the same plant as a fixed `[plant]` table."""
        return {
            "friction": self.friction,
            "slope_deg": list(self.slope_deg),
            "joint_offsets": dict(self.joint_offsets),
            "joint_scale_errors": dict(self.joint_scale_errors),
            "mass_errors": {b: {"scale": m.scale, "com_shift": list(m.com_shift)} for b, m in self.mass_errors.items()},
            "pushes": [dataclasses.asdict(p) for p in self.pushes],
        }


def check_pushes(pushes, plant_dt: float, walk_end: float) -> None:
    """Each push starts and lasts a whole number of plant steps (the plant
    samples its input at step starts, so anything else would be rounded
    into a different impulse), starts before the walk ends and lasts no
    longer than the walk."""
    for i, p in enumerate(pushes):
        w = f"plant.pushes[{i}]"
        if p.time >= walk_end:
            raise ScenarioConfigError(f"{w}.time = {p.time} s is after the walk's end at {walk_end:.3f} s")
        if p.duration > walk_end:
            raise ScenarioConfigError(f"{w}.duration = {p.duration} s is longer than the {walk_end:.3f} s walk")
        for key, v in (("time", p.time), ("duration", p.duration)):
            k = v / plant_dt
            if abs(k - round(k)) > 1e-6:
                raise ScenarioConfigError(f"{w}.{key} = {v} s is not a whole number of plant steps of {plant_dt} s")
        if round(p.duration / plant_dt) < 1:
            raise ScenarioConfigError(
                f"{w}.duration = {p.duration} s must last at least one plant step of {plant_dt} s: "
                "a shorter push is none"
            )


def _per_joint(where: str, value, joint_names: list[str], bound: float) -> dict[str, float]:
    out = {}
    for j, v in table(where, value).items():
        if j not in joint_names:
            raise ScenarioConfigError(f"{where}.{j}: no such joint")
        out[j] = number(f"{where}.{j}", v, -bound, bound)
    return out


def _parse_random(raw, link_names: list[str]) -> RandomDrift:
    where = "plant.random"
    r = table(where, raw)
    only(where, r, list(RandomDrift.__dataclass_fields__))
    kw = {}
    for key, hi in (
        ("joint_offset_sigma", 0.05),
        ("mass_scale_sigma", 0.3),
        ("com_shift_sigma", 0.05),
        ("slope_sigma_deg", 3.0),
    ):
        if key in r:
            kw[key] = number(f"{where}.{key}", r[key], 0.0, hi)
    if "mass_links" in r:
        links = r["mass_links"]
        if not isinstance(links, list) or not all(isinstance(b, str) for b in links):
            raise ScenarioConfigError(f"{where}.mass_links = {links!r} must be a list of link names")
        for b in links:
            if b not in link_names:
                raise ScenarioConfigError(f"{where}.mass_links: {b!r}: no such link")
        if len(set(links)) != len(links):
            raise ScenarioConfigError(f"{where}.mass_links = {links!r} names a link twice")
        kw["mass_links"] = tuple(links)
    if "friction" in r:
        lo, hi = vector(f"{where}.friction", r["friction"], 2, lo=0.0, hi=1.5)
        if not 0.0 < lo <= hi:
            raise ScenarioConfigError(
                f"{where}.friction = {r['friction']!r} must be a range [low, high] with 0 < low <= high"
            )
        kw["friction"] = (lo, hi)
    return RandomDrift(**kw)


def parse_plant(raw: dict, joint_names: list[str], link_names: list[str]) -> PlantDrift:
    """A scenario's `[plant]` table as a PlantDrift; raises ScenarioConfigError."""
    t = table("plant", raw)
    only(
        "plant",
        t,
        [
            "friction",
            "slope_deg",
            "rigid_ankles",
            "ankle_compliance",
            "joint_offsets",
            "joint_scale_errors",
            "mass_errors",
            "random",
            "pushes",
        ],
    )
    kw = {}
    if "rigid_ankles" in t:
        if not isinstance(t["rigid_ankles"], bool):
            raise ScenarioConfigError(f"plant.rigid_ankles = {t['rigid_ankles']!r} must be true or false")
        if t["rigid_ankles"] and "ankle_compliance" in t:
            raise ScenarioConfigError(
                "plant.rigid_ankles = true and [plant.ankle_compliance] contradict each other: a "
                "rigid ankle has no bush"
            )
        if t["rigid_ankles"]:
            kw["ankle_compliance"] = None
    if "random" in t:
        kw["random"] = _parse_random(t["random"], link_names)
        if kw["random"].friction is not None and "friction" in t:
            raise ScenarioConfigError(
                "plant.friction and plant.random.friction are both set: the drawn friction would replace the fixed one"
            )
    if "friction" in t:
        kw["friction"] = number("plant.friction", t["friction"], 0.0, 1.5, lo_open=True)
    if "slope_deg" in t:
        kw["slope_deg"] = vector("plant.slope_deg", t["slope_deg"], 2, lo=-10.0, hi=10.0)
    if "ankle_compliance" in t:
        a = table("plant.ankle_compliance", t["ankle_compliance"])
        fields = list(AnkleCompliance.__dataclass_fields__)
        only("plant.ankle_compliance", a, fields)
        kw["ankle_compliance"] = AnkleCompliance(
            **{
                k: number(f"plant.ankle_compliance.{k}", v, 0.0, 1e9, lo_open=k.startswith("stiffness"))
                for k, v in a.items()
            }
        )
    for key, bound in (("joint_offsets", 0.2), ("joint_scale_errors", 0.5)):
        if key in t:
            kw[key] = _per_joint(f"plant.{key}", t[key], joint_names, bound)
    if "mass_errors" in t:
        errors = {}
        for b, v in table("plant.mass_errors", t["mass_errors"]).items():
            if b not in link_names:
                raise ScenarioConfigError(f"plant.mass_errors.{b}: no such link")
            v = table(f"plant.mass_errors.{b}", v)
            only(f"plant.mass_errors.{b}", v, ["scale", "com_shift"])
            errors[b] = MassError(
                scale=number(f"plant.mass_errors.{b}.scale", v.get("scale", 1.0), 0.0, 3.0, lo_open=True),
                com_shift=vector(
                    f"plant.mass_errors.{b}.com_shift", v.get("com_shift", [0.0, 0.0, 0.0]), 3, lo=-0.1, hi=0.1
                ),
            )
        kw["mass_errors"] = errors
    if "pushes" in t:
        if not isinstance(t["pushes"], list):
            raise ScenarioConfigError("plant.pushes must be an array of tables ([[plant.pushes]])")
        pushes = []
        for i, p in enumerate(t["pushes"]):
            w = f"plant.pushes[{i}]"
            p = table(w, p)
            only(w, p, ["time", "duration", "force", "torque", "link"])
            for k in ("time", "duration", "force"):
                if k not in p:
                    raise ScenarioConfigError(f"{w}.{k} is missing")
            link = p.get("link", "WAIST")
            if link not in link_names:
                raise ScenarioConfigError(f"{w}.link = {link!r}: no such link")
            pushes.append(
                Push(
                    time=number(f"{w}.time", p["time"], 0.0),
                    duration=number(f"{w}.duration", p["duration"], 0.0, lo_open=True),
                    force=vector(f"{w}.force", p["force"], 3, lo=-1000.0, hi=1000.0),
                    link=link,
                    torque=vector(f"{w}.torque", p.get("torque", [0.0, 0.0, 0.0]), 3, lo=-500.0, hi=500.0),
                )
            )
        kw["pushes"] = tuple(pushes)
    return PlantDrift(**kw)
