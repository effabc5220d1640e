"""run.rrd: a rerun recording of one run, logged at a decimated rate.

Entities: robot/<link> boxes posed over time, plan/footsteps and
actual/footprints, world/obstacles, the CoM reference, the measured and
reference ZMP, the support polygon, and scalar series of drift and margin.
"""

from __future__ import annotations

import numpy as np
import rerun as rr

from harness import robots
from harness.report.metrics import drift
from harness.report.plots import sole_outline
from harness.sim.cosim import RunRecord


def _outline3(pts2, z=0.001):
    closed = np.vstack([pts2, pts2[:1]])
    return np.column_stack([closed, np.full(len(closed), z)])


def write(record: RunRecord, path) -> None:
    s = record.setup
    rec = rr.RecordingStream(application_id="humanoid_walk", recording_id=f"{s.scenario_name}-{s.mode}-{s.seed}")
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    model = robots.load(s.robot)
    for name, pose, size in model.visual_boxes():
        rec.log(
            f"robot/{name}/box",
            rr.Boxes3D(centers=[pose[:3, 3]], half_sizes=[np.asarray(size) / 2], colors=[(180, 180, 200)]),
            static=True,
        )
    for k, (name, pose, mesh, scale) in enumerate(model.visual_meshes()):
        where = f"robot/{name}/mesh{k}"
        rec.log(where, rr.Transform3D(translation=pose[:3, 3], mat3x3=pose[:3, :3] * np.asarray(scale)), static=True)
        rec.log(where, rr.Asset3D(path=mesh), static=True)
    rec.log(
        "plan/footsteps",
        rr.LineStrips3D(
            [_outline3(sole_outline(record.sole_outline, int(sd), x, y, yaw)) for sd, x, y, yaw in record.footsteps],
            colors=[(40, 90, 220)],
        ),
        static=True,
    )
    rec.log(
        "plan/waist_path",
        rr.LineStrips3D(
            [np.column_stack([record.planned_waist[:, :2], np.zeros(len(record.t))])], colors=[(40, 90, 220)]
        ),
        static=True,
    )
    for ob in record.obstacles:
        sx, sy, sz = ob["size"]
        rec.log(
            f"world/obstacles/{ob['name']}",
            rr.Boxes3D(
                centers=[[*ob["center"], sz / 2]],
                half_sizes=[[sx / 2, sy / 2, sz / 2]],
                rotation_axis_angles=[rr.RotationAxisAngle(axis=[0, 0, 1], radians=ob.get("yaw", 0.0))],
                colors=[(150, 100, 50)],
            ),
            static=True,
        )
    d = drift(record)
    names = record.body_names
    for t_pose, poses in record.body_poses:
        k = min(int(round(t_pose / s.control_dt)) - 1, len(record.t) - 1)
        rec.set_time("sim_time", duration=float(t_pose))
        for name, m in zip(names, poses):
            rec.log(f"robot/{name}", rr.Transform3D(translation=m[:3, 3], mat3x3=m[:3, :3]))
        rec.log("reference/com", rr.Points3D([record.ref_com[k]], radii=0.015, colors=[(0, 160, 0)]))
        rec.log("reference/zmp", rr.Points3D([[*record.ref_zmp[k], 0.002]], radii=0.01, colors=[(0, 160, 0)]))
        if np.all(np.isfinite(record.cop[k])):
            rec.log("measured/zmp", rr.Points3D([[*record.cop[k], 0.002]], radii=0.01, colors=[(220, 30, 30)]))
        if record.hulls[k] is not None and len(record.hulls[k]) >= 2:
            rec.log(
                "measured/support_polygon", rr.LineStrips3D([_outline3(record.hulls[k], 0.002)], colors=[(220, 120, 0)])
            )
        rec.log("series/drift_xy_m", rr.Scalars(float(np.hypot(d[k, 0], d[k, 1]))))
        rec.log("series/drift_yaw_rad", rr.Scalars(float(d[k, 2])))
        if np.isfinite(record.margin[k]):
            rec.log("series/zmp_margin_m", rr.Scalars(float(record.margin[k])))
    rec.log(
        "actual/footprints",
        rr.LineStrips3D(
            [
                _outline3(sole_outline(record.sole_outline, sd, x, y, yaw), 0.002)
                for _, sd, _, (x, y, yaw) in record.landings
            ],
            colors=[(220, 30, 30)],
        ),
        static=True,
    )
    rec.save(str(path))
