"""The motion-capture model against the statistics its docstring states,
on a synthetic waist path (no Drake)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness._core import MocapSettings
from harness.sim.mocap import MotionCapture

DT = 0.005
SPEED, YAW_RATE = 0.25, 0.1
QUIET = MocapSettings(
    sigma_xy=0.0,
    sigma_yaw=0.0,
    correlated_sigma_xy=0.0,
    correlated_sigma_yaw=0.0,
    bias_xy=0.0,
    bias_yaw=0.0,
    dropout=0.0,
    outlier_rate=0.0,
)


def truth(t: float) -> np.ndarray:
    """A waist walking at 0.25 m/s along x while turning at 0.1 rad/s."""
    return np.array([SPEED * t, 0.0, YAW_RATE * t])


def frames(config: MocapSettings, seconds: float, seed: int = 0) -> np.ndarray:
    """(tick time, stamp, x, y, yaw) of every estimate delivered."""
    mc = MotionCapture(config, seed, DT)
    out = []
    for k in range(int(round(seconds / DT))):
        t = k * DT
        e = mc.observe(t, truth(t))
        if e is not None:
            out.append((t, e.t, e.x, e.y, e.yaw))
    return np.array(out)


def test_frames_come_at_the_cameras_rate_stamped_with_the_nominal_latency():
    rate = lambda f: (len(f) - 1) / (f[-1, 0] - f[0, 0])  # noqa: E731
    assert abs(rate(frames(QUIET.replace(latency_jitter=0.0), 20.0)) - 100.0) < 0.1
    # With ±5 ms of jitter, frames 10 ms apart sometimes land in one tick or
    # out of order; the controller reads the newest, the rest are lost.
    f = frames(QUIET, 20.0)
    assert 90.0 < rate(f) < 99.0, rate(f)
    np.testing.assert_allclose(f[:, 1], f[:, 0] - 0.02, atol=1e-12)
    # With no error at all, x/speed is when the frame was really taken: the
    # stamp is off by the jitter and the tick's quantisation, never more.
    taken = f[:, 2] / SPEED
    off = f[:, 1] - taken
    assert off.min() >= -0.005 - 1e-9 and off.max() <= 0.005 + DT + 1e-9, (off.min(), off.max())
    assert off.std() > 1e-3, "the timestamps must jitter"


def test_the_old_white_noise_model_is_reachable_with_exact_stamps():
    old = QUIET.replace(rate=200.0, synchronized=True, latency_jitter=0.0)
    f = frames(old, 5.0)
    assert len(f) == int(round((5.0 - 0.02) / DT))
    np.testing.assert_allclose(f[:, 2] / SPEED, f[:, 1], atol=1e-9)


def test_a_frame_taken_between_ticks_reads_the_waist_of_that_instant():
    # At 150 Hz on the controller's clock, frame k is taken at k/150 s, on
    # a 5 ms tick only when k is a multiple of 3: each reads the waist where
    # it was at that instant (the path is linear, so exactly).
    # The path also moves sideways and turns across ±pi, where the yaw
    # between two ticks is not the mean of their raw angles.
    path = lambda t: np.array([SPEED * t, -0.1 * t, math.remainder(math.pi - 0.05 + 0.2 * t, 2 * math.pi)])  # noqa: E731
    mc = MotionCapture(QUIET.replace(rate=150.0, synchronized=True, latency_jitter=0.0), 0, DT)
    got = [e for k in range(600) if (e := mc.observe(k * DT, path(k * DT))) is not None]
    taken = np.array([e.x for e in got]) / SPEED * 150.0
    k = np.round(taken)
    assert (k % 3 != 0).mean() > 0.5, "most frames are taken between ticks"
    np.testing.assert_allclose(taken, k, atol=1e-9)
    want = np.array([path(i / 150.0) for i in k])
    np.testing.assert_allclose([e.y for e in got], want[:, 1], atol=1e-12)
    yaw_error = np.array([math.remainder(e.yaw - w, 2 * math.pi) for e, w in zip(got, want[:, 2])])
    assert np.abs(yaw_error).max() < 1e-12, np.abs(yaw_error).max()
    assert want[:, 2].min() < -3.0 and want[:, 2].max() > 3.0, "the path crosses ±pi"


def test_the_correlated_error_has_its_sigma_and_correlation_time():
    # Not 1 s, so a correlation time multiplied instead of divided shows.
    c = QUIET.replace(synchronized=True, latency_jitter=0.0, correlated_sigma_xy=0.002, correlation_time=0.5)
    f = frames(c, 600.0)
    e = f[:, 2] - SPEED * f[:, 1]
    assert abs(e.std() - 0.002) < 0.0003, e.std()
    # Zero-mean: 600 s over 0.5 s is about 600 independent values, the mean's 1σ about 8e-5 m.
    assert abs(e.mean()) < 4e-4, e.mean()
    for lag, expected in ((50, math.exp(-1.0)), (100, math.exp(-2.0))):  # frames: 0.5 and 1 s
        r = np.corrcoef(e[:-lag], e[lag:])[0, 1]
        assert abs(r - expected) < 0.1, (lag, r)
    # White noise alone decorrelates from one frame to the next.
    w = frames(QUIET.replace(synchronized=True, latency_jitter=0.0, sigma_xy=0.002), 60.0)
    ew = w[:, 2] - SPEED * w[:, 1]
    assert abs(np.corrcoef(ew[:-1], ew[1:])[0, 1]) < 0.05
    assert abs(ew.mean()) < 1.5e-4, ew.mean()  # 6000 frames: the mean's 1σ is 2.6e-5 m


def _waist_frame_error(f: np.ndarray) -> np.ndarray:
    """The estimate's error in the waist frame (forward, left, yaw)."""
    x, yaw = SPEED * f[:, 1], YAW_RATE * f[:, 1]
    dx, dy = f[:, 2] - x, f[:, 3]
    c, s = np.cos(yaw), np.sin(yaw)
    return np.column_stack([c * dx + s * dy, -s * dx + c * dy, f[:, 4] - yaw])


