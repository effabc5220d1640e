"""The summary of `harness compare`: comparison.md's table and the plots
of every mode side by side."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from harness.report.metrics import drift

#: Columns of comparison.md: header, how to get the figure from metrics,
#: format; a figure that does not exist shows as n/a.
COLUMNS = [
    ("final error (cm)", lambda m: m["final_error"]["xy_m"] * 100, "{:.2f}"),
    ("final yaw (deg)", lambda m: math.degrees(m["final_error"]["yaw_rad"]), "{:+.2f}"),
    ("max error (cm)", lambda m: m["max_error_xy_m"] * 100, "{:.2f}"),
    ("footstep error max (cm)", lambda m: _cm(m["footstep_error_m"]["max"]), "{:.2f}"),
    ("ZMP margin p01 (cm)", lambda m: _cm(m["zmp"]["p01_margin_m"]), "{:.2f}"),
    ("ZMP margin min (cm)", lambda m: _cm(m["zmp"]["min_margin_m"]), "{:.2f}"),
    ("corrections applied", lambda m: m["corrections"]["applied"], "{:d}"),
    ("corrections rejected", lambda m: m["corrections"]["rejected"], "{:d}"),
    ("obstacle contacts", lambda m: m["obstacle_contacts"], "{:d}"),
    ("fell", lambda m: int(m["fell"]), "{:d}"),
]
#: How a mode's summary row aggregates its seeds, per column.
SUMMARY = ["mean", "mean", "max", "max", "min", "min", "sum", "sum", "sum", "sum"]


def _cm(x):
    """m → cm; a figure that does not exist (None) stays NaN in the table."""
    return math.nan if x is None else x * 100


def cell(fmt: str, v) -> str:
    """A table cell; a figure that does not exist (None or NaN) is n/a."""
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else fmt.format(v)


def summarize(rows: list[dict]) -> dict:
    """A mode's summary figures, by column header (None where no run has one)."""
    out = {}
    for (name, get, fmt), how in zip(COLUMNS, SUMMARY):
        vals = [v for v in (get(m) for m in rows) if not (isinstance(v, float) and math.isnan(v))]
        if not vals:
            out[name] = None
            continue
        agg = {"mean": np.mean, "max": np.max, "min": np.min, "sum": np.sum}[how](vals)
        out[name] = int(agg) if fmt == "{:d}" else float(agg)
    return out


def markdown(scenario: str, seeds: list[int], runs: list[dict], summary: dict) -> str:
    head = "| mode | seed | " + " | ".join(c[0] for c in COLUMNS) + " |"
    lines = [
        f"# {scenario}: {' vs '.join(summary)}, seeds {', '.join(map(str, seeds))}",
        "",
        head,
        "|" + "---|" * (len(COLUMNS) + 2),
    ]
    for r in runs:
        cells = [cell(fmt, get(r["metrics"])) for _, get, fmt in COLUMNS]
        lines.append(f"| {r['row']} | {r['seed']} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "Summary per mode (mean of the final errors, worst of the max errors and margins, totals of the counts):",
        "",
        head,
        "|" + "---|" * (len(COLUMNS) + 2),
    ]
    for mode, figs in summary.items():
        cells = [cell(fmt, figs[name]) for name, _, fmt in COLUMNS]
        lines.append(f"| **{mode}** | all | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plots(records: dict, modes: dict, out: Path) -> None:
    """`records` by (row, seed); `modes` gives each row's mode."""
    import matplotlib as mpl
    from matplotlib.figure import Figure
    from matplotlib.patches import Polygon

    from harness.report.plots import obstacle_outline, sole_outline

    base = {"open-loop": "tab:red", "naive": "tab:orange", "corrected": "tab:green"}
    rows = list(modes)
    # One colour per row: the mode's own when it is the mode's only row.
    shared = {m: [r for r in rows if modes[r] == m] for m in set(modes.values())}
    cycle = iter(mpl.rcParams["axes.prop_cycle"].by_key()["color"])
    colors = {r: base[modes[r]] if len(shared[modes[r]]) == 1 else next(cycle) for r in rows}
    fig = Figure(figsize=(9, 7))
    ax = fig.subplots(2, 1, sharex=True)
    for (row, seed), rec in records.items():
        d = drift(rec)
        label = row if seed == min(s for r, s in records if r == row) else None
        ax[0].plot(rec.t, np.hypot(d[:, 0], d[:, 1]) * 100, color=colors[row], lw=0.8, label=label)
        ax[1].plot(rec.t, np.degrees(d[:, 2]), color=colors[row], lw=0.8)
    ax[0].set_ylabel("waist drift |xy| (cm)")
    ax[0].legend(loc="upper left")
    ax[1].set_ylabel("yaw drift (deg)")
    ax[1].set_xlabel("time (s)")
    fig.suptitle("drift against the original plan, every seed")
    fig.tight_layout()
    fig.savefig(out / "drift_compare.png", dpi=110)

    fig = Figure(figsize=(8, 8))
    ax = fig.subplots()
    first = min(s for _, s in records)
    any_rec = next(iter(records.values()))
    for ob in any_rec.obstacles:
        ax.add_patch(Polygon(obstacle_outline(ob), closed=True, color="tab:brown", alpha=0.5))
    for side, x, y, yaw in any_rec.footsteps:
        ax.add_patch(
            Polygon(
                sole_outline(any_rec.sole_outline, int(side), x, y, yaw), closed=True, fill=False, ec="tab:blue", lw=1.2
            )
        )
    ax.plot([], [], color="tab:blue", label="planned footsteps")
    for (row, seed), rec in records.items():
        if seed != first:
            continue
        for _, side, _, (x, y, yaw) in rec.landings:
            ax.add_patch(
                Polygon(
                    sole_outline(rec.sole_outline, side, x, y, yaw), closed=True, fill=False, ec=colors[row], lw=0.7
                )
            )
        ax.plot(rec.waist[:, 0], rec.waist[:, 1], color=colors[row], lw=0.8, label=f"{row} (seed {seed})")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.legend(loc="best")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("planned footsteps and each mode's footprints and waist path")
    fig.tight_layout()
    fig.savefig(out / "path_compare.png", dpi=110)
