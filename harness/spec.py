"""What one run is: a frozen, checked `RunSpec`, and the words its settings take.

The modes and validators are the Rust core's words (`_core.MODES`,
`_core.VALIDATORS`); the enums below are checked against them on import, so
the two languages cannot disagree. Every setting is checked when the spec is
made, and a bad one raises `SpecError` naming the setting, the value and
what is allowed; the command line translates the setting into its flag.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

from harness import _core

#: Plant time steps allowed, s: finer than 0.1 ms only costs time.
MIN_PLANT_DT = 1e-4
#: Seeds are numpy/`random` seeds: non-negative, and below 2**63 so that every
#: stream derived from them is one machine integer.
MAX_SEED = 2**63 - 1


class SpecError(ValueError):
    """A run setting with a bad value: `setting` names it (a `RunSpec`
    field, or a study's own setting such as `workers`), `value` is what was
    given and `reason` what is allowed."""

    def __init__(self, setting: str, value: object, reason: str):
        self.setting, self.value, self.reason = setting, value, reason
        super().__init__(f"{setting} = {value!r}: {reason}")


class Mode(StrEnum):
    """How the controller uses the motion capture."""

    OPEN_LOOP = "open-loop"  #: the plan as planned
    NAIVE = "naive"  #: the paper's Fig. 2: a CoM/waist offset from the error
    CORRECTED = "corrected"  #: the paper's footstep correction (§IV)

    def reads(self, key: str) -> bool:
        """Whether this mode reads the scenario setting `key` (dotted), as
        the Rust core decides: open loop reads no `mocap.*` key, and each
        closed-loop mode reads its own `controller.*` table alone."""
        return _core.mode_reads(self.value, key)


class Plant(StrEnum):
    """Which robot the plant is, against the scenario's `[plant]` table."""

    SCENARIO = "scenario"  #: the scenario's drift sources, on HRP-2's bush
    NOMINAL = "nominal"  #: no drift source; the bush stays (it is the robot's)
    RIGID = "rigid"  #: the drift sources on rigid ankles, with the stabilizer tuned for them


class Validator(StrEnum):
    """The corrected mode's step validator (`controller.correction.validator`)."""

    PAPER = "paper"  #: the paper's step rule
    FULL = "full"  #: reach, clearance, obstacles and induced ZMP, with fallbacks


for _enum, _words in ((Mode, _core.MODES), (Validator, _core.VALIDATORS)):
    if sorted(m.value for m in _enum) != sorted(_words):
        raise ImportError(f"harness.spec.{_enum.__name__} {[m.value for m in _enum]} differs from the core's {_words}")


def _word(setting: str, enum: type[StrEnum], value: object):
    if isinstance(value, enum):
        return value
    try:
        return enum(value)
    except ValueError:
        words = ", ".join(m.value for m in enum)
        raise SpecError(setting, value, f"must be one of {words}") from None


def _override_value(key: str, v: object) -> object:
    """A TOML value: a finite number, a bool, a string, or a list or table of them."""
    if isinstance(v, list | tuple):
        return [_override_value(key, x) for x in v]
    if isinstance(v, Mapping):
        if not all(isinstance(k, str) for k in v):
            raise SpecError(f"overrides[{key!r}]", v, "a table's keys must be strings")
        return {k: _override_value(f"{key}.{k}", x) for k, x in v.items()}
    if isinstance(v, bool | str | int):
        return v
    if isinstance(v, float):
        if not math.isfinite(v):
            raise SpecError(f"overrides[{key!r}]", v, "must be a finite number")
        return v
    raise SpecError(f"overrides[{key!r}]", v, "must be a number, a bool, a string, or a list or table of them")


def _overrides(raw: object) -> tuple[tuple[str, object], ...]:
    if raw is None:
        return ()
    if isinstance(raw, Mapping):
        items = list(raw.items())
    elif isinstance(raw, list | tuple) and all(isinstance(p, list | tuple) and len(p) == 2 for p in raw):
        items = [tuple(p) for p in raw]
    else:
        raise SpecError("overrides", raw, "must map dotted scenario keys to values")
    out = {}
    for key, value in items:
        if not isinstance(key, str) or not key or any(not part or part != part.strip() for part in key.split(".")):
            raise SpecError("overrides", key, "a key must be a dotted scenario key such as 'mocap.sigma_xy'")
        if key in out:
            raise SpecError("overrides", key, "a key is given twice")
        out[key] = _override_value(key, value)
    return tuple(sorted(out.items()))


@dataclass(frozen=True)
class RunSpec:
    """One co-simulated walk, every setting checked when it is made.

    - `scenario`: a shipped name (`models/scenarios/NAME.toml`) or a file
      path (with a `/` or ending in `.toml`);
    - `mode`: a `Mode` or its word; `plant`: a `Plant` or its word;
    - `seed`: the seed of every noise source of the run (non-negative);
    - `plant_dt`: the plant's time step, s, from 0.1 ms to the 5 ms control
      period, which it must divide;
    - `validator`: the corrected mode's step validator, or None for the
      scenario's;
    - `overrides`: dotted scenario keys and their values, as a mapping
      (`{"mocap.sigma_xy": 0.01}`); kept sorted, as pairs;
    - `robot`: a shipped robot (`models/<robot>/robot.toml`), or None for
      the one the scenario names (HRP-2 if it names none).
    """

    scenario: str | Path
    mode: Mode = Mode.OPEN_LOOP
    plant: Plant = Plant.SCENARIO
    seed: int = 0
    plant_dt: float = _core.CONTROL_PERIOD
    validator: Validator | None = None
    overrides: tuple[tuple[str, object], ...] = field(default=())
    robot: str | None = None

    def __post_init__(self):
        set_ = object.__setattr__
        if not isinstance(self.scenario, str | Path) or not str(self.scenario).strip():
            raise SpecError("scenario", self.scenario, "must name a shipped scenario or a scenario file")
        set_(self, "mode", _word("mode", Mode, self.mode))
        set_(self, "plant", _word("plant", Plant, self.plant))
        if self.validator is not None:
            set_(self, "validator", _word("validator", Validator, self.validator))
            if self.mode is not Mode.CORRECTED:
                reason = f"applies to the corrected mode only, not {self.mode}"
                raise SpecError("validator", self.validator.value, reason)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or not 0 <= self.seed <= MAX_SEED:
            raise SpecError("seed", self.seed, f"must be an integer from 0 to {MAX_SEED}")
        set_(self, "plant_dt", check_plant_dt(self.plant_dt))
        set_(self, "overrides", _overrides(self.overrides))
        if self.robot is not None:
            from harness import robots

            if self.robot not in robots.names():
                raise SpecError("robot", self.robot, f"must be a shipped robot: {', '.join(robots.names())}")

    def __hash__(self) -> int:
        # The overrides may hold lists and tables, which do not hash.
        fields = (str(self.scenario), self.mode, self.plant, self.seed, self.plant_dt, self.validator, self.key)
        return hash((*fields, self.robot))

    @property
    def key(self) -> str:
        """The overrides as one string, equal for equal overrides."""
        return json.dumps(self.overrides, sort_keys=True)

    @property
    def settings(self) -> dict[str, object]:
        """The overrides as the scenario takes them, the validator included."""
        out = dict(self.overrides)
        if self.validator is not None:
            out["controller.correction.validator"] = self.validator.value
        return out

    def label(self) -> str:
        """`scenario mode seed N` (and the robot, when named), for progress bars and messages."""
        robot = f" on {self.robot}" if self.robot else ""
        return f"{Path(str(self.scenario)).stem}{robot} {self.mode} seed {self.seed}"


def check_plant_dt(dt: object, control_dt: float = _core.CONTROL_PERIOD) -> float:
    """`dt` as a plant step: finite, in [MIN_PLANT_DT, control_dt], dividing control_dt."""
    if isinstance(dt, bool) or not isinstance(dt, int | float) or not math.isfinite(dt):
        raise SpecError("plant_dt", dt, "must be a finite number of seconds")
    if not MIN_PLANT_DT <= dt <= control_dt:
        raise SpecError("plant_dt", dt, f"must be in [{MIN_PLANT_DT}, {control_dt}] s (the control period)")
    if abs(round(control_dt / dt) * dt - control_dt) > 1e-12:
        raise SpecError("plant_dt", dt, f"must divide the {control_dt * 1000:g} ms control period")
    return float(dt)
