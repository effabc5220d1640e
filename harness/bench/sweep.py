"""`harness bench sweep`: sweep throughput, local engine with 1 and 2
workers and Ray with 2, on the same 8 tasks (lateral, open loop and
corrected, seeds 0-3), in one invocation.

Scheduling overhead per task = ((elapsed − engine start) × workers − Σ task
wall time) / tasks: what each task costs beyond its own co-simulation
(worker start-up and imports, scheduling, result transport); starting the
local Ray instance is reported apart.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from harness import sweep


def main() -> int:
    tasks = sweep.make_tasks("lateral", ["open-loop", "corrected"], [0, 1, 2, 3], [])
    runs = [("local", 1), ("local", 2)]
    try:
        import ray  # noqa: F401

        runs.append(("ray", 2))
    except ImportError:
        print("ray not installed (uv sync --extra ray): skipping the Ray engine")
    print(f"{len(tasks)} tasks: lateral, open-loop and corrected, seeds 0-3")
    print(f"{'engine':<8} {'workers':>7} {'elapsed s':>10} {'runs/min':>9} {'task s (mean)':>14} {'overhead/task s':>16} {'engine start s':>15}")
    for engine, workers in runs:
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            rows = sweep.run_sweep(tasks, Path(d), engine, workers, progress=False)
            elapsed = time.perf_counter() - t0
        busy = sum(r["wall_s"] for r in rows)
        start = sweep.last_ray_init_s if engine == "ray" else 0.0
        over = ((elapsed - start) * workers - busy) / len(rows)
        print(f"{engine:<8} {workers:>7} {elapsed:>10.1f} {len(rows) / elapsed * 60:>9.1f} {busy / len(rows):>14.2f} {over:>16.2f} {start:>15.1f}")
    return 0
