"""Sensor models: the only way the controller learns about the robot.

The ankle force sensors report each sole's normal force. HRP-2 carries a
six-axis force/torque sensor in each ankle (hrp2-data.md §4: 0.085 m below the ankle); the foot force
control uses the normal component. The model takes the true contact force
on each foot (the foot's own weight, about 1.6 kg, is below the sensor in
the real robot and ignored here) and adds seeded Gaussian noise.
"""

from __future__ import annotations

import numpy as np

#: Noise of a normal-force reading, N (1σ).
FORCE_NOISE_N = 2.0


class AnkleForceSensors:
    def __init__(self, seed: int, noise_n: float = FORCE_NOISE_N):
        self.rng = np.random.default_rng([seed, 0xF0CE])
        self.noise = noise_n

    def read(self, foot_forces: np.ndarray) -> tuple[float, float]:
        """(right, left) normal forces, N, from the true (2, 3) foot forces."""
        n = foot_forces[:, 2] + self.rng.normal(0.0, self.noise, 2) if self.noise > 0 else foot_forces[:, 2]
        return float(n[0]), float(n[1])
