"""Drake MultibodyPlant of the robot: the simulated world the controller drives.

Discrete plant, lagged contact approximation, point contact on spheres at
each sole's four corners or on a grid over it (`[plant] sole_contact`), PD
position control through the plant's own actuators; models/hrp2/README.md
gives the contact figures and where they come from.

The plant loads the same URDF as the Rust controller, and takes what else it
needs of the robot from the Rust model and its robot file: the frames the
file welds on, the sole's contact spheres, the legs (and their servo
gains), the sensor frames and the visual boxes. Drift sources (`drift`) change the plant only: the ankle bush
splits each foot into the ankle link and a sole pad joined by six spring
joints, the friction and slope change the ground, joint offsets shift the
servo's zero, mass errors change link inertias, pushes apply external forces.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

# The submodules, not pydrake.all: that one also imports matplotlib and
# the visualizers, about a second of every worker's start.
from pydrake.common.eigen_geometry import Quaternion
from pydrake.geometry import (
    AddContactMaterial,
    Box,
    CollisionFilterDeclaration,
    GeometrySet,
    HalfSpace,
    ProximityProperties,
    Sphere,
)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    JointActuatorIndex,
    PdControllerGains,
    PrismaticJoint,
    RevoluteJoint,
    SpatialInertia,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from harness._core import CONTROL_PERIOD, Model
from harness.robots import leg_joints
from harness.sim.drift import PlantDrift
from harness.sim.pushes import PushSchedule


@dataclass
class PlantOptions:
    time_step: float = CONTROL_PERIOD
    #: (kp, kd) of the legs' and the other joints' servos; the robot file's unless set.
    leg_gains: tuple[float, float] | None = None
    upper_gains: tuple[float, float] | None = None


@dataclass
class RobotPlant:
    """A built diagram: plant, its robot instance and a simulator."""

    diagram: object
    plant: MultibodyPlant
    robot: object
    simulator: Simulator
    options: PlantOptions
    drift: PlantDrift = field(default_factory=PlantDrift)
    #: The joints the controller drives, in actuator order (the bush springs follow them).
    actuated_joints: list = field(default_factory=list)
    n_actuators: int = 0
    ground_ids: set = field(default_factory=set)
    obstacle_ids: dict = field(default_factory=dict)
    #: A body welded to the world that carries every obstacle's geometry, so
    #: a contact's body index tells obstacle from ground.
    obstacle_body: object = None
    #: Sole frames (right, left) whose pose is the footprint: the pads under a bush.
    sole_frames: tuple = ()
    #: Bodies carrying each foot's contact spheres (right, left).
    contact_bodies: tuple = ()
    offsets: np.ndarray | None = None
    gains: np.ndarray | None = None
    #: Unit normal of the ground plane (world), for the centre of pressure.
    ground_normal: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    #: The ankle force/torque sensor frames (right, left) and the chest IMU's.
    force_sensor_frames: tuple = ()
    imu_frame: object = None
    #: Index in the plant's q of each actuated joint, in actuator order.
    joint_q_index: np.ndarray | None = None
    #: Index in q of each foot's bush joints (BUSH_JOINT_AXES), (2, 6); None when rigid.
    bush_q_index: np.ndarray | None = None
    #: The Rust model the plant was built from, and the scene graph's
    #: inspector (the geometries' shapes and poses on their bodies).
    model: Model | None = None
    inspector: object = None

    def __post_init__(self):
        # Called every tick: look the port and context up once.
        self._ctx = self.plant.GetMyMutableContextFromRoot(self.simulator.get_mutable_context())
        self._desired = self.plant.get_desired_state_input_port(self.robot)
        self._buffer = np.zeros(2 * self.n_actuators)

    def command(self, targets, velocities) -> None:
        """Feeds the PD servos: the controller's targets, shifted by the
        joints' calibration gain and offset errors, and zero for the bush springs."""
        n, m = len(self.actuated_joints), self.n_actuators
        b = self._buffer
        b[:n] = targets
        b[m : m + n] = velocities
        if self.gains is not None:
            b[:n] *= self.gains
            b[m : m + n] *= self.gains
        if self.offsets is not None:
            b[:n] += self.offsets
        self._desired.FixValue(self._ctx, b)

    @property
    def plant_context(self):
        return self._ctx


