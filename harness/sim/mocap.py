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

#: Frames whose errors are drawn at a time: the same values, in the same
#: order, as one frame's at a time, without a Python call per draw in the loop.
FRAME_BATCH = 256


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
        self.kick = math.sqrt(1.0 - self.decay * self.decay)
        # Read once: each is a call into the settings' Rust object.
        self.correlated = (config.correlated_sigma_xy, config.correlated_sigma_xy, config.correlated_sigma_yaw)
        self.latency, self.latency_jitter, self.dropout = config.latency, config.latency_jitter, config.dropout
        self.enabled, self.blackout = config.enabled, config.blackout
        self.history: deque[tuple[float, float, float, float]] = deque(
            maxlen=int(math.ceil((2 * config.latency + 2 * self.period) / dt)) + 4
        )
        self.in_flight: list[tuple[float, float, tuple[float, float, float]]] = []
        # Frames carry their sequence number: one overtaken in transit by a
        # newer one is stale when it lands and is dropped.
        self.last_delivered = -math.inf
        # The frames' errors, drawn ahead in batches (`_draw`), from frame `errors_from` on.
        self.errors: list = []
        self.errors_from = 0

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

    def _draw(self) -> None:
        """The next `FRAME_BATCH` frames' errors, which do not depend on the
        pose: the Gauss-Markov drift, the white noise, whether the frame is
        lost, its outlier offset and its arrival time. Every random number
        of a frame is drawn for every frame, used or not, in this order."""
        c, gauss, fault, clock = self.c, self.noise.gauss, self.faults.random, self.clock.random
        decay, kick, blackout = self.decay, self.kick, self.blackout
        sigma_xy, sigma_yaw, m = c.sigma_xy, c.sigma_yaw, c.outlier_magnitude
        start = len(self.errors) and self.errors_from + len(self.errors)
        self.errors, self.errors_from = [], start
        for frame in range(start, start + FRAME_BATCH):
            tc = self.t_first + frame * self.period
            nx, ny, nyaw = gauss(0.0, 1.0), gauss(0.0, 1.0), gauss(0.0, 1.0)
            gm = (gauss(0.0, 1.0), gauss(0.0, 1.0), gauss(0.0, 1.0))
            u_drop, u_out = fault(), fault()
            direction, sign = fault() * 2 * math.pi, (1.0 if fault() < 0.5 else -1.0)
            jitter = (2.0 * clock() - 1.0) * self.latency_jitter
            self.drift = d = [decay * d + kick * s * n for d, s, n in zip(self.drift, self.correlated, gm)]
            lost = (
                not self.enabled or (blackout is not None and blackout[0] <= tc < blackout[1]) or u_drop < self.dropout
            )
            if lost:
                self.errors.append(None)
                continue
            outlier = (m * math.cos(direction), m * math.sin(direction), sign * m) if u_out < c.outlier_rate else None
            white = (nx * sigma_xy, ny * sigma_xy, nyaw * sigma_yaw)
            self.errors.append((d, white, outlier, tc + self.latency + jitter))

    def _capture(self, tc: float) -> None:
        k = self.frame - self.errors_from
        if k >= len(self.errors):
            self._draw()
            k = 0
        e = self.errors[k]
        if e is None:
            return
        (d0, d1, d2), (wx, wy, wyaw), outlier, arrival = e
        x, y, yaw = self._pose_at(tc)
        bx, by, byaw = self.bias
        ca, sa = math.cos(yaw), math.sin(yaw)
        x += ca * bx - sa * by + d0 + wx
        y += sa * bx + ca * by + d1 + wy
        yaw += byaw + d2 + wyaw
        if outlier is not None:
            x, y, yaw = x + outlier[0], y + outlier[1], yaw + outlier[2]
        self.in_flight.append((arrival, tc, (x, y, math.remainder(yaw, 2 * math.pi))))

    def observe(self, t: float, pose: np.ndarray):
        x, y, yaw = pose.tolist()
        self.history.append((t, x, y, yaw))
        due = t + 1e-9
        while self.t_first + self.frame * self.period <= due:
            self._capture(self.t_first + self.frame * self.period)
            self.frame += 1
        # Most ticks nothing lands: a frame is in flight for the latency.
        if not self.in_flight or min(f[0] for f in self.in_flight) > due:
            return None
        arrived = [f for f in self.in_flight if f[0] <= due and f[1] > self.last_delivered]
        self.in_flight = [f for f in self.in_flight if f[0] > due]
        if not arrived:
            return None
        _, self.last_delivered, (x, y, yaw) = max(arrived, key=lambda f: f[1])
        return (t - self.latency, x, y, yaw)
