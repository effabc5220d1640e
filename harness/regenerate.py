"""`harness report`: every figure the README shows, regenerated from the
working tree, into `reports/`, and the README's generated tables rewritten
between their markers (`<!-- report:NAME -->` … `<!-- /report:NAME -->`).

- `open-loop`: each shipped scenario open loop on the nominal plant (on
  HRP-2's bush), `paper` at a 1 ms plant step and with its drift set
  (reports/open-loop.json);
- `bush`: the stabilizer's figures of the same runs;
- `robots`: `straight`, `turn`, `lateral` and `paper` open loop on the
  nominal plant on each robot (reports/robots.json), and `compare-jvrc1`:
  `harness compare --robot jvrc1` of `paper`, seeds 0–4
  (reports/jvrc1-paper-compare/);
- `compare`, `late`: `harness compare` of `paper` and of `paper-late`, seeds
  0–4 (reports/paper-compare/, reports/paper-late-compare/);
- `drift-sources`: `paper-random` open loop with each of its drift sources
  alone, none and all, and corrected with all (reports/drift-sources.json);
- `plants`: `paper-random` (`paper` without the hip-yaw stand-in), seeds
  0–9, on HRP-2's two bush presets each with corner and grid soles: open
  loop on the nominal plant and with its physical drift sources, and
  corrected with them (reports/plants.json);
- `ablation`: the ablation comparison of `paper`, seeds 0–9: the
  paper's scheme as written, each addition in turn, open loop and naive
  (reports/paper-ablation/);
- `naive-sweep`: the naive mode's Fig. 2 gain K (reports/paper-naive-sweep/);
- `sweep`: the motion-capture noise study (reports/paper-sweep/);
- `ankle-sweep`: the bush's tilt stiffness study (reports/paper-ankle-sweep/,
  reports/paper-rigid-sweep/);
- `reports/paper-replay.png`: the corrected `paper` walk in its run.html;
- `bench-ik` (and `bench-ik-jvrc1`), `bench-sim`, `bench-sweep`,
  `bench-compare`: the benchmarks' printed tables.

`tests/test_report.py` reruns the headline runs (seed 0) and checks them
against the committed JSON, and the README against both.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from harness import REPO_ROOT, scenarios
from harness._core import CONTROL_PERIOD
from harness.report import metrics
from harness.report.comparison import COLUMNS, cell

REPORTS = REPO_ROOT / "reports"
README = REPO_ROOT / "README.md"
#: The open-loop table's runs: (scenario, plant, plant time step).
OPEN_LOOP_RUNS = [(name, "nominal", CONTROL_PERIOD) for name in scenarios.shipped_names()] + [
    ("paper", "nominal", 0.001),
    ("paper", "scenario", CONTROL_PERIOD),
]
COMPARE_SEEDS = [0, 1, 2, 3, 4]
#: The robots table's walks: each scenario open loop on the nominal plant.
ROBOT_SCENARIOS = ("straight", "turn", "lateral", "paper")
ABLATION_SEEDS = list(range(10))


@dataclass(frozen=True)
class Study:
    """A sweep of the report: `sweep.make_tasks`'s arguments."""

    modes: tuple[str, ...]
    seeds: tuple[int, ...]
    vary: tuple[tuple[str, tuple], ...] = ()
    plant: str = "scenario"
    scenario: str = "paper"