def add_robot(plant, model: Model):
    """The robot of `model`'s robot file into `plant`: its URDF, and the
    frames the file welds on, as massless bodies (as the Rust model has
    them). Returns the model instance."""
    parser = Parser(plant)
    robot = parser.AddModels(model.robot.urdf)[0]
    for name, parent, pose in model.robot.frames():
        body = plant.AddRigidBody(name, robot, SpatialInertia.Zero())
        plant.WeldFrames(plant.GetBodyByName(parent, robot).body_frame(), body.body_frame(), RigidTransform(pose))
    # A description without <transmission> elements (JVRC-1's) gives Drake
    # no actuators: every joint the controller drives gets one, at the
    # URDF's effort limit.
    # (By global index: before Finalize() the per-instance list is empty.)
    driven = {plant.get_joint_actuator(JointActuatorIndex(i)).joint().name() for i in range(plant.num_actuators())}
    for name, effort in zip(model.joint_names, model.effort_limits):
        if name not in driven:
            plant.AddJointActuator(f"{name}_motor", plant.GetJointByName(name, robot), float(effort))
    return robot


def kinematic_plant(model: Model):
    """A continuous plant with only the robot: for kinematics comparisons."""
    plant = MultibodyPlant(0.0)
    robot = add_robot(plant, model)
    plant.Finalize()
    return plant, robot


def set_configuration(plant, context, q, model: Model):
    """Sets a Rust-layout configuration of `model` (xyz, quat wxyz, joints) on a Drake context."""
    quat = Quaternion(w=q[3], x=q[4], y=q[5], z=q[6])
    plant.SetFreeBodyPose(context, plant.GetBodyByName(model.body_names[0]), RigidTransform(quat, q[0:3]))
    for i, name in enumerate(model.joint_names):
        plant.GetJointByName(name).set_angle(context, q[7 + i])


def position_permutation(plant, model: Model):
    """Index array p with drake_q[p[k]] = rust_q[k]: the Rust base is (xyz,
    quaternion wxyz), Drake's (wxyz, xyz)."""
    start = plant.GetBodyByName(model.body_names[0]).floating_positions_start()
    perm = [start + 4, start + 5, start + 6, start, start + 1, start + 2, start + 3]
    perm += [plant.GetJointByName(n).position_start() for n in model.joint_names]
    return np.array(perm)


def velocity_permutation(plant, model: Model):
    """Index array p with drake_v[p[k]] = rust_v[k]; both bases are [ω, v]."""
    start = plant.GetBodyByName(model.body_names[0]).floating_velocities_start_in_v()
    perm = [start + i for i in range(6)]
    perm += [plant.GetJointByName(n).velocity_start() for n in model.joint_names]
    return np.array(perm)


def _combined_mu_partner(mu_target: float, mu_sole: float) -> float:
    """Drake combines friction as 2·μa·μb/(μa + μb): the ground μ that gives
    `mu_target` against the soles' `mu_sole`."""
    return mu_sole * mu_target / (2.0 * mu_sole - mu_target)


SOLE_MU = 0.9  # the soles' contact spheres (models/hrp2/README.md: contact)
#: N/m: each contact sphere's point stiffness (idem).
POINT_STIFFNESS = 1e6
#: s/m: the contacts' Hunt–Crossley dissipation (their force vanishes at a
#: separation speed of 1/d).
HUNT_CROSSLEY_DISSIPATION = 20.0
PAD_MASS = 0.3  # kg moved from each ankle link to its sole pad
BUSH_LINK_MASS = 0.05  # kg, each of the links between the bush joints


def _contact_props(mu: float, stiffness: float = POINT_STIFFNESS) -> ProximityProperties:
    props = ProximityProperties()
    AddContactMaterial(
        dissipation=HUNT_CROSSLEY_DISSIPATION,
        point_stiffness=stiffness,
        friction=CoulombFriction(mu, mu),
        properties=props,
    )
    return props


