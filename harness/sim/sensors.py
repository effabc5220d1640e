"""Sensor models: the only way the controller learns about the robot.

HRP-2's own sensors (frames in the URDF, figures in models/hrp2/README.md):

- a six-axis force/torque sensor in each ankle, 0.085 m below the ankle
  joint (`*_FORCE_SENSOR`). It reads the wrench the sole transmits to the
  ankle, in its own frame. The model takes the plant's contact forces on the
  sole (the pad under the bush), and ignores the weight and inertia of what
  hangs below the sensor (about 0.4 kg in the plant).
- an IMU in the chest (`CHEST_IMU`, in CHEST_LINK1): a gyro and an
  accelerometer. The accelerometer reads the specific force R^T (a − g); a
  is the frame's acceleration over the last control period, from the
  plant's velocities.
- joint encoders: the angle each servo believes its joint is at. With the
  plant's calibration errors (a zero offset, a transmission scale error)
  that is not the joint's true angle, and the controller is not told.

No noise figures of HRP-2's own sensors are published: the defaults below
are estimates from typical parts, each marked in models/hrp2/README.md.
Every model draws its noise and its per-run bias from its own seeded stream.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from harness._core import GRAVITY


@dataclass(frozen=True)
class ForceTorqueNoise:
    #: white noise per reading (1σ): N, N·m. Estimate: 6-axis strain-gauge
    #: sensors of this size resolve about 0.5–2 N and 0.05–0.2 N·m.
    force: float = 2.0
    moment: float = 0.2
    #: residual offset after the sensor is zeroed, drawn per run (1σ).
    force_bias: float = 1.0
    moment_bias: float = 0.1


@dataclass(frozen=True)
class ImuNoise:
    #: gyro white noise per 5 ms reading, rad/s (1σ). Estimate: a MEMS-class
    #: gyro, 0.01 °/s/√Hz.
    gyro: float = 0.002
    #: what is left of the gyro's bias when the run starts, rad/s (1σ). A
    #: robot's gyro is zeroed while the robot is held still before it is
    #: run; what remains is the bias's drift within the run, about 10 °/h
    #: for a tactical-grade MEMS gyro (estimate). The turn-on bias itself
    #: (about 0.1 °/s, 0.002 rad/s) cannot be left to the controller's own
    #: standing average: the stabilizer acts on the attitude from the first
    #: tick, turns an integrated bias into a real rotation of the robot,
    #: and the gyro then reads about zero. Measured on `paper` with the bush,
    #: nominal plant, seeds 4 and 5 at 0.002 rad/s: a fall at 18 s and a
    #: 9 cm footstep error; at 5e-5 rad/s seeds 0–6 all walk, ending within
    #: 1 cm.
    gyro_bias: float = 5e-5
    #: accelerometer white noise per reading and per-run bias, m/s² (1σ).
    accel: float = 0.02
    accel_bias: float = 0.02


#: Encoder resolution, rad. Estimate: motor-side incremental encoders
#: behind a 1:100 (or more) harmonic drive resolve far below this.
ENCODER_STEP = 1e-5


class ForceTorqueSensors:
    """Both ankles' sensors: a (12,) reading, right force, right moment,
    left force, left moment, each in its sensor frame."""

    def __init__(self, seed: int, noise: ForceTorqueNoise = ForceTorqueNoise()):
        self.rng = np.random.default_rng([seed, 1])
        per_axis = lambda f, m: np.tile(np.r_[np.full(3, f), np.full(3, m)], 2)  # noqa: E731
        self.white = per_axis(noise.force, noise.moment)
        self.bias = self.rng.standard_normal(12) * per_axis(noise.force_bias, noise.moment_bias)

    def read(self, wrenches: np.ndarray) -> np.ndarray:
        """From the true (2, 6) wrenches (force, moment) in the sensor frames."""
        return wrenches.reshape(12) + self.bias + self.white * self.rng.standard_normal(12)


class Imu:
    """Gyro and accelerometer, (6,): ω then specific force, in the IMU frame."""

    def __init__(self, seed: int, period: float, noise: ImuNoise = ImuNoise()):
        self.rng = np.random.default_rng([seed, 2])
        self.period = period
        b = self.rng.standard_normal(6)
        self.bias = np.r_[b[:3] * noise.gyro_bias, b[3:] * noise.accel_bias]
        self.white = np.r_[np.full(3, noise.gyro), np.full(3, noise.accel)]
        self._last_v: np.ndarray | None = None
        self._last_r = np.eye(3)

    def read(self, rotation: np.ndarray, omega_world: np.ndarray, v_world: np.ndarray) -> np.ndarray:
        """From the frame's true orientation (3, 3), angular and linear
        velocity (world); called once per control period. Both readings are
        the means over the period (a delta-angle and delta-velocity IMU):
        an instantaneous sample would alias the chest's vibration on a fine
        plant step into the attitude."""
        if self._last_v is None:
            a, gyro = np.zeros(3), rotation.T @ omega_world
        else:
            a = (v_world - self._last_v) / self.period
            gyro = _rotation_vector(self._last_r.T @ rotation) / self.period
        self._last_v, self._last_r = v_world.copy(), rotation.copy()
        specific = a + _UP_G
        true = np.concatenate((gyro, rotation.T @ specific))
        return true + self.bias + self.white * self.rng.standard_normal(6)


_UP_G = np.array([0.0, 0.0, GRAVITY])


def _rotation_vector(r: np.ndarray) -> np.ndarray:
    """The axis-angle vector of a rotation matrix (angles well below π)."""
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2.0
    s = math.sqrt(w.dot(w))  # np.linalg.norm's own sum, without its wrapper's cost
    angle = math.atan2(s, (r[0, 0] + r[1, 1] + r[2, 2] - 1.0) / 2.0)
    return w * (angle / s) if s > 1e-12 else w


class Encoders:
    """Joint angles as the servos' encoders read them, in actuator order."""

    def __init__(self, offsets: np.ndarray | None, gains: np.ndarray | None, step: float = ENCODER_STEP):
        self.offsets = offsets
        self.gains = gains
        self.step = step

    def read(self, angles: np.ndarray) -> np.ndarray:
        q = angles - self.offsets if self.offsets is not None else angles.copy()
        if self.gains is not None:
            q /= self.gains
        return np.round(q / self.step) * self.step
