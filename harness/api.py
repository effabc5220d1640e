"""The Python API: one run, or many, from `RunSpec`s.

    import harness
    result = harness.run(harness.RunSpec("straight"))
    print(result.metrics.final_error.xy_m, result.metrics.zmp.p01_margin_m)

Drake is imported when a run starts, not when `harness` is.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from harness.results import Metrics
from harness.spec import RunSpec, SpecError

if TYPE_CHECKING:
    from harness.sim.cosim import RunRecord


@dataclass
class RunResult:
    """A finished run: its spec, its metrics and what it recorded tick by
    tick (`record.t`, `record.waist`, `record.cop`, `record.margin`, …;
    `record.corrections` is the decision log)."""

    spec: RunSpec
    metrics: Metrics
    record: RunRecord


def run(
    spec: RunSpec,
    out: str | Path | None = None,
    *,
    recording: bool = False,
    html: bool = False,
    progress: bool = False,
    until_s: float | None = None,
) -> RunResult:
    """Checks `spec`, then walks it in Drake to the plan's end, a fall or
    `until_s` seconds. With `out`, writes what `harness run` writes there
    (metrics.json, corrections.jsonl, plots; run.rrd with `recording`,
    run.html with `html`)."""
    from harness.report import metrics as metrics_mod
    from harness.sim import cosim

    if not isinstance(spec, RunSpec):
        raise SpecError("spec", spec, "must be a harness.RunSpec")
    world = cosim.prepare(spec)
    if out is not None:
        if until_s is not None:
            raise SpecError("until_s", until_s, "a run written to a directory walks the whole plan")
        from harness.run_output import run_to_dir

        m, rec = run_to_dir(world, Path(out), progress=progress, record=recording, html=html)
    else:
        rec = cosim.simulate(world, cosim.SimOptions(record_bodies=False, progress=progress, until_s=until_s))
        m = metrics_mod.compute(rec)
    return RunResult(spec, Metrics.from_json(m), rec)


def _run_one(spec: RunSpec) -> RunResult:
    """A worker's run: checked already by the parent, the reach included."""
    from harness.report import metrics as metrics_mod
    from harness.sim import cosim

    rec = cosim.simulate(cosim.prepare(spec, check_reach=False), cosim.SimOptions(record_bodies=False))
    return RunResult(spec, Metrics.from_json(metrics_mod.compute(rec)), rec)


def execute(
    specs: Sequence[RunSpec],
    *,
    workers: int | None = None,
    engine: str = "local",
    address: str | None = None,
) -> list[RunResult]:
    """Every spec walked, on `workers` local processes (default: the cores)
    or on Ray (`engine="ray"`, a local instance or `address`). Every spec is
    checked, and each walk's reach once, before the first run; the results
    come back in the specs' order. Ctrl-C raises `harness.Interrupted`.
    The local workers are spawned processes, which import the calling
    script: a script calls this under `if __name__ == "__main__"`."""
    from harness import engine as engine_mod
    from harness.sim import cosim

    specs = list(specs)
    for s in specs:
        if not isinstance(s, RunSpec):
            raise SpecError("specs", s, "must be harness.RunSpec values")
    walks = set()
    for s in specs:
        walk = (str(s.scenario), s.mode, s.plant, s.key, s.validator)
        cosim.prepare(s, check_reach=walk not in walks)
        walks.add(walk)
    return engine_mod.execute(specs, _run_one, workers=workers, engine=engine, address=address)