NAIVE_SWEEP = Study(("naive",), tuple(range(5)), (("controller.naive.rate_gain", (0.25, 0.5, 1.0)),))
SWEEP = Study(("open-loop", "corrected"), tuple(range(20)), (("mocap.sigma_xy", (0.005, 0.01, 0.02)),))
#: How soft an ankle the stabilizer walks on: `paper` open loop with its
#: drift set, seeds 0-4, on bushes of five pitch stiffnesses, and on rigid
#: ankles (with the rigid ankles' settings).
ANKLE_SWEEP = Study(
    ("open-loop",), tuple(range(5)), (("plant.ankle_compliance.stiffness_pitch", (300, 450, 600, 1000, 3000)),)
)
RIGID_SWEEP = Study(("open-loop",), tuple(range(5)), plant="rigid")
#: `paper-random`'s [plant.random] sources one at a time: the others'
#: spreads set to zero (each seed draws the same value of a source whatever
#: the others' spreads are, so a row shows that very error's share).
_SPREADS_OFF = {
    "encoder zeros": ("plant.random.joint_offset_sigma",),
    "link masses and CoMs": ("plant.random.mass_scale_sigma", "plant.random.com_shift_sigma"),
    "friction": ("plant.random.friction",),
    "floor tilt": ("plant.random.slope_sigma_deg",),
}
DRIFT_SOURCE_SEEDS = [0, 1, 2, 3, 4]
#: The plants table: (label, overrides) of each plant, and its runs' (mode, plant).
PLANTS = [
    (f"{preset}, {contact}", {"plant.ankle_compliance.preset": preset, "plant.sole_contact": contact})
    for preset in ("benallegue-2014", "laas-2017")
    for contact in ("corners", "grid")
]
PLANT_RUNS = [("open-loop", "nominal"), ("open-loop", "scenario"), ("corrected", "scenario")]
PLANT_SEEDS = list(range(10))
#: The decision the plants table makes (the compliance issue's rule, fixed
#: before it was measured): if the LAAS bush drifts `paper-random` open loop
#: by this median or more from its physical sources alone, `paper`'s drift
#: set becomes the physical one.
PHYSICAL_DRIFT_RULE_M = 0.10


def _only(source: str) -> dict:
    """The overrides that leave `source` alone of paper-random's spreads."""
    out = {}
    for other, keys in _SPREADS_OFF.items():
        if other != source:
            out |= {k: [0.9, 0.9] if k.endswith(".friction") else 0.0 for k in keys}
    return out


#: (row label, mode, plant, overrides).
DRIFT_SOURCE_RUNS = (
    [("none", "open-loop", "nominal", {})]
    + [(source, "open-loop", "scenario", _only(source)) for source in _SPREADS_OFF]
    + [("all", "open-loop", "scenario", {}), ("all", "corrected", "scenario", {})]
)


def _cm(x) -> str:
    return "n/a" if x is None else f"{x * 100:.2f}"


def open_loop_row(m: dict) -> dict:
    """The figures of one open-loop run the README shows."""
    s = m["stabilizer"]
    return {
        "scenario": m["scenario"],
        "plant": m["plant"],
        "plant_dt_s": m["plant_dt_s"],
        "fell": m["fell"],
        "final_xy_m": m["final_error"]["xy_m"],
        "final_yaw_rad": m["final_error"]["yaw_rad"],
        "footstep_error_max_m": m["footstep_error_m"]["max"],
        "zmp_p01_margin_m": m["zmp"]["p01_margin_m"],
        "zmp_min_margin_m": m["zmp"]["min_margin_m"],
        "landings": f"{m['landings_measured']}/{m['steps_planned']}",
        "zmp_tracking_rms_m": s["zmp_tracking_rms_m"],
        "dcm_error_true_rms_m": s["dcm_error_true_rms_m"],
        "dcm_error_true_max_m": s["dcm_error_true_max_m"],
        "dcm_error_estimated_rms_m": s["dcm_error_estimated_rms_m"],
        "bush_max_tilt_rad": s["bush_max_tilt_rad"],
        "bush_max_shear_m": s["bush_max_shear_m"],
        "bush_max_torsion_rad": s["bush_max_torsion_rad"],
    }


def open_loop_markdown(rows: list[dict]) -> str:
    lines = [
        "| scenario | plant | plant step | fell | final error (cm) | footstep error max (cm) "
        "| ZMP margin p01 / min (cm) | landings |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['scenario']} | {r['plant']} | {r['plant_dt_s'] * 1000:g} ms | {'yes' if r['fell'] else 'no'} "
            f"| {_cm(r['final_xy_m'])} | "
            f"{_cm(r['footstep_error_max_m'])} | {_cm(r['zmp_p01_margin_m'])} / {_cm(r['zmp_min_margin_m'])} "
            f"| {r['landings']} |"
        )
    return "\n".join(lines) + "\n"


