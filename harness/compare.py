"""`harness compare`: open loop, naive and corrected on the same plant,
disturbances, motion-capture noise and seeds, side by side.

With `ablation`, it compares instead the paper's scheme as written and what each
of this project's additions buys, one row each (`ABLATION`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from harness import outputs
from harness._core import CONTROL_PERIOD
from harness.engine import execute
from harness.pool import check_workers
from harness.report import comparison, metrics
from harness.run_output import run_to_dir
from harness.sim import cosim
from harness.spec import Mode, RunSpec, SpecError


@dataclass(frozen=True)
class CompareJob:
    """One run of a comparison: its row, its spec and where it writes."""

    row: str
    spec: RunSpec
    out: Path
    record: bool
    html: bool


def run_job(job: CompareJob):
    """One run in a worker (a comparison's, a check's): prepared again
    there (the Rust objects do not cross processes), checked already by the
    parent. Returns its metrics and its record, without the body poses."""
    world = cosim.prepare(job.spec, check_reach=False)
    m, rec = run_to_dir(world, job.out, progress=False, record=job.record, html=job.html)
    rec.body_poses = []  # the plots need the paths only
    return m, rec


_PAPER = "controller.correction."
#: The correction blind to its own uncertainty: every estimated error
#: corrected, the obstacles kept a fixed margin away.
_BLIND = {_PAPER + "deadband": "none", _PAPER + "obstacle_band": "fixed"}
#: The ablation's rows: (label, mode, overrides). Algorithm 1 as the paper
#: writes it (the estimate at hand, the outward-only step rule, Eq. 7's
#: cubic on the old CoM), then this project's additions one at a time, the
#: last corrected row being the defaults.
ABLATION = [
    (
        "paper-exact",
        Mode.CORRECTED,
        {**_BLIND, _PAPER + "filter": "paper", _PAPER + "validator": "paper", _PAPER + "com_blend": "paper"},
    ),
    ("+ median filter", Mode.CORRECTED, {**_BLIND, _PAPER + "validator": "paper", _PAPER + "com_blend": "paper"}),
    ("+ full validator", Mode.CORRECTED, {**_BLIND, _PAPER + "com_blend": "paper"}),
    ("+ LIPM blend", Mode.CORRECTED, _BLIND),
    ("+ uncertainty", Mode.CORRECTED, {}),
    ("open-loop", Mode.OPEN_LOOP, {}),
    ("naive", Mode.NAIVE, {}),
]


def main(
    scenario: str,
    seeds: list[int],
    *,
    plant: str = "scenario",
    validator: str | None = None,
    plant_dt: float = CONTROL_PERIOD,
    out: Path = Path("out"),
    record: bool = True,
    overrides: dict | None = None,
    progress: bool = True,
    workers: int = 1,
    ablation: bool = False,
    robot: str | None = None,
) -> dict:
    """`workers` > 1 runs the co-simulations on a local process pool."""
    if ablation and validator is not None:
        raise SpecError("ablation", True, "sets the validator in its rows: give no validator with it")
    rows = ABLATION if ablation else [(m.value, m, {}) for m in Mode]
    check_workers(workers, len(rows) * len(seeds))
    # Every input is checked before the first run. The validator is the
    # corrected mode's only.
    jobs = []
    for label, mode, row_overrides in rows:
        for seed in seeds:
            spec = RunSpec(
                scenario,
                mode,
                plant,
                seed,
                plant_dt,
                validator if mode == Mode.CORRECTED else None,
                {**(overrides or {}), **row_overrides},
                robot,
            )
            cosim.prepare(spec, check_reach=(seed == seeds[0]))
            # One browser replay per row, of the first seed, with the recordings.
            where = out / _dirname(label) / f"seed_{seed}"
            jobs.append(CompareJob(label, spec, where, record, record and seed == seeds[0]))
    outputs.claim_out(out, "compare")
    # An earlier comparison's rows go: a row or a seed this one does not
    # run would otherwise stay beside the new ones.
    rows_ever = {_dirname(label) for label, _, _ in ABLATION} | {_dirname(m.value) for m in Mode}
    outputs.clear(out, outputs.WRITES["compare"], sorted(rows_ever))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), desc=f"compare {scenario}", unit="run")
    # The longest runs first, so that the last one does not run alone: the
    # naive mode usually falls early, the others walk to the end.
    order = sorted(jobs, key=lambda j: j.spec.mode == Mode.NAIVE)
    try:
        results = execute(order, run_job, workers=workers, on_result=lambda *_: bar is not None and bar.update(1))
    finally:
        if bar is not None:
            bar.close()
    done = {(j.row, j.spec.seed): r for j, r in zip(order, results)}
    mode_of = {label: str(mode) for label, mode, _ in rows}
    runs = [
        {"row": j.row, "mode": mode_of[j.row], "seed": j.spec.seed, "metrics": done[(j.row, j.spec.seed)][0]}
        for j in jobs
    ]
    records = {key: r[1] for key, r in done.items()}
    summary = {label: comparison.summarize([r["metrics"] for r in runs if r["row"] == label]) for label, _, _ in rows}
    result = {
        "scenario": scenario,
        "seeds": seeds,
        "plant": str(plant),
        "validator": str(validator) if validator else "scenario default",
        "ablation": ablation,
        "runs": runs,
        "summary": summary,
    }
    metrics.write_json(out / "comparison.json", result)
    (out / "comparison.md").write_text(comparison.markdown(scenario, seeds, runs, summary))
    comparison.plots(records, mode_of, out)
    return result


def _dirname(label: str) -> str:
    """A row's output directory: its label without spaces or signs."""
    return label.replace("+ ", "plus-").replace(" ", "-")
