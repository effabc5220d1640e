"""Ground truth of the simulated robot, for scoring only.

It reads the plant's true state (`PlantSample`): to score the run
(drift, measured ZMP, contacts, falls), and as the physical quantity the
sensor models (`sensors`, `mocap`) measure. The controller never sees a
sample: the loop hands it sensor outputs only.
"""

from __future__ import annotations

import numpy as np

from harness._core import BodyState, FootContacts, PlantSample, TruthReader, support_hull
from harness.sim.plant import HUNT_CROSSLEY_DISSIPATION, position_permutation, velocity_permutation

#: A fall: the waist origin below this height (m; 0.61 m when walking) ...
FALL_WAIST_HEIGHT = 0.40
#: ... or the waist tilted further than this from upright (rad).
FALL_TILT = 0.5


class Probe:
    """Reads one `PlantSample` from a RobotPlant's current state.

    Called after every plant step (the loop reads the feet between control
    ticks too), so it touches as few Drake objects as it can: one Rust call
    (`TruthReader`) takes the plant's positions, velocities and generalized
    contact forces. The feet come from those forces (`FootContacts`
    recovers each foot's wrench from the six joints above it, at the
    configuration the step started from), the waist, the IMU and the centre
    of mass from the positions and velocities (`BodyState`, with the
    plant's masses). The contacts are read one by one only when a sole
    point entered or left the ground in the step (which of them carried
    load), or when Drake has more of them than the soles' points in the
    ground (which obstacle is touched).
    """

    def __init__(self, rp):
        self.rp = rp
        plant = self.plant = rp.plant
        self._ctx = rp.plant_context
        self._world = int(plant.world_body().index())
        self._obstacles = int(rp.obstacle_body.index()) if rp.obstacle_body is not None else -1
        self._port = plant.get_contact_results_output_port()
        self._tau = plant.get_generalized_contact_forces_output_port(rp.robot)
        feet = _foot_contacts(rp)
        self._reader = TruthReader(feet, _body_state(rp), plant.num_positions(), rp.joint_q_index, rp.bush_q_index)
        # A discrete plant's state is its positions and velocities, and the
        # context's own vector is read without the copy
        # GetPositionsAndVelocities makes.
        x = plant.GetPositionsAndVelocities(self._ctx)
        ctx = self._ctx
        if ctx.num_discrete_state_groups() == 1 and np.array_equal(ctx.get_discrete_state(0).value(), x):
            self._state = lambda: ctx.get_discrete_state(0).value()
        else:
            self._state = lambda: plant.GetPositionsAndVelocities(ctx)
        # The first read's wrenches: the state as the plant starts it.
        self.read()

    def substep(self) -> None:
        """After a plant step within the control period: the feet's
        wrenches go into the period's mean (every step must be read: the
        next one's wrenches are found at the configuration this one ends in)."""
        self._reader.substep(self._state(), self._tau.Eval(self._ctx))

    def read(self) -> PlantSample:
        ctx = self._ctx
        s = self._reader.read(self._state(), self._tau.Eval(ctx))
        contacts = None
        if s.uncertain and s.hull is not None:
            # A sole point entered or left the ground during the step, or
            # rose fast in it: only the plant's contact forces tell whether
            # it carried load.
            contacts = self._port.EvalAbstract(ctx).get_value()
            s.hull = self._loaded_hull(contacts)
        if self._obstacles >= 0:
            contacts = contacts or self._port.EvalAbstract(ctx).get_value()
            if contacts.num_point_pair_contacts() != s.ground_contacts:
                touched = self._touched(contacts)
                if touched:
                    s.obstacle_contacts = touched
                    if s.hull is not None:
                        # The feet's wrenches hold what an obstacle pushes on
                        # them (an ankle sensor reads it too), so the support
                        # holds those contacts as well.
                        s.hull = self._loaded_hull(contacts, obstacles=True)
        return s

    def _loaded_hull(self, contacts, obstacles: bool = False) -> np.ndarray:
        """The hull of the ground contacts that pushed on the robot, and of
        the obstacles' that pushed at all if asked."""
        world, bar, n, pts = self._world, self._obstacles if obstacles else -2, self.rp.ground_normal, []
        for i in range(contacts.num_point_pair_contacts()):
            info = contacts.point_pair_contact_info(i)
            a, b = int(info.bodyA_index()), int(info.bodyB_index())
            if bar in (a, b):
                if np.any(info.contact_force() != 0.0):
                    pts.append(info.contact_point()[:2])
                continue
            if world not in (a, b):
                continue
            # contact_force() acts on body B: the robot's is its opposite when B is the ground.
            push = n @ info.contact_force()
            if (-push if b == world else push) > 0.0:
                pts.append(info.contact_point()[:2])
        return support_hull(np.array(pts).reshape(-1, 2))

    def _touched(self, contacts) -> frozenset:
        names, obstacles, ids = set(), self._obstacles, self.rp.obstacle_ids
        for i in range(contacts.num_point_pair_contacts()):
            info = contacts.point_pair_contact_info(i)
            if obstacles in (int(info.bodyA_index()), int(info.bodyB_index())):
                pair = info.point_pair()
                names.add(ids.get(pair.id_A) or ids.get(pair.id_B))
        return frozenset(names)


