"""The paper's closed loop in Drake: corrected vs open loop vs naive (CI assertions)."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from harness._core import MODES, MocapSettings
from harness.cli import main as cli_main
from harness.expectations import evaluate
from harness.report import metrics
from harness.sim import cosim
from harness.sim.mocap import MotionCapture
from harness.spec import RunSpec

# One exact frame per tick (the motion capture synchronised with the controller).
PERFECT_MOCAP = {
    **{
        f"mocap.{k}": 0.0
        for k in (
            "sigma_xy",
            "sigma_yaw",
            "correlated_sigma_xy",
            "correlated_sigma_yaw",
            "bias_xy",
            "bias_yaw",
            "dropout",
            "outlier_rate",
            "latency",
            "latency_jitter",
        )
    },
    "mocap.rate": 200.0,
    "mocap.synchronized": True,
}
FAULTS = {
    "mocap.dropout": 0.3,
    "mocap.outlier_rate": 0.05,
    "mocap.outlier_magnitude": 0.5,
    "mocap.blackout": [17.0, 19.0],
}


def run(scenario, mode, seed=0, plant="scenario", overrides=None, **kw):
    world = cosim.prepare(RunSpec(scenario, mode, plant, seed, 0.005, None, overrides))
    rec = cosim.simulate(world, cosim.SimOptions(record_bodies=False, **kw))
    return rec, metrics.compute(rec)


def assert_expected(scenario, mode, m):
    """The run holds the scenario's shipped [expect] bounds for its mode."""
    report = evaluate(RunSpec(scenario, mode), m)
    assert report.lines and report.passed, report.table()


@pytest.mark.walk
@pytest.mark.parametrize("seed", range(5))
def test_paper_corrected_reaches_the_goal(seed):
    rec, m = run("paper", "corrected", seed)
    assert_expected("paper", "corrected", m)
    # The heading is corrected to within what the estimate cannot see (the
    # marker offset's yaw, 0.0113 rad on seed 4) and 3σ of the estimate's
    # yaw (the deadband is 2σ, 0.011 rad) of the turn's 0.19 rad. Measured:
    # seed 4 ends 0.0275 rad off, the offset and 2.99σ.
    offset = MotionCapture(MocapSettings(), seed, 0.005).bias[2]
    band = next(d["deadband"][2] for d in rec.corrections if d["deadband"] is not None)
    assert abs(m["final_error"]["yaw_rad"]) <= abs(offset) + 1.5 * band, (m["final_error"], offset, band)
    assert m["corrections"]["applied"] >= 5
    applied = [d for d in rec.corrections if d["verdict"] == "applied"]
    changed = [d for d in rec.corrections if d["verdict"] in ("applied", "withdrawn")]
    gaps = np.diff([d["t"] for d in changed])
    assert np.all(gaps >= 2 * 0.8 - 1e-9), "at most one correction per two steps"
    # Each correction is within the paper's bounds, and each applied one
    # corrects a drift beyond its deadband on some axis.
    bounds = np.array([0.05, 0.04, 0.1])
    for d in changed:
        assert np.all(np.abs(d["bounded"]) <= bounds + 1e-12), d
    for d in applied:
        assert np.any(np.abs(d["drift"]) > np.array(d["deadband"])), d
    # Every double support after the first correction is either decided or in progress: none is skipped.
    in_progress = [d for d in rec.corrections if d["verdict"] == "in-progress"]
    assert len(in_progress) >= len(applied) - 1


@pytest.mark.walk
@pytest.mark.parametrize("seed", range(5))
def test_paper_open_loop_drifts(seed):
    _, m = run("paper", "open-loop", seed)
    assert_expected("paper", "open-loop", m)
    assert m["final_error"]["xy_m"] >= 0.20, m["final_error"]
    assert m["corrections"] == {"applied": 0, "rejected": 0, "rejected_by_check": {}, "by_reason": {}}


@pytest.mark.walk
@pytest.mark.parametrize("seed", range(3))
def test_the_late_bar_stops_open_loop_and_not_the_corrected_walk(seed):
    """`paper-late`: a bar across the last leg, after the drift has built up
    (paper §I). Open loop meets it (seeds 0–2: bar_3 touched at 29.5 s,
    then a fall at 30.3 s); corrected steps over it with none (final error
    0.88–1.38 cm, about the motion capture's marker offset and the 2σ its
    deadband leaves). The full validator checks the obstacles where the
    world has them, not in the drifted controller's frame: there, it would
    refuse every correction near the bar."""
    _, open_loop = run("paper-late", "open-loop", seed, until_s=32.0)
    assert open_loop["obstacle_contacts"] > 0 or open_loop["fell"], open_loop["obstacle_contact_events"]
    assert any(e["obstacle"] == "bar_3" for e in open_loop["obstacle_contact_events"])
    _, corrected = run("paper-late", "corrected", seed)
    assert_expected("paper-late", "corrected", corrected)


