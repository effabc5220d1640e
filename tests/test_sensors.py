"""The sensor models' readings against the truth they are made from (noise off)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness._core import GRAVITY
from harness.sim.sensors import NOISE_BATCH, ForceTorqueNoise, ImuNoise, RobotSensors


def rot(axis, angle):
    """Rotation matrix about a unit axis (Rodrigues)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


_QUIET = dict(ft=ForceTorqueNoise(0, 0, 0, 0), imu=ImuNoise(0.0, 0.0, 0.0, 0.0))
_STILL = (np.eye(3), np.zeros(3), np.zeros(3))
_NO_LOAD = np.zeros((2, 6))


def test_the_imu_reads_the_mean_rates_of_its_period():
    sensors = RobotSensors(0, 0.005, **_QUIET)
    tilt = rot([1.0, 0.0, 0.0], 0.1)
    sensors.read(_NO_LOAD, (tilt, np.zeros(3), np.zeros(3)), np.zeros(0))
    # 2 rad/s about the body's own z for one period, and 1 m/s² along world x.
    w_body = np.array([0.0, 0.0, 2.0])
    after = tilt @ rot(w_body, 2.0 * 0.005)
    out = sensors.read(_NO_LOAD, (after, after @ w_body * 0.3, np.array([0.005, 0.0, 0.0])), np.zeros(0)).imu
    np.testing.assert_allclose(out[:3], w_body, atol=1e-9)  # the delta angle, not the sample passed in
    np.testing.assert_allclose(out[3:], after.T @ np.array([1.0, 0.0, GRAVITY]), atol=1e-9)


def test_the_noise_and_bias_are_seeded_and_sized():
    """Across batches of drawn noise (NOISE_BATCH readings each), the white
    noise has its stated spread and the biases are the seed's."""
    a, b = RobotSensors(3, 0.005), RobotSensors(3, 0.005)
    np.testing.assert_array_equal(a.imu_bias, b.imu_bias)
    np.testing.assert_array_equal(a.ft_bias, b.ft_bias)
    readings = [a.read(_NO_LOAD, _STILL, np.zeros(0)) for _ in range(4000)]
    # Across the batches, the force/torque readings are the stream drawn one
    # reading at a time: the bias first, then 12 samples per reading.
    stream = np.random.default_rng([3, 1])
    stream.standard_normal(12)
    white = np.tile(np.r_[np.full(3, ForceTorqueNoise().force), np.full(3, ForceTorqueNoise().moment)], 2)
    one_at_a_time = [a.ft_bias + white * stream.standard_normal(12) for _ in range(3 * NOISE_BATCH + 2)]
    np.testing.assert_array_equal(
        np.array([r.force_torque for r in readings[: len(one_at_a_time)]]), np.array(one_at_a_time)
    )
    imu = np.array([r.imu for r in readings]) - a.imu_bias
    imu[:, 5] -= GRAVITY
    ft = np.array([r.force_torque for r in readings]) - a.ft_bias
    assert np.allclose(imu.std(axis=0)[:3], ImuNoise().gyro, rtol=0.1) and np.allclose(
        imu.std(axis=0)[3:], ImuNoise().accel, rtol=0.1
    )
    assert np.allclose(ft.std(axis=0)[:3], ForceTorqueNoise().force, rtol=0.1) and np.allclose(
        ft.std(axis=0)[3:6], ForceTorqueNoise().moment, rtol=0.1
    )
    assert abs(np.corrcoef(ft[:-1, 0], ft[1:, 0])[0, 1]) < 0.05, "white: no reading repeats the one before"
    other = RobotSensors(4, 0.005)
    assert not np.array_equal(other.imu_bias, a.imu_bias) and not np.array_equal(other.ft_bias, a.ft_bias)


def test_encoders_read_what_the_servo_believes_not_the_joint():
    offsets, gains = np.array([0.01, -0.02]), np.array([0.9, 1.0])
    target = np.array([0.3, -0.4])
    true = target * gains + offsets  # where the plant's calibration errors put the joint
    np.testing.assert_allclose(
        RobotSensors(0, 0.005, offsets, gains, **_QUIET).read(_NO_LOAD, _STILL, true).encoders, target, atol=1e-5
    )
    assert (
        abs(RobotSensors(0, 0.005, **_QUIET).read(_NO_LOAD, _STILL, np.array([0.123456789])).encoders[0] - 0.12346)
        < 1e-12
    )


def test_force_torque_sensors_pass_the_wrench_through_without_noise():
    w = np.arange(12, dtype=float).reshape(2, 6)
    np.testing.assert_array_equal(
        RobotSensors(0, 0.005, **_QUIET).read(w, _STILL, np.zeros(0)).force_torque, w.reshape(12)
    )


def test_bad_sensor_input_is_an_error_naming_it():
    sensors = RobotSensors(0, 0.005, np.zeros(2), None)
    with pytest.raises(ValueError, match="joints has 3 entries"):
        sensors.read(_NO_LOAD, _STILL, np.zeros(3))
    with pytest.raises(ValueError, match="rotation"):
        sensors.read(_NO_LOAD, (np.eye(2), np.zeros(3), np.zeros(3)), np.zeros(2))
    with pytest.raises(ValueError, match="wrenches"):
        sensors.read(np.full((2, 6), np.nan), _STILL, np.zeros(2))
