"""A scenario written in code, walked open loop and corrected over two
motion-capture noise levels and two seeds, on every core. Open loop reads
no motion capture (`Mode.reads`), so it walks once per seed. The workers
are spawned processes that import this file: its work sits under
`if __name__ == "__main__"`."""

import statistics
import tempfile
from pathlib import Path

import harness

SCENARIO = """
name = "short-turn"
description = "Six steps along a gentle turn, with a 0.01 rad encoder zero error on the right hip yaw."
[path]
waypoints = [[0.0, 0.0], [0.6, 0.1]]
step_length = 0.15
[plant.joint_offsets]
RLEG_JOINT0 = 0.01
"""
KEY, SIGMAS, SEEDS = "mocap.sigma_xy", (0.001, 0.01), (0, 1)


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "short-turn.toml"
        path.write_text(SCENARIO)
        specs = [
            harness.RunSpec(path, mode=mode, seed=seed, overrides={KEY: sigma} if sigma else {})
            for mode in (harness.Mode.OPEN_LOOP, harness.Mode.CORRECTED)
            for sigma in (SIGMAS if mode.reads(KEY) else (None,))
            for seed in SEEDS
        ]
        results = harness.execute(specs)
    for group in sorted({(r.spec.mode, r.spec.overrides) for r in results}):
        runs = [r for r in results if (r.spec.mode, r.spec.overrides) == group]
        err = statistics.median(r.metrics.final_error.xy_m for r in runs)
        mode, overrides = group
        print(f"{mode:>10} {dict(overrides) or 'no motion capture'}: final error median {err * 100:.2f} cm")


if __name__ == "__main__":
    main()
