"""`harness sweep`: Monte Carlo over seeds, modes and scenario parameters.

A task is one co-simulation, identified by its key: the scenario (name and
the hash of its file), the plant, the plant time step, the mode, the seed
and the parameter values. The engine only schedules tasks: `local` is a
process pool on this machine, `ray` the same tasks on a Ray cluster (a
local instance by default). Each finished task appends one JSON line to
DIR/runs.jsonl at once, so a sweep that is interrupted resumes where it
stopped; runs.csv, summary.md and the plots are written from that file at
the end. DIR/sweep.json names the sweep a directory holds, so that a
different sweep is never mixed into it.

A mode runs once per value of the parameters it reads: open loop reads no
`mocap.*` key, the naive mode alone reads `controller.naive.*` and the
corrected mode alone `controller.correction.*`; every mode reads
`controller.estimator.*` and `controller.stabilizer.*`. A varied key a mode
does not read is "n/a" in its rows.
"""

from __future__ import annotations

import csv
import dataclasses
import itertools
import json
import os
import shutil
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import harness
from harness import MODELS_DIR, outputs
from harness._core import CONTROL_PERIOD
from harness.engine import check_engine, execute
from harness.report import metrics
from harness.sim import cosim
from harness.spec import Mode, Plant, RunSpec, SpecError

#: Final error at or under this, no fall and no obstacle contact: a success.
SUCCESS_XY_M = 0.02


@dataclass(frozen=True)
class Task:
    scenario: str
    mode: str
    seed: int
    #: ((dotted key, value), ...) of the varied keys this mode reads: a
    #: mode that does not read one runs once, with no value for it.
    params: tuple
    plant: str = "scenario"
    plant_dt: float = CONTROL_PERIOD
    #: Hash of the scenario file's text (cosim.RunSetup.scenario_hash without overrides).
    scenario_hash: str = ""
    #: The robot that walks (resolved: the flag's, the scenario's or HRP-2).
    robot: str = "hrp2"

    @property
    def overrides(self) -> dict:
        return dict(self.params)

    @property
    def key(self) -> str:
        return json.dumps(
            [
                self.scenario_hash,
                self.plant,
                self.plant_dt,
                self.mode,
                self.seed,
                [list(p) for p in self.params],
                self.robot,
            ]
        )


def parse_vary(items: list[str]) -> list[tuple[str, list]]:
    """KEY=V1,V2,... → [(key, [values])]; values are numbers where they
    parse, true and false bools, strings otherwise."""
    out = []
    for item in items:
        if "=" not in item:
            raise SpecError("vary", item, "must be KEY=V1,V2,...")
        key, vals = item.split("=", 1)
        key = key.strip()
        if not vals.strip():
            raise SpecError("vary", item, "gives no values")
        values = []
        for v in vals.split(","):
            v = v.strip()
            try:
                values.append(int(v) if v.lstrip("-").isdigit() else float(v))
            except ValueError:
                values.append({"true": True, "false": False}.get(v.lower(), v))
        if any(k == key for k, _ in out):
            raise SpecError("vary", key, "is given twice")
        seen = set()
        for v in values:
            # 1 and 1.0 are one value, though spelt apart; true is not 1.
            same = ("bool", v) if isinstance(v, bool) else ("str", v) if isinstance(v, str) else ("number", float(v))
            if same in seen:
                raise SpecError("vary", item, f"repeats the value {v}")
            seen.add(same)
        out.append((key, values))
    return out


