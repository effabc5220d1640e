"""The stabilizer on HRP-2's compliant ankles, in Drake.

The plant carries the HRP-2 bush (its robot file's nominal preset,
`laas-2017`: Kx 4034, Ky 23770, Kz 239018 N/m per foot,
`harness.sim.drift.AnkleCompliance`) and no drift source, as every HRP-2
plant does by default. Every shipped scenario is
walked open loop with the stabilizer at its defaults (tuned for the bush),
`paper` at 5 ms and 1 ms plant steps; `straight` is walked again with the
controller as it was before the stabilizer (foot force difference only, at
the rigid ankles' gain, HRP-2's robot file's `[rigid_ankles]`).
"""

from __future__ import annotations

import numpy as np
import pytest

from harness import robots
from harness.expectations import evaluate
from harness.report import metrics
from harness.sim import cosim
from harness.sim.plant import BUSH_JOINT_AXES
from harness.spec import RunSpec


def run(scenario, overrides=None, dt=0.005):
    world = cosim.prepare(RunSpec(scenario, "open-loop", "nominal", 0, dt, overrides=overrides))
    rec = cosim.simulate(world, cosim.SimOptions(record_bodies=False))
    return rec, metrics.compute(rec)


@pytest.mark.walk
@pytest.mark.parametrize("scenario", ["straight", "lateral", "turn", "paper"])
def test_every_shipped_scenario_walks_on_the_hrp2_bush(scenario):
    rec, m = run(scenario)
    assert m["landings_measured"] == m["steps_planned"]
    # The scenario's own [expect] bounds (no fall or contact, the ZMP margin,
    # and for the walks without a drift set the footstep error and the ZMP
    # tracking), on the nominal plant.
    report = evaluate(RunSpec(scenario, "open-loop", "nominal"), m)
    assert report.lines and report.passed, report.table()
    s = m["stabilizer"]
    # Measured: true DCM error RMS 0.47-0.90 cm; the bounds of the walks
    # without a drift set.
    assert s["dcm_error_true_rms_m"] <= 0.03, s
    if scenario == "paper":
        assert m["zmp"]["p01_margin_m"] >= 0.01 and m["footstep_error_m"]["max"] <= 0.045, m
    # The bush carries the feet's moments: 8.4 mrad at most on `lateral`,
    # 20.0 on `paper` (measured), at 707 and 502 N·m/rad.
    assert 0.005 < s["bush_max_tilt_rad"] < 0.1, "the bush works, within its range"
    # The estimate follows the plant's DCM to within the sensors' errors.
    ok = np.isfinite(rec.dcm_est[1:, 0])
    err = np.linalg.norm(rec.dcm_est[1:][ok] - rec.dcm_true[:-1][ok], axis=1)
    assert np.sqrt(np.mean(err**2)) <= 0.02


@pytest.mark.walk
def test_the_recorded_shear_feedforward_follows_the_stance_bush():
    """`record.foot_shifts` holds the feedforward's move of each ankle's
    target (world axes); turned into its sole's axes it is the model's
    shear, against the bush's measured one (`record.bush`, pad minus
    mount: the opposite sign). At the touchdowns of `straight` (seed 0)
    the stance foot's model gives 4.46 mm on average and the bush 4.61
    mm, correlated at 0.96 over the 14 steps (measured)."""
    rec, _ = run("straight")
    x = BUSH_JOINT_AXES.index("X")
    model, bush = [], []
    for tl, (_, side, _, _) in zip(rec.landing_times, rec.landings):
        k, stance = int(np.searchsorted(rec.t, tl)), 1 - side
        yaw = rec.soles[k, stance, 2]
        forward = np.array([np.cos(yaw), np.sin(yaw)])
        model.append(-forward @ rec.foot_shifts[k, stance])
        bush.append(rec.bush[k, stance, x])
    assert len(model) >= 10 and np.mean(bush) > 0.002, bush
    assert abs(np.mean(model) - np.mean(bush)) <= 0.001, (model, bush)
    assert np.corrcoef(model, bush)[0, 1] >= 0.9, (model, bush)


