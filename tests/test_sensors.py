"""The sensor models' readings against the truth they are made from (noise off)."""

from __future__ import annotations

import math

import numpy as np

from harness._core import GRAVITY
from harness.sim.sensors import Encoders, ForceTorqueNoise, ForceTorqueSensors, Imu, ImuNoise


def rot(axis, angle):
    """Rotation matrix about a unit axis (Rodrigues)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def test_the_imu_reads_the_mean_rates_of_its_period():
    imu = Imu(0, 0.005, ImuNoise(0.0, 0.0, 0.0, 0.0))
    tilt = rot([1.0, 0.0, 0.0], 0.1)
    imu.read(tilt, np.zeros(3), np.zeros(3))
    # 2 rad/s about the body's own z for one period, and 1 m/s² along world x.
    w_body = np.array([0.0, 0.0, 2.0])
    after = tilt @ rot(w_body, 2.0 * 0.005)
    out = imu.read(after, after @ w_body * 0.3, np.array([0.005, 0.0, 0.0]))
    np.testing.assert_allclose(out[:3], w_body, atol=1e-9)  # the delta angle, not the sample passed in
    np.testing.assert_allclose(out[3:], after.T @ np.array([1.0, 0.0, GRAVITY]), atol=1e-9)


def test_the_imu_noise_and_bias_are_seeded_and_sized():
    a, b = Imu(3, 0.005), Imu(3, 0.005)
    np.testing.assert_array_equal(a.bias, b.bias)
    readings = np.array([a.read(np.eye(3), np.zeros(3), np.zeros(3)) - a.bias for _ in range(4000)])
    sd = readings.std(axis=0)
    assert np.allclose(sd[:3], ImuNoise().gyro, rtol=0.1) and np.allclose(sd[3:], ImuNoise().accel, rtol=0.1)
    assert not np.array_equal(Imu(4, 0.005).bias, a.bias)


def test_encoders_read_what_the_servo_believes_not_the_joint():
    offsets, gains = np.array([0.01, -0.02]), np.array([0.9, 1.0])
    target = np.array([0.3, -0.4])
    true = target * gains + offsets  # where the plant's calibration errors put the joint
    np.testing.assert_allclose(Encoders(offsets, gains).read(true), target, atol=1e-5)
    assert abs(Encoders(None, None).read(np.array([0.123456789]))[0] - 0.12346) < 1e-12


def test_force_torque_sensors_pass_the_wrench_through_without_noise():
    w = np.arange(12, dtype=float).reshape(2, 6)
    np.testing.assert_array_equal(ForceTorqueSensors(0, ForceTorqueNoise(0, 0, 0, 0)).read(w), w.reshape(12))
