"""Sensor models: the only way the controller learns about the robot.

The robot's own sensors, at the frames its robot file names (HRP-2's
figures in models/hrp2/README.md):

- a six-axis force/torque sensor in each ankle (HRP-2's 0.085 m below the
  ankle joint). It reads the wrench the sole transmits to the
  ankle, in its own frame. The model takes the plant's contact forces on the
  sole (the pad under the bush), and ignores the weight and inertia of what
  hangs below the sensor (about 0.4 kg in the plant).
- an IMU (HRP-2's in the chest, JVRC-1's on the pelvis): a gyro and an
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

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from harness._core import SensorModels, SensorReadings

if TYPE_CHECKING:
    from harness._core import PlantSample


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


#: Noise samples drawn at a time from each stream: the same values, in the
#: same order, as one draw per reading.
NOISE_BATCH = 256


class RobotSensors:
    """The ankle sensors, the IMU and the encoders, read once per control
    period in one Rust call (`SensorModels`): force/torque (12: right force,
    moment, left force, moment, each in its sensor frame), IMU (6: ω then
    specific force, in the IMU frame) and the encoders (actuator order).
    The force/torque sensors and the IMU each draw their per-run bias and
    their noise from their own seeded stream; `offsets` and `gains` are the
    plant's calibration errors, which the encoders do not know."""

    def __init__(
        self,
        seed: int,
        period: float,
        offsets: np.ndarray | None = None,
        gains: np.ndarray | None = None,
        ft: ForceTorqueNoise = ForceTorqueNoise(),
        imu: ImuNoise = ImuNoise(),
        encoder_step: float = ENCODER_STEP,
    ):
        self._ft_rng = np.random.default_rng([seed, 1])
        self._imu_rng = np.random.default_rng([seed, 2])
        per_axis = lambda f, m: np.tile(np.r_[np.full(3, f), np.full(3, m)], 2)  # noqa: E731
        self.ft_bias = self._ft_rng.standard_normal(12) * per_axis(ft.force_bias, ft.moment_bias)
        b = self._imu_rng.standard_normal(6)
        self.imu_bias = np.r_[b[:3] * imu.gyro_bias, b[3:] * imu.accel_bias]
        imu_white = np.r_[np.full(3, imu.gyro), np.full(3, imu.accel)]
        self._models = SensorModels(
            period, self.ft_bias, per_axis(ft.force, ft.moment), self.imu_bias, imu_white, offsets, gains, encoder_step
        )
        self._next = NOISE_BATCH

    def read(self, wrenches: np.ndarray, imu: tuple, joints: np.ndarray) -> SensorReadings:
        """From the true (2, 6) ankle wrenches, the IMU frame's rotation
        (3, 3), angular and linear velocity (world), and the joints' true
        angles. The IMU's readings are the means over the period (a
        delta-angle and delta-velocity IMU): an instantaneous sample would
        alias the chest's vibration on a fine plant step into the attitude."""
        n_ft, n_imu = self._noise()
        return self._models.read(wrenches, *imu, joints, n_ft, n_imu)

    def read_truth(self, truth: PlantSample) -> SensorReadings:
        """`read` of the plant's true state as the probe sampled it."""
        n_ft, n_imu = self._noise()
        return self._models.read_truth(truth, n_ft, n_imu)

    def _noise(self) -> tuple[np.ndarray, np.ndarray]:
        """This reading's standard normal samples, force/torque and IMU."""
        if self._next == NOISE_BATCH:
            self._ft_noise = self._ft_rng.standard_normal((NOISE_BATCH, 12))
            self._imu_noise = self._imu_rng.standard_normal((NOISE_BATCH, 6))
            self._next = 0
        k = self._next
        self._next += 1
        return self._ft_noise[k], self._imu_noise[k]
