"""Checks for the scenario table the harness reads itself ([plant]): each
bad key or value raises ScenarioConfigError naming it. The [controller]
and [mocap] tables are the Rust core's (serde), checked there."""

from __future__ import annotations

import math

#: The controller on rigid ankles (the rigid plant, or `rigid_ankles = true`):
#: foot force difference control alone, at the point contacts' gain. On
#: point contacts the CoP loop and the bush feedforward, which the defaults
#: switch on for HRP-2's bush, rock the robot off its feet.
RIGID_STABILIZER = {
    "controller.stabilizer.dcm.enabled": False,
    "controller.stabilizer.cop.enabled": False,
    "controller.stabilizer.feedforward.enabled": False,
    "controller.stabilizer.foot_force.gain": 3e-5,
}


class ScenarioConfigError(ValueError):
    """A scenario table the harness reads has a bad key or value."""


def number(where: str, v, lo=-math.inf, hi=math.inf, lo_open=False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ScenarioConfigError(f"{where} = {v!r} must be a finite number")
    if v < lo or v > hi or (lo_open and v == lo):
        raise ScenarioConfigError(f"{where} = {v} is out of range ({'(' if lo_open else '['}{lo}, {hi}])")
    return float(v)


def vector(where: str, v, n: int, **kw) -> tuple[float, ...]:
    if not isinstance(v, list) or len(v) != n:
        raise ScenarioConfigError(f"{where} = {v!r} must be a list of {n} numbers")
    return tuple(number(f"{where}[{i}]", x, **kw) for i, x in enumerate(v))


def table(where: str, v) -> dict:
    if not isinstance(v, dict):
        raise ScenarioConfigError(f"{where} must be a table, got {v!r}")
    return v


def only(where: str, t: dict, allowed) -> None:
    for k in t:
        if k not in allowed:
            raise ScenarioConfigError(f"unknown key {where}.{k} (allowed: {', '.join(allowed)})")
