"""`harness check`: walk a scenario and hold every run to its `[expect]`
bounds (rust/humanoid-core/src/expect.rs), for a user's own CI.

    report = harness.check(harness.RunSpec("paper", "corrected"))
    assert report.passed, report.table()

A bound is checked on each (mode, seed) run; the table gives each
expectation's worst seed. `junit_xml` writes one test case per (scenario,
mode, seed, expectation), in the JUnit XML that CI systems read.
"""

from __future__ import annotations

import math
import socket
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree as ET

from harness.results import Metrics
from harness.spec import Mode, RunSpec, SpecError

#: What each `[expect]` key measures, from a run's metrics; None where the
#: run has no such figure (a margin after an early fall), which fails.
MEASURES: dict[str, Callable[[Metrics], float | None]] = {
    "zmp_margin_p01_m": lambda m: m.zmp.p01_margin_m,
    "zmp_margin_min_m": lambda m: m.zmp.min_margin_m,
    "final_error_m": lambda m: m.final_error.xy_m,
    "footstep_error_max_m": lambda m: m.footstep_error_m.max,
    "zmp_tracking_rms_m": lambda m: m.stabilizer.zmp_tracking_rms_m,
    "falls": lambda m: int(m.fell),
    "obstacle_contacts": lambda m: m.obstacle_contacts,
    "corrections_rejected": lambda m: m.corrections.rejected,
    "ik_misses": lambda m: m.inverse_geometry.unreachable,
}


@dataclass(frozen=True)
class Line:
    """One bound on one run: `margin` is how far inside the bound the
    measured value is (negative: by how much it is broken)."""

    mode: str
    seed: int
    key: str
    at_least: bool
    bound: float
    measured: float | None
    run_dir: Path | None

    @property
    def margin(self) -> float:
        if self.measured is None or not math.isfinite(self.measured):
            return -math.inf
        return self.measured - self.bound if self.at_least else self.bound - self.measured

    @property
    def passed(self) -> bool:
        return self.margin >= 0.0

    def describe(self) -> str:
        sign = "≥" if self.at_least else "≤"
        shown = "none" if self.measured is None else f"{self.measured:g}"
        return f"{self.key} = {shown} on {self.mode} seed {self.seed}, the bound is {sign} {self.bound:g}"


@dataclass(frozen=True)
class CheckReport:
    """Every bound on every run of a check."""

    scenario: str
    lines: tuple[Line, ...]

    @property
    def passed(self) -> bool:
        return all(line.passed for line in self.lines)

    @property
    def failures(self) -> list[Line]:
        return [line for line in self.lines if not line.passed]

    def worst(self) -> list[Line]:
        """Per (mode, expectation), the seed with the smallest margin."""
        out: dict[tuple[str, str], Line] = {}
        for line in self.lines:
            key = (line.mode, line.key)
            if key not in out or line.margin < out[key].margin:
                out[key] = line
        return list(out.values())

    def table(self) -> str:
        """The summary: expectation, bound, measured (worst seed), margin,
        pass or fail; and for each failure, the run that shows it."""
        rows = [("mode", "expectation", "bound", "measured (worst seed)", "margin", "")]
        for line in self.worst():
            sign = "≥" if line.at_least else "≤"
            shown = "none" if line.measured is None else f"{line.measured:.4g} (seed {line.seed})"
            margin = "-" if not math.isfinite(line.margin) else f"{line.margin:+.4g}"
            rows.append(
                (line.mode, line.key, f"{sign} {line.bound:g}", shown, margin, "pass" if line.passed else "FAIL")
            )
        widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
        text = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
        for line in self.failures:
            where = ""
            if line.run_dir is not None:
                where = f": see {line.run_dir}/run.html and {line.run_dir}/run.rrd"
            text.append(f"FAIL {line.describe()}{where}")
        return "\n".join(text)


def _scenario(name: str, overrides: dict | None = None, robot: str | None = None):
    from harness import robots, scenarios

    path = scenarios.resolve(name)
    return scenarios.load(path, robots.load(robots.of_scenario(path, robot)), overrides)


def bounds_of(spec: RunSpec, expect: dict[str, float] | None = None):
    """The bounds `spec`'s mode is held to: the scenario's `[expect]`, with
    `expect` (key → bound, or `MODE.key` → bound) over it, checked by the
    core as the file's own table is."""
    overrides = dict(spec.overrides)
    for key, value in (expect or {}).items():
        overrides[f"expect.{key}"] = value
    return _scenario(spec.scenario, overrides, spec.robot).expect(spec.mode.value)


def default_modes(scenario: str, robot: str | None = None) -> list[str]:
    """The modes a check walks unless told: open loop and corrected, and
    naive if `[expect.naive]` exists, each where `[expect]` bounds it."""
    from harness._core import MODES

    sc = _scenario(scenario, robot=robot)
    wanted = {"open-loop", "corrected", *sc.expect_modes}
    return [m for m in MODES if m in wanted and sc.expect(m)] or ["open-loop", "corrected"]