def make_tasks(
    scenario: str,
    modes: list[str],
    seeds: list[int],
    vary: list[tuple[str, list]],
    plant: str = "scenario",
    plant_dt: float = CONTROL_PERIOD,
    robot: str | None = None,
) -> list[Task]:
    """The cross product, each mode over the keys it reads only, every
    value checked against every mode that reads it before any run starts."""
    modes = [_mode(m) for m in modes]
    if len(set(modes)) != len(modes):
        raise SpecError("modes", ",".join(modes), "names a mode twice")
    if not seeds:
        raise SpecError("seeds", seeds, "must name at least one seed")
    keys = [k for k, _ in vary]
    for key in keys:
        if not any(m.reads(key) for m in modes):
            names = ", ".join(m.value for m in modes)
            raise SpecError("vary", key, f"is read by none of the modes ({names}): every value would walk the same")
    first = cosim.prepare(RunSpec(scenario, modes[0], plant, seeds[0], plant_dt, robot=robot))  # the walk itself, once
    robot = first.setup.robot
    for key in keys:
        _check_kept(key, first.setup.plant_label)
    path, digest = str(first.setup.scenario_path), cosim.scenario_hash(first.setup.scenario_path, {})
    # Every value with every mode: the scenario checks all its tables in
    # any mode, and each mode adds its own checks (the motion capture's
    # supply for the corrected mode, the naive gain against its rate), so a
    # bad value never hides behind the first mode.
    for m in modes:
        for combo in itertools.product(*[v for _, v in vary]):
            overrides = dict(zip(keys, combo))
            try:
                spec = RunSpec(path, m, plant, seeds[0], plant_dt, overrides=overrides, robot=robot)
                cosim.prepare(spec, check_reach=False)
            except (ValueError, FileNotFoundError) as e:
                where = ", ".join(f"{k}={v}" for k, v in overrides.items()) or "no varied key"
                raise ValueError(f"{e} (mode {m}, with {where})") from None
    tasks = []
    for m in modes:
        read = [(k, values) for k, values in vary if m.reads(k)]
        for combo in itertools.product(*[v for _, v in read]):
            params = tuple(zip([k for k, _ in read], combo))
            tasks += [Task(path, m.value, s, params, plant, plant_dt, digest, robot) for s in seeds]
    return tasks


def _check_kept(key: str, plant: Plant) -> None:
    """A varied `plant.*` key that the plant variant throws away would run
    one walk per value and report them apart."""
    kept = ("plant.rigid_ankles", "plant.sole_contact")  # the robot's, kept by the nominal plant
    robot = key.startswith("plant.ankle_compliance.") or key in kept
    if plant is Plant.NOMINAL and key.startswith("plant.") and not robot:
        raise SpecError("vary", key, "the nominal plant has no drift source, so every value would walk the same")
    if plant is Plant.RIGID and key.startswith("plant.ankle_compliance."):
        raise SpecError("vary", key, "the rigid plant has no bush, so every value would walk the same")


def _mode(word: str) -> Mode:
    try:
        return Mode(word.strip() if isinstance(word, str) else word)
    except ValueError:
        raise SpecError("modes", word, f"must be one of {', '.join(m.value for m in Mode)}") from None


def run_task(task: Task) -> dict:
    """One co-simulation → one row. Never raises: a crash is a row too."""
    row = {
        "key": task.key,
        "scenario": Path(task.scenario).stem,
        "mode": task.mode,
        "seed": task.seed,
        **{f"param:{k}": v for k, v in task.params},
    }
    t0 = time.perf_counter()
    try:
        spec = RunSpec(
            task.scenario, task.mode, task.plant, task.seed, task.plant_dt, overrides=task.overrides, robot=task.robot
        )
        world = cosim.prepare(spec, check_reach=False)
        rec = cosim.simulate(world, cosim.SimOptions(record_bodies=False))
        m = metrics.compute(rec)
        row.update(
            status="fell" if m["fell"] else "ok",
            fell=m["fell"],
            final_xy_m=m["final_error"]["xy_m"],
            final_x_m=m["final_error"]["x_m"],
            final_y_m=m["final_error"]["y_m"],
            final_yaw_rad=m["final_error"]["yaw_rad"],
            max_error_xy_m=m["max_error_xy_m"],
            footstep_error_max_m=m["footstep_error_m"]["max"],
            zmp_p01_margin_m=m["zmp"]["p01_margin_m"],
            zmp_min_margin_m=m["zmp"]["min_margin_m"],
            obstacle_contacts=m["obstacle_contacts"],
            corrections_applied=m["corrections"]["applied"],
            corrections_rejected=m["corrections"]["rejected"],
            touchdown_shear_x_mean_m=m["compliance"]["touchdown_shear_x_mean_m"],
            turn_yaw_slip_mean_rad=m["compliance"]["turn_yaw_slip_mean_rad"],
            sim_time_s=m["sim_time_s"],
        )
        row["success"] = (not m["fell"]) and m["obstacle_contacts"] == 0 and m["final_error"]["xy_m"] <= SUCCESS_XY_M
    except Exception as e:  # noqa: BLE001 - a crashed run is recorded, the sweep goes on
        row.update(
            status="error", error=f"{type(e).__name__}: {e}", traceback=traceback.format_exc(limit=3), success=False
        )
    row["wall_s"] = time.perf_counter() - t0
    row["pid"] = os.getpid()
    row["env"] = Path(sys.prefix).name  # the Python environment that ran it, by name
    return row


