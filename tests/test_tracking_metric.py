"""`metrics.stabilizer`'s ZMP tracking on a made-up record: the measured
CoP is a moving average (`CopWindow`), and the desired ZMP it is scored
against goes through the same one."""

from types import SimpleNamespace

import numpy as np
import pytest

from harness.report.metrics import stabilizer
from harness.sim.cosim import ZMP_FILTER_TICKS


def _record(measured_lag_ticks: int = 0, airborne: slice | None = None):
    n, dt = 400, 0.005
    t = np.arange(n) * dt
    # The desired ZMP crosses a double support at 1 m/s, back and forth.
    desired = np.stack([0.1 * np.sin(2 * np.pi * t), np.zeros(n)], axis=1)
    raw = np.roll(desired, measured_lag_ticks, axis=0)
    raw[:measured_lag_ticks] = desired[0]
    on_ground = np.ones(n, bool)
    if airborne is not None:
        on_ground[airborne] = False
    # What the plant's CoP window gives of a CoP that is `raw`.
    measured = np.full((n, 2), np.nan)
    window: list = []
    for i in range(n):
        window = [*window[-(ZMP_FILTER_TICKS - 1) :], raw[i]] if on_ground[i] else []
        if window:
            measured[i] = np.mean(window, axis=0)
    zeros = np.zeros((n, 2))
    return SimpleNamespace(
        t=t, zmp_desired=desired, zmp_anchored=measured, dcm_est=zeros, dcm_ref=zeros, dcm_true=zeros, bush=None
    )


def test_a_cop_on_its_desired_zmp_scores_no_tracking_error():
    assert stabilizer(_record())["zmp_tracking_rms_m"] == pytest.approx(0.0, abs=1e-12)
    # The window starts again after the feet leave the ground, on both.
    assert stabilizer(_record(airborne=slice(200, 210)))["zmp_tracking_rms_m"] == pytest.approx(0.0, abs=1e-12)


def test_a_cop_late_by_a_tick_scores_the_distance_it_lags():
    # 5 ms behind a ZMP moving at up to 0.63 m/s: its RMS speed times 5 ms.
    lag = stabilizer(_record(measured_lag_ticks=1))["zmp_tracking_rms_m"]
    speed_rms = 0.1 * 2 * np.pi / np.sqrt(2)
    assert lag == pytest.approx(speed_rms * 0.005, rel=0.02)
