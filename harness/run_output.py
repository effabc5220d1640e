"""`harness run`: one co-simulated walk, written to a directory."""

from __future__ import annotations

import json
from pathlib import Path

from harness import outputs
from harness.report import metrics
from harness.sim import cosim


def run_to_dir(
    world: cosim.World, out: Path, progress: bool = True, record: bool = True, html: bool = False, on_bodies=None
):
    """One prepared run: writes metrics.json, corrections.jsonl, drift.png,
    path.png, run.rrd (`record`) and run.html (`html`) into `out`; returns
    (metrics, record). `on_bodies` sees the body poses as they are taken."""
    # matplotlib and rerun take seconds to import: not before a bad scenario
    # has been refused.
    from harness.report import plots, recording

    outputs.claim_out(out, "run")
    # A reused directory keeps nothing of an earlier run (a run.html the
    # new run does not write, say).
    outputs.clear(out, outputs.WRITES["run"])
    rec = cosim.simulate(
        world,
        cosim.SimOptions(progress=progress, record_bodies=record or html or on_bodies is not None, on_bodies=on_bodies),
    )
    m = metrics.compute(rec)
    metrics.write_json(out / "metrics.json", m)
    with open(out / "corrections.jsonl", "w") as f:
        for d in rec.corrections:
            f.write(json.dumps(d, allow_nan=False) + "\n")
    plots.drift_plot(rec, out / "drift.png")
    plots.path_plot(rec, out / "path.png")
    if record:
        recording.write(rec, out / "run.rrd")
    if html:
        from harness.report import replay

        replay.write(rec, out / "run.html")
    return m, rec


def _cm(x) -> str:
    return "n/a" if x is None else f"{x * 100:.2f} cm"


def summary_line(m: dict) -> str:
    fe = m["final_error"]
    line = (
        f"{m['scenario']} {m['mode']} plant={m['plant']}: fell={m['fell']} final {_cm(fe['xy_m'])} "
        f"{fe['yaw_rad']:+.4f} rad, footstep max {_cm(m['footstep_error_m']['max'])}, "
        f"ZMP margin p01 {_cm(m['zmp']['p01_margin_m'])} min {_cm(m['zmp']['min_margin_m'])}, "
        f"corrections {m['corrections']['applied']} applied / {m['corrections']['rejected']} rejected, "
        f"contacts {m['obstacle_contacts']}, RTF {m['real_time_factor']:.1f}, "
        f"tick {m['tick_us']['median']:.0f}/{m['tick_us']['p99']:.0f} µs"
    )
    ig = m["inverse_geometry"]
    if ig["unreachable"]:
        line += (
            f"\nWARNING: the inverse geometry missed {ig['unreachable']} of {ig['ticks']} ticks: "
            "the targets were not met there"
        )
    return line