def _lines(spec: RunSpec, bounds, metrics: Metrics, run_dir: Path | None) -> list[Line]:
    return [
        Line(spec.mode.value, spec.seed, b.key, b.at_least, b.value, MEASURES[b.key](metrics), run_dir) for b in bounds
    ]


def evaluate(
    spec: RunSpec, metrics: Metrics | dict, expect: dict[str, float] | None = None, run_dir: Path | None = None
) -> CheckReport:
    """A finished run (its `Metrics`, or the dict of metrics.json) held to
    `spec`'s bounds, without walking it again."""
    m = metrics if isinstance(metrics, Metrics) else Metrics.from_json(metrics)
    return CheckReport(spec.scenario, tuple(_lines(spec, bounds_of(spec, expect), m, run_dir)))


def check(spec: RunSpec, expect: dict[str, float] | None = None, out: str | Path | None = None) -> CheckReport:
    """Walks `spec` and holds it to its scenario's `[expect]` (with
    `expect` over it). With `out`, the run writes what `harness run` writes
    there, its replay included."""
    from harness.api import run

    bounds = bounds_of(spec, expect)
    if not bounds:
        raise SpecError("expect", spec.scenario, f"the scenario's [expect] holds no bound for {spec.mode.value}")
    result = run(spec, out, recording=out is not None, html=out is not None)
    return CheckReport(spec.scenario, tuple(_lines(spec, bounds, result.metrics, Path(out) if out else None)))


def check_many(
    specs: Sequence[RunSpec],
    out: Path,
    expect: dict[str, float] | None = None,
    *,
    workers: int = 1,
    progress: bool = False,
) -> CheckReport:
    """Every spec walked on `workers` processes (the pool `compare` uses),
    each into out/MODE/seed_N, and held to its bounds. Every spec and bound
    is checked before the first run."""
    from harness import outputs
    from harness.compare import CompareJob, run_job
    from harness.engine import execute
    from harness.pool import check_workers
    from harness.sim import cosim

    if not specs:
        raise SpecError("seeds", specs, "a check needs at least one run")
    scenario = specs[0].scenario
    # The seeds of a mode share its bounds: the scenario is read once per
    # (scenario, mode, overrides), not once per run.
    by_mode: dict[tuple, list] = {}
    bounds = {}
    for spec in specs:
        key = (spec.scenario, spec.mode, spec.overrides)
        if key not in by_mode:
            by_mode[key] = bounds_of(spec, expect)
        if not by_mode[key]:
            raise SpecError(
                "modes", spec.mode.value, f"the scenario's [expect] holds no bound for {spec.mode.value}: give one"
            )
        bounds[spec] = by_mode[key]
        cosim.prepare(spec, check_reach=spec.seed == specs[0].seed)
    check_workers(workers, len(specs))
    outputs.claim_out(out, "check")
    outputs.clear(out, outputs.WRITES["check"], [m.value for m in Mode])
    jobs = [
        CompareJob(spec.mode.value, spec, out / spec.mode.value / f"seed_{spec.seed}", True, True) for spec in specs
    ]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), desc=f"check {scenario}", unit="run")
    try:
        results = execute(jobs, run_job, workers=workers, on_result=lambda *_: bar is not None and bar.update(1))
    finally:
        if bar is not None:
            bar.close()
    lines = []
    for job, (m, _) in zip(jobs, results):
        lines.extend(_lines(job.spec, bounds[job.spec], Metrics.from_json(m), job.out))
    return CheckReport(scenario, tuple(lines))


def junit_xml(report: CheckReport, elapsed_s: float = 0.0) -> bytes:
    """The report as JUnit XML (the Apache Ant schema Jenkins, GitLab and
    GitHub Actions' reporters read): one suite, one case per (mode, seed,
    expectation), a failure carrying the measured value and the bound."""
    suites = ET.Element("testsuites")
    suite = ET.SubElement(
        suites,
        "testsuite",
        name=f"harness.check.{report.scenario}",
        package="harness.check",
        id="0",
        timestamp=time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime()),
        hostname=socket.gethostname() or "localhost",
        tests=str(len(report.lines)),
        failures=str(len(report.failures)),
        errors="0",
        time=f"{elapsed_s:.3f}",
    )
    ET.SubElement(suite, "properties")
    for line in report.lines:
        case = ET.SubElement(
            suite,
            "testcase",
            name=f"{line.mode}.seed_{line.seed}.{line.key}",
            classname=f"{report.scenario}.{line.mode}",
            time="0",
        )
        if not line.passed:
            failure = ET.SubElement(case, "failure", message=line.describe(), type="ExpectationFailed")
            failure.text = line.describe() + (f"\nrun: {line.run_dir}" if line.run_dir else "")
    ET.SubElement(suite, "system-out")
    ET.SubElement(suite, "system-err")
    return ET.tostring(suites, encoding="utf-8", xml_declaration=True)
