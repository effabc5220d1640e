"""`harness compare`: open loop, naive and corrected on the same plant,
disturbances, motion-capture noise and seeds, side by side."""

from __future__ import annotations

from pathlib import Path

from harness._core import CONTROL_PERIOD, MODES
from harness.outputs import prepare_out
from harness.report import comparison, metrics
from harness.run import run_to_dir
from harness.sim import cosim


def _run(job: tuple):
    """One compare run in a worker: prepared again there (the Rust objects
    do not cross processes), checked already by the parent."""
    scenario, mode, plant, seed, dt, validator, overrides, out, record = job
    world = cosim.prepare(scenario, mode, plant, seed, dt, validator, overrides, check_reach=False)
    m, rec = run_to_dir(world, out, progress=False, record=record)
    rec.body_poses = []  # the plots need the paths only
    return m, rec


def main(scenario: str, seeds: list[int], plant: str = "scenario", validator: str | None = None, dt: float = CONTROL_PERIOD, out: Path = Path("out"), record: bool = True, overrides: dict | None = None, progress: bool = True, workers: int = 1) -> dict:
    """`workers` > 1 runs the co-simulations on a local process pool."""
    if workers < 1:
        raise ValueError(f"--workers {workers} must be at least 1")
    # Every input is checked before the first run. The validator is the
    # corrected mode's only.
    jobs = {}
    for mode in MODES:
        v = validator if mode == "corrected" else None
        for seed in seeds:
            cosim.prepare(scenario, mode, plant, seed, dt, v, overrides, check_reach=(seed == seeds[0]))
            jobs[(mode, seed)] = (scenario, mode, plant, seed, dt, v, overrides, out / mode / f"seed_{seed}", record)
    prepare_out(out)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), desc=f"compare {scenario}", unit="run")
    done = {}
    if workers == 1:
        for key, job in jobs.items():
            done[key] = _run(job)
            if bar is not None:
                bar.update(1)
    else:
        from concurrent.futures import as_completed

        from harness.pool import process_pool

        with process_pool(workers) as pool:
            futures = {pool.submit(_run, job): key for key, job in jobs.items()}
            for f in as_completed(futures):
                done[futures[f]] = f.result()
                if bar is not None:
                    bar.update(1)
    if bar is not None:
        bar.close()
    runs = [{"mode": mode, "seed": seed, "metrics": done[(mode, seed)][0]} for mode, seed in jobs]
    records = {key: done[key][1] for key in jobs}
    summary = {mode: comparison.summarize([r["metrics"] for r in runs if r["mode"] == mode]) for mode in MODES}
    result = {"scenario": scenario, "seeds": seeds, "plant": plant, "validator": validator or "scenario default", "runs": runs, "summary": summary}
    metrics.write_json(out / "comparison.json", result)
    (out / "comparison.md").write_text(comparison.markdown(scenario, seeds, runs, summary))
    comparison.plots(records, out)
    return result
