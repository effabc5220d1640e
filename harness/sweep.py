"""`harness sweep`: Monte Carlo over seeds, modes and scenario parameters.

A task is one co-simulation, identified by (mode, seed, parameter values).
The engine only schedules tasks: `local` is a process pool on this machine,
`ray` the same tasks on a Ray cluster (a local instance by default). Each
finished task appends one JSON line to DIR/runs.jsonl at once, so a sweep
that is interrupted resumes where it stopped; runs.csv, summary.md and the
plots are written from that file at the end.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
import os
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness import cosim, metrics

#: Final error at or under this, no fall and no obstacle contact: a success.
SUCCESS_XY_M = 0.02


@dataclass(frozen=True)
class Task:
    scenario: str
    mode: str
    seed: int
    params: tuple  # ((dotted key, value), ...)
    plant: str = "scenario"

    @property
    def key(self) -> str:
        return json.dumps([self.mode, self.seed, [list(p) for p in self.params]])


def parse_vary(items: list[str]) -> list[tuple[str, list]]:
    """KEY=V1,V2,... → [(key, [values])]; values are numbers where they parse."""
    out = []
    for item in items:
        if "=" not in item:
            raise ValueError(f"--vary {item!r} must be KEY=V1,V2,...")
        key, vals = item.split("=", 1)
        key = key.strip()
        if not vals.strip():
            raise ValueError(f"--vary {item!r} gives no values")
        values = []
        for v in vals.split(","):
            v = v.strip()
            try:
                values.append(int(v) if v.lstrip("-").isdigit() else float(v))
            except ValueError:
                values.append({"true": True, "false": False}.get(v.lower(), v))
        if any(k == key for k, _ in out):
            raise ValueError(f"--vary {key} is given twice")
        out.append((key, values))
    return out


def make_tasks(scenario: str, modes: list[str], seeds: list[int], vary: list[tuple[str, list]], plant: str = "scenario") -> list[Task]:
    """The cross product, each combination checked before any run starts."""
    for m in modes:
        if m not in cosim.MODES:
            raise ValueError(f"--modes: {m!r} is not one of {', '.join(cosim.MODES)}")
    keys = [k for k, _ in vary]
    combos = list(itertools.product(*[v for _, v in vary])) or [()]
    for combo in combos:
        overrides = dict(zip(keys, combo))
        for m in modes:
            try:
                cosim.prepare(scenario, m, plant, seeds[0], 0.005, None, overrides)
            except (ValueError, FileNotFoundError) as e:
                where = ", ".join(f"{k}={v}" for k, v in overrides.items()) or "no --vary"
                raise ValueError(f"{e} (with {where})") from None
    return [Task(scenario, m, s, tuple(zip(keys, combo)), plant) for combo in combos for m in modes for s in seeds]


def run_task(task: Task) -> dict:
    """One co-simulation → one row. Never raises: a crash is a row too."""
    row = {"key": task.key, "mode": task.mode, "seed": task.seed, **{f"param:{k}": v for k, v in task.params}}
    t0 = time.perf_counter()
    try:
        model, sc, setup = cosim.prepare(task.scenario, task.mode, task.plant, task.seed, 0.005, None, dict(task.params))
        rec = cosim.simulate(model, sc, setup, record_bodies=False)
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
            sim_time_s=m["sim_time_s"],
        )
        row["success"] = (not m["fell"]) and m["obstacle_contacts"] == 0 and m["final_error"]["xy_m"] <= SUCCESS_XY_M
    except Exception as e:  # noqa: BLE001 - a crashed run is recorded, the sweep goes on
        row.update(status="error", error=f"{type(e).__name__}: {e}", traceback=traceback.format_exc(limit=3), success=False)
    row["wall_s"] = time.perf_counter() - t0
    row["pid"] = os.getpid()
    return row


def done_keys(path: Path) -> set:
    if not path.exists():
        return set()
    keys = set()
    for line in path.read_text().splitlines():
        try:
            keys.add(json.loads(line)["key"])
        except (json.JSONDecodeError, KeyError):
            continue  # a line cut by an interruption is run again
    return keys


def load_rows(path: Path) -> list[dict]:
    rows, seen = [], set()
    for line in path.read_text().splitlines() if path.exists() else []:
        try:
            r = json.loads(line)
        except json.JSONDecodeError:
            continue
        if r["key"] not in seen:
            seen.add(r["key"])
            rows.append(r)
    return rows


def _local(tasks, workers, on_row):
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    # Spawned workers: Drake and the Rust extension are not fork-safe.
    with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as pool:
        futures = [pool.submit(run_task, t) for t in tasks]
        for f in as_completed(futures):
            on_row(f.result())


#: Seconds the last Ray engine run spent starting or joining Ray (for `bench sweep`).
last_ray_init_s = 0.0


def _ray(tasks, workers, address, on_row):
    global last_ray_init_s
    try:
        import ray
    except ImportError:
        raise ValueError("--engine ray needs the ray extra: .tools/bin/uv sync --extra ray") from None
    t0 = time.perf_counter()
    if address:
        ray.init(address=address, ignore_reinit_error=True, log_to_driver=False)
    else:
        ray.init(num_cpus=workers, include_dashboard=False, ignore_reinit_error=True, log_to_driver=False)
    last_ray_init_s = time.perf_counter() - t0
    try:
        remote = ray.remote(num_cpus=1)(run_task)
        pending = [remote.remote(t) for t in tasks]
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for r in ready:
                on_row(ray.get(r))
    finally:
        ray.shutdown()


def run_sweep(tasks: list[Task], out: Path, engine: str = "local", workers: int | None = None, address: str | None = None, progress: bool = True) -> list[dict]:
    out.mkdir(parents=True, exist_ok=True)
    log = out / "runs.jsonl"
    done = done_keys(log)
    todo = [t for t in tasks if t.key not in done]
    workers = workers or os.cpu_count() or 1
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), desc="sweep", unit="run")
    failures = 0

    def on_row(row):
        nonlocal failures
        with open(log, "a") as f:
            f.write(json.dumps(row) + "\n")
            f.flush()
        if row["status"] != "ok":
            failures += 1
        if bar is not None:
            bar.set_postfix(fell_or_failed=failures)
            bar.update(1)

    if todo:
        if engine == "local":
            _local(todo, workers, on_row)
        elif engine == "ray":
            _ray(todo, workers, address, on_row)
        else:
            raise ValueError(f"--engine {engine!r} must be local or ray")
    if bar is not None:
        bar.close()
    keys = {t.key for t in tasks}
    rows = [r for r in load_rows(log) if r["key"] in keys]
    write_outputs(rows, [k for k, _ in tasks[0].params] if tasks else [], out)
    return rows


CSV_FIELDS = [
    "mode", "seed", "status", "success", "fell", "final_xy_m", "final_x_m", "final_y_m", "final_yaw_rad", "max_error_xy_m",
    "footstep_error_max_m", "zmp_p01_margin_m", "zmp_min_margin_m", "obstacle_contacts", "corrections_applied",
    "corrections_rejected", "sim_time_s", "wall_s", "error",
]


def write_outputs(rows: list[dict], params: list[str], out: Path) -> None:
    rows = sorted(rows, key=lambda r: (r["mode"], [str(r.get(f"param:{p}")) for p in params], r["seed"]))
    fields = ["mode", *[f"param:{p}" for p in params], *CSV_FIELDS[1:]]
    with open(out / "runs.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    groups = summarize(rows, params)
    (out / "summary.md").write_text(summary_markdown(groups, params))
    (out / "summary.json").write_text(json.dumps(groups, indent=2) + "\n")
    _plots(rows, params, groups, out)


def summarize(rows: list[dict], params: list[str]) -> list[dict]:
    """Per mode and parameter value: final error median/p95/max over runs that
    finished (fallen runs included; crashed runs have none), rates, ZMP p01."""
    out = []
    keyf = lambda r: (r["mode"], *[r.get(f"param:{p}") for p in params])  # noqa: E731
    for key in sorted({keyf(r) for r in rows}, key=str):
        g = [r for r in rows if keyf(r) == key]
        errs = np.array([r["final_xy_m"] for r in g if "final_xy_m" in r])
        p01 = np.array([r["zmp_p01_margin_m"] for r in g if "zmp_p01_margin_m" in r])
        out.append(
            {
                "mode": key[0],
                **{p: v for p, v in zip(params, key[1:])},
                "runs": len(g),
                "final_xy_median_m": float(np.median(errs)) if len(errs) else math.nan,
                "final_xy_p95_m": float(np.percentile(errs, 95)) if len(errs) else math.nan,
                "final_xy_max_m": float(np.max(errs)) if len(errs) else math.nan,
                "fall_rate": sum(bool(r.get("fell")) for r in g) / len(g),
                "error_rate": sum(r["status"] == "error" for r in g) / len(g),
                "success_rate": sum(bool(r.get("success")) for r in g) / len(g),
                "zmp_p01_margin_median_m": float(np.median(p01)) if len(p01) else math.nan,
            }
        )
    return out


def summary_markdown(groups: list[dict], params: list[str]) -> str:
    head = ["mode", *params, "runs", "final error median (cm)", "p95 (cm)", "max (cm)", "fall rate", "success rate", "ZMP margin p01, median (cm)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for g in groups:
        cells = [
            g["mode"], *[str(g[p]) for p in params], str(g["runs"]),
            f"{g['final_xy_median_m'] * 100:.2f}", f"{g['final_xy_p95_m'] * 100:.2f}", f"{g['final_xy_max_m'] * 100:.2f}",
            f"{g['fall_rate']:.2f}", f"{g['success_rate']:.2f}", f"{g['zmp_p01_margin_median_m'] * 100:.2f}",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    note = f"Success: final waist error ≤ {SUCCESS_XY_M * 100:.0f} cm, no fall, no obstacle contact. Crashed runs count as failures."
    return "\n".join(lines) + "\n\n" + note + "\n"


def _plots(rows, params, groups, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    modes = sorted({r["mode"] for r in rows})
    fig, ax = plt.subplots(figsize=(8, 5))
    data = [[r["final_xy_m"] * 100 for r in rows if r["mode"] == m and "final_xy_m" in r] for m in modes]
    ax.boxplot(data, showfliers=True)
    ax.set_xticks(range(1, len(modes) + 1), modes)
    ax.set_yscale("log")
    ax.axhline(SUCCESS_XY_M * 100, color="g", ls="--", lw=0.8, label="success bound")
    ax.set_ylabel("final waist error (cm, log)")
    ax.set_title("final error distribution per mode (all seeds and parameter values)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "error_distribution.png", dpi=110)
    plt.close(fig)
    for p in params:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for m in modes:
            vals = sorted({g[p] for g in groups if g["mode"] == m}, key=lambda v: (isinstance(v, str), v))
            rates = [np.mean([g["success_rate"] for g in groups if g["mode"] == m and g[p] == v]) for v in vals]
            ax.plot([str(v) for v in vals], rates, marker="o", label=m)
        ax.set_ylim(-0.05, 1.05)
        ax.set_xlabel(p)
        ax.set_ylabel("success rate")
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / f"success_vs_{p.replace('.', '_')}.png", dpi=110)
        plt.close(fig)
