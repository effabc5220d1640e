"""Simulated motion capture: the controller's estimate x̂ of the waist SE(2) pose.

Built from the plant's true waist pose, from a scenario's `[mocap]` table,
which the Rust core reads and checks (`_core.MocapSettings`; the controller
is told the same figures and sizes its correction's deadband from them).
Every key is optional; the defaults are the published figures below or,
where nothing is published, an estimate said to be one.

    [mocap]
    rate = 100.0               # Hz, the cameras' own clock ...
    synchronized = false       # ... free-running: its phase against the controller's
                               # clock is drawn per seed (true: frames at tick times)
    latency = 0.02             # s, nominal capture-to-controller delay: all the controller knows
    latency_jitter = 0.005     # s, the real delay is latency ± this (uniform)
    sigma_xy = 0.001           # m, white noise per frame on x and y (1σ)
    sigma_yaw = 0.003          # rad, on the yaw
    correlated_sigma_xy = 0.002   # m, first-order Gauss-Markov error (stationary 1σ) ...
    correlated_sigma_yaw = 0.003  # rad ...
    correlation_time = 1.0        # s, ... and its correlation time
    bias_xy = 0.003            # m, per-run marker-to-body offset drawn per seed (1σ per axis)
    bias_yaw = 0.005           # rad, its yaw (1σ)
    dropout = 0.10             # probability that a frame is missing
    outlier_rate = 0.02        # probability that a frame is aberrant ...
    outlier_magnitude = 0.3    # ... off by this much (m in a random direction, and ±rad in yaw)
    blackout = [12.0, 14.0]    # no frame at all over this window (s); absent by default
    enabled = true             # false: no estimates (open loop never uses them)

Where the figures come from:
- white noise: Vicon's dynamic error stays below 2 mm (Merriaux et al., "A
  Study of Vicon System Positioning Performance", Sensors 17(7):1591, 2017);
  1 mm per frame. The yaw of a rigid body whose markers sit about 0.15 m from
  its centre, with 1 mm per marker, is about 0.003 rad (an estimate).
- correlated error: optical motion capture noise is not one white variance;
  several noise types coexist, camera calibration first among them
  (Skurowski & Pawlyta, "On the Noise Complexity in an Optical Motion Capture
  Facility", Sensors 19(20):4435, 2019). 2 mm and 0.003 rad with a 1 s
  correlation time are estimates: the calibration error changes as the body
  crosses the volume, about 0.2 m per second of walking.
- bias: the markers' rigid body is registered to the waist by hand once per
  session, which leaves an offset larger than the camera noise, millimetres
  to a centimetre and about 0.01 rad (an estimate: 3 mm per axis and
  0.005 rad at 1σ put 95 % of the seeds within 7 mm and 0.01 rad). It is
  in the waist frame, so it turns with the robot, and no filter can remove
  it: the corrected walk follows it.
- rate and latency: Qualisys measured 6–7 ms from capture to output with ten
  cameras at 200 Hz (ETH Zurich test, published by Qualisys). 100 Hz, and
  20 ms ± 5 ms to the robot's controller through its middleware, are
  estimates. The controller stamps each frame with its arrival tick minus
  the nominal latency, so the jitter and the tick's quantisation are errors
  of the timestamp it aligns with its own past waist.
- dropouts, outliers and blackouts are stress faults, not published figures.

The white-noise model of earlier versions is `rate = 200, synchronized =
true, latency_jitter = 0` with no correlated error and no bias.
"""

from __future__ import annotations

import math
import random
from collections import deque

import numpy as np

from harness._core import MocapSettings