#: What every row of runs.jsonl holds, a crashed run's too (`run_task`).
ROW_FIELDS = ("key", "scenario", "mode", "seed", "status")


def read_log(path: Path) -> list[dict]:
    """The rows of runs.jsonl, the last of each key winning. A line cut by
    an interruption can only be the last one, and `repair_log` removes it
    first; any other malformed line is an error naming it."""
    rows: dict[str, dict] = {}
    if not path.exists():
        return []
    for n, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip():
            continue
        try:
            r = json.loads(line)
            missing = [f for f in ROW_FIELDS if f not in r]
        except (json.JSONDecodeError, TypeError):
            r, missing = None, ROW_FIELDS
        if r is None or not isinstance(r, dict) or missing:
            lacks = f" (it lacks {', '.join(missing)})" if r is not None else ""
            raise ValueError(f"{path} line {n} is not a run record{lacks}: {line[:80]!r}")
        rows[r["key"]] = r
    return list(rows.values())


def repair_log(path: Path) -> bool:
    """Drops a last line that a kill cut mid-write; True if it did."""
    if not path.exists():
        return False
    data = path.read_bytes()
    if not data or data.endswith(b"\n"):
        return False
    cut = data.rfind(b"\n") + 1
    path.write_bytes(data[:cut])
    return True


def done_keys(path: Path) -> set:
    """Keys of the runs that finished; error rows are run again."""
    return {r["key"] for r in read_log(path) if r.get("status") != "error"}


def varied_keys(tasks: list[Task]) -> list[str]:
    """The sweep's varied keys that some mode reads, in the order given."""
    return list(dict.fromkeys(k for t in tasks for k, _ in t.params))


def _sweep_identity(tasks: list[Task]) -> dict:
    t = tasks[0]
    return {
        "scenario": Path(t.scenario).stem,
        "scenario_hash": t.scenario_hash,
        "robot": t.robot,
        "plant": t.plant,
        "plant_dt": t.plant_dt,
        "modes": sorted({x.mode for x in tasks}),
        "seeds": sorted({x.seed for x in tasks}),
        "vary": sorted(varied_keys(tasks)),
    }


def claim_out(out: Path, tasks: list[Task], resume: bool = False, force: bool = False) -> None:
    """Checks that `out` is empty or holds this sweep. A different sweep is
    refused unless `force` (its rows are discarded) or `resume` (the new
    sweep's rows are added; its keys differ, so none is mixed up)."""
    outputs.claim_out(out, "sweep")
    manifest, log = out / "sweep.json", out / "runs.jsonl"
    ident = _sweep_identity(tasks)
    if log.exists() and log.stat().st_size:
        old = _manifest(manifest)
        if old != ident:
            if force:
                log.unlink()
            elif not resume:
                was = (
                    f"scenario {old['scenario']} ({old['scenario_hash']}), plant {old['plant']}, modes "
                    f"{','.join(old['modes'])}"
                    if old
                    else "a sweep whose sweep.json is missing"
                )
                reason = f"holds a different sweep ({was}): force replaces it, resume adds to it"
                raise SpecError("out", str(out), reason)
    manifest.write_text(json.dumps(ident, indent=2) + "\n")


#: The fields of sweep.json, as `_sweep_identity` writes them.
_IDENTITY = ("scenario", "scenario_hash", "robot", "plant", "plant_dt", "modes", "seeds", "vary")