LONG_WALK = """name = "long-straight"
description = "10 m straight ahead at 0.2 m steps: time for a large error to be corrected."
[path]
waypoints = [[0.0, 0.0], [10.0, 0.0]]
step_length = 0.2
"""
# A 40 N·m yaw twist on the waist for 0.2 s, on a μ 0.3 floor, 0.5 s into a
# 3 s blackout of the motion capture: the soles slip and the robot turns.
# A short twist well above the soles' torsional friction turns the robot in
# proportion to the torque (measured: 0.21 rad at 35 N·m, 0.33 at 40, 0.45
# at 45); a long one near that friction is steep in it (0.5 s: 0.32 rad at
# 24 N·m, 0.41 at 25, 0.48 at 26), so steep that a small change of the
# stabilizer left a 25 N·m turn too large to correct within the walk.
TWIST_IN_BLACKOUT = {
    "plant.friction": 0.3,
    "mocap.blackout": [3.5, 6.5],
    "plant.pushes": [
        {"time": 4.0, "duration": 0.2, "force": [0.0, 0.0, 0.0], "torque": [0.0, 0.0, 40.0], "link": "WAIST"}
    ],
}


@pytest.mark.walk
def test_a_real_error_found_after_a_blackout_is_corrected(tmp_path):
    """The twist turns the robot 0.33 rad while nothing is measured; at the
    blackout's end it is 18 cm off its path. The estimates after it all
    agree, so the error is real and is corrected one bounded step at a time
    (halved where the full bound is out of reach): it peaks at 0.46 m and
    the walk ends 1.14 cm from the goal. A filter that called any error
    above 0.25 m or 0.35 rad implausible would never act on this one."""
    path = tmp_path / "long.toml"
    path.write_text(LONG_WALK)
    rec, m = run(str(path), "corrected", overrides=TWIST_IN_BLACKOUT)
    err = np.hypot(*(rec.waist[:, :2] - rec.planned_waist[:, :2]).T)
    assert err[int(6.5 / 0.005)] >= 0.15, "the twist must move the robot 15 cm off its path during the blackout"
    assert not m["fell"]
    assert m["final_error"]["xy_m"] <= 0.02, m["final_error"]
    assert abs(m["final_error"]["yaw_rad"]) <= 0.02
    first = next(d for d in rec.corrections if d["verdict"] == "applied" and d["t"] >= 6.5)
    assert first["t"] < 7.5 and math.hypot(*first["raw"][:2]) >= 0.15, first


@pytest.mark.walk
def test_corrected_survives_localization_faults():
    rec, m = run("paper", "corrected", 0, overrides=FAULTS)
    assert not m["fell"]
    assert m["final_error"]["xy_m"] <= 0.03, m["final_error"]
    assert m["corrections"]["by_reason"].get("no-estimate", 0) >= 1, "the blackout must show"


@pytest.mark.walk
def test_frames_a_known_start_offset_is_corrected():
    """Start the real robot 3 cm, -2 cm, 0.05 rad off (about the world origin);
    noise-free motion capture on the nominal plant."""
    offset = (0.03, -0.02, 0.05)
    rec_c, m_c = run("straight", "corrected", plant="nominal", overrides=PERFECT_MOCAP, initial_offset=offset)
    assert not m_c["fell"]
    last = sorted(rec_c.landings)[-2:]
    for _, _, planned, actual in last:
        assert math.hypot(*(actual[:2] - planned[:2])) <= 0.01, (planned, actual)
        assert abs(math.remainder(actual[2] - planned[2], 2 * math.pi)) <= 0.01

    # Open loop the whole walk is the plan moved by the offset, on rigid
    # ankles, where the plant is the controller's model (on the bush it
    # also drifts, by its shear and torsion).
    rec_o, m_o = run("straight", "open-loop", plant="rigid", overrides=PERFECT_MOCAP, initial_offset=offset)
    c, s = math.cos(offset[2]), math.sin(offset[2])
    px, py = rec_o.planned_waist[-1, :2]
    expected = np.array([c * px - s * py + offset[0] - px, s * px + c * py + offset[1] - py])
    err = np.array([m_o["final_error"]["x_m"], m_o["final_error"]["y_m"]])
    assert np.linalg.norm(err - expected) <= 0.01, (err, expected)
    assert abs(m_o["final_error"]["yaw_rad"] - offset[2]) <= 0.01


