"""`harness bench sweep`: sweep throughput on the same 4 `paper` tasks
(open loop and corrected, seeds 0-1), with the local engine on 1 and 2
workers, repetitions alternated (this machine's speed drifts), then Ray
with 2 workers once.

Scheduling overhead per task = ((elapsed − engine start) × workers − Σ task
wall time) / tasks: what each task costs beyond its own co-simulation
(worker start-up and imports, scheduling, result transport); starting the
local Ray instance is reported apart. The speed-up is the median 1-worker
elapsed time over the median 2-worker one.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

from harness import engine as engine_mod
from harness import sweep

REPETITIONS = 2


def _once(tasks, engine: str, workers: int) -> tuple[float, float, float]:
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        rows = sweep.run_sweep(tasks, Path(d), engine, workers, progress=False)
        elapsed = time.perf_counter() - t0
    busy = sum(r["wall_s"] for r in rows) / len(rows)
    start = engine_mod.last_ray_init_s if engine == "ray" else 0.0
    return elapsed, busy, start


def main() -> int:
    tasks = sweep.make_tasks("paper", ["open-loop", "corrected"], [0, 1], [])
    runs = [("local", 1), ("local", 2)] * REPETITIONS
    try:
        import ray  # noqa: F401

        runs.append(("ray", 2))
    except ImportError:
        print("ray not installed (uv sync --extra ray): skipping the Ray engine")
    print(f"{len(tasks)} tasks: paper, open-loop and corrected, seeds 0-1; local runs alternated, {REPETITIONS} each")
    print(
        f"{'engine':<8} {'workers':>7} {'elapsed s':>10} {'runs/min':>9} {'task s (mean)':>14} "
        f"{'overhead/task s':>16} {'engine start s':>15}"
    )
    elapsed_of: dict[int, list[float]] = {1: [], 2: []}
    for engine, workers in runs:
        elapsed, busy, start = _once(tasks, engine, workers)
        if engine == "local":
            elapsed_of[workers].append(elapsed)
        over = (elapsed - start) * workers / len(tasks) - busy
        print(
            f"{engine:<8} {workers:>7} {elapsed:>10.1f} {len(tasks) / elapsed * 60:>9.1f} {busy:>14.2f} "
            f"{over:>16.2f} {start:>15.1f}"
        )
    one, two = statistics.median(elapsed_of[1]), statistics.median(elapsed_of[2])
    print(f"local speed-up, 1 → 2 workers (median elapsed): {one / two:.2f}x")
    return 0
