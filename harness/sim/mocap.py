"""Simulated motion capture: the controller's estimate x̂ of the waist SE(2) pose.

Built from the plant's true waist pose with seeded faults, from a scenario's
`[mocap]` table (every key optional; the defaults are the realistic ones):

    [mocap]
    sigma_xy = 0.01          # m, Gaussian noise on x and y (1σ)
    sigma_yaw = 0.01         # rad, on the yaw
    dropout = 0.10           # probability that a sample is missing
    outlier_rate = 0.02      # probability that a sample is aberrant ...
    outlier_magnitude = 0.3  # ... off by this much (m in a random direction, and ±rad in yaw)
    latency = 0.02           # s between the pose and its estimate reaching the controller,
                             # a whole number of control periods (5 ms)
    blackout = [12.0, 14.0]  # no estimate at all over this window (s); absent by default
    enabled = true           # false: no estimates (open loop never uses them)
"""

from __future__ import annotations

import math
import random
from collections import deque
from dataclasses import dataclass

import numpy as np

from harness.config import ScenarioConfigError, number, only, table


@dataclass(frozen=True)
class MocapConfig:
    sigma_xy: float = 0.01
    sigma_yaw: float = 0.01
    dropout: float = 0.10
    outlier_rate: float = 0.02
    outlier_magnitude: float = 0.3
    latency: float = 0.02
    blackout: tuple[float, float] | None = None
    enabled: bool = True


def parse_mocap(raw: dict, control_dt: float) -> MocapConfig:
    """The `[mocap]` table; the latency must be whole control periods,
    since estimates reach the controller once per tick."""
    t = table("mocap", raw)
    fields = list(MocapConfig.__dataclass_fields__)
    only("mocap", t, fields)
    kw = {}
    for k in ("sigma_xy", "sigma_yaw", "outlier_magnitude"):
        if k in t:
            kw[k] = number(f"mocap.{k}", t[k], 0.0, 5.0)
    for k in ("dropout", "outlier_rate"):
        if k in t:
            kw[k] = number(f"mocap.{k}", t[k], 0.0, 1.0)
    if "latency" in t:
        kw["latency"] = number("mocap.latency", t["latency"], 0.0, 1.0)
        ticks = kw["latency"] / control_dt
        if abs(ticks - round(ticks)) > 1e-6:
            raise ScenarioConfigError(f"mocap.latency = {t['latency']} s is not a whole number of {control_dt} s control periods")
    if "blackout" in t:
        b = t["blackout"]
        if not (isinstance(b, list) and len(b) == 2):
            raise ScenarioConfigError(f"mocap.blackout = {b!r} must be [start, end] in seconds")
        t0, t1 = (number(f"mocap.blackout[{i}]", x, 0.0) for i, x in enumerate(b))
        if t1 <= t0:
            raise ScenarioConfigError(f"mocap.blackout = {b!r}: the end must come after the start")
        kw["blackout"] = (t0, t1)
    if "enabled" in t:
        if not isinstance(t["enabled"], bool):
            raise ScenarioConfigError(f"mocap.enabled = {t['enabled']!r} must be true or false")
        kw["enabled"] = t["enabled"]
    return MocapConfig(**kw)


class MotionCapture:
    """One estimate per control tick, or None.

    `observe(t, pose)` takes the true waist pose at tick time t; the estimate
    returned is of the pose `latency` earlier, with its measurement time.
    """

    def __init__(self, config: MocapConfig, seed: int, dt: float):
        self.c = config
        # Python's generator: a handful of scalars per tick cost ~1 µs here,
        # numpy's ~40 µs.
        self.rng = random.Random(f"mocap-{seed}")
        self.delay = int(round(config.latency / dt))
        self.history = deque(maxlen=self.delay + 1)

    def observe(self, t: float, pose: np.ndarray):
        c = self.c
        self.history.append((t, (float(pose[0]), float(pose[1]), float(pose[2]))))
        # Draw every random number every tick, so one fault's setting does
        # not shift the others' sequences between runs.
        r = self.rng
        u_drop, u_out = r.random(), r.random()
        nx, ny, nyaw = r.gauss(0.0, 1.0), r.gauss(0.0, 1.0), r.gauss(0.0, 1.0)
        direction, sign = r.random() * 2 * math.pi, (1.0 if r.random() < 0.5 else -1.0)
        if not c.enabled or len(self.history) <= self.delay:
            return None
        t_meas, true = self.history[0]
        if c.blackout is not None and c.blackout[0] <= t_meas < c.blackout[1]:
            return None
        if u_drop < c.dropout:
            return None
        x, y, yaw = true[0] + nx * c.sigma_xy, true[1] + ny * c.sigma_xy, true[2] + nyaw * c.sigma_yaw
        if u_out < c.outlier_rate:
            m = c.outlier_magnitude
            x, y, yaw = x + m * math.cos(direction), y + m * math.sin(direction), yaw + sign * m
        return (t_meas, x, y, math.remainder(yaw, 2 * math.pi))
