"""JVRC-1, a robot whose files no one here wrote, walked in Drake by the
same controller: open loop on the nominal plant, and the paper's correction
on `paper` with its drift set (the figures are the README's, from
`harness report`)."""

from __future__ import annotations

import pytest

from harness.report import metrics
from harness.sim import cosim
from harness.spec import RunSpec


def walk(scenario, mode="open-loop", plant="nominal"):
    world = cosim.prepare(RunSpec(scenario, mode, plant, 0, robot="jvrc1"))
    assert world.setup.robot == "jvrc1" and world.model.robot.name == "jvrc1"
    return metrics.compute(cosim.simulate(world, cosim.SimOptions(record_bodies=False)))


@pytest.mark.walk
def test_jvrc1_walks_straight_open_loop():
    m = walk("straight")
    assert m["robot"] == "jvrc1" and m["ankle"].startswith("rigid") and m["bush"] is None
    assert not m["fell"] and m["landings_measured"] == m["steps_planned"]
    # Measured at this commit: ZMP margin p01 2.86 cm, footstep error max
    # 0.30 cm, ZMP tracking RMS 0.92 cm; without the swing foot's turn
    # with the stance tilt, 2.20, 0.22 and 1.88 cm (it landed 50 ms early).
    assert m["zmp"]["p01_margin_m"] >= 0.01, m["zmp"]
    assert m["footstep_error_m"]["max"] <= 0.03, m["footstep_error_m"]
    assert m["stabilizer"]["zmp_tracking_rms_m"] <= 0.015, m["stabilizer"]


@pytest.mark.walk
def test_jvrc1_steps_sideways_off_its_soles_edges():
    """`lateral` on the 8 cm sole: the sway's turns ask the most of its
    width. Without the dynamics filter the trunk's angular momentum moved
    the ZMP up to 1.7 cm outward there, and the desired ZMP sat on the
    stabilizer's 1 cm margin."""
    m = walk("lateral")
    assert not m["fell"] and m["landings_measured"] == m["steps_planned"]
    # Measured at this commit: ZMP margin p01 2.29 cm, ZMP tracking RMS
    # 1.17 cm; without the dynamics filter, 0.90 and 1.30 cm.
    assert m["zmp"]["p01_margin_m"] >= 0.01, m["zmp"]
    assert m["stabilizer"]["zmp_tracking_rms_m"] <= 0.015, m["stabilizer"]


@pytest.mark.walk
def test_jvrc1_corrected_paper_ends_near_its_plan():
    m = walk("paper", "corrected", "scenario")
    # Measured at this commit, seed 0: 1.45 cm, 14 corrections applied.
    assert not m["fell"] and m["obstacle_contacts"] == 0
    assert m["final_error"]["xy_m"] <= 0.02, m["final_error"]
    assert m["corrections"]["applied"] > 0
