"""Ground truth of the simulated robot, for scoring only.

It reads the plant's true state: to score the run (drift, measured ZMP,
contacts, falls), and as the physical quantity the sensor models
(`sensors`, `mocap`) measure. The controller never sees a `Sample`: the
loop hands it sensor outputs only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from harness._core import ground_contacts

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
    cop: np.ndarray | None  # raw centre of pressure on the ground plane (world x, y)
    hull: np.ndarray | None  # (m, 2) support polygon, counter-clockwise
    obstacle_contacts: frozenset  # names of obstacles touched now
    foot_forces: np.ndarray  # (2, 3) total ground force on each foot (right, left), world frame
    wrenches: np.ndarray  # (2, 6) force, moment of the ground on each foot at its ankle sensor, sensor frame (the loop averages it over the control period)
    imu: tuple  # the IMU frame's rotation (3, 3), angular and linear velocity (world)
    joints: np.ndarray  # true angles of the actuated joints, actuator order
    com: np.ndarray  # (3,) whole-robot CoM, world
    com_velocity: np.ndarray  # (3,)
    bush: np.ndarray | None  # (2, 6) bush deflection per foot (plant.BUSH_AXES: x, y, z m; yaw, roll, pitch rad); None when rigid


class Probe:
    """Reads one Sample from a RobotPlant's current state.

    Called every tick, so it touches as few Drake objects as it can: the
    plant's sampled contact results (no extra contact solve) and the cached
    waist pose; sole poses only when asked.
    """

    def __init__(self, rp):
        self.rp = rp
        self.plant = rp.plant
        self.waist = rp.plant.GetBodyByName("WAIST", rp.robot)
        self._world = int(rp.plant.world_body().index())
        self._obstacles = int(rp.obstacle_body.index()) if rp.obstacle_body is not None else -1
        self._foot_of = {int(b.index()): side for side, b in enumerate(rp.contact_bodies)}
        self._port = rp.plant.get_contact_results_output_port()
        self._ctx = rp.plant_context
        self._ground = (tuple(rp.ground_normal), (0.0, 0.0, 0.0))
        self._robot = [rp.robot]
        self._none = np.zeros((0, 3))
        self._sensor_frames = rp.force_sensor_frames
        self._sensors = np.empty((2, 4, 4))

    def soles(self) -> np.ndarray:
        """(2, 3): right and left sole frames' (x, y, yaw)."""
        ctx = self.rp.plant_context
        return np.array([se2_of(f.CalcPoseInWorld(ctx)) for f in self.rp.sole_frames])

    def _contacts(self):
        """The ground's point contacts on the robot, summed per foot in Rust
        (`ground_contacts`): each foot's force (world) and its wrench at its
        ankle sensor (sensor frame), the centre of pressure and support
        hull, and the obstacles touched. Python only
        collects the contacts: Drake hands them out one pair at a time."""
        contacts = self._port.Eval(self._ctx)
        pts, forces, feet, touched = [], [], [], set()
        world, obstacles, foot_of = self._world, self._obstacles, self._foot_of
        info_of = contacts.point_pair_contact_info
        for i in range(contacts.num_point_pair_contacts()):
            info = info_of(i)
            a, b = int(info.bodyA_index()), int(info.bodyB_index())
            if obstacles == a or obstacles == b:
                pair = info.point_pair()
                touched.add(self.rp.obstacle_ids.get(pair.id_A) or self.rp.obstacle_ids.get(pair.id_B))
                continue
            if a != world and b != world:
                continue
            # contact_force() acts on body B; flip it when B is the ground.
            f = info.contact_force()
            if b == world:
                f, b = -f, a
            feet.append(foot_of.get(b, -1))
            pts.append(info.contact_point())
            forces.append(f)
        ctx = self._ctx
        self._sensors[0] = self._sensor_frames[0].CalcPoseInWorld(ctx).GetAsMatrix4()
        self._sensors[1] = self._sensor_frames[1].CalcPoseInWorld(ctx).GetAsMatrix4()
        if not pts:
            pts = forces = self._none
        force, wrenches, zmp = ground_contacts(pts, forces, feet, self._sensors, *self._ground)
        return force, wrenches, zmp, touched

    def foot_wrenches(self) -> np.ndarray:
        """The feet's wrenches alone, for the sensors between control ticks."""
        return self._contacts()[1]

    def read(self) -> Sample:
        ctx = self._ctx
        x_w = self.plant.EvalBodyPoseInWorld(ctx, self.waist)
        r = x_w.rotation().matrix()
        p = x_w.translation()
        force, wrenches, zmp, touched = self._contacts()
        plant = self.plant
        x_imu = self.rp.imu_frame.CalcPoseInWorld(ctx)
        v_imu = self.rp.imu_frame.CalcSpatialVelocityInWorld(ctx)
        q = plant.GetPositions(ctx)
        bush = None
        if self.rp.bush_q_index is not None:
            bush = q[self.rp.bush_q_index]
        cop = hull = None
        if zmp is not None:
            cop, _, hull = zmp
        return Sample(
            waist=np.array([p[0], p[1], math.atan2(r[1, 0], r[0, 0])]),
            waist_height=float(p[2]),
            tilt=float(math.acos(max(-1.0, min(1.0, r[2, 2])))),
            cop=cop,
            hull=hull,
            obstacle_contacts=frozenset(touched),
            foot_forces=force,
            wrenches=wrenches,
            imu=(x_imu.rotation().matrix(), v_imu.rotational(), v_imu.translational()),
            joints=q[self.rp.joint_q_index],
            com=plant.CalcCenterOfMassPositionInWorld(ctx, self._robot),
            com_velocity=plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx, self._robot),
            bush=bush,
        )


def fallen(s: Sample) -> bool:
    return s.waist_height < FALL_WAIST_HEIGHT or s.tilt > FALL_TILT
