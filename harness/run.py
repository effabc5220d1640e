"""`harness run`: one co-simulated walk, written to a directory."""

from __future__ import annotations

import json
from pathlib import Path

from harness import cosim, metrics, plots, recording


def run_to_dir(scenario: str, mode: str, plant: str, seed: int, dt: float, out: Path, progress: bool = True, record: bool = True, validator: str | None = None, overrides: dict | None = None):
    """One run: writes metrics.json, corrections.jsonl, drift.png, path.png
    and run.rrd into `out`; returns (metrics, record)."""
    model, sc, setup = cosim.prepare(scenario, mode, plant, seed, dt, validator, overrides)
    rec = cosim.simulate(model, sc, setup, progress=progress, record_bodies=record)
    m = metrics.compute(rec)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(m, indent=2) + "\n")
    with open(out / "corrections.jsonl", "w") as f:
        for d in rec.corrections:
            f.write(json.dumps(d) + "\n")
    plots.drift_plot(rec, out / "drift.png")
    plots.path_plot(rec, out / "path.png")
    if record:
        recording.write(rec, out / "run.rrd")
    return m, rec


def summary_line(m: dict) -> str:
    fe = m["final_error"]
    return (
        f"{m['scenario']} {m['mode']} plant={m['plant']}: fell={m['fell']} final {fe['xy_m'] * 100:.2f} cm "
        f"{fe['yaw_rad']:+.4f} rad, footstep max {m['footstep_error_m']['max'] * 100:.2f} cm, "
        f"ZMP margin p01 {m['zmp']['p01_margin_m'] * 100:.2f} cm min {m['zmp']['min_margin_m'] * 100:.2f} cm, "
        f"corrections {m['corrections']['applied']} applied / {m['corrections']['rejected']} rejected, "
        f"contacts {m['obstacle_contacts']}, RTF {m['real_time_factor']:.1f}, tick {m['tick_us']['median']:.0f}/{m['tick_us']['p99']:.0f} µs"
    )