def stabilizer_markdown(rows: list[dict]) -> str:
    """The stabilizer's figures of the open-loop runs."""
    lines = [
        "| scenario | plant | plant step | ZMP tracking RMS (cm) | DCM error true RMS / max "
        "(cm) | DCM error estimated RMS (cm) | bush tilt / torsion max (mrad) | bush shear "
        "max (mm) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["bush_max_tilt_rad"] is None:
            angles = shear = "n/a"
        else:
            angles = f"{r['bush_max_tilt_rad'] * 1000:.1f} / {r['bush_max_torsion_rad'] * 1000:.1f}"
            shear = f"{r['bush_max_shear_m'] * 1000:.2f}"
        lines.append(
            f"| {r['scenario']} | {r['plant']} | {r['plant_dt_s'] * 1000:g} ms | {_cm(r['zmp_tracking_rms_m'])} | "
            f"{_cm(r['dcm_error_true_rms_m'])} / {_cm(r['dcm_error_true_max_m'])} | "
            f"{_cm(r['dcm_error_estimated_rms_m'])} "
            f"| {angles} | {shear} |"
        )
    return "\n".join(lines) + "\n"


def drift_source_rows(workers: int) -> list[dict]:
    """The drift-sources study's runs, one row per (source, mode, seed)."""
    from harness import engine, sweep

    path = scenarios.resolve("paper-random")
    tasks, labels = [], []
    for label, mode, plant, overrides in DRIFT_SOURCE_RUNS:
        for seed in DRIFT_SOURCE_SEEDS:
            tasks.append(sweep.Task(str(path), mode, seed, tuple(overrides.items()), plant))
            labels.append(label)
    rows = engine.execute(tasks, sweep.run_task, workers=workers)
    keep = (
        "mode",
        "seed",
        "status",
        "fell",
        "final_xy_m",
        "final_yaw_rad",
        "footstep_error_max_m",
        "zmp_p01_margin_m",
        "obstacle_contacts",
    )
    return [{"source": label, **{k: r.get(k) for k in keep}} for label, r in zip(labels, rows)]


def drift_sources_markdown(rows: list[dict]) -> str:
    import numpy as np

    lines = [
        "| drift source | mode | runs | final error median / max (cm) | final yaw median "
        "abs (deg) | footstep error max, median (cm) | falls | obstacle contacts | failed "
        "|",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["source"], r["mode"]), []).append(r)
    for (source, mode), rs in groups.items():
        ok = [r for r in rs if r["status"] != "error"]
        col = lambda key: np.array([r[key] for r in ok] or [np.nan], dtype=float)  # noqa: E731, B023
        xy, yaw, foot = col("final_xy_m"), np.degrees(np.abs(col("final_yaw_rad"))), col("footstep_error_max_m")
        lines.append(
            f"| {source} | {mode} | {len(rs)} | {_cm(float(np.median(xy)))} / {_cm(float(xy.max()))} "
            f"| {float(np.median(yaw)):.2f} | "
            f"{_cm(float(np.median(foot)))} | {sum(bool(r['fell']) for r in ok)} | "
            f"{sum(r['obstacle_contacts'] for r in ok)} "
            f"| {len(rs) - len(ok)} |"
        )
    return "\n".join(lines) + "\n"


def plant_rows(workers: int) -> list[dict]:
    """The plants study's runs, one row per (plant, mode, plant variant, seed)."""
    from harness import engine, sweep

    path = str(scenarios.resolve("paper-random"))
    tasks, labels = [], []
    for label, overrides in PLANTS:
        for mode, plant in PLANT_RUNS:
            for seed in PLANT_SEEDS:
                tasks.append(sweep.Task(path, mode, seed, tuple(overrides.items()), plant))
                labels.append((label, plant))
    keep = (
        "mode",
        "seed",
        "status",
        "fell",
        "final_xy_m",
        "zmp_p01_margin_m",
        "obstacle_contacts",
        "touchdown_shear_x_mean_m",
        "turn_yaw_slip_mean_rad",
    )
    rows = engine.execute(tasks, sweep.run_task, workers=workers)
    return [
        {"bush_and_soles": label, "plant": plant, **{k: r.get(k) for k in keep}}
        for (label, plant), r in zip(labels, rows)
    ]


