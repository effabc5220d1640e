"""The README's tables and the committed study come from this tree: the
README shows exactly what `harness report` wrote into reports/, and the
headline runs, rerun here, give the committed figures.

Tolerance: a seeded run is deterministic on one machine; 1 mm on errors and
margins leaves room for another CPU's floating point, and none for a
changed result (a change in the controller or the plant moves these by
centimetres, or at least by several millimetres)."""

from __future__ import annotations

import json

import pytest

from harness import regenerate
from harness._core import MODES
from harness.report import metrics
from harness.sim import cosim
from harness.spec import RunSpec

TOL_M = 1e-3


def test_readme_tables_are_the_committed_reports():
    text = regenerate.README.read_text()
    rows, comp = regenerate.load_committed()
    assert regenerate.block(text, "open-loop") == regenerate.open_loop_markdown(rows)
    assert regenerate.block(text, "bush") == regenerate.stabilizer_markdown(rows)
    assert regenerate.block(text, "compare") == regenerate.compare_markdown(comp["summary"])
    sources = json.loads((regenerate.REPORTS / "drift-sources.json").read_text())
    assert regenerate.block(text, "drift-sources") == regenerate.drift_sources_markdown(sources)
    _, late = regenerate.load_committed("paper-late")
    assert regenerate.block(text, "late") == regenerate.compare_markdown(late["summary"])
    assert regenerate.block(text, "sweep") == (regenerate.REPORTS / "paper-sweep" / "summary.md").read_text()
    parts = [(regenerate.REPORTS / d / "summary.md").read_text() for d in ("paper-ankle-sweep", "paper-rigid-sweep")]
    assert regenerate.block(text, "ankle-sweep") == regenerate.ankle_sweep_markdown(*parts)
    assert comp["seeds"] == regenerate.COMPARE_SEEDS
    ablation = _ablation()
    assert ablation["seeds"] == regenerate.ABLATION_SEEDS and ablation["ablation"]
    assert regenerate.block(text, "ablation") == regenerate.ablation_markdown(regenerate.ablation_rows(ablation))
    assert (
        regenerate.block(text, "naive-sweep") == (regenerate.REPORTS / "paper-naive-sweep" / "summary.md").read_text()
    )
    # The benchmarks' timings cannot be pinned; their blocks must be the
    # benches' own output, each with its table header.
    for name, header in (
        ("bench-ik", "per-tick cost from Python"),
        ("bench-sim", "loop/bare"),
        ("bench-sweep", "runs/min"),
        ("bench-compare", "of the 1-worker time"),
    ):
        assert header in regenerate.block(text, name), name


def _ablation() -> dict:
    return json.loads((regenerate.REPORTS / "paper-ablation" / "comparison.json").read_text())


def _close(got, want, what):
    if want is None:
        assert got is None, what
    else:
        assert got == pytest.approx(want, abs=TOL_M), what


@pytest.mark.walk
@pytest.mark.parametrize("mode", MODES)
def test_the_compare_headline_runs_are_reproduced(mode):
    _, comp = regenerate.load_committed()
    want = next(r["metrics"] for r in comp["runs"] if r["mode"] == mode and r["seed"] == 0)
    got = metrics.compute(
        cosim.simulate(cosim.prepare(RunSpec("paper", mode, "scenario", 0)), cosim.SimOptions(record_bodies=False))
    )
    assert got["fell"] == want["fell"]
    _close(got["final_error"]["xy_m"], want["final_error"]["xy_m"], "final error")
    _close(got["max_error_xy_m"], want["max_error_xy_m"], "max error")
    _close(got["zmp"]["p01_margin_m"], want["zmp"]["p01_margin_m"], "ZMP p01")
    assert got["corrections"]["applied"] == want["corrections"]["applied"]
    assert got["obstacle_contacts"] == want["obstacle_contacts"]


@pytest.mark.walk
def test_the_open_loop_drift_row_is_reproduced():
    rows, _ = regenerate.load_committed()
    want = next(r for r in rows if r["scenario"] == "paper" and r["plant"] == "scenario")
    got = regenerate.open_loop_row(
        metrics.compute(
            cosim.simulate(
                cosim.prepare(RunSpec("paper", "open-loop", "scenario", 0)), cosim.SimOptions(record_bodies=False)
            )
        )
    )
    assert got["fell"] == want["fell"] and got["landings"] == want["landings"]
    for k in ("final_xy_m", "footstep_error_max_m", "zmp_p01_margin_m", "zmp_min_margin_m"):
        _close(got[k], want[k], k)


@pytest.mark.walk
def test_the_paper_exact_ablation_row_is_reproduced():
    """Algorithm 1 as written, seed 0, against the committed ablation."""
    from harness.compare import ABLATION

    label, mode, overrides = ABLATION[0]
    want = next(r["metrics"] for r in _ablation()["runs"] if r["row"] == label and r["seed"] == 0)
    got = metrics.compute(
        cosim.simulate(
            cosim.prepare(RunSpec("paper", mode, "scenario", 0, overrides=overrides)),
            cosim.SimOptions(record_bodies=False),
        )
    )
    assert got["fell"] == want["fell"]
    _close(got["final_error"]["xy_m"], want["final_error"]["xy_m"], "final error")
    _close(got["zmp"]["p01_margin_m"], want["zmp"]["p01_margin_m"], "ZMP p01")
    assert (got["corrections"]["applied"], got["corrections"]["rejected"]) == (
        want["corrections"]["applied"],
        want["corrections"]["rejected"],
    )
