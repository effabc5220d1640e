"""Drake MultibodyPlant of the robot: the simulated world the controller drives.

Settings follow ../shared/drake-notes.md (walked 45 steps): discrete plant,
lagged contact approximation, point contact on four sphere corners per sole,
PD position control through the plant's own actuators.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.all import (
    AddMultibodyPlant,
    CollisionFilterDeclaration,
    CoulombFriction,
    DiagramBuilder,
    HalfSpace,
    JointActuatorIndex,
    MultibodyPlant,
    MultibodyPlantConfig,
    Parser,
    PdControllerGains,
    ProximityProperties,
    RigidTransform,
    Simulator,
    AddContactMaterial,
)

from harness import HRP2_URDF

# Legs need stiff servos (Kp 1e4 rocked and fell in the notes); the upper
# body carries little load.
LEG_GAINS = (1e5, 1e3)
UPPER_GAINS = (3e3, 30.0)
GROUND_MU = 0.9


@dataclass
class PlantOptions:
    time_step: float = 0.005
    ground_mu: float = GROUND_MU
    leg_gains: tuple[float, float] = LEG_GAINS
    upper_gains: tuple[float, float] = UPPER_GAINS
    with_ground: bool = True


@dataclass
class RobotPlant:
    """A built diagram: plant, its robot instance and a simulator."""

    diagram: object
    plant: MultibodyPlant
    robot: object
    simulator: Simulator
    options: PlantOptions
    actuated_joints: list = field(default_factory=list)

    @property
    def root_context(self):
        return self.simulator.get_mutable_context()

    @property
    def plant_context(self):
        return self.plant.GetMyMutableContextFromRoot(self.root_context)


def kinematic_plant(urdf=HRP2_URDF):
    """A continuous plant with only the robot: for kinematics comparisons."""
    plant = MultibodyPlant(0.0)
    robot = Parser(plant).AddModels(str(urdf))[0]
    plant.Finalize()
    return plant, robot


def set_configuration(plant, context, q, joint_names, base_body="WAIST"):
    """Sets a Rust-layout configuration (xyz, quat wxyz, joints) on a Drake context."""
    from pydrake.all import Quaternion

    quat = Quaternion(w=q[3], x=q[4], y=q[5], z=q[6])
    plant.SetFreeBodyPose(context, plant.GetBodyByName(base_body), RigidTransform(quat, q[0:3]))
    for i, name in enumerate(joint_names):
        plant.GetJointByName(name).set_angle(context, q[7 + i])


def velocity_permutation(plant, joint_names, base_body="WAIST"):
    """Index array p with drake_v[p[k]] = rust_v[k]; both bases are [ω, v]."""
    base = plant.GetBodyByName(base_body)
    start = base.floating_velocities_start_in_v()
    perm = [start + i for i in range(6)]
    perm += [plant.GetJointByName(n).velocity_start() for n in joint_names]
    return np.array(perm)


def build_robot_plant(urdf=HRP2_URDF, options: PlantOptions | None = None) -> RobotPlant:
    options = options or PlantOptions()
    builder = DiagramBuilder()
    config = MultibodyPlantConfig(
        time_step=options.time_step, discrete_contact_approximation="lagged", contact_model="point"
    )
    plant, scene_graph = AddMultibodyPlant(config, builder)
    robot = Parser(plant).AddModels(str(urdf))[0]

    if options.with_ground:
        props = ProximityProperties()
        AddContactMaterial(
            dissipation=20.0,
            point_stiffness=1e6,
            friction=CoulombFriction(options.ground_mu, options.ground_mu),
            properties=props,
        )
        plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground", props)

    # The feet would otherwise collide with each other and the legs.
    robot_geoms = plant.CollectRegisteredGeometries(_robot_bodies(plant, robot))
    scene_graph.collision_filter_manager().Apply(CollisionFilterDeclaration().ExcludeWithin(robot_geoms))

    # Gains by global actuator index: before Finalize() the per-instance index
    # list is empty and a loop over it silently sets nothing (drake-notes #1).
    actuated = []
    for i in range(plant.num_actuators()):
        act = plant.get_mutable_joint_actuator(JointActuatorIndex(i))
        kp, kd = options.leg_gains if "LEG" in act.joint().name() else options.upper_gains
        act.set_controller_gains(PdControllerGains(p=kp, d=kd))
        actuated.append(act.joint().name())
    plant.Finalize()
    for i in range(plant.num_actuators()):
        act = plant.get_joint_actuator(JointActuatorIndex(i))
        if not act.has_controller():
            raise RuntimeError(f"actuator {act.name()} has no PD gains")

    diagram = builder.Build()
    simulator = Simulator(diagram)
    return RobotPlant(diagram, plant, robot, simulator, options, actuated)


def _robot_bodies(plant, robot):
    return [plant.get_body(i) for i in plant.GetBodyIndices(robot)]
