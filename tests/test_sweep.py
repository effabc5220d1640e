"""`harness sweep`: engines agree, resume, early errors, aggregates."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from harness import sweep
from harness.cli import main as cli_main
from harness.engine import check_ray_address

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


@pytest.mark.walk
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


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def bare_ray_cluster(tmp_path):
    """A one-node Ray cluster started from a Python environment with Ray and
    Drake only (the README's install step for a cluster node), in a clean
    environment and working directory: its workers cannot import this
    project unless the job ships it."""
    ray = pytest.importorskip("ray", reason="the ray extra is part of `make test`'s set-up")
    from importlib.metadata import version
    from pathlib import Path

    from harness import REPO_ROOT

    uv = REPO_ROOT / ".tools" / "bin" / "uv"
    if not uv.exists():
        pytest.skip(f"{uv} (made by `make setup`) builds the cluster's environment")
    env_dir, home = tmp_path / "node-env", tmp_path / "home"
    home.mkdir()
    # The install sees this machine's registry settings; the node itself runs in a clean environment.
    installing = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")} | {
        "UV_PYTHON_DOWNLOADS": "never"
    }
    subprocess.run(
        [str(uv), "venv", "-q", "--python", sys.executable, str(env_dir)], check=True, env=installing, cwd=tmp_path
    )
    node_python = env_dir / "bin" / "python"
    subprocess.run(
        [
            str(uv),
            "pip",
            "install",
            "-q",
            "--python",
            str(node_python),
            f"ray=={ray.__version__}",
            f"drake=={version('drake')}",
        ],
        check=True,
        env=installing,
        cwd=tmp_path,
    )
    # Ray's token authentication: a token of the test's own, for the head and this driver.
    import secrets

    token = secrets.token_hex(32)
    clean = {"PATH": "/usr/bin:/bin", "HOME": str(home), "RAY_AUTH_TOKEN": token}
    probe = subprocess.run(
        [str(node_python), "-c", "import harness"], env=clean, cwd=tmp_path, capture_output=True, text=True
    )
    assert probe.returncode != 0 and "No module named 'harness'" in probe.stderr, (
        "the node environment must not have the project"
    )
    port = _free_port()
    # A short temp dir of its own: Ray's socket paths are length-limited,
    # and a test's local Ray instance may be running beside it.
    temp = Path(f"/tmp/ray-node-{os.getpid()}")
    head = subprocess.Popen(
        [
            str(env_dir / "bin" / "ray"),
            "start",
            "--head",
            "--block",
            f"--port={port}",
            "--num-cpus=2",
            "--include-dashboard=false",
            "--disable-usage-stats",
            f"--temp-dir={temp}",
        ],
        env=clean,
        cwd=tmp_path,
        stdout=open(tmp_path / "head.log", "w"),  # noqa: SIM115 - the head node outlives this block
        stderr=subprocess.STDOUT,
    )
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                check_ray_address(f"127.0.0.1:{port}")
                break
            except ValueError:
                assert head.poll() is None and time.monotonic() < deadline, (
                    "the Ray head did not start: " + (tmp_path / "head.log").read_text()[-2000:]
                )
                time.sleep(0.5)
        time.sleep(2)  # the GCS answers before the raylet has registered
        yield f"127.0.0.1:{port}", token
    finally:
        head.terminate()  # `--block`: stopping it stops the cluster's processes
        head.wait(timeout=60)


@pytest.mark.walk
def test_a_ray_cluster_without_the_project_runs_the_shipped_code(local_sweep, bare_ray_cluster, tmp_path):
    """`--address`: the job's working directory carries the package (with
    its extension), the models and the scenario, and the rows are the
    local engine's."""
    address, token = bare_ray_cluster
    out = tmp_path / "cluster"
    # The driver in a process of its own, as a user runs it: Ray reads its
    # token once per process, and this one may have met another cluster.
    env = {k: v for k, v in os.environ.items() if k != "RAY_AUTH_TOKEN_PATH"} | {"RAY_AUTH_TOKEN": token}
    driver = subprocess.run(
        [sys.executable, "-m", "harness", "sweep", *SMALL, "--engine", "ray", "--address", address, "--out", str(out)],
        env=env,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert driver.returncode == 0, driver.stderr[-3000:]
    local, cluster = _rows(local_sweep), _rows(out)
    assert set(local) == set(cluster) and len(local) == 4
    for key in local:
        for f in METRIC_FIELDS:
            assert local[key][f] == cluster[key][f], (key, f)
    runs = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    assert {r["env"] for r in runs} == {"node-env"}, "the cluster's workers ran the tasks"


@pytest.mark.walk
def test_sweep_rows_are_the_runs_harness_run_makes(local_sweep, tmp_path):
    """A sweep row and `harness run` of the same task are the same run; and
    the summary's medians are those of runs.csv (computed here with the
    standard library from the CSV text, not the summary's own code)."""
    import statistics

    out = tmp_path / "one"
    assert (
        cli_main(
            [
                "run",
                "--scenario",
                "lateral",
                "--mode",
                "corrected",
                "--seed",
                "1",
                "--no-recording",
                "--quiet",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    m = json.loads((out / "metrics.json").read_text())
    row = _rows(local_sweep)[("corrected", "1")]
    assert float(row["final_xy_m"]) == pytest.approx(m["final_error"]["xy_m"], abs=1e-12)
    assert float(row["zmp_p01_margin_m"]) == pytest.approx(m["zmp"]["p01_margin_m"], abs=1e-12)
    table = (local_sweep / "summary.md").read_text()
    for mode in ("open-loop", "corrected"):
        errs = [float(r["final_xy_m"]) for r in _rows(local_sweep).values() if r["mode"] == mode]
        line = next(ln for ln in table.splitlines() if ln.startswith(f"| {mode} |"))
        assert f"| {statistics.median(errs) * 100:.2f} |" in line, line
    assert (local_sweep / "error_distribution.png").stat().st_size > 1000
    assert {r["scenario"] for r in _rows(local_sweep).values()} == {"lateral"}


def test_modes_do_not_multiply_over_keys_they_do_not_read():
    tasks = sweep.make_tasks(
        "lateral",
        ["open-loop", "naive", "corrected"],
        [0, 1],
        sweep.parse_vary(["mocap.sigma_xy=0.005,0.02", "controller.correction.max_yaw=0.05,0.1,0.2"]),
    )
    count = {m: sum(t.mode == m for t in tasks) for m in ("open-loop", "naive", "corrected")}
    assert count == {"open-loop": 2, "naive": 4, "corrected": 12}, count
    assert len({t.key for t in tasks}) == len(tasks)
    ol = [t for t in tasks if t.mode == "open-loop"]
    assert all(t.params == () and t.overrides == {} for t in ol)


def test_a_key_no_mode_reads_is_refused():
    with pytest.raises(ValueError, match=r"vary = 'mocap\.sigma_xy': is read by none of the modes \(open-loop\)"):
        sweep.make_tasks("lateral", ["open-loop"], [0], sweep.parse_vary(["mocap.sigma_xy=0.005,0.02"]))


def test_seed_ranges_are_bounded_before_building_them():
    from harness.seeds import parse_seeds

    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="at most 100000"):
        parse_seeds("0-10000000000")
    assert time.perf_counter() - t0 < 1.0


def test_a_dead_ray_address_fails_fast(tmp_path, capsys):
    pytest.importorskip("ray", reason="the ray extra is part of `make test`'s set-up")
    t0 = time.perf_counter()
    args = [
        "sweep",
        "--scenario",
        "lateral",
        "--modes",
        "open-loop",
        "--seeds",
        "0",
        "--engine",
        "ray",
        "--address",
        "127.0.0.1:9",
        "--quiet",
        "--out",
        str(tmp_path / "r"),
    ]
    assert cli_main(args) == 2
    assert "no Ray cluster answers" in capsys.readouterr().err
    assert time.perf_counter() - t0 < 30


ONE = ["--modes", "open-loop", "--seeds", "0", "--workers", "1", "--quiet"]


@pytest.mark.walk
def test_another_sweep_into_the_same_out_is_refused(tmp_path, capsys):
    out = tmp_path / "mixed"
    assert cli_main(["sweep", "--scenario", "lateral", *ONE, "--out", str(out)]) == 0
    assert cli_main(["sweep", "--scenario", "straight", *ONE, "--out", str(out)]) == 2
    assert "holds a different sweep (scenario lateral" in capsys.readouterr().err
    # The same scenario edited is a different sweep too: its hash is in the key.
    edited = tmp_path / "lateral.toml"
    edited.write_text((sweep.cosim.scenarios.resolve("lateral")).read_text() + "\n# edited\n")
    assert cli_main(["sweep", "--scenario", str(edited), *ONE, "--out", str(out)]) == 2
    capsys.readouterr()
    assert cli_main(["sweep", "--scenario", "straight", *ONE, "--resume", "--out", str(out)]) == 0
    assert {r["scenario"] for r in _rows(out).values()} == {"straight"}, "runs.csv holds this sweep's rows only"
    assert len((out / "runs.jsonl").read_text().splitlines()) == 2, "the other sweep's row is kept, not mixed in"
    assert cli_main(["sweep", "--scenario", "lateral", *ONE, "--force", "--out", str(out)]) == 0
    assert [json.loads(x)["scenario"] for x in (out / "runs.jsonl").read_text().splitlines()] == ["lateral"]


@pytest.mark.walk
def test_a_cut_last_line_does_not_swallow_the_next_row(tmp_path):
    out = tmp_path / "cut"
    tasks = sweep.make_tasks("lateral", ["open-loop"], [0, 1], [])
    done = sweep.run_task(tasks[0])
    sweep.claim_out(out, tasks)
    (out / "runs.jsonl").write_text(json.dumps(done) + "\n" + json.dumps(sweep.run_task(tasks[1]))[:40])
    rows = sweep.run_sweep(tasks, out, workers=1, progress=False)
    assert sorted(r["seed"] for r in rows) == [0, 1]
    lines = (out / "runs.jsonl").read_text().splitlines()
    assert len(lines) == 2 and all(json.loads(x)["status"] == "ok" for x in lines)


@pytest.mark.walk
def test_a_malformed_line_is_a_clear_error(tmp_path, capsys):
    out = tmp_path / "bad"
    assert cli_main(["sweep", "--scenario", "lateral", *ONE, "--out", str(out)]) == 0
    log = out / "runs.jsonl"
    log.write_text('{"not": "a row"}\n' + log.read_text())
    assert cli_main(["sweep", "--scenario", "lateral", *ONE, "--out", str(out)]) == 2
    assert "runs.jsonl line 1 is not a run record" in capsys.readouterr().err


@pytest.mark.walk
def test_error_rows_are_run_again_on_resume(tmp_path):
    out = tmp_path / "retry"
    tasks = sweep.make_tasks("lateral", ["open-loop"], [0], [])
    sweep.claim_out(out, tasks)
    (out / "runs.jsonl").write_text(
        json.dumps(
            {
                "key": tasks[0].key,
                "scenario": "lateral",
                "mode": "open-loop",
                "seed": 0,
                "status": "error",
                "error": "RuntimeError: boom",
            }
        )
        + "\n"
    )
    rows = sweep.run_sweep(tasks, out, workers=1, progress=False)
    assert [r["status"] for r in rows] == ["ok"]


@pytest.mark.walk
def test_a_killed_sweep_leaves_no_workers(tmp_path):
    out = tmp_path / "orphans"
    cmd = [
        sys.executable,
        "-m",
        "harness",
        "sweep",
        "--scenario",
        "paper",
        "--modes",
        "open-loop",
        "--seeds",
        "0-3",
        "--workers",
        "2",
        "--quiet",
        "--out",
        str(out),
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    children: set[int] = set()
    deadline = time.time() + 120
    while time.time() < deadline and len(children) < 2:
        children = _descendants(proc.pid)
        time.sleep(0.2)
    assert children, "the pool started its workers"
    time.sleep(2.0)  # the workers are inside their runs
    proc.kill()  # SIGKILL to the parent alone: no chance to clean up
    proc.wait()
    deadline = time.time() + 20
    while time.time() < deadline and any(_alive(p) for p in children):
        time.sleep(0.2)
    assert not [p for p in children if _alive(p)], "workers outlived the sweep"


def _descendants(pid: int) -> set[int]:
    out, todo = set(), [pid]
    while todo:
        p = todo.pop()
        try:
            kids = [int(x) for x in Path(f"/proc/{p}/task/{p}/children").read_text().split()]
        except OSError:
            continue
        out.update(kids)
        todo += kids
    return out


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.walk
def test_vary_crosses_parameters_and_plots_success(tmp_path):
    out = tmp_path / "vary"
    args = [
        "sweep",
        "--scenario",
        "lateral",
        "--modes",
        "corrected",
        "--seeds",
        "0",
        "--vary",
        "mocap.sigma_xy=0.005,0.02",
        "--quiet",
        "--workers",
        "2",
        "--out",
        str(out),
    ]
    assert cli_main(args) == 0
    with open(out / "runs.csv") as f:
        rows = list(csv.DictReader(f))
    assert sorted(float(r["param:mocap.sigma_xy"]) for r in rows) == [0.005, 0.02]
    assert (out / "success_vs_mocap_sigma_xy.png").exists()


@pytest.mark.walk
def test_resume_after_a_kill_gives_every_row_once(tmp_path):
    out = tmp_path / "resume"
    cmd = [
        sys.executable,
        "-m",
        "harness",
        "sweep",
        "--scenario",
        "lateral",
        "--modes",
        "open-loop",
        "--seeds",
        "0-3",
        "--workers",
        "1",
        "--quiet",
        "--out",
        str(out),
    ]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    log = out / "runs.jsonl"
    deadline = time.time() + 300
    while time.time() < deadline and (not log.exists() or len(log.read_text().splitlines()) < 1):
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    first = len(log.read_text().splitlines())
    assert 1 <= first < 4, "killed part-way"
    assert (
        cli_main(
            [
                "sweep",
                "--scenario",
                "lateral",
                "--modes",
                "open-loop",
                "--seeds",
                "0-3",
                "--workers",
                "2",
                "--quiet",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    keys = [json.loads(line)["key"] for line in log.read_text().splitlines()]
    assert len(keys) == len(set(keys)) == 4, "no run done twice"
    assert sorted(r["seed"] for r in _rows(out).values()) == ["0", "1", "2", "3"]


@pytest.mark.parametrize(
    "extra, expected",
    [
        (["--vary", "mocap.sigma=0.01"], "mocap.sigma"),
        (["--modes", "open-loop", "--vary", "mocap.sigmaa=0.01"], "mocap.sigmaa"),
        (["--vary", "plant.friction=0.5,-1"], "plant.friction"),
        (["--vary", "controller.correction.max_yaw=fast"], 'max_yaw = "fast"'),
        (["--vary", "controller.max_yaw=0.1"], "unknown field `max_yaw`"),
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


@pytest.mark.walk
def test_ctrl_c_stops_a_sweep_keeps_its_finished_runs_and_exits_130(tmp_path):
    """Ctrl-C reaches the whole process group, as a terminal sends it: the
    pool's queued runs are dropped and its workers stopped, the finished
    rows stay in runs.jsonl, and the command says so in one line."""
    out = tmp_path / "stopped"
    cmd = [sys.executable, "-m", "harness", "sweep", "--scenario", "lateral", "--modes", "open-loop"]
    cmd += ["--seeds", "0-15", "--workers", "2", "--quiet", "--out", str(out)]
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True, start_new_session=True)
    log = out / "runs.jsonl"
    deadline = time.monotonic() + 240
    while not (log.exists() and log.read_text().count("\n") >= 1):
        assert proc.poll() is None and time.monotonic() < deadline, "no run finished"
        time.sleep(0.2)
    t0 = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130, err
    assert time.monotonic() - t0 < 8, "the queued runs were simulated after the signal"
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("harness sweep: interrupted"), err
    rows = sweep.read_log(log)
    assert 1 <= len(rows) <= 4 and all(r["status"] == "ok" for r in rows)
    assert not (out / "summary.md").exists()