@pytest.mark.walk
def test_paper_meets_the_tracking_goals_on_the_isotropic_bush():
    """The stabilizer's goals, ZMP tracking RMS ≤ 1.5 cm and true DCM error
    RMS ≤ 1 cm on `paper`, were set on the isotropic `benallegue-2014` bush
    and are held there. On LAAS's softer shear (the nominal bush) `paper`
    tracks to 0.86 and 0.47 cm, and on the isotropic bush to 1.19 and
    0.46 cm (seed 0, measured; README)."""
    _, m = run("paper", {"plant.ankle_compliance": {"preset": "benallegue-2014"}})
    s = m["stabilizer"]
    assert s["zmp_tracking_rms_m"] <= 0.015 and s["dcm_error_true_rms_m"] <= 0.01, s


@pytest.mark.walk
def test_a_1_ms_plant_step_walks_as_the_5_ms_one():
    # The 5 ms step damps the bush's own dynamics numerically; 1 ms does not.
    _, fine = run("paper", dt=0.001)
    _, coarse = run("paper")
    assert fine["plant_dt_s"] == 0.001 and fine["control_dt_s"] == 0.005
    assert not fine["fell"] and fine["zmp"]["p01_margin_m"] >= 0.01 and fine["footstep_error_m"]["max"] <= 0.045
    assert fine["obstacle_contacts"] == 0
    # Measured: 2.37 cm (2.05 cm at the 5 ms step), what the shear
    # feedforward leaves of the bush's shear, and its torsion.
    assert fine["final_error"]["xy_m"] <= 0.04, fine["final_error"]
    # Where the two walks end: 0.37 cm apart (seed 0, measured).
    a, b = fine["final_error"], coarse["final_error"]
    assert np.hypot(a["x_m"] - b["x_m"], a["y_m"] - b["y_m"]) <= 0.01, (a, b)


@pytest.mark.walk
def test_without_the_stabilizer_the_robot_falls_on_its_bush():
    """With the foot force difference control alone, the dynamics filter's
    plan still walks `straight` on the bush, but on the soles' edges (ZMP
    margin p01 0.00 cm), and `turn` falls (measured; without the filter,
    `straight` falls too)."""
    _, straight = run("straight", robots.load("hrp2").robot.rigid_ankles)
    assert straight["fell"] or straight["zmp"]["p01_margin_m"] < 0.001, straight["zmp"]
    _, turn = run("turn", robots.load("hrp2").robot.rigid_ankles)
    assert turn["fell"], "the foot force difference control alone should not carry the robot on its bush"


@pytest.mark.walk
@pytest.mark.parametrize(
    "force",
    [
        # 0.1 s pushes on the waist at t = 2 s. Measured at this commit, the
        # largest that keeps the CoP inside the sole: sagittal 25 N·s with
        # the stabilizer (2.3 mm inside; 26 reaches the edge), 20 without
        # (21 reaches it); lateral 40 with it (17.6 mm inside; 42 reaches
        # the edge, 45 falls), under 35 without (35 reaches it, 42 falls).
        pytest.param((250.0, 0.0, 0.0), id="sagittal-25Ns"),
        pytest.param((0.0, 400.0, 0.0), id="lateral-40Ns"),
    ],
)
def test_a_standing_push_is_survived_with_the_stabilizer_and_not_without(stand_scenario, force):
    push = {"plant.pushes": [{"time": 2.0, "duration": 0.1, "force": list(force), "link": "WAIST"}]}

    def after_push(stabilizer):
        world = cosim.prepare(RunSpec(str(stand_scenario), "open-loop", "scenario", 0, overrides=stabilizer | push))
        rec = cosim.simulate(world, cosim.SimOptions(record_bodies=False, until_s=5.0))
        return rec.fell, float(np.min(rec.margin[rec.t >= 2.0]))

    fell, margin = after_push({})
    assert not fell and margin >= 0.0, f"with the stabilizer: margin {margin:.4f} m"
    fell, margin = after_push(robots.load("hrp2").robot.rigid_ankles)
    assert fell or margin < 0.001, f"without it the CoP should reach the sole's edge: margin {margin:.4f} m"