@pytest.mark.walk
def test_naive_mode_moves_the_com_not_the_feet():
    rec, m = run("paper", "naive", 0)
    assert m["corrections"]["applied"] == 0
    assert m["naive"]["max_com_offset_m"] > 0.05, "the naive scheme pulls the CoM target towards the plan"
    # Its footprints drift like open loop's, since the footsteps never move
    # (14 cm by its fall at 28 s, against 23 cm open loop at the goal) ...
    assert m["footstep_error_m"]["max"] >= 0.10
    # ... while Fig. 2's law integrates the error into the CoM over fixed
    # feet until the ZMP reaches the support polygon's edge (Eq. 4), within
    # a millimetre (open loop keeps centimetres).
    assert m["fell"] and m["zmp"]["min_margin_m"] < 0.001


@pytest.mark.walk
def test_compare_writes_every_file_and_the_table_matches(tmp_path):
    out = tmp_path / "cmp"
    assert cli_main(["compare", "--scenario", "lateral", "--seeds", "0", "--out", str(out)]) == 0
    for f in ("comparison.json", "comparison.md", "drift_compare.png", "path_compare.png"):
        assert (out / f).stat().st_size > 500, f
    result = json.loads((out / "comparison.json").read_text())
    assert {(r["mode"], r["seed"]) for r in result["runs"]} == {(m, 0) for m in MODES}
    for mode in MODES:
        d = out / mode / "seed_0"
        for f in ("metrics.json", "corrections.jsonl", "run.rrd", "drift.png", "path.png"):
            assert (d / f).exists(), (mode, f)
    from harness.report.comparison import COLUMNS, cell

    table = (out / "comparison.md").read_text()
    for r in result["runs"]:
        row = next(line for line in table.splitlines() if line.startswith(f"| {r['mode']} | {r['seed']} |"))
        cells = [c.strip() for c in row.strip("|").split("|")][2:]
        for (name, get, fmt), cell_ in zip(COLUMNS, cells):
            assert cell_ == cell(fmt, get(r["metrics"])), (r["mode"], name)
    for mode, figs in result["summary"].items():
        row = next(line for line in table.splitlines() if line.startswith(f"| **{mode}** |"))
        cells = [c.strip() for c in row.strip("|").split("|")][2:]
        for (name, _, fmt), cell_ in zip(COLUMNS, cells):
            assert cell_ == cell(fmt, figs[name]), (mode, name)
    applied = [
        json.loads(line) for line in (out / "corrected" / "seed_0" / "corrections.jsonl").read_text().splitlines()
    ]
    assert sum(d["verdict"] == "applied" for d in applied) == result["runs"][2]["metrics"]["corrections"]["applied"]
    assert re.search(r"\| \*\*corrected\*\* \| all \|", table)


@pytest.mark.walk
def test_compare_on_one_worker_gives_the_same_runs(tmp_path):
    """The pool only schedules: one worker and two give the same figures."""
    from harness import compare

    timing = {"wall_time_s", "real_time_factor", "tick_us"}
    results = [
        compare.main("lateral", [0], out=tmp_path / f"w{w}", record=False, progress=False, workers=w) for w in (1, 2)
    ]
    for a, b in zip(*(r["runs"] for r in results)):
        assert (a["mode"], a["seed"]) == (b["mode"], b["seed"])
        assert {k: v for k, v in a["metrics"].items() if k not in timing} == {
            k: v for k, v in b["metrics"].items() if k not in timing
        }


def test_unknown_mode_is_an_argument_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        cli_main(["run", "--scenario", "straight", "--mode", "sideways", "--out", str(tmp_path / "o")])
    assert e.value.code == 2
    assert "invalid choice: 'sideways'" in capsys.readouterr().err


def test_bad_seeds_exit_2(tmp_path, capsys):
    assert cli_main(["compare", "--scenario", "straight", "--seeds", "3-x", "--out", str(tmp_path / "o")]) == 2
    assert "--seeds '3-x'" in capsys.readouterr().err


@pytest.mark.parametrize(
    "extra, expected",
    [
        ("[controller.correction]\nmax_forwrd = 0.05\n", "unknown field `max_forwrd`"),
        ('[controller.correction]\nvalidator = "strict"\n', 'validator = "strict"'),
        ("[controller.correction]\nmax_yaw = -0.1\n", "controller.correction.max_yaw"),
        ('[controller.naive]\ngain = "big"\n', 'gain = "big"'),
        ("[controller]\nmax_yaw = 0.1\n", "unknown field `max_yaw`"),
        ("[mocap]\nsigma = 0.01\n", "unknown field `sigma`"),
        ("[mocap]\ndropout = 1.5\n", "mocap.dropout"),
        ("[mocap]\nblackout = [5.0, 4.0]\n", "mocap.blackout"),
    ],
)
def test_bad_controller_and_mocap_tables_exit_2(tmp_path, capsys, extra, expected):
    from harness import scenarios

    p = tmp_path / "bad.toml"
    p.write_text(scenarios.resolve("lateral").read_text() + "\n" + extra)
    assert cli_main(["run", "--scenario", str(p), "--mode", "corrected", "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert expected in capsys.readouterr().err
