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

from harness._core import MocapDelivery, MocapFrame, MocapSettings

#: Frames whose errors are drawn at a time: the same values, in the same
#: order, as one frame's at a time, without a Python call per draw in the loop.
FRAME_BATCH = 256


class MotionCapture:
    """Frames on the cameras' clock, delivered to the controller's ticks.

    `observe(t, waist)` takes the true waist at tick time t (a probe's
    `PlantSample`, or its (x, y, yaw)) and returns the newest frame that
    has arrived since the last tick (`MocapFrame`: stamp t − nominal
    latency, x, y, yaw), or None. The frames' errors are drawn here, from
    seeded streams; their delivery (`MocapDelivery`) is the core's.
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
        self.t_first = 0.0 if config.synchronized else self.clock.random() * self.period
        # The Gauss-Markov state starts from its stationary distribution.
        self.correlated = (config.correlated_sigma_xy, config.correlated_sigma_xy, config.correlated_sigma_yaw)
        self.drift = [self.noise.gauss(0.0, 1.0) * s for s in self.correlated]
        self.decay = math.exp(-self.period / config.correlation_time)
        self.kick = math.sqrt(1.0 - self.decay * self.decay)
        self.delivery = MocapDelivery(
            self.t_first,
            self.period,
            config.latency,
            self.bias,
            int(math.ceil((2 * config.latency + 2 * self.period) / dt)) + 4,
        )
        # At most this many frames are taken in one tick.
        self.per_tick = int(math.ceil(dt / self.period)) + 1
        self.drawn = 0

    def _draw(self) -> None:
        """The next `FRAME_BATCH` frames' errors, which do not depend on the
        pose: the Gauss-Markov drift, the white noise, whether the frame is
        lost, its outlier offset and its arrival time. Every random number
        of a frame is drawn for every frame, used or not, in this order."""
        c, gauss, fault, clock = self.c, self.noise.gauss, self.faults.random, self.clock.random
        decay, kick, blackout, m = self.decay, self.kick, c.blackout, c.outlier_magnitude
        sigma = (c.sigma_xy, c.sigma_xy, c.sigma_yaw)
        enabled, dropout, rate, latency, jitter_range = (
            c.enabled,
            c.dropout,
            c.outlier_rate,
            c.latency,
            c.latency_jitter,
        )
        lost, drift, white, outlier, has_outlier, arrival = [], [], [], [], [], []
        for frame in range(self.drawn, self.drawn + FRAME_BATCH):
            tc = self.t_first + frame * self.period
            n = (gauss(0.0, 1.0), gauss(0.0, 1.0), gauss(0.0, 1.0))
            gm = (gauss(0.0, 1.0), gauss(0.0, 1.0), gauss(0.0, 1.0))
            u_drop, u_out = fault(), fault()
            direction, sign = fault() * 2 * math.pi, (1.0 if fault() < 0.5 else -1.0)
            jitter = (2.0 * clock() - 1.0) * jitter_range
            self.drift = [decay * d + kick * s * g for d, s, g in zip(self.drift, self.correlated, gm)]
            lost.append(not enabled or (blackout is not None and blackout[0] <= tc < blackout[1]) or u_drop < dropout)
            drift.append(self.drift)
            white.append([w * s for w, s in zip(n, sigma)])
            has_outlier.append(u_out < rate)
            outlier.append([m * math.cos(direction), m * math.sin(direction), sign * m])
            arrival.append(tc + latency + jitter)
        self.delivery.queue(lost, drift, white, outlier, has_outlier, arrival)
        self.drawn += FRAME_BATCH

    def observe(self, t: float, waist) -> MocapFrame | None:
        if self.delivery.queued < self.per_tick:
            self._draw()
        return self.delivery.observe(t, waist)
