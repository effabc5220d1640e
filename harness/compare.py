"""`harness compare`: open loop, naive and corrected on the same plant,
disturbances, motion-capture noise and seeds, side by side.

`--ablation` compares instead the paper's scheme as written and what each
of this project's additions buys, one row each (`ABLATION`)."""

from __future__ import annotations

from pathlib import Path

from harness._core import CONTROL_PERIOD, MODES
from harness.outputs import prepare_out
from harness.pool import check_workers
from harness.report import comparison, metrics
from harness.run import run_to_dir
from harness.sim import cosim


def _run(job: tuple):
    """One compare run in a worker: prepared again there (the Rust objects
    do not cross processes), checked already by the parent."""
    scenario, mode, plant, seed, dt, validator, overrides, out, record, html = job
    world = cosim.prepare(scenario, mode, plant, seed, dt, validator, overrides, check_reach=False)
    m, rec = run_to_dir(world, out, progress=False, record=record, html=html)
    rec.body_poses = []  # the plots need the paths only
    return m, rec


_PAPER = "controller.correction."
#: The ablation's rows: (label, mode, overrides). Algorithm 1 as the paper
#: writes it (the estimate at hand, the outward-only step rule, Eq. 7's
#: cubic on the old CoM), then this project's additions one at a time, the
#: last row being the defaults.
ABLATION = [
    (
        "paper-exact",
        "corrected",
        {_PAPER + "filter": "paper", _PAPER + "validator": "paper", _PAPER + "com_blend": "paper"},
    ),
    ("+ median filter", "corrected", {_PAPER + "validator": "paper", _PAPER + "com_blend": "paper"}),
    ("+ full validator", "corrected", {_PAPER + "com_blend": "paper"}),
    ("+ LIPM blend", "corrected", {}),
    ("open-loop", "open-loop", {}),
    ("naive", "naive", {}),
]


def main(
    scenario: str,
    seeds: list[int],
    plant: str = "scenario",
    validator: str | None = None,
    dt: float = CONTROL_PERIOD,
    out: Path = Path("out"),
    record: bool = True,
    overrides: dict | None = None,
    progress: bool = True,
    workers: int = 1,
    ablation: bool = False,
) -> dict:
    """`workers` > 1 runs the co-simulations on a local process pool."""
    if ablation and validator is not None:
        raise ValueError(
            f"--validator {validator} and --ablation cannot be combined: the ablation's rows set "
            "the validator themselves"
        )
    rows = ABLATION if ablation else [(mode, mode, {}) for mode in MODES]
    check_workers(workers, len(rows) * len(seeds))
    # Every input is checked before the first run. The validator is the
    # corrected mode's only.
    jobs = {}
    for label, mode, row_overrides in rows:
        v = validator if mode == "corrected" else None
        merged = {**(overrides or {}), **row_overrides} or None
        for seed in seeds:
            cosim.prepare(scenario, mode, plant, seed, dt, v, merged, check_reach=(seed == seeds[0]))
            # One browser replay per row, of the first seed, with the recordings.
            jobs[(label, seed)] = (
                scenario,
                mode,
                plant,
                seed,
                dt,
                v,
                merged,
                out / _dirname(label) / f"seed_{seed}",
                record,
                record and seed == seeds[0],
            )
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

        # The longest runs first, so that the last one does not run alone:
        # the naive mode usually falls early, the others walk to the end.
        order = sorted(jobs, key=lambda key: jobs[key][1] == "naive")
        with process_pool(workers, len(jobs)) as pool:
            futures = {pool.submit(_run, jobs[key]): key for key in order}
            for f in as_completed(futures):
                done[futures[f]] = f.result()
                if bar is not None:
                    bar.update(1)
    if bar is not None:
        bar.close()
    mode_of = {label: mode for label, mode, _ in rows}
    runs = [
        {"row": label, "mode": mode_of[label], "seed": seed, "metrics": done[(label, seed)][0]} for label, seed in jobs
    ]
    records = {key: done[key][1] for key in jobs}
    summary = {label: comparison.summarize([r["metrics"] for r in runs if r["row"] == label]) for label, _, _ in rows}
    result = {
        "scenario": scenario,
        "seeds": seeds,
        "plant": plant,
        "validator": validator or "scenario default",
        "ablation": ablation,
        "runs": runs,
        "summary": summary,
    }
    metrics.write_json(out / "comparison.json", result)
    (out / "comparison.md").write_text(comparison.markdown(scenario, seeds, runs, summary))
    comparison.plots(records, {label: mode for label, mode, _ in rows}, out)
    return result


def _dirname(label: str) -> str:
    """A row's output directory: its label without spaces or signs."""
    return label.replace("+ ", "plus-").replace(" ", "-")
