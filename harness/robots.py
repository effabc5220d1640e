"""The robots a run can walk: each a folder of `models/` with its robot file
(`models/<robot>/robot.toml`, read by the Rust core), from which every
joint, link and figure of the robot comes."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from harness import MODELS_DIR
from harness._core import Model, Robot, scenario_robot

#: The robot a scenario walks when neither it nor the caller names one.
DEFAULT_ROBOT = "hrp2"


def names() -> list[str]:
    """The shipped robots: the folders of `models/` that hold a robot file."""
    return sorted(p.parent.name for p in MODELS_DIR.glob("*/robot.toml"))


def robot_file(name: str) -> Path:
    """`models/<name>/robot.toml`; a ValueError naming the robots otherwise."""
    if name not in names():
        raise ValueError(f"unknown robot {name!r} (shipped: {', '.join(names())})")
    return MODELS_DIR / name / "robot.toml"


@cache
def load(name: str) -> Model:
    """The robot's model, its robot file's roles resolved (loaded once per process)."""
    return Model(str(robot_file(name)))


def leg_joints(robot: Robot) -> tuple[str, ...]:
    """The twelve leg joints, the right leg then the left, each hip to ankle."""
    return tuple(j for leg in robot.leg_joints for j in leg)


def of_scenario(path: Path, robot: str | None = None) -> str:
    """The robot that walks the scenario at `path`: `robot` if given, else the
    one the file names, else `DEFAULT_ROBOT`; checked against the shipped ones."""
    chosen = robot or scenario_robot(str(path)) or DEFAULT_ROBOT
    if chosen not in names():
        where = "" if robot else f" (named by {path})"
        raise ValueError(f"unknown robot {chosen!r}{where}; shipped: {', '.join(names())}")
    return chosen