def plants_markdown(rows: list[dict]) -> str:
    import numpy as np

    lines = [
        "| bush, soles | mode | plant | runs | final error median / max (cm) | falls | obstacle contacts "
        "| ZMP margin p01, worst (cm) | touchdown fore-aft shear, mean (mm) | stance sole yaw slip per "
        "turning step, mean (mrad) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["bush_and_soles"], r["mode"], r["plant"]), []).append(r)
    for (label, mode, plant), rs in groups.items():
        ok = [r for r in rs if r["status"] != "error"]
        col = lambda key: np.array([np.nan if r[key] is None else r[key] for r in ok] or [np.nan], dtype=float)  # noqa: E731, B023
        xy, p01 = col("final_xy_m"), col("zmp_p01_margin_m")
        shear, slip = col("touchdown_shear_x_mean_m"), col("turn_yaw_slip_mean_rad")
        lines.append(
            f"| {label} | {mode} | {'drift sources' if plant == 'scenario' else plant} | {len(rs)} "
            f"| {_cm(float(np.median(xy)))} / {_cm(float(np.max(xy)))} | {sum(bool(r['fell']) for r in ok)} "
            f"| {sum(r['obstacle_contacts'] or 0 for r in ok)} | {_cm(float(np.nanmin(p01)))} "
            f"| {float(np.nanmean(shear)) * 1000:.2f} | {float(np.nanmean(slip)) * 1000:.2f} |"
        )
    return "\n".join(lines) + "\n"


def plants_decision(rows: list[dict]) -> str:
    """The decision rule applied to the LAAS bush's runs, in a sentence."""
    import numpy as np

    physical = [
        r["final_xy_m"]
        for r in rows
        if r["bush_and_soles"].startswith("laas-2017") and r["mode"] == "open-loop" and r["plant"] == "scenario"
    ]
    median = float(np.median(physical))
    verdict = "at least" if median >= PHYSICAL_DRIFT_RULE_M else "under"
    return (
        f"The LAAS bush's open-loop `paper-random` drift from its physical sources, both soles: median "
        f"{_cm(median)} cm over {len(physical)} runs, {verdict} the rule's {_cm(PHYSICAL_DRIFT_RULE_M)} cm.\n"
    )


def ankle_sweep_markdown(bush: str, rigid: str) -> str:
    return bush + "\nRigid ankles (`--plant rigid`):\n\n" + rigid


def robots_markdown(rows: list[dict]) -> str:
    """Each robot's open-loop walks on the nominal plant, side by side."""
    lines = [
        "| robot | scenario | fell | landings | footstep error max (cm) | ZMP margin p01 / min (cm) "
        "| ZMP tracking RMS (cm) | final error (cm) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['robot']} | {r['scenario']} | {'yes' if r['fell'] else 'no'} | {r['landings']} | "
            f"{_cm(r['footstep_error_max_m'])} | {_cm(r['zmp_p01_margin_m'])} / {_cm(r['zmp_min_margin_m'])} | "
            f"{_cm(r['zmp_tracking_rms_m'])} | {_cm(r['final_xy_m'])} |"
        )
    return "\n".join(lines) + "\n"


def compare_markdown(summary: dict) -> str:
    head = "| mode | " + " | ".join(c[0] for c in COLUMNS) + " |"
    lines = [head, "|" + "---|" * (len(COLUMNS) + 1)]
    for mode, figs in summary.items():
        cells = [cell(fmt, figs[name]) for name, _, fmt in COLUMNS]
        lines.append(f"| {mode} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def ablation_rows(result: dict) -> list[dict]:
    """Per ablation row, its figures over the seeds."""
    import numpy as np

    out = []
    for row in result["summary"]:
        ms = [r["metrics"] for r in result["runs"] if r["row"] == row]
        xy = np.array([m["final_error"]["xy_m"] for m in ms])
        p01 = [m["zmp"]["p01_margin_m"] for m in ms if m["zmp"]["p01_margin_m"] is not None]
        low = [m["zmp"]["min_margin_m"] for m in ms if m["zmp"]["min_margin_m"] is not None]
        out.append(
            {
                "row": row,
                "runs": len(ms),
                "final_xy_median_m": float(np.median(xy)),
                "final_xy_p95_m": float(np.percentile(xy, 95)),
                "final_xy_max_m": float(xy.max()),
                "final_yaw_max_abs_rad": max(abs(m["final_error"]["yaw_rad"]) for m in ms),
                "max_error_xy_m": max(m["max_error_xy_m"] for m in ms),
                "zmp_p01_worst_m": min(p01) if p01 else None,
                "zmp_min_worst_m": min(low) if low else None,
                "applied": sum(m["corrections"]["applied"] for m in ms),
                "held": sum(m["corrections"]["by_reason"].get("within-deadband", 0) for m in ms),
                "withdrawn": sum(m["corrections"]["by_reason"].get("withdrawn", 0) for m in ms),
                "rejected": sum(m["corrections"]["rejected"] for m in ms),
                "falls": sum(bool(m["fell"]) for m in ms),
                "contacts": sum(m["obstacle_contacts"] for m in ms),
            }
        )
    return out


def ablation_markdown(rows: list[dict]) -> str:
    import math

    lines = [
        "| row | runs | final error median / p95 / max (cm) | final yaw max abs (deg) | max "
        "error along the way (cm) | ZMP margin p01 / min, worst (cm) | corrections applied "
        "/ rejected | held back by the deadband / withdrawn | falls | obstacle contacts |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['row']} | {r['runs']} | {_cm(r['final_xy_median_m'])} / {_cm(r['final_xy_p95_m'])} "
            f"/ {_cm(r['final_xy_max_m'])} | "
            f"{math.degrees(r['final_yaw_max_abs_rad']):.2f} | {_cm(r['max_error_xy_m'])} | "
            f"{_cm(r['zmp_p01_worst_m'])} "
            f"/ {_cm(r['zmp_min_worst_m'])} | "
            f"{r['applied']} / {r['rejected']} | {r['held']} / {r['withdrawn']} | {r['falls']} | {r['contacts']} |"
        )
    return "\n".join(lines) + "\n"


def _compare_into(out: Path, **kw) -> dict:
    """`harness compare` into `out` (emptied), its tables and plots only."""
    from harness import compare

    with tempfile.TemporaryDirectory() as tmp:
        result = compare.main(out=Path(tmp), record=False, progress=False, workers=os.cpu_count() or 1, **kw)
        if out.exists():
            shutil.rmtree(out)
        out.mkdir()
        for f in ("comparison.json", "comparison.md", "drift_compare.png", "path_compare.png"):
            shutil.copy(Path(tmp) / f, out / f)
    return result


def _sweep_into(name: str, study: Study) -> str:
    """`harness sweep` of `study` into reports/NAME (emptied); its summary table."""
    from harness import sweep

    out = REPORTS / name
    if out.exists():
        shutil.rmtree(out)
    vary = [(k, list(v)) for k, v in study.vary]
    tasks = sweep.make_tasks(study.scenario, list(study.modes), list(study.seeds), vary, study.plant)
    sweep.run_sweep(tasks, out, progress=False)
    return (out / "summary.md").read_text()


def replay_screenshot(png: Path) -> None:
    """The README's picture of the `paper` walk: the corrected run, seed 0,
    in its run.html replay at 9 s, between the bars."""
    from harness.report import replay
    from harness.sim import cosim
    from harness.spec import RunSpec

    rec = cosim.simulate(cosim.prepare(RunSpec("paper", "corrected", "scenario", 0)), cosim.SimOptions(until_s=12.0))
    with tempfile.TemporaryDirectory() as tmp:
        html = Path(tmp) / "run.html"
        replay.write(rec, html)
        (shot,), errors = replay.screenshots(html, [(9.0, True)])
    if errors:
        raise RuntimeError(f"the replay page reported script errors: {errors}")
    png.write_bytes(shot)


def replace_block(text: str, name: str, body: str) -> str:
    """`text` with the block between the markers of `name` replaced."""
    pattern = re.compile(rf"(<!-- report:{re.escape(name)} -->\n).*?(<!-- /report:{re.escape(name)} -->)", re.S)
    if not pattern.search(text):
        raise ValueError(f"README.md has no <!-- report:{name} --> block")
    return pattern.sub(lambda m: m.group(1) + body + m.group(2), text)


def block(text: str, name: str) -> str:
    m = re.search(rf"<!-- report:{re.escape(name)} -->\n(.*?)<!-- /report:{re.escape(name)} -->", text, re.S)
    if not m:
        raise ValueError(f"README.md has no <!-- report:{name} --> block")
    return m.group(1)


def _captured(fn) -> str:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        fn()
    return "```\n" + buf.getvalue() + "```\n"


def main() -> int:
    from harness.bench import compare as bench_compare
    from harness.bench import ik as bench_ik
    from harness.bench import sim as bench_sim
    from harness.bench import sweep as bench_sweep
    from harness.sim import cosim
    from harness.spec import RunSpec

    REPORTS.mkdir(exist_ok=True)
    text = README.read_text()

    print("open-loop runs ...", flush=True)
    rows = []
    for name, plant, dt in OPEN_LOOP_RUNS:
        rec = cosim.simulate(
            cosim.prepare(RunSpec(name, "open-loop", plant, 0, dt)), cosim.SimOptions(record_bodies=False)
        )
        rows.append(open_loop_row(metrics.compute(rec)))
    metrics.write_json(REPORTS / "open-loop.json", rows)
    text = replace_block(text, "open-loop", open_loop_markdown(rows))
    text = replace_block(text, "bush", stabilizer_markdown(rows))

    print("each robot's open-loop walks ...", flush=True)
    from harness import robots

    rows = []
    for robot in robots.names():
        for name in ROBOT_SCENARIOS:
            spec = RunSpec(name, "open-loop", "nominal", 0, robot=robot)
            rec = cosim.simulate(cosim.prepare(spec), cosim.SimOptions(record_bodies=False))
            rows.append({"robot": robot, **open_loop_row(metrics.compute(rec))})
    metrics.write_json(REPORTS / "robots.json", rows)
    text = replace_block(text, "robots", robots_markdown(rows))
    print("compare paper on jvrc1, seeds 0-4 ...", flush=True)
    result = _compare_into(REPORTS / "jvrc1-paper-compare", scenario="paper", seeds=COMPARE_SEEDS, robot="jvrc1")
    text = replace_block(text, "compare-jvrc1", compare_markdown(result["summary"]))

    for scenario, name in (("paper", "compare"), ("paper-late", "late")):
        print(f"compare {scenario}, seeds 0-4 ...", flush=True)
        result = _compare_into(REPORTS / f"{scenario}-compare", scenario=scenario, seeds=COMPARE_SEEDS)
        text = replace_block(text, name, compare_markdown(result["summary"]))

    print("ablation, seeds 0-9 ...", flush=True)
    result = _compare_into(REPORTS / "paper-ablation", scenario="paper", seeds=ABLATION_SEEDS, ablation=True)
    text = replace_block(text, "ablation", ablation_markdown(ablation_rows(result)))
    print("naive gain sweep ...", flush=True)
    text = replace_block(text, "naive-sweep", _sweep_into("paper-naive-sweep", NAIVE_SWEEP))

    print("drift sources ...", flush=True)
    rows = drift_source_rows(os.cpu_count() or 1)
    metrics.write_json(REPORTS / "drift-sources.json", rows)
    text = replace_block(text, "drift-sources", drift_sources_markdown(rows))

    print("plants, seeds 0-9 ...", flush=True)
    rows = plant_rows(os.cpu_count() or 1)
    metrics.write_json(REPORTS / "plants.json", rows)
    text = replace_block(text, "plants", plants_markdown(rows) + "\n" + plants_decision(rows))

    print("sweep ...", flush=True)
    text = replace_block(text, "sweep", _sweep_into("paper-sweep", SWEEP))

    print("ankle sweep ...", flush=True)
    parts = [
        _sweep_into(name, args)
        for name, args in (("paper-ankle-sweep", ANKLE_SWEEP), ("paper-rigid-sweep", RIGID_SWEEP))
    ]
    text = replace_block(text, "ankle-sweep", ankle_sweep_markdown(*parts))

    print("replay screenshot ...", flush=True)
    replay_screenshot(REPORTS / "paper-replay.png")

    print("benches ...", flush=True)
    text = replace_block(text, "bench-ik", _captured(bench_ik.main))
    text = replace_block(text, "bench-ik-jvrc1", _captured(lambda: bench_ik.main("jvrc1")))
    text = replace_block(text, "bench-sim", _captured(bench_sim.main))
    text = replace_block(text, "bench-sweep", _captured(bench_sweep.main))
    text = replace_block(text, "bench-compare", _captured(bench_compare.main))
    README.write_text(text)
    print(f"wrote {REPORTS}/ and the README's generated tables")
    return 0


def load_committed(scenario: str = "paper") -> tuple[list[dict], dict]:
    """The committed open-loop rows and a scenario's comparison.json, for the tests."""
    return json.loads((REPORTS / "open-loop.json").read_text()), json.loads(
        (REPORTS / f"{scenario}-compare" / "comparison.json").read_text()
    )