def fallen(s: PlantSample) -> bool:
    return s.waist_height < FALL_WAIST_HEIGHT or s.tilt > FALL_TILT


def _chains(rp) -> list:
    """Each foot's six joints above its contact body, from the top of the
    chain down to the foot."""
    plant = rp.plant
    inboard = {
        int(plant.get_joint(j).child_body().index()): plant.get_joint(j) for j in plant.GetJointIndices(rp.robot)
    }
    chains = []
    for body in rp.contact_bodies:
        chain, b = [], body
        for _ in range(6):
            joint = inboard[int(b.index())]
            chain.insert(0, joint)
            b = joint.parent_body()
        chains.append(chain)
    return chains


def _ankles(rp) -> list:
    return [rp.plant.GetBodyByName(a, rp.robot) for a in rp.model.robot.ankles]


def _model_maps(rp) -> tuple[np.ndarray, np.ndarray]:
    """Each model position's and velocity's index in the plant's."""
    return position_permutation(rp.plant, rp.model), velocity_permutation(rp.plant, rp.model)


def _foot_contacts(rp) -> FootContacts:
    """The feet as `FootContacts` sees them, read from the built plant: the
    six joints above each foot's body, its contact spheres and its sole
    frame, its ankle link and the sensor (and the bush's mount) on it."""
    from pydrake.geometry import Sphere

    plant, ctx, model = rp.plant, rp.plant_context, rp.model
    chains, spheres, soles = _chains(rp), [], np.empty((2, 4, 4))
    for s, body in enumerate(rp.contact_bodies):
        shapes = [(g, rp.inspector.GetShape(g)) for g in plant.GetCollisionGeometriesForBody(body)]
        spheres.append(
            np.array(
                [
                    [*rp.inspector.GetPoseInFrame(g).translation(), shape.radius()]
                    for g, shape in shapes
                    if isinstance(shape, Sphere)
                ]
            )
        )
        soles[s] = rp.sole_frames[s].CalcPose(ctx, body.body_frame()).GetAsMatrix4()
    ankles = _ankles(rp)
    sensors = np.array([f.CalcPose(ctx, a.body_frame()).GetAsMatrix4() for f, a in zip(rp.force_sensor_frames, ankles)])
    q_map, _ = _model_maps(rp)
    tau = np.array([[j.velocity_start() for j in chain] for chain in chains])
    # Hunt–Crossley's force vanishes once a point separates at 1/d: a sphere
    # rising at half that is counted as uncertain.
    rest = (tuple(rp.ground_normal), (0.0, 0.0, 0.0), 1.0, rp.options.time_step / (2.0 * HUNT_CROSSLEY_DISSIPATION))
    names = [a.name() for a in ankles]
    if rp.bush_q_index is not None:
        mounts = np.array(
            [
                chain[0].frame_on_parent().CalcPose(ctx, a.body_frame()).GetAsMatrix4()
                for chain, a in zip(chains, ankles)
            ]
        )
        return FootContacts.on_bushes(model, q_map, names, sensors, mounts, rp.bush_q_index, tau, spheres, soles, *rest)
    return FootContacts.on_legs(
        model, q_map, names, sensors, [[j.name() for j in chain] for chain in chains], tau, spheres, soles, *rest
    )


def _body_state(rp) -> BodyState:
    """The waist, IMU and centre of mass as `BodyState` computes them: the
    plant's masses and centres of mass (the drift set's, the bush's links),
    the IMU's frame, and on the bush its joints and links."""
    plant, ctx, model = rp.plant, rp.plant_context, rp.model
    bodies = [plant.GetBodyByName(n, rp.robot) for n in model.body_names]
    masses = np.array([b.get_mass(ctx) for b in bodies])
    coms = np.array([b.CalcCenterOfMassInBodyFrame(ctx) for b in bodies])
    q_map, v_map = _model_maps(rp)
    if not np.array_equal(rp.imu_frame.GetFixedPoseInBodyFrame().GetAsMatrix4(), np.eye(4)):
        raise RuntimeError(f"the IMU frame {rp.imu_frame.name()} must be its link's own frame")
    imu = rp.imu_frame.body().name()
    if rp.bush_q_index is None:
        return BodyState.rigid(model, q_map, v_map, masses, coms, imu)
    chains, ankles = _chains(rp), _ankles(rp)
    mounts = np.array(
        [chain[0].frame_on_parent().CalcPose(ctx, a.body_frame()).GetAsMatrix4() for chain, a in zip(chains, ankles)]
    )
    links = [[j.child_body() for j in chain] for chain in chains]
    return BodyState.on_bushes(
        model,
        q_map,
        v_map,
        masses,
        coms,
        imu,
        [a.name() for a in ankles],
        mounts,
        [[j.position_start() for j in chain] for chain in chains],
        [[j.velocity_start() for j in chain] for chain in chains],
        [[b.get_mass(ctx) for b in ls] for ls in links],
        [[b.CalcCenterOfMassInBodyFrame(ctx) for b in ls] for ls in links],
    )