def _manifest(path: Path) -> dict | None:
    """The sweep a directory's sweep.json names; None without one, and an
    error naming the file when it is not one."""
    if not path.exists():
        return None
    try:
        old = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise SpecError("out", str(path.parent), f"{path} is not a sweep manifest ({e}): remove it or force") from None
    if not isinstance(old, dict) or sorted(old) != sorted(_IDENTITY):
        raise SpecError("out", str(path.parent), f"{path} lacks the fields of a sweep ({', '.join(_IDENTITY)})")
    return old


#: The scenario files' folder in the shipped working directory.
SHIPPED_SCENARIOS = "scenario"


def ship(tasks: list[Task], stage: Path) -> list[Task]:
    """Copies what a cluster worker needs of this project into `stage`, to
    be Ray's `working_dir`: the `harness` package with its built extension
    (which sits beside the package's modules), the models, and the sweep's
    scenario file. Returns the tasks with the scenario at a path relative to
    it (the workers start in their copy). A node needs only Python 3.12
    with Ray and Drake (README)."""
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(Path(harness.__file__).parent, stage / "harness", ignore=ignore)
    shutil.copytree(MODELS_DIR, stage / "models", ignore=ignore)
    (stage / SHIPPED_SCENARIOS).mkdir()
    scenario = Path(tasks[0].scenario)  # a sweep walks one scenario (make_tasks)
    shutil.copy2(scenario, stage / SHIPPED_SCENARIOS / scenario.name)
    return [dataclasses.replace(t, scenario=f"{SHIPPED_SCENARIOS}/{scenario.name}") for t in tasks]


def run_sweep(
    tasks: list[Task],
    out: Path,
    engine: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
    resume: bool = False,
    force: bool = False,
) -> list[dict]:
    if resume and force:
        raise SpecError("resume", True, "and force say opposite things: give one")
    engine, workers = check_engine(engine, workers, address, len(tasks))  # before anything is written
    claim_out(out, tasks, resume, force)
    log = out / "runs.jsonl"
    if repair_log(log):
        print(f"note: dropped the cut last line of {log} (an interrupted write); that run is done again")
    done = done_keys(log)
    todo = [t for t in tasks if t.key not in done]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), desc="sweep", unit="run")
    failures = 0

    def on_row(_task, row):
        nonlocal failures
        with open(log, "a") as f:
            f.write(json.dumps(row, allow_nan=False) + "\n")
            f.flush()
        if row["status"] != "ok":
            failures += 1
        if bar is not None:
            bar.set_postfix(fell_or_failed=failures)
            bar.update(1)

    try:
        execute(todo, run_task, workers=workers, engine=engine, address=address, on_result=on_row, ship=ship)
    finally:
        if bar is not None:
            bar.close()
    keys = {t.key for t in tasks}
    rows = [r for r in read_log(log) if r["key"] in keys]
    write_outputs(rows, varied_keys(tasks), out)
    return rows


CSV_FIELDS = [
    "scenario",
    "mode",
    "seed",
    "status",
    "success",
    "fell",
    "final_xy_m",
    "final_x_m",
    "final_y_m",
    "final_yaw_rad",
    "max_error_xy_m",
    "footstep_error_max_m",
    "zmp_p01_margin_m",
    "zmp_min_margin_m",
    "obstacle_contacts",
    "corrections_applied",
    "corrections_rejected",
    "sim_time_s",
    "wall_s",
    "error",
]


