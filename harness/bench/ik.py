"""`harness bench ik`: every tick of the `paper` plan through our inverse
geometry and its peers, side by side, in one run. Prints medians and p99s.

Peers: Drake's DoDifferentialInverseKinematics on the stacked task Jacobian,
and Pink (Pinocchio + daqp) on the same URDF; both take one QP per tick.
Their per-tick time includes the Python that assembles their inputs, as a
harness would pay it. Accuracy is the largest CoM/sole position error after
each tick against that tick's targets.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from harness import robots, scenarios
from harness._core import Controller, InverseGeometry


def _targets(plan):
    a = plan.arrays()
    out = []
    for k in range(plan.n_ticks):
        feet = []
        for s in range(2):
            x, y, z, yaw = a["feet"][k, s]
            m = np.eye(4)
            c, sn = np.cos(yaw), np.sin(yaw)
            m[:2, :2] = [[c, -sn], [sn, c]]
            m[:3, 3] = [x, y, z]
            feet.append(m)
        sup = {-1: None, 0: "right", 1: "left"}[int(a["support"][k])]
        out.append((a["com"][k], feet[0], feet[1], float(a["waist"][k, 2]), sup))
    return out


def _stats(us):
    us = np.asarray(us)
    return float(np.median(us)), float(np.percentile(us, 99))


def bench_ours(model, plan, targets, q0, always_qp=False):
    ik = InverseGeometry(model, model.load_posture(model.robot.half_sitting), plan.dt, always_qp)
    q = q0.copy()
    times, worst = [], 0.0
    for com, rs, ls, yaw, sup in targets:
        t0 = time.perf_counter()
        r = ik.solve(q, com, rs, ls, yaw, sup)
        times.append((time.perf_counter() - t0) * 1e6)
        q = r.q
        e = r.errors
        worst = max(worst, e.com, e.right_position, e.left_position)
    return times, worst


def _task_error(model, q, com, rs, ls):
    return max(
        np.linalg.norm(model.com(q) - com),
        np.linalg.norm(model.frame_pose(q, model.robot.soles[0])[:3, 3] - rs[:3, 3]),
        np.linalg.norm(model.frame_pose(q, model.robot.soles[1])[:3, 3] - ls[:3, 3]),
    )


def bench_drake(model, plan, targets, q0):
    from pydrake.all import (
        DifferentialInverseKinematicsParameters,
        DoDifferentialInverseKinematics,
        JacobianWrtVariable,
        RigidTransform,
        RotationMatrix,
    )

    from harness.sim.plant import kinematic_plant, set_configuration

    plant, _ = kinematic_plant(model)
    ctx = plant.CreateDefaultContext()
    set_configuration(plant, ctx, q0.copy(), model)
    params = DifferentialInverseKinematicsParameters(plant.num_positions(), plant.num_velocities())
    params.set_time_step(plan.dt)
    lo, hi = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    params.set_joint_position_limits((lo, hi))
    vl = plant.GetVelocityUpperLimits()
    params.set_joint_velocity_limits((-vl, vl))
    world = plant.world_frame()
    soles = [plant.GetFrameByName(s) for s in model.robot.soles]
    waist = plant.GetBodyByName(model.robot.base).body_frame()
    times, worst = [], 0.0
    q_rust = np.empty(model.nq)
    for com, rs, ls, yaw, _sup in targets:
        t0 = time.perf_counter()
        rows_v, rows_j = [], []
        for frame, target in zip(soles, (rs, ls)):
            x = frame.CalcPose(ctx, world)
            xd = RigidTransform(RotationMatrix(target[:3, :3]), target[:3, 3])
            err_rot = (xd.rotation() @ x.rotation().inverse()).ToAngleAxis()
            rows_v.append(
                np.concatenate([err_rot.axis() * err_rot.angle(), xd.translation() - x.translation()]) / plan.dt
            )
            rows_j.append(
                plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, frame, np.zeros(3), world, world)
            )
        rows_v.append((com - plant.CalcCenterOfMassPositionInWorld(ctx)) / plan.dt)
        rows_j.append(plant.CalcJacobianCenterOfMassTranslationalVelocity(ctx, JacobianWrtVariable.kV, world, world))
        rw = waist.CalcPose(ctx, world).rotation()
        e = (RotationMatrix.MakeZRotation(yaw) @ rw.inverse()).ToAngleAxis()
        rows_v.append(e.axis() * e.angle() / plan.dt)
        rows_j.append(
            plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, waist, np.zeros(3), world, world)[:3]
        )
        n_map = _dense(plant.MakeVelocityToQDotMap(ctx))
        nplus = _dense(plant.MakeQDotToVelocityMap(ctx))
        res = DoDifferentialInverseKinematics(
            plant.GetPositions(ctx),
            plant.GetVelocities(ctx),
            np.concatenate(rows_v),
            np.vstack(rows_j),
            params,
            n_map,
            nplus,
        )
        v = res.joint_velocities if res.joint_velocities is not None else np.zeros(plant.num_velocities())
        qd = plant.MapVelocityToQDot(ctx, v)
        q = plant.GetPositions(ctx) + qd * plan.dt
        q[:4] /= np.linalg.norm(q[:4])  # Drake's base quaternion comes first here
        plant.SetPositions(ctx, q)
        times.append((time.perf_counter() - t0) * 1e6)
        _drake_to_rust(plant, ctx, model, q_rust)
        worst = max(worst, _task_error(model, q_rust, com, rs, ls))
    return times, worst


def _dense(m):
    return m.toarray() if hasattr(m, "toarray") else np.asarray(m)


def _drake_to_rust(plant, ctx, model, out):
    x = plant.GetBodyByName(model.robot.base).EvalPoseInWorld(ctx)
    quat = x.rotation().ToQuaternion()
    out[0:3] = x.translation()
    out[3:7] = [quat.w(), quat.x(), quat.y(), quat.z()]
    for i, n in enumerate(model.joint_names):
        out[7 + i] = plant.GetJointByName(n).get_angle(ctx)


def bench_pink(model, plan, targets, q0):
    import pink
    import pinocchio as pin
    from pink.tasks import ComTask, FrameTask, PostureTask

    pmodel = pin.buildModelFromUrdf(model.robot.urdf, pin.JointModelFreeFlyer())
    for name, parent, pose in model.robot.frames():
        p = pmodel.getFrameId(parent)
        placement = pmodel.frames[p].placement * pin.SE3(pose[:3, :3], pose[:3, 3])
        pmodel.addFrame(pin.Frame(name, pmodel.frames[p].parentJoint, p, placement, pin.FrameType.OP_FRAME))
    data = pmodel.createData()
    q_r = q0.copy()
    q = pin.neutral(pmodel)
    q[0:3] = q_r[0:3]
    q[3:7] = [q_r[4], q_r[5], q_r[6], q_r[3]]
    for i, n in enumerate(model.joint_names):
        q[pmodel.joints[pmodel.getJointId(n)].idx_q] = q_r[7 + i]
    config = pink.Configuration(pmodel, data, q)
    feet = [FrameTask(s, position_cost=100.0, orientation_cost=100.0) for s in model.robot.soles]
    com_task = ComTask(cost=10.0)
    waist = FrameTask(model.robot.base, position_cost=0.0, orientation_cost=1.0)
    posture = PostureTask(cost=1e-3)
    posture.set_target(q)
    tasks = [*feet, com_task, waist, posture]
    times, worst = [], 0.0
    q_rust = np.empty(model.nq)
    joint_q = [pmodel.joints[pmodel.getJointId(n)].idx_q for n in model.joint_names]
    for com, rs, ls, yaw, _sup in targets:
        t0 = time.perf_counter()
        feet[0].set_target(pin.SE3(rs[:3, :3], rs[:3, 3]))
        feet[1].set_target(pin.SE3(ls[:3, :3], ls[:3, 3]))
        com_task.set_target(com)
        c, s = np.cos(yaw), np.sin(yaw)
        waist.set_target(pin.SE3(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]), np.zeros(3)))
        v = pink.solve_ik(config, tasks, plan.dt, solver="daqp")
        config.integrate_inplace(v, plan.dt)
        times.append((time.perf_counter() - t0) * 1e6)
        qp = config.q
        q_rust[0:3] = qp[0:3]
        q_rust[3:7] = [qp[6], qp[3], qp[4], qp[5]]
        q_rust[7:] = qp[joint_q]
        worst = max(worst, _task_error(model, q_rust, com, rs, ls))
    return times, worst


def bench_dls_floor(model, plan, targets, q0):
    """One unconstrained damped-least-squares step of the same 18-variable
    problem, in numpy on precomputed Jacobians: the floor any IK pays."""
    q = q0.copy()
    jac = np.vstack(
        [
            model.frame_jacobian(q, model.robot.soles[0]),
            model.frame_jacobian(q, model.robot.soles[1]),
            model.com_jacobian(q),
            model.frame_jacobian(q, model.robot.base)[:3],
        ]
    )
    legs = set(robots.leg_joints(model.robot))
    cols = list(range(6)) + [6 + i for i, n in enumerate(model.joint_names) if n in legs]
    j = jac[:, cols]
    e = np.ones(j.shape[0]) * 1e-3
    times = []
    for _ in targets:
        t0 = time.perf_counter()
        np.linalg.solve(j.T @ j + 1e-9 * np.eye(j.shape[1]), j.T @ e)
        times.append((time.perf_counter() - t0) * 1e6)
    return times, float("nan")


#: The peers' modules, of the `bench` dependency group: Drake's velocity map
#: comes back as a scipy sparse matrix, and Pink runs on Pinocchio and daqp.
PEERS = ("scipy", "pink", "pinocchio", "daqp", "qpsolvers")


def missing_peers() -> list[str]:
    import importlib.util

    return [m for m in PEERS if importlib.util.find_spec(m) is None]


def main(robot: str | None = None) -> int:
    missing = missing_peers()
    if missing:
        print(
            f"harness bench ik: its peers are not installed ({', '.join(missing)}): "
            "`make bench` installs them, or `.tools/bin/uv sync --inexact --group bench`",
            file=sys.stderr,
        )
        return 2
    path = scenarios.resolve("paper")
    model = robots.load(robots.of_scenario(path, robot))
    sc = scenarios.load(path, model)
    plan = sc.plan()
    targets = _targets(plan)
    # Where the controller starts: the posture placed on the plan's first stance.
    posture = model.load_posture(model.robot.half_sitting)
    q0 = Controller(model, sc, posture, list(model.joint_names)).configuration()
    rows = [("ours (Rust, Clarabel when a bound binds)", bench_ours(model, plan, targets, q0))]
    rows.append(("ours, Clarabel every iteration", bench_ours(model, plan, targets, q0, always_qp=True)))
    rows.append(("Drake DoDifferentialInverseKinematics", bench_drake(model, plan, targets, q0)))
    rows.append(("Pink 4 + daqp", bench_pink(model, plan, targets, q0)))
    rows.append(("DLS floor (numpy, 18 vars, one step)", bench_dls_floor(model, plan, targets, q0)))
    print(f"{model.robot.name}, paper plan, {plan.n_ticks} ticks, per-tick cost from Python")
    print(f"{'solver':<42} {'median µs':>10} {'p99 µs':>10} {'worst pos err m':>16}")
    for name, (times, worst) in rows:
        med, p99 = _stats(times)
        print(f"{name:<42} {med:>10.1f} {p99:>10.1f} {worst:>16.2e}")
    return 0
