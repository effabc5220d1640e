"""Ground-truth measurements of the simulated robot, for metrics only.

Nothing here feeds the controller: it reads the plant's true state to score
the run (drift, measured ZMP, contacts, falls). The controller's only outside
measurement is the motion-capture model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from harness._core import contact_zmp

#: A fall: the waist origin below this height (m; 0.61 m when walking) ...
FALL_WAIST_HEIGHT = 0.40
#: ... or the waist tilted further than this from upright (rad).
FALL_TILT = 0.5


def se2_of(pose) -> np.ndarray:
    """(x, y, yaw) of a Drake RigidTransform: the yaw of its x axis on the ground."""
    r = pose.rotation().matrix()
    p = pose.translation()
    return np.array([p[0], p[1], math.atan2(r[1, 0], r[0, 0])])


@dataclass
class Sample:
    waist: np.ndarray  # (x, y, yaw)
    waist_height: float
    tilt: float
    soles: np.ndarray  # (2, 3): right, left (x, y, yaw)
    cop: np.ndarray | None  # raw centre of pressure on z = 0
    hull: np.ndarray | None  # (m, 2) support polygon, counter-clockwise
    obstacle_contacts: frozenset  # names of obstacles touched now
    foot_forces: np.ndarray  # (2, 3) total ground force on each foot (right, left), world frame


class Probe:
    """Reads one Sample from a RobotPlant's current state."""

    def __init__(self, rp):
        self.rp = rp
        self.plant = rp.plant
        self.waist = rp.plant.GetBodyByName("WAIST", rp.robot)
        self.world = rp.plant.world_frame()
        self._robot_bodies = {int(i) for i in rp.plant.GetBodyIndices(rp.robot)}
        self._foot_of = {int(b.index()): side for side, b in enumerate(rp.contact_bodies)}

    def read(self) -> Sample:
        ctx = self.rp.plant_context
        x_w = self.plant.EvalBodyPoseInWorld(ctx, self.waist)
        r = x_w.rotation().matrix()
        soles = np.array([se2_of(f.CalcPoseInWorld(ctx)) for f in self.rp.sole_frames])
        contacts = self.plant.get_contact_results_output_port().Eval(ctx)
        pts, forces, touched = [], [], set()
        feet = np.zeros((2, 3))
        for i in range(contacts.num_point_pair_contacts()):
            info = contacts.point_pair_contact_info(i)
            pair = info.point_pair()
            ob = self.rp.obstacle_ids.get(pair.id_A) or self.rp.obstacle_ids.get(pair.id_B)
            if ob is not None:
                touched.add(ob)
                continue
            if pair.id_A not in self.rp.ground_ids and pair.id_B not in self.rp.ground_ids:
                continue
            # contact_force() acts on body B; flip it when B is the ground.
            f = info.contact_force()
            body = int(info.bodyB_index())
            if body not in self._robot_bodies:
                f, body = -f, int(info.bodyA_index())
            side = self._foot_of.get(body)
            if side is not None:
                feet[side] += f
            pts.append(info.contact_point())
            forces.append(f)
        cop = hull = None
        if pts:
            z = contact_zmp(np.array(pts), np.array(forces))
            if z is not None:
                cop, _, hull = z
        return Sample(
            waist=se2_of(x_w),
            waist_height=float(x_w.translation()[2]),
            tilt=float(math.acos(max(-1.0, min(1.0, r[2, 2])))),
            soles=soles,
            cop=cop,
            hull=hull,
            obstacle_contacts=frozenset(touched),
            foot_forces=feet,
        )


def fallen(s: Sample) -> bool:
    return s.waist_height < FALL_WAIST_HEIGHT or s.tilt > FALL_TILT