def write_outputs(rows: list[dict], params: list[str], out: Path) -> None:
    rows = sorted(rows, key=lambda r: (r["mode"], [str(r.get(f"param:{p}")) for p in params], r["seed"]))
    fields = ["scenario", "mode", *[f"param:{p}" for p in params], *CSV_FIELDS[2:]]
    with open(out / "runs.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    groups = summarize(rows, params)
    (out / "summary.md").write_text(summary_markdown(groups, params))
    metrics.write_json(out / "summary.json", groups)
    _plots(rows, params, groups, out)


def summarize(rows: list[dict], params: list[str]) -> list[dict]:
    """Per mode and parameter value: final error median/p95/max over runs that
    finished (fallen runs included; crashed runs have none), rates, ZMP p01."""
    out = []
    keyf = lambda r: (r["mode"], *[r.get(f"param:{p}") for p in params])  # noqa: E731
    # Numbers in numeric order (300 before 1000), words after them.
    order = lambda key: [(isinstance(v, str), 0 if isinstance(v, str) or v is None else v, str(v)) for v in key]  # noqa: E731
    for key in sorted({keyf(r) for r in rows}, key=order):
        g = [r for r in rows if keyf(r) == key]
        errs = np.array([r["final_xy_m"] for r in g if r.get("final_xy_m") is not None])
        p01 = np.array([r["zmp_p01_margin_m"] for r in g if r.get("zmp_p01_margin_m") is not None])
        out.append(
            {
                "mode": key[0],
                **{p: v for p, v in zip(params, key[1:])},
                "runs": len(g),
                "final_xy_median_m": float(np.median(errs)) if len(errs) else None,
                "final_xy_p95_m": float(np.percentile(errs, 95)) if len(errs) else None,
                "final_xy_max_m": float(np.max(errs)) if len(errs) else None,
                "fall_rate": sum(bool(r.get("fell")) for r in g) / len(g),
                "error_rate": sum(r["status"] == "error" for r in g) / len(g),
                "success_rate": sum(bool(r.get("success")) for r in g) / len(g),
                "zmp_p01_margin_median_m": float(np.median(p01)) if len(p01) else None,
            }
        )
    return out


def summary_markdown(groups: list[dict], params: list[str]) -> str:
    head = [
        "mode",
        *params,
        "runs",
        "final error median (cm)",
        "p95 (cm)",
        "max (cm)",
        "fall rate",
        "success rate",
        "ZMP margin p01, median (cm)",
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    cm = lambda x: "n/a" if x is None else f"{x * 100:.2f}"  # noqa: E731
    for g in groups:
        cells = [
            g["mode"],
            *["n/a" if g[p] is None else str(g[p]) for p in params],
            str(g["runs"]),
            cm(g["final_xy_median_m"]),
            cm(g["final_xy_p95_m"]),
            cm(g["final_xy_max_m"]),
            f"{g['fall_rate']:.2f}",
            f"{g['success_rate']:.2f}",
            cm(g["zmp_p01_margin_median_m"]),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    note = (
        f"Success: final waist error ≤ {SUCCESS_XY_M * 100:.0f} cm, no fall, no obstacle contact. "
        "Crashed runs count as failures."
    )
    if any(g.get(p) is None for g in groups for p in params):
        note += " n/a: the mode does not read that key, so it ran once, not once per value."
    return "\n".join(lines) + "\n\n" + note + "\n"


def _plots(rows, params, groups, out: Path) -> None:
    from matplotlib.figure import Figure

    modes = sorted({r["mode"] for r in rows})
    fig = Figure(figsize=(8, 5))
    ax = fig.subplots()
    data = [[r["final_xy_m"] * 100 for r in rows if r["mode"] == m and r.get("final_xy_m") is not None] for m in modes]
    ax.boxplot(data, showfliers=True)
    ax.set_xticks(range(1, len(modes) + 1), modes)
    ax.set_yscale("log")
    ax.axhline(SUCCESS_XY_M * 100, color="g", ls="--", lw=0.8, label="success bound")
    ax.set_ylabel("final waist error (cm, log)")
    ax.set_title("final error distribution per mode (all seeds and parameter values)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "error_distribution.png", dpi=110)
    for p in params:
        fig = Figure(figsize=(7, 4.5))
        ax = fig.subplots()
        for m in modes:
            vals = sorted({g[p] for g in groups if g["mode"] == m}, key=lambda v: (isinstance(v, str), v))
            rates = [np.mean([g["success_rate"] for g in groups if g["mode"] == m and g[p] == v]) for v in vals]
            if vals == [None]:
                ax.axhline(rates[0], ls=":", color="gray", label=f"{m} (does not read {p})")
                continue
            ax.plot([str(v) for v in vals], rates, marker="o", label=m)
        ax.set_ylim(-0.05, 1.05)
        ax.set_xlabel(p, parse_math=False)
        ax.set_ylabel("success rate")
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / f"success_vs_{p.replace('.', '_')}.png", dpi=110)
