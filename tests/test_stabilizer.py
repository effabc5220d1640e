"""The stabilizer on HRP-2's compliant ankles, in Drake.

The plant carries the HRP-2 bush (4e4 N/m and 600 N·m/rad per foot, damping
600 N·s/m and 30 N·m·s/rad, `harness.sim.drift.AnkleCompliance`) and no
drift source. Every shipped scenario is walked open loop with the
stabilizer's settings for the bush; `straight` is walked again with the
controller as it was before the stabilizer (foot force difference only).
"""

from __future__ import annotations

import numpy as np
import pytest

from harness.config import BUSH_STABILIZER as STABILIZER
from harness.config import HRP2_BUSH as BUSH
from harness.report import metrics
from harness.sim import cosim

def run(scenario, overrides):
    world = cosim.prepare(scenario, "open-loop", "nominal", 0, overrides=overrides)
    rec = cosim.simulate(world, cosim.SimOptions(record_bodies=False))
    return rec, metrics.compute(rec)


@pytest.mark.parametrize("scenario", ["straight", "lateral", "turn", "paper"])
def test_every_shipped_scenario_walks_on_the_hrp2_bush(scenario):
    rec, m = run(scenario, BUSH | STABILIZER)
    assert not m["fell"], m["fall_time_s"]
    assert m["landings_measured"] == m["steps_planned"]
    # Measured at this commit: p01 3.2–3.7 cm, footstep error max 0.5–1.0 cm.
    assert m["zmp"]["p01_margin_m"] >= 0.01, m["zmp"]
    assert m["footstep_error_m"]["max"] <= 0.03, m["footstep_error_m"]
    assert m["obstacle_contacts"] == 0, m["obstacle_contact_events"]
    s = m["stabilizer"]
    # Measured: ZMP tracking RMS 1.6–2.0 cm, true DCM error RMS 1.3–1.9 cm.
    assert s["zmp_tracking_rms_m"] <= 0.03, s
    assert s["dcm_error_true_rms_m"] <= 0.03, s
    assert 0.01 < s["bush_max_tilt_rad"] < 0.1, "the bush works, within its range"
    # The estimate follows the plant's DCM to within the sensors' errors.
    ok = np.isfinite(rec.dcm_est[1:, 0])
    err = np.linalg.norm(rec.dcm_est[1:][ok] - rec.dcm_true[:-1][ok], axis=1)
    assert np.sqrt(np.mean(err**2)) <= 0.02


def test_without_the_stabilizer_the_robot_falls_on_its_bush():
    _, off = run("straight", BUSH)
    assert off["fell"], "the foot force difference control alone should not carry the robot on its bush"
