"""The paper's closed loop in Drake: corrected vs open loop vs naive (CI assertions)."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from harness._core import MODES
from harness.cli import main as cli_main
from harness.report import metrics
from harness.sim import cosim

PERFECT_MOCAP = {"mocap.sigma_xy": 0.0, "mocap.sigma_yaw": 0.0, "mocap.dropout": 0.0, "mocap.outlier_rate": 0.0, "mocap.latency": 0.0}
FAULTS = {"mocap.dropout": 0.3, "mocap.outlier_rate": 0.05, "mocap.outlier_magnitude": 0.5, "mocap.blackout": [17.0, 19.0]}


def run(scenario, mode, seed=0, plant="scenario", overrides=None, **kw):
    world = cosim.prepare(scenario, mode, plant, seed, 0.005, None, overrides)
    rec = cosim.simulate(world, cosim.SimOptions(record_bodies=False, **kw))
    return rec, metrics.compute(rec)


@pytest.mark.parametrize("seed", range(5))
def test_paper_corrected_reaches_the_goal(seed):
    rec, m = run("paper", "corrected", seed)
    assert not m["fell"]
    assert m["final_error"]["xy_m"] <= 0.02, m["final_error"]
    assert abs(m["final_error"]["yaw_rad"]) <= 0.02, m["final_error"]
    assert m["zmp"]["p01_margin_m"] >= 0.005, m["zmp"]
    assert m["obstacle_contacts"] == 0
    assert m["corrections"]["applied"] >= 5
    applied = [d for d in rec.corrections if d["verdict"] == "applied"]
    gaps = np.diff([d["t"] for d in applied])
    assert np.all(gaps >= 2 * 0.8 - 1e-9), "at most one correction per two steps"
    # Each applied correction is its raw error clipped to the paper's bounds.
    bounds = np.array([0.05, 0.04, 0.1])
    for d in applied:
        np.testing.assert_allclose(d["bounded"], np.clip(d["raw"], -bounds, bounds), atol=1e-12)
    # Every double support after the first correction is either decided or in progress: none is skipped.
    in_progress = [d for d in rec.corrections if d["verdict"] == "in-progress"]
    assert len(in_progress) >= len(applied) - 1


@pytest.mark.parametrize("seed", range(5))
def test_paper_open_loop_drifts(seed):
    _, m = run("paper", "open-loop", seed)
    assert not m["fell"]
    assert m["final_error"]["xy_m"] >= 0.20, m["final_error"]
    assert m["corrections"] == {"applied": 0, "rejected": 0, "rejected_by_check": {}, "by_reason": {}}


@pytest.mark.parametrize("seed", range(3))
def test_the_late_bar_stops_open_loop_and_not_the_corrected_walk(seed):
    """`paper-late`: a bar across the last leg, after the drift has built up
    (paper §I). Open loop meets it (measured, seeds 0–1: contacts from
    28.6 s, then a fall at 31 s); corrected steps over it with none (final
    error 0.2–0.3 cm). Until the full validator checked the obstacles where
    the world has them, rather than in the drifted controller's frame, it
    refused every correction near the bar and the corrected walk fell too."""
    _, open_loop = run("paper-late", "open-loop", seed, until_s=32.0)
    assert open_loop["obstacle_contacts"] > 0 or open_loop["fell"], open_loop["obstacle_contact_events"]
    assert any(e["obstacle"] == "bar_3" for e in open_loop["obstacle_contact_events"])
    _, corrected = run("paper-late", "corrected", seed)
    assert not corrected["fell"]
    assert corrected["obstacle_contacts"] == 0, corrected["obstacle_contact_events"]
    assert corrected["final_error"]["xy_m"] <= 0.02, corrected["final_error"]


def test_corrected_survives_localization_faults():
    rec, m = run("paper", "corrected", 0, overrides=FAULTS)
    assert not m["fell"]
    assert m["final_error"]["xy_m"] <= 0.03, m["final_error"]
    assert m["corrections"]["by_reason"].get("no-estimate", 0) >= 1, "the blackout must show"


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

    rec_o, m_o = run("straight", "open-loop", plant="nominal", overrides=PERFECT_MOCAP, initial_offset=offset)
    # Open loop the whole walk is the plan moved by the offset.
    c, s = math.cos(offset[2]), math.sin(offset[2])
    px, py = rec_o.planned_waist[-1, :2]
    expected = np.array([c * px - s * py + offset[0] - px, s * px + c * py + offset[1] - py])
    err = np.array([m_o["final_error"]["x_m"], m_o["final_error"]["y_m"]])
    assert np.linalg.norm(err - expected) <= 0.01, (err, expected)
    assert abs(m_o["final_error"]["yaw_rad"] - offset[2]) <= 0.01


def test_naive_mode_moves_the_com_not_the_feet():
    rec, m = run("paper", "naive", 0)
    assert m["corrections"]["applied"] == 0
    assert m["naive"]["max_com_offset_m"] > 0.05, "the naive scheme pulls the CoM target towards the plan"
    # Its footprints drift like open loop's, since the footsteps never move.
    assert m["footstep_error_m"]["max"] >= 0.15
    assert m["zmp"]["min_margin_m"] < 0.0, "and its ZMP leaves the support polygon"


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
    applied = [json.loads(line) for line in (out / "corrected" / "seed_0" / "corrections.jsonl").read_text().splitlines()]
    assert sum(d["verdict"] == "applied" for d in applied) == result["runs"][2]["metrics"]["corrections"]["applied"]
    assert re.search(r"\| \*\*corrected\*\* \| all \|", table)


def test_compare_on_one_worker_gives_the_same_runs(tmp_path):
    """The pool only schedules: one worker and two give the same figures."""
    from harness import compare

    timing = {"wall_time_s", "real_time_factor", "tick_us"}
    results = [compare.main("lateral", [0], out=tmp_path / f"w{w}", record=False, progress=False, workers=w) for w in (1, 2)]
    for a, b in zip(*(r["runs"] for r in results)):
        assert (a["mode"], a["seed"]) == (b["mode"], b["seed"])
        assert {k: v for k, v in a["metrics"].items() if k not in timing} == {k: v for k, v in b["metrics"].items() if k not in timing}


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
        ("[controller.correction]\nvalidator = \"strict\"\n", "validator = \"strict\""),
        ("[controller.correction]\nmax_yaw = -0.1\n", "controller.correction.max_yaw"),
        ("[controller.naive]\ngain = \"big\"\n", "gain = \"big\""),
        ("[controller]\nmax_yaw = 0.1\n", "unknown field `max_yaw`"),
        ("[mocap]\nsigma = 0.01\n", "mocap.sigma"),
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

