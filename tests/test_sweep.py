"""`harness sweep`: engines agree, resume, early errors, aggregates."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from harness import sweep
from harness.cli import main as cli_main

SMALL = ["--scenario", "lateral", "--modes", "open-loop,corrected", "--seeds", "0-1", "--quiet"]
#: Everything a run measures; wall time and worker pid differ by design.
METRIC_FIELDS = [f for f in sweep.CSV_FIELDS if f not in ("wall_s", "error")]


def _rows(path):
    with open(path / "runs.csv") as f:
        return {(r["mode"], r["seed"]): r for r in csv.DictReader(f)}


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    assert cli_main(["sweep", *SMALL, "--engine", "local", "--workers", "2", "--out", str(out)]) == 0
    return out


def test_local_and_ray_engines_give_identical_rows(local_sweep, tmp_path):
    pytest.importorskip("ray", reason="the ray extra is part of `make test`'s set-up")
    out = tmp_path / "ray"
    assert cli_main(["sweep", *SMALL, "--engine", "ray", "--workers", "2", "--out", str(out)]) == 0
    local, ray_rows = _rows(local_sweep), _rows(out)
    assert set(local) == set(ray_rows) == {(m, s) for m in ("open-loop", "corrected") for s in ("0", "1")}
    for key in local:
        for f in METRIC_FIELDS:
            assert local[key][f] == ray_rows[key][f], (key, f)
    pids = {json.loads(line)["pid"] for line in (out / "runs.jsonl").read_text().splitlines()}
    assert os.getpid() not in pids, "Ray ran the tasks in its workers"


def test_summary_matches_runs_csv(local_sweep):
    rows = list(_rows(local_sweep).values())
    summary = json.loads((local_sweep / "summary.json").read_text())
    table = (local_sweep / "summary.md").read_text()
    for g in summary:
        errs = np.array([float(r["final_xy_m"]) for r in rows if r["mode"] == g["mode"]])
        assert g["runs"] == len(errs)
        assert g["final_xy_median_m"] == pytest.approx(np.median(errs))
        assert g["final_xy_p95_m"] == pytest.approx(np.percentile(errs, 95))
        assert g["final_xy_max_m"] == pytest.approx(errs.max())
        ok = [r["success"] == "True" for r in rows if r["mode"] == g["mode"]]
        assert g["success_rate"] == pytest.approx(sum(ok) / len(ok))
        line = next(ln for ln in table.splitlines() if ln.startswith(f"| {g['mode']} |"))
        assert f"| {g['final_xy_median_m'] * 100:.2f} |" in line and f"| {g['success_rate']:.2f} |" in line
    assert (local_sweep / "error_distribution.png").stat().st_size > 1000


def test_vary_crosses_parameters_and_plots_success(tmp_path):
    out = tmp_path / "vary"
    args = ["sweep", "--scenario", "lateral", "--modes", "corrected", "--seeds", "0", "--vary", "mocap.sigma_xy=0.005,0.02", "--quiet", "--workers", "2", "--out", str(out)]
    assert cli_main(args) == 0
    with open(out / "runs.csv") as f:
        rows = list(csv.DictReader(f))
    assert sorted(float(r["param:mocap.sigma_xy"]) for r in rows) == [0.005, 0.02]
    assert (out / "success_vs_mocap_sigma_xy.png").exists()


def test_resume_after_a_kill_gives_every_row_once(tmp_path):
    out = tmp_path / "resume"
    cmd = [sys.executable, "-m", "harness", "sweep", "--scenario", "lateral", "--modes", "open-loop", "--seeds", "0-3", "--workers", "1", "--quiet", "--out", str(out)]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    log = out / "runs.jsonl"
    deadline = time.time() + 300
    while time.time() < deadline and (not log.exists() or len(log.read_text().splitlines()) < 1):
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    first = len(log.read_text().splitlines())
    assert 1 <= first < 4, "killed part-way"
    assert cli_main(["sweep", "--scenario", "lateral", "--modes", "open-loop", "--seeds", "0-3", "--workers", "2", "--quiet", "--out", str(out)]) == 0
    keys = [json.loads(line)["key"] for line in log.read_text().splitlines()]
    assert len(keys) == len(set(keys)) == 4, "no run done twice"
    assert sorted(r["seed"] for r in _rows(out).values()) == ["0", "1", "2", "3"]


@pytest.mark.parametrize(
    "extra, expected",
    [
        (["--vary", "mocap.sigma=0.01"], "mocap.sigma"),
        (["--vary", "plant.friction=0.5,-1"], "plant.friction"),
        (["--vary", "controller.max_yaw=fast"], "controller.max_yaw"),
        (["--vary", "nowhere.x=1"], "nowhere.x"),
        (["--vary", "mocap.sigma_xy"], "KEY=V1,V2"),
        (["--modes", "open-loop,teleport"], "teleport"),
        (["--workers", "0"], "--workers 0"),
    ],
)
def test_bad_keys_and_values_fail_before_any_run(tmp_path, capsys, extra, expected):
    out = tmp_path / "bad"
    assert cli_main(["sweep", "--scenario", "lateral", "--seeds", "0", "--quiet", *extra, "--out", str(out)]) == 2
    assert expected in capsys.readouterr().err
    assert not (out / "runs.jsonl").exists()


def test_a_crashing_task_becomes_an_error_row(monkeypatch):
    """Crashes inside a task become rows, so the engine never sees an exception."""

    def crash(*args, **kwargs):
        raise RuntimeError("simulated crash")

    monkeypatch.setattr(sweep.cosim, "simulate", crash)
    row = sweep.run_task(sweep.Task("lateral", "open-loop", 1, ()))
    assert row["status"] == "error" and "simulated crash" in row["error"] and row["success"] is False
