"""`harness bench compare`: `make run`'s comparison (`paper`, seeds 0-4,
every mode, recordings and replays on) with 1 worker and with the machine's
cores, repetitions alternated (this machine's speed drifts): three of each,
so one slow phase of the machine cannot set a median. Prints each run's
elapsed time and the median ratio. 10 to 20 minutes on 2 cores, as the
machine's speed drifts."""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from pathlib import Path

from harness import compare

REPETITIONS = 3


def main() -> int:
    cores = os.cpu_count() or 1
    if cores < 2:
        print("one core: nothing to compare")
        return 0
    print(f"compare paper, seeds 0-4, recordings on; 1 and {cores} workers alternated, {REPETITIONS} each")
    print(f"{'workers':>7} {'elapsed s':>10}")
    elapsed: dict[int, list[float]] = {1: [], cores: []}
    for _ in range(REPETITIONS):
        for workers in (1, cores):
            with tempfile.TemporaryDirectory() as d:
                t0 = time.perf_counter()
                compare.main("paper", [0, 1, 2, 3, 4], out=Path(d) / "paper", progress=False, workers=workers)
                elapsed[workers].append(time.perf_counter() - t0)
            print(f"{workers:>7} {elapsed[workers][-1]:>10.1f}", flush=True)
    one, many = statistics.median(elapsed[1]), statistics.median(elapsed[cores])
    print(f"{cores} workers take {many / one * 100:.1f} % of the 1-worker time (medians {many:.1f} s / {one:.1f} s)")
    return 0
