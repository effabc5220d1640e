"""The correction that knows how well it sees (correction/uncertainty.rs):
never worse than open loop where the drift is smaller than the
localization's own error."""

from __future__ import annotations

import numpy as np
import pytest

from harness import scenarios
from harness.report import metrics
from harness.sim import cosim
from harness.spec import RunSpec

C = "controller.correction."
#: The correction blind to its own uncertainty (the paper's, and the
#: ablation's rows before `+ uncertainty`): every estimated error
#: corrected, the obstacles kept a fixed 1 cm away. The default knows it:
#: the drift within 2σ held back, a larger one less 2σ corrected, the next
#: two steps kept 1 cm + 2σ from an obstacle they would approach.
BLIND = {C + "deadband": "none", C + "obstacle_band": "fixed"}


def walk(path, mode, seed, plant="scenario", overrides=None):
    world = cosim.prepare(RunSpec(str(path), mode, plant, seed, 0.005, None, overrides))
    rec = cosim.simulate(world, cosim.SimOptions(record_bodies=False))
    return rec, metrics.compute(rec)


@pytest.fixture(scope="module")
def bars(tmp_path_factory):
    """`paper-random`'s first leg: the two bars at a 1 cm step-over
    clearance, which open loop walks on seed 6 (the file's is 2 cm: at 1 cm
    open loop touches a bar on seed 3), with its drift drawn from physical sources (encoder
    zeros, masses, friction, floor tilt), a walk of 16 s."""
    text = scenarios.resolve("paper-random").read_text()
    leg = text.replace("waypoints = [[0.0, 0.0], [1.2, 0.0], [1.2, 1.3]]", "waypoints = [[0.0, 0.0], [1.2, 0.0]]")
    leg = leg.replace("step_over_clearance = 0.02", "step_over_clearance = 0.01")
    assert "waypoints = [[0.0, 0.0], [1.2, 0.0]]" in leg and "step_over_clearance = 0.01" in leg
    path = tmp_path_factory.mktemp("bars") / "bars.toml"
    path.write_text(leg.replace('name = "paper-random"', 'name = "bars-random"'))
    return path


@pytest.mark.walk
def test_knowing_its_uncertainty_keeps_the_corrected_feet_off_the_bars(bars):
    """Seed 6 draws a marker offset of −7.7 mm forward (2.6σ). Blind to it,
    the correction moves the feet by what is mostly that offset and they
    touch a bar (open loop: none). Told the motion capture's figures, it
    holds back what it cannot tell from its own error (the deadband), and
    that keeps the feet off the bars, with or without the obstacle band.
    The band alone does not on the LAAS bush: the steps before the bar are
    moved toward it while they are more than two steps ahead, and once in
    the band they come no nearer than in the plan in force (2 contacts,
    measured; README). The band's own test is in `correction/mod.rs`."""
    _, blind = walk(bars, "corrected", 6, overrides=BLIND)
    assert blind["obstacle_contacts"] > 0, "the blind correction must touch a bar here"
    _, open_loop = walk(bars, "open-loop", 6)
    assert open_loop["obstacle_contacts"] == 0
    for label, overrides in [
        ("deadband alone", {C + "obstacle_band": "fixed"}),
        ("both, the default", {}),
    ]:
        rec, m = walk(bars, "corrected", 6, overrides=overrides)
        assert m["obstacle_contacts"] == 0, (label, m["obstacle_contact_events"])
        assert not m["fell"], label
    # With both, the decisions say why: some held back by the deadband,
    # some refused for an obstacle while the bars are ahead.
    reasons = {d["verdict"] for d in rec.corrections}
    assert "within-deadband" in reasons or m["corrections"]["rejected_by_check"].get("obstacle", 0) > 0, reasons


@pytest.fixture(scope="module")
def no_drift(tmp_path_factory):
    """`paper` without its drift set: on rigid ankles the plant is the
    controller's model, and open loop ends 0.5 cm from the plan."""
    text = scenarios.resolve("paper").read_text()
    start = text.index("[plant.joint_scale_errors]")
    end = text.index("\n\n", start)
    path = tmp_path_factory.mktemp("nodrift") / "paper-nodrift.toml"
    path.write_text(text[:start] + text[end + 2 :])
    return path


@pytest.mark.walk
@pytest.mark.parametrize("seed", [1, 7])
def test_with_no_drift_the_correction_is_no_worse_than_open_loop(no_drift, seed):
    """Of seeds 0–9, the one whose marker offset passes the deadband most (1:
    −8.3 mm forward, 2.4σ) and the one with the largest offset still
    within it on every axis (7: 5.4 mm, −0.0087 rad). Open loop ends 0.46
    cm from the plan; believing its estimate, the blind correction moves
    the robot by the offset and ends 0.65 and 0.45 cm worse. The default
    ends within 0.2 cm of open loop (seed 1: +0.16), applies only
    corrections of a drift beyond its deadband on some axis, and holds or
    withdraws only within it."""
    _, open_loop = walk(no_drift, "open-loop", seed, plant="rigid")
    rec, corrected = walk(no_drift, "corrected", seed, plant="rigid")
    assert corrected["final_error"]["xy_m"] <= open_loop["final_error"]["xy_m"] + 0.002, (
        corrected["final_error"],
        open_loop["final_error"],
    )
    for d in rec.corrections:
        if d["verdict"] == "applied":
            assert np.any(np.abs(d["drift"]) > np.array(d["deadband"])), d
        elif d["verdict"] in ("within-deadband", "withdrawn"):
            assert np.all(np.abs(d["drift"]) <= np.array(d["deadband"])), d