class MotionCapture:
    """Frames on the cameras' clock, delivered to the controller's ticks.

    `observe(t, pose)` takes the true waist pose at tick time t and returns
    the newest frame that has arrived since the last tick, as (stamp, x, y,
    yaw) with stamp = t − nominal latency, or None.
    """

    def __init__(self, config: MocapSettings, seed: int, dt: float):
        self.c = config
        # One Python generator per error source, so that one source's
        # setting does not shift another's sequence between runs (a handful
        # of scalars per frame cost ~1 µs here, numpy's ~40 µs).
        self.noise = random.Random(f"mocap-noise-{seed}")
        self.faults = random.Random(f"mocap-faults-{seed}")
        self.clock = random.Random(f"mocap-clock-{seed}")
        fixed = random.Random(f"mocap-bias-{seed}")
        self.bias = (
            fixed.gauss(0.0, 1.0) * config.bias_xy,
            fixed.gauss(0.0, 1.0) * config.bias_xy,
            fixed.gauss(0.0, 1.0) * config.bias_yaw,
        )
        self.period = 1.0 / config.rate
        phase = 0.0 if config.synchronized else self.clock.random() * self.period
        self.frame = 0
        self.t_first = phase
        # The Gauss-Markov state starts from its stationary distribution.
        self.drift = [
            self.noise.gauss(0.0, 1.0) * s
            for s in (config.correlated_sigma_xy, config.correlated_sigma_xy, config.correlated_sigma_yaw)
        ]
        self.decay = math.exp(-self.period / config.correlation_time)
        self.history: deque[tuple[float, float, float, float]] = deque(
            maxlen=int(math.ceil((2 * config.latency + 2 * self.period) / dt)) + 4
        )
        self.in_flight: list[tuple[float, float, tuple[float, float, float]]] = []
        # Frames carry their sequence number: one overtaken in transit by a
        # newer one is stale when it lands and is dropped.
        self.last_delivered = -math.inf

    def _pose_at(self, tc: float) -> tuple[float, float, float]:
        """The true waist at capture time tc, linear between ticks."""
        h = self.history
        for k in range(len(h) - 1, 0, -1):
            t0 = h[k - 1][0]
            if t0 <= tc + 1e-12:
                (t0, x0, y0, a0), (t1, x1, y1, a1) = h[k - 1], h[k]
                s = 0.0 if t1 <= t0 else min(max((tc - t0) / (t1 - t0), 0.0), 1.0)
                return x0 + s * (x1 - x0), y0 + s * (y1 - y0), a0 + s * math.remainder(a1 - a0, 2 * math.pi)
        return h[0][1], h[0][2], h[0][3]

    def _capture(self, tc: float) -> None:
        c = self.c
        # Every random number of a frame is drawn for every frame, used or not.
        nx, ny, nyaw = (self.noise.gauss(0.0, 1.0) for _ in range(3))
        gm = [self.noise.gauss(0.0, 1.0) for _ in range(3)]
        u_drop, u_out = self.faults.random(), self.faults.random()
        direction, sign = self.faults.random() * 2 * math.pi, (1.0 if self.faults.random() < 0.5 else -1.0)
        jitter = (2.0 * self.clock.random() - 1.0) * c.latency_jitter
        kick = math.sqrt(1.0 - self.decay * self.decay)
        sig = (c.correlated_sigma_xy, c.correlated_sigma_xy, c.correlated_sigma_yaw)
        self.drift = [self.decay * d + kick * s * n for d, s, n in zip(self.drift, sig, gm)]
        if not c.enabled or (c.blackout is not None and c.blackout[0] <= tc < c.blackout[1]) or u_drop < c.dropout:
            return
        x, y, yaw = self._pose_at(tc)
        bx, by, byaw = self.bias
        ca, sa = math.cos(yaw), math.sin(yaw)
        x += ca * bx - sa * by + self.drift[0] + nx * c.sigma_xy
        y += sa * bx + ca * by + self.drift[1] + ny * c.sigma_xy
        yaw += byaw + self.drift[2] + nyaw * c.sigma_yaw
        if u_out < c.outlier_rate:
            m = c.outlier_magnitude
            x, y, yaw = x + m * math.cos(direction), y + m * math.sin(direction), yaw + sign * m
        self.in_flight.append((tc + c.latency + jitter, tc, (x, y, math.remainder(yaw, 2 * math.pi))))

    def observe(self, t: float, pose: np.ndarray):
        self.history.append((t, float(pose[0]), float(pose[1]), float(pose[2])))
        while self.t_first + self.frame * self.period <= t + 1e-9:
            self._capture(self.t_first + self.frame * self.period)
            self.frame += 1
        arrived = [f for f in self.in_flight if f[0] <= t + 1e-9 and f[1] > self.last_delivered]
        self.in_flight = [f for f in self.in_flight if f[0] > t + 1e-9]
        if not arrived:
            return None
        _, self.last_delivered, (x, y, yaw) = max(arrived, key=lambda f: f[1])
        return (t - self.c.latency, x, y, yaw)
