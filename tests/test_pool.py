"""The local process pool: how many workers a machine can take."""

from __future__ import annotations

import os
import time
from concurrent.futures.process import BrokenProcessPool

import pytest

from harness import pool
from harness.cli import main as cli_main

GIB = 2**30


@pytest.fixture
def two_gib(monkeypatch):
    """A machine with 2 GiB available: five runs' worth at 400 MiB."""
    monkeypatch.setattr(pool, "available_memory", lambda: 2 * GIB)


def test_workers_are_bounded_by_the_runs_at_once_the_memory_holds(two_gib):
    pool.check_workers(5, 100)
    with pytest.raises(
        ValueError, match=r"workers = 6: 6 runs at once need about 2\.3 GB .* 2\.0 GB available: at most 5"
    ):
        pool.check_workers(6, 100)
    # Only as many processes start as there are runs.
    pool.check_workers(10**14, 5)
    with pytest.raises(ValueError, match="workers = 0: must be at least 1"):
        pool.check_workers(0, 5)


def test_a_machine_that_does_not_say_its_memory_is_not_refused(monkeypatch):
    monkeypatch.setattr(pool, "available_memory", lambda: None)
    pool.check_workers(10**6, 10**6)


def test_this_machine_says_its_memory():
    free = pool.available_memory()
    assert free is not None and free > pool.RUN_MEMORY


def test_a_huge_worker_count_for_a_few_runs_starts_a_pool_of_that_many():
    # The pool's call queue has a slot per worker: 1e14 of them overflowed
    # a C int before the pool was sized to its runs.
    with pool.WorkerPool(10**14, 2) as p:
        assert {p.submit(os.getpid).result() for _ in range(2)} - {os.getpid()}


def _alive(pid: int) -> bool:
    """Running, not a zombie waiting to be reaped."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_stop_kills_the_running_run_and_the_queued_one_never_runs():
    p = pool.WorkerPool(1, 2)
    worker = p.submit(os.getpid).result()
    running, queued = p.submit(time.sleep, 60), p.submit(time.sleep, 60)
    deadline = time.monotonic() + 10
    while not running.running():
        assert time.monotonic() < deadline
        time.sleep(0.01)
    p.stop()
    while _alive(worker):
        assert time.monotonic() < deadline, "the running worker was not killed"
        time.sleep(0.05)
    # Dropped, or lost with the killed worker if it was already handed over.
    assert queued.cancelled() or isinstance(queued.exception(timeout=10), BrokenProcessPool)


@pytest.mark.parametrize("command", ["sweep", "compare"])
def test_too_many_workers_fail_before_any_run_and_write_nothing(tmp_path, capsys, two_gib, command):
    out = tmp_path / "out"
    seeds = "0-1" if command == "compare" else "0-5"  # 6 runs either way
    args = [
        command,
        "--scenario",
        "straight",
        "--seeds",
        seeds,
        "--workers",
        "99999999999999",
        "--quiet",
        "--out",
        str(out),
    ]
    if command == "sweep":
        args[1:1] = ["--modes", "open-loop"]
    assert cli_main(args) == 2
    err = capsys.readouterr().err
    assert "--workers 99999999999999: 6 runs at once" in err and "at most 5" in err
    assert not out.exists()
