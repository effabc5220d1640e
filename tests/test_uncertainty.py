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
#: The correction blind to its own uncertainty (the default): every
#: estimated error corrected, the obstacles kept a fixed 1 cm away.
BLIND = {C + "deadband": "none", C + "obstacle_band": "fixed"}
#: The correction that knows it: the drift within 2σ held back, a larger
#: one less (2σ)²/drift corrected, the next two steps kept 1 cm + 2σ from
#: an obstacle they would approach.
AWARE = {C + "deadband": "garrote", C + "obstacle_band": "uncertainty"}


def walk(path, mode, seed, plant="scenario", overrides=None):
    world = cosim.prepare(RunSpec(str(path), mode, plant, seed, 0.005, None, overrides))
    rec = cosim.simulate(world, cosim.SimOptions(record_bodies=False))
    return rec, metrics.compute(rec)


@pytest.fixture(scope="module")
def bars(tmp_path_factory):
    """`paper-random`'s first leg: the two bars at a 1 cm step-over
    clearance, which open loop walks (the file's is 2 cm, for the default
    correction), with its drift drawn from physical sources (encoder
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
    touch a bar (3 contacts; open loop none). Told the motion capture's
    figures, it holds back what it cannot tell from its own error (the
    deadband) and moves no step toward a bar inside 1 cm + 2σ of it (the
    obstacle band); either alone keeps the feet off the bars, so the test
    fails if either is removed. The default is the blind scheme."""
    _, blind = walk(bars, "corrected", 6)
    assert blind["obstacle_contacts"] > 0, "the blind correction must touch a bar here"
    _, open_loop = walk(bars, "open-loop", 6)
    assert open_loop["obstacle_contacts"] == 0
    for label, overrides in [
        ("both", AWARE),
        ("deadband alone", {C + "deadband": "garrote"}),
        ("obstacle band alone", {C + "obstacle_band": "uncertainty"}),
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
    text = scenarios.resolve("paper").read_text().replace("step_over_clearance = 0.02", "step_over_clearance = 0.01")
    start = text.index("[plant.joint_scale_errors]")
    end = text.index("\n\n", start)
    path = tmp_path_factory.mktemp("nodrift") / "paper-nodrift.toml"
    path.write_text(text[:start] + text[end + 2 :])
    return path


@pytest.mark.walk
@pytest.mark.parametrize("seed", [2, 7])
def test_with_no_drift_the_correction_is_no_worse_than_open_loop(no_drift, seed):
    """The seeds of 0–9 with the largest marker offset that is still within
    the deadband on every axis (2: 5.6 mm forward; 7: 5.4 mm, −0.0087 rad),
    where a correction that believes its estimate moves the robot by the
    offset: the corrected walk ends within 0.2 cm of open loop's final
    error, and every correction it applied was of a drift beyond its
    deadband on some axis. (An offset beyond k·σ, 2.6σ on seed 6, is
    partly corrected as drift: the README's known limits.)"""
    from harness._core import MocapSettings
    from harness.sim.mocap import MotionCapture

    _, open_loop = walk(no_drift, "open-loop", seed, plant="rigid")
    rec, corrected = walk(no_drift, "corrected", seed, plant="rigid", overrides=AWARE)
    band = np.array(next(d["deadband"] for d in rec.corrections if d["deadband"] is not None))
    offset = np.abs(MotionCapture(MocapSettings(), seed, 0.005).bias)
    assert np.all(offset <= band), (offset, band)
    assert corrected["final_error"]["xy_m"] <= open_loop["final_error"]["xy_m"] + 0.002, (
        corrected["final_error"],
        open_loop["final_error"],
    )
    for d in rec.corrections:
        if d["verdict"] == "applied":
            assert np.any(np.abs(d["drift"]) > np.array(d["deadband"])), d
        elif d["verdict"] == "within-deadband":
            assert np.all(np.abs(d["drift"]) <= np.array(d["deadband"])), d
