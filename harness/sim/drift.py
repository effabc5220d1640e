"""Drift sources: how the simulated robot differs from what the controller believes.

They come from a scenario's `[plant]` table and act on the Drake plant only;
the controller never sees them. Every key is checked, and a bad one raises
`ScenarioConfigError` naming it.

The rubber bush under each sole is not a drift source but part of HRP-2:
`[plant.ankle_compliance]` puts it on the plant (the figures below are
HRP-2's), `--plant nominal` removes the drift sources and keeps the bush,
and `--plant rigid` takes the bush away and keeps the drift sources, with
the stabilizer as tuned for rigid ankles (`harness.config.RIGID_STABILIZER`).
The shipped scenarios do not carry the bush yet: walking on it needs the
stabilizer's settings for it (`harness.config.BUSH_STABILIZER`, README).

    [plant]
    friction = 0.9                  # sole-ground Coulomb friction (combined)
    slope_deg = [0.0, 0.0]          # ground tilt, degrees: rising along +x, rising along +y
    [plant.ankle_compliance]        # HRP-2's bush under each sole, per foot (models/hrp2/README.md)
    stiffness_z = 4.0e4             # N/m, the LAAS flexibility estimator's
    damping_z = 600.0               # N·s/m, idem
    stiffness_tilt = 600.0          # N·m/rad, roll and pitch, idem
    damping_tilt = 30.0             # N·m·s/rad, within its 10–60
    [plant.joint_offsets]           # encoder zero errors, rad: the joint sits at target + offset
    RLEG_JOINT0 = 0.005
    [plant.joint_scale_errors]      # transmission/encoder gain errors: the joint sits at (1 + e)·target
    RLEG_JOINT0 = -0.1
    [plant.mass_errors.WAIST]       # per link: mass scale and CoM shift (m, link frame)
    scale = 1.05
    com_shift = [0.01, 0.0, 0.0]
    [[plant.pushes]]                # external force on a link, world frame
    time = 10.0                     # s, a whole number of plant steps
    duration = 0.1                  # s, a whole number of plant steps
    force = [0.0, 40.0, 0.0]        # N
    link = "WAIST"
"""

from __future__ import annotations

from dataclasses import dataclass, field

from harness.config import ScenarioConfigError, number, only, table, vector


@dataclass(frozen=True)
class AnkleCompliance:
    stiffness_z: float = 4.0e4
    damping_z: float = 600.0
    stiffness_tilt: float = 600.0
    damping_tilt: float = 30.0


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


@dataclass(frozen=True)
class PlantDrift:
    friction: float = 0.9
    slope_deg: tuple[float, float] = (0.0, 0.0)
    #: The bush; None is a rigid ankle.
    ankle_compliance: AnkleCompliance | None = None
    joint_offsets: dict[str, float] = field(default_factory=dict)
    joint_scale_errors: dict[str, float] = field(default_factory=dict)
    mass_errors: dict[str, MassError] = field(default_factory=dict)
    pushes: tuple[Push, ...] = ()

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
        return f"bush kz {a.stiffness_z:g} N/m, k_tilt {a.stiffness_tilt:g} N·m/rad, damping {a.damping_z:g} N·s/m, {a.damping_tilt:g} N·m·s/rad"

    def sources(self) -> list[str]:
        """Human-readable list of the active drift sources."""
        out = []
        if self.friction != PlantDrift.friction:
            out.append(f"friction {self.friction}")
        if any(self.slope_deg):
            out.append(f"slope {self.slope_deg[0]}°/{self.slope_deg[1]}°")
        out += [f"{j} offset {v:+.4f} rad" for j, v in self.joint_offsets.items()]
        out += [f"{j} scale error {v:+.3f}" for j, v in self.joint_scale_errors.items()]
        out += [f"{b} mass ×{m.scale}, CoM +{list(m.com_shift)} m" for b, m in self.mass_errors.items()]
        out += [f"push {list(p.force)} N on {p.link} at {p.time} s for {p.duration} s" for p in self.pushes]
        return out or ["none (nominal plant)"]


def check_pushes(pushes, plant_dt: float, walk_end: float) -> None:
    """Each push starts and lasts a whole number of plant steps (the plant
    samples its input at step starts, so anything else would be rounded
    into a different impulse) and starts before the walk ends."""
    for i, p in enumerate(pushes):
        w = f"plant.pushes[{i}]"
        for key, v in (("time", p.time), ("duration", p.duration)):
            k = v / plant_dt
            if abs(k - round(k)) > 1e-6:
                raise ScenarioConfigError(f"{w}.{key} = {v} s is not a whole number of plant steps of {plant_dt} s")
        if p.time >= walk_end:
            raise ScenarioConfigError(f"{w}.time = {p.time} s is after the walk's end at {walk_end:.3f} s")


def _per_joint(where: str, value, joint_names: list[str], bound: float) -> dict[str, float]:
    out = {}
    for j, v in table(where, value).items():
        if j not in joint_names:
            raise ScenarioConfigError(f"{where}.{j}: no such joint")
        out[j] = number(f"{where}.{j}", v, -bound, bound)
    return out


def parse_plant(raw: dict, joint_names: list[str], link_names: list[str]) -> PlantDrift:
    """A scenario's `[plant]` table as a PlantDrift; raises ScenarioConfigError."""
    t = table("plant", raw)
    only("plant", t, ["friction", "slope_deg", "ankle_compliance", "joint_offsets", "joint_scale_errors", "mass_errors", "pushes"])
    kw = {}
    if "friction" in t:
        kw["friction"] = number("plant.friction", t["friction"], 0.0, 1.5, lo_open=True)
    if "slope_deg" in t:
        kw["slope_deg"] = vector("plant.slope_deg", t["slope_deg"], 2, lo=-10.0, hi=10.0)
    if "ankle_compliance" in t:
        a = table("plant.ankle_compliance", t["ankle_compliance"])
        fields = list(AnkleCompliance.__dataclass_fields__)
        only("plant.ankle_compliance", a, fields)
        kw["ankle_compliance"] = AnkleCompliance(
            **{k: number(f"plant.ankle_compliance.{k}", v, 0.0, 1e9, lo_open=k.startswith("stiffness")) for k, v in a.items()}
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
                com_shift=vector(f"plant.mass_errors.{b}.com_shift", v.get("com_shift", [0.0, 0.0, 0.0]), 3, lo=-0.1, hi=0.1),
            )
        kw["mass_errors"] = errors
    if "pushes" in t:
        if not isinstance(t["pushes"], list):
            raise ScenarioConfigError("plant.pushes must be an array of tables ([[plant.pushes]])")
        pushes = []
        for i, p in enumerate(t["pushes"]):
            w = f"plant.pushes[{i}]"
            p = table(w, p)
            only(w, p, ["time", "duration", "force", "link"])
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
                )
            )
        kw["pushes"] = tuple(pushes)
    return PlantDrift(**kw)