def test_the_bias_is_fixed_per_seed_and_turns_with_the_waist():
    c = QUIET.replace(synchronized=True, latency_jitter=0.0, bias_xy=0.003, bias_yaw=0.005)
    per_seed = []
    for seed in range(200):
        e = _waist_frame_error(frames(c, 0.2 if seed else 30.0, seed))
        # Constant in the waist frame over the run, while the waist turns 3 rad.
        assert np.ptp(e, axis=0).max() < 1e-9, seed
        per_seed.append(e[0])
    spread = np.std(per_seed, axis=0)
    np.testing.assert_allclose(spread, [0.003, 0.003, 0.005], rtol=0.2)
    # Zero-mean over the seeds: the mean's 1σ is 2e-4 m and 3.5e-4 rad.
    assert np.all(np.abs(np.mean(per_seed, axis=0)) < [1e-3, 1e-3, 1.5e-3]), np.mean(per_seed, axis=0)


def test_each_error_source_draws_its_own_numbers():
    """Turning the bias on changes the estimates by the bias alone: the
    white, correlated and fault sequences are the same."""
    base = MocapSettings()
    a = frames(base.replace(bias_xy=0.0, bias_yaw=0.0), 10.0)
    b = frames(base, 10.0)
    assert len(a) == len(b)
    np.testing.assert_array_equal(a[:, 1], b[:, 1])
    d = _waist_frame_error(b) - _waist_frame_error(a)
    # Outliers wrap the yaw differently; the frames without them agree.
    clean = np.abs(d[:, 2] - np.median(d[:, 2])) < 1e-6
    assert clean.mean() > 0.9
    assert np.ptp(d[clean], axis=0).max() < 1e-6 and np.abs(np.median(d[clean], axis=0)).max() > 1e-4


@pytest.mark.parametrize("seed", [0, 1])
def test_dropouts_and_outliers_come_at_their_rates(seed):
    c = QUIET.replace(dropout=0.1, outlier_rate=0.02, outlier_magnitude=0.3, synchronized=True, latency_jitter=0.0)
    f = frames(c, 200.0, seed)
    assert abs(len(f) / (100 * (200.0 - 0.02)) - 0.9) < 0.01
    dx, dy = f[:, 2] - SPEED * f[:, 1], f[:, 3]
    off = np.hypot(dx, dy)
    out = off > 0.2
    assert abs(out.mean() - 0.02) < 0.005
    assert np.allclose(off[out], 0.3, atol=1e-9)
    # In a random direction and a random yaw sign: about 350 outliers, whose
    # unit vectors average to about 1/sqrt(350) = 0.05 when uniform.
    assert np.hypot(dx[out].mean(), dy[out].mean()) / 0.3 < 0.15
    dyaw = np.angle(np.exp(1j * (f[:, 4] - YAW_RATE * f[:, 1])))
    assert np.allclose(np.abs(dyaw[out]), 0.3, atol=1e-9) and abs((dyaw[out] > 0.0).mean() - 0.5) < 0.1


def test_a_blackout_delivers_nothing_taken_inside_it():
    f = frames(QUIET.replace(blackout=(2.0, 3.0)), 5.0)
    taken = f[:, 2] / SPEED
    assert not np.any((taken >= 2.0) & (taken < 3.0))
    assert np.any(taken < 2.0) and np.any(taken >= 3.0)


def test_the_delivery_refuses_what_it_cannot_deliver():
    """Rows that do not line up, a non-finite waist, and a frame due with
    no errors queued for it are errors naming the problem, not a silent
    frame."""
    from harness._core import MocapDelivery

    d = MocapDelivery(0.0, 0.01, 0.02, (0.0, 0.0, 0.0), 8)
    with pytest.raises(ValueError, match="one row per frame"):
        d.queue([False], [(0.0, 0.0, 0.0)], [], [(0.0, 0.0, 0.0)], [False], [0.02])
    with pytest.raises(ValueError, match="must be finite"):
        d.observe(0.0, (math.nan, 0.0, 0.0))
    with pytest.raises(ValueError, match="frame 0 is due"):
        d.observe(0.0, (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="non-negative"):
        MocapDelivery(0.0, 0.01, -0.02, (0.0, 0.0, 0.0), 8)