def _sphere_stiffness(weight: float) -> float:
    """A sole sphere's point stiffness, N/m, for the share `weight` of its
    sole: Drake puts a sphere and the ground in series, k·k_g/(k + k_g),
    and every sole is as stiff as four corner spheres of POINT_STIFFNESS
    are together against the ground, whatever its contact, so that the
    corners' own spheres keep POINT_STIFFNESS."""
    pair = weight * 4 * POINT_STIFFNESS / 2  # the pair's stiffness this sphere needs
    return pair * POINT_STIFFNESS / (POINT_STIFFNESS - pair)


class _NoDeformableHalfSpaceWarning(logging.Filter):
    """Drake warns on every build that a rigid half space cannot touch
    deformable bodies; there are none here, so that one message says nothing."""

    def filter(self, record: logging.LogRecord) -> bool:
        return "half spaces are not currently supported for deformable contact" not in record.getMessage()


logging.getLogger("drake").addFilter(_NoDeformableHalfSpaceWarning())


#: The bush's joints, mount to pad, each a spring held at zero: shear,
#: compression, then torsion and tilt, with the AnkleCompliance axis whose
#: stiffness and damping each one takes. The pad's pose in the mount is
#: (x, y, z) then yaw·roll·pitch, so each angle reads as its own axis.
_BUSH_JOINTS = (
    ("X", PrismaticJoint, [1.0, 0.0, 0.0], "x"),
    ("Y", PrismaticJoint, [0.0, 1.0, 0.0], "y"),
    ("Z", PrismaticJoint, [0.0, 0.0, 1.0], "z"),
    ("YAW", RevoluteJoint, [0.0, 0.0, 1.0], "yaw"),
    ("ROLL", RevoluteJoint, [1.0, 0.0, 0.0], "roll"),
    ("PITCH", RevoluteJoint, [0.0, 1.0, 0.0], "pitch"),
)
BUSH_JOINT_AXES = tuple(axis for axis, *_ in _BUSH_JOINTS)


def _add_contact_points(plant, body, side: str, points, weights, radius: float, sole_in_body: RigidTransform) -> list:
    """The sole's contact spheres on `body`, from their centres in the sole
    frame and their shares of the sole's stiffness; their ids."""
    return [
        plant.RegisterCollisionGeometry(
            body,
            sole_in_body @ RigidTransform(np.asarray(xyz)),
            Sphere(radius),
            f"{side}_sole_contact_{i}",
            _contact_props(SOLE_MU, _sphere_stiffness(w)),
        )
        for i, (xyz, w) in enumerate(zip(points, weights, strict=True))
    ]


def _add_bush(plant, robot, side: str, ankle, bush, sole_in_ankle: RigidTransform, sole_size) -> object:
    """Sole pad under `side`'s ankle link on six spring joints at the sole
    frame (`BUSH_JOINT_AXES`): the LAAS flexibility model's six-axis spring per
    contact; OpenHRP's *_BUSH_* joints are its z, roll and pitch. Returns
    the pad."""
    parent = plant.AddFrame(FixedOffsetFrame(f"{side}_BUSH_MOUNT", ankle.body_frame(), sole_in_ankle))
    small = SpatialInertia.SolidBoxWithMass(BUSH_LINK_MASS, 0.03, 0.03, 0.01)
    pad = plant.AddRigidBody(f"{side}_SOLE_PAD", robot, SpatialInertia.SolidBoxWithMass(PAD_MASS, *sole_size, 0.02))
    for i, (axis, kind, unit, figure) in enumerate(_BUSH_JOINTS):
        child = pad if i == len(_BUSH_JOINTS) - 1 else plant.AddRigidBody(f"{side}_BUSH_{axis}_LINK", robot, small)
        joint = plant.AddJoint(kind(f"{side}_BUSH_{axis}", parent, child.body_frame(), unit))
        # Springs as PD actuators held at zero: SAP treats PD implicitly, so the
        # stiff, light links stay stable at 5 ms where an explicit spring would not.
        gains = PdControllerGains(p=bush.stiffness(figure), d=bush.damping(figure))
        plant.AddJointActuator(f"{joint.name()}_spring", joint).set_controller_gains(gains)
        parent = child.body_frame()
    return pad


