"""drift.png and path.png of one run. Each plot returns its matplotlib
`Figure`, made without pyplot, so that neither the caller's backend nor a
display is touched; with `path` it is also saved there."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from harness._core import sole_corners
from harness.report.metrics import drift

if TYPE_CHECKING:
    from harness.sim.cosim import RunRecord


def sole_outline(shape, side: int, x: float, y: float, yaw: float) -> np.ndarray:
    """The sole rectangle `shape` = (front, rear, inner, outer), the
    model's (`RunRecord.sole_outline`), of a `side` foot at (x, y, yaw):
    its corners (4, 2), as the core places them."""
    return sole_corners(tuple(shape), int(side), (float(x), float(y), float(yaw)))


def obstacle_outline(ob) -> np.ndarray:
    (cx, cy), (sx, sy, _), yaw = ob["center"], ob["size"], ob.get("yaw", 0.0)
    c, s = math.cos(yaw), math.sin(yaw)
    pts = np.array([[sx, sy], [-sx, sy], [-sx, -sy], [sx, -sy]]) / 2
    return pts @ np.array([[c, s], [-s, c]]) + [cx, cy]


def drift_plot(record: RunRecord, path=None) -> Figure:
    d = drift(record)
    fig = Figure(figsize=(9, 8))
    ax = fig.subplots(3, 1, sharex=True)
    ax[0].plot(record.t, d[:, 0] * 100, label="x")
    ax[0].plot(record.t, d[:, 1] * 100, label="y")
    ax[0].plot(record.t, np.hypot(d[:, 0], d[:, 1]) * 100, "k", label="|xy|")
    ax[0].set_ylabel("waist drift (cm)")
    ax[0].legend(loc="upper left")
    ax[1].plot(record.t, np.degrees(d[:, 2]))
    ax[1].set_ylabel("yaw drift (deg)")
    ax[2].plot(record.t, record.margin * 100, lw=0.6)
    ax[2].axhline(0, color="r", lw=0.8)
    ax[2].set_ylabel("ZMP margin (cm)")
    ax[2].set_xlabel("time (s)")
    s = record.setup
    # A name is shown as written: matplotlib would read `$...$` in it as math.
    fig.suptitle(
        f"{s.scenario_name}, {s.mode}, plant {s.plant_label}, seed {s.seed}" + (" (fell)" if record.fell else ""),
        parse_math=False,
    )
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def path_plot(record: RunRecord, path=None) -> Figure:
    fig = Figure(figsize=(8, 8))
    ax = fig.subplots()
    for ob in record.obstacles:
        ax.add_patch(Polygon(obstacle_outline(ob), closed=True, color="tab:brown", alpha=0.5))
    for side, x, y, yaw in record.footsteps:
        ax.add_patch(
            Polygon(
                sole_outline(record.sole_outline, int(side), x, y, yaw), closed=True, fill=False, ec="tab:blue", lw=0.8
            )
        )
    for _, side, _, (x, y, yaw) in record.landings:
        ax.add_patch(
            Polygon(sole_outline(record.sole_outline, side, x, y, yaw), closed=True, fill=False, ec="tab:red", lw=0.8)
        )
    ax.plot(record.planned_waist[:, 0], record.planned_waist[:, 1], "b--", lw=1, label="planned waist")
    ax.plot(record.waist[:, 0], record.waist[:, 1], "r", lw=1, label="actual waist")
    ax.plot([], [], color="tab:blue", label="planned footsteps")
    ax.plot([], [], color="tab:red", label="actual footprints")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.legend(loc="best")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{record.setup.scenario_name}, {record.setup.mode}: top view", parse_math=False)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
