"""`harness compare`: open loop, naive and corrected on the same plant,
disturbances, motion-capture noise and seeds, side by side."""

from __future__ import annotations

from pathlib import Path

from harness._core import MODES
from harness.outputs import prepare_out
from harness.report import comparison, metrics
from harness.run import run_to_dir
from harness.sim import cosim


def main(scenario: str, seeds: list[int], plant: str = "scenario", validator: str | None = None, dt: float = 0.005, out: Path = Path("out"), record: bool = True, overrides: dict | None = None, progress: bool = True) -> dict:
    # Every input is checked before the first run. The validator is the
    # corrected mode's only.
    worlds = {(mode, seed): cosim.prepare(scenario, mode, plant, seed, dt, validator if mode == "corrected" else None, overrides, check_reach=(seed == seeds[0])) for mode in MODES for seed in seeds}
    prepare_out(out)
    runs, records = [], {}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(worlds), desc=f"compare {scenario}", unit="run")
    for (mode, seed), world in worlds.items():
        m, rec = run_to_dir(world, out / mode / f"seed_{seed}", progress=False, record=record)
        runs.append({"mode": mode, "seed": seed, "metrics": m})
        rec.body_poses = []  # the plots need the paths only
        records[(mode, seed)] = rec
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    summary = {mode: comparison.summarize([r["metrics"] for r in runs if r["mode"] == mode]) for mode in MODES}
    result = {"scenario": scenario, "seeds": seeds, "plant": plant, "validator": validator or "scenario default", "runs": runs, "summary": summary}
    metrics.write_json(out / "comparison.json", result)
    (out / "comparison.md").write_text(comparison.markdown(scenario, seeds, runs, summary))
    comparison.plots(records, out)
    return result
