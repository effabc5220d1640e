"""Sensor models: the only way the controller learns about the robot.

The ankle force sensors report each sole's normal force. HRP-2 carries a
six-axis force/torque sensor in each ankle (0.085 m below the ankle, models/hrp2/README.md); the foot force
control uses the normal component. The model takes the true contact force
on each foot (the foot's own weight, about 1.6 kg, is below the sensor in
the real robot and ignored here) and adds seeded Gaussian noise.
"""

from __future__ import annotations

import random

import numpy as np

#: Noise of a normal-force reading, N (1σ).
FORCE_NOISE_N = 2.0


class AnkleForceSensors:
    def __init__(self, seed: int, noise_n: float = FORCE_NOISE_N):
        self.rng = random.Random(f"ankle-force-{seed}")
        self.noise = noise_n

    def read(self, foot_forces: np.ndarray) -> tuple[float, float]:
        """(right, left) normal forces, N, from the true (2, 3) foot forces."""
        g = self.rng.gauss
        return float(foot_forces[0, 2]) + self.noise * g(0.0, 1.0), float(foot_forces[1, 2]) + self.noise * g(0.0, 1.0)