def _ground_pose(slope_deg) -> RigidTransform:
    pitch, roll = (math.radians(a) for a in slope_deg)
    # Rising along +x tilts the normal towards −x; rising along +y towards +y's opposite.
    return RigidTransform(RollPitchYaw(roll, -pitch, 0.0), np.zeros(3))


def build_robot_plant(
    model: Model, options: PlantOptions | None = None, drift: PlantDrift | None = None, obstacles=()
) -> RobotPlant:
    """The robot of `model`'s robot file on the ground among `obstacles`
    (dicts: name, center, size, yaw), with `drift` applied to the plant only."""
    options = options or PlantOptions()
    drift = drift or PlantDrift()
    builder = DiagramBuilder()
    config = MultibodyPlantConfig(
        time_step=options.time_step, discrete_contact_approximation="lagged", contact_model="point"
    )
    plant, scene_graph = AddMultibodyPlant(config, builder)
    robot = add_robot(plant, model)
    info = model.robot
    sides = ("right", "left")
    ankles = [plant.GetBodyByName(a, robot) for a in info.ankles]
    compliant = drift.ankle_compliance is not None

    ground_ids, obstacle_ids = set(), {}
    # Drake combines the two surfaces' μ: pick the ground's so the pair's is the drift set's friction.
    ground_mu = _combined_mu_partner(drift.friction, SOLE_MU)
    ground_pose = _ground_pose(drift.slope_deg)
    gid = plant.RegisterCollisionGeometry(
        plant.world_body(), ground_pose, HalfSpace(), "ground", _contact_props(ground_mu)
    )
    ground_ids.add(gid)
    obstacle_body = None
    if obstacles:
        scene = plant.AddModelInstance("scene")
        obstacle_body = plant.AddRigidBody("obstacles", scene, SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
        plant.WeldFrames(plant.world_frame(), obstacle_body.body_frame())
    for ob in obstacles:
        cx, cy = ob["center"]
        sx, sy, sz = ob["size"]
        pose = RigidTransform(RollPitchYaw(0.0, 0.0, ob.get("yaw", 0.0)), [cx, cy, sz / 2])
        gid = plant.RegisterCollisionGeometry(
            obstacle_body, pose, Box(sx, sy, sz), f"obstacle_{ob['name']}", _contact_props(SOLE_MU)
        )
        plant.RegisterVisualGeometry(
            obstacle_body, pose, Box(sx, sy, sz), f"obstacle_{ob['name']}_visual", np.array([0.6, 0.4, 0.2, 1.0])
        )
        obstacle_ids[gid] = ob["name"]

    front, rear, inner, outer = model.sole_outline
    pads, soles = {}, []
    for k, (side, ankle) in enumerate(zip(sides, ankles)):
        sole_in_ankle = _relative_pose(model, info.ankles[k], info.soles[k])
        points = info.contact_points(side, drift.sole_contact)
        weights = info.contact_weights(drift.sole_contact)
        if compliant:
            pads[k] = _add_bush(
                plant, robot, side, ankle, drift.ankle_compliance, sole_in_ankle, (front + rear, inner + outer)
            )
            soles += _add_contact_points(plant, pads[k], side, points, weights, info.contact_radius, RigidTransform())
        else:
            soles += _add_contact_points(plant, ankle, side, points, weights, info.contact_radius, sole_in_ankle)

    # Link hulls (the description's collision shapes, and the visual boxes
    # where there are obstacles) detect obstacle contacts; they never touch
    # the ground (the sole spheres carry the robot) nor each other.
    if obstacles:
        props = _contact_props(SOLE_MU)
        for link, pose, size in model.visual_boxes():
            plant.RegisterCollisionGeometry(
                plant.GetBodyByName(link, robot), RigidTransform(pose), Box(*size), f"{link}_hull", props
            )
    # Read after every registration: the plant hands out a reference to its
    # own list, which later registrations reallocate.
    hulls = [g for b in _robot_bodies(plant, robot) for g in plant.GetCollisionGeometriesForBody(b) if g not in soles]
    robot_geoms = plant.CollectRegisteredGeometries(_robot_bodies(plant, robot))
    filters = scene_graph.collision_filter_manager()
    filters.Apply(CollisionFilterDeclaration().ExcludeWithin(robot_geoms))
    if hulls:
        filters.Apply(CollisionFilterDeclaration().ExcludeBetween(GeometrySet(hulls), GeometrySet(list(ground_ids))))

    # Gains by global actuator index: before Finalize() the per-instance index
    # list is empty and a loop over it silently sets nothing.
    actuated = []
    legs = set(leg_joints(info))
    leg_gains = options.leg_gains or info.leg_gains
    upper_gains = options.upper_gains or info.upper_gains
    for i in range(plant.num_actuators()):
        act = plant.get_mutable_joint_actuator(JointActuatorIndex(i))
        if act.has_controller():
            continue  # a bush spring
        kp, kd = leg_gains if act.joint().name() in legs else upper_gains
        act.set_controller_gains(PdControllerGains(p=kp, d=kd))
        actuated.append(act.joint().name())
    plant.Finalize()
    for i in range(plant.num_actuators()):
        act = plant.get_joint_actuator(JointActuatorIndex(i))
        if not act.has_controller():
            raise RuntimeError(f"actuator {act.name()} has no PD gains")
    n_bush = plant.num_actuators() - len(actuated)
    if any(
        plant.get_joint_actuator(JointActuatorIndex(i)).joint().name() in actuated
        for i in range(len(actuated), plant.num_actuators())
    ):
        raise RuntimeError("the bush springs must come after the servoed joints in actuator order")
    if drift.pushes:
        schedule = builder.AddSystem(PushSchedule(plant, drift.pushes, options.time_step))
        builder.Connect(schedule.get_output_port(), plant.get_applied_spatial_force_input_port())

    diagram = builder.Build()
    simulator = Simulator(diagram)
    offsets = None
    if drift.joint_offsets:
        offsets = np.array([drift.joint_offsets.get(n, 0.0) for n in actuated])
    soles = tuple(pads[k].body_frame() if k in pads else plant.GetFrameByName(info.soles[k], robot) for k in range(2))
    gains = None
    if drift.joint_scale_errors:
        gains = np.array([1.0 + drift.joint_scale_errors.get(n, 0.0) for n in actuated])
    contact_bodies = tuple(pads.get(k, ankles[k]) for k in range(2))
    bush_q = None
    if pads:
        bush_q = np.array(
            [[plant.GetJointByName(f"{s}_BUSH_{a}", robot).position_start() for a in BUSH_JOINT_AXES] for s in sides]
        )
    rp = RobotPlant(
        diagram,
        plant,
        robot,
        simulator,
        options,
        drift,
        actuated,
        len(actuated) + n_bush,
        ground_ids,
        obstacle_ids,
        obstacle_body,
        soles,
        contact_bodies,
        offsets,
        gains,
        ground_normal=ground_pose.rotation().matrix()[:, 2].copy(),
        force_sensor_frames=tuple(plant.GetFrameByName(f, robot) for f in info.force_sensors),
        imu_frame=plant.GetFrameByName(info.imu, robot),
        joint_q_index=np.array([plant.GetJointByName(n, robot).position_start() for n in actuated]),
        bush_q_index=bush_q,
        model=model,
        inspector=scene_graph.model_inspector(),
    )
    ctx = rp.plant_context
    for k in pads:
        # The pad and the bush's links take their mass from the ankle link.
        ankle = ankles[k]
        ankle.SetMass(ctx, ankle.default_mass() - PAD_MASS - (len(BUSH_JOINT_AXES) - 1) * BUSH_LINK_MASS)
    for link, err in drift.mass_errors.items():
        body = plant.GetBodyByName(link, robot)
        body.SetMass(ctx, body.get_mass(ctx) * err.scale)
        body.SetCenterOfMassInBodyFrame(ctx, body.default_com() + np.asarray(err.com_shift))
    return rp


def _relative_pose(model: Model, a: str, b: str) -> RigidTransform:
    """Pose of frame b in frame a, for two frames welded together (any
    configuration gives it; the reference posture is at hand)."""
    q = model.load_posture(model.robot.half_sitting)
    return RigidTransform(np.linalg.inv(model.frame_pose(q, a)) @ model.frame_pose(q, b))


def _robot_bodies(plant, robot):
    return [plant.get_body(i) for i in plant.GetBodyIndices(robot)]
