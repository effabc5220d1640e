"""`harness model-check`: load a robot in Rust and in Drake, print a summary
and the largest disagreement between the two, at half-sitting and at
`CONFIGURATIONS` random configurations. Exits 1 if they disagree (any body
pose or the CoM beyond 1e-9, the mass, or the joint count)."""

from __future__ import annotations

import numpy as np

from harness import robots
from harness.sim.plant import kinematic_plant, set_configuration

#: What Rust and Drake may differ by: floating-point rounding, not modelling.
TOLERANCE = 1e-9
#: Random configurations compared besides half-sitting (seeded).
CONFIGURATIONS = 100


def _random_configurations(model, n: int, seed: int = 0) -> list[np.ndarray]:
    """`n` configurations with every joint uniform within its limits and the
    base anywhere within a metre, turned any way."""
    rng = np.random.default_rng(seed)
    lo, hi = model.lower_limits, model.upper_limits
    out = []
    for _ in range(n):
        quat = rng.standard_normal(4)
        out.append(np.concatenate([rng.uniform(-1, 1, 3), quat / np.linalg.norm(quat), rng.uniform(lo, hi)]))
    return out


def summary(robot: str = robots.DEFAULT_ROBOT) -> dict:
    model = robots.load(robot)
    info = model.robot
    q = model.load_posture(info.half_sitting)
    plant, _ = kinematic_plant(model)
    ctx = plant.CreateDefaultContext()
    world = plant.world_frame()
    bodies = [plant.GetBodyByName(name).body_frame() for name in model.body_names]
    worst = worst_half_sitting = 0.0
    for k, qk in enumerate([q, *_random_configurations(model, CONFIGURATIONS)]):
        set_configuration(plant, ctx, qk, model)
        rust = model.body_poses(qk)
        diff = max(float(np.abs(f.CalcPose(ctx, world).GetAsMatrix4() - x).max()) for f, x in zip(bodies, rust))
        diff = max(diff, float(np.abs(model.com(qk) - plant.CalcCenterOfMassPositionInWorld(ctx)).max()))
        worst = max(worst, diff)
        if k == 0:
            worst_half_sitting = diff
    set_configuration(plant, ctx, q, model)
    com = model.com(q)
    soles = [model.frame_pose(q, s)[:3, 3] for s in info.soles]
    return {
        "robot": info.name,
        "urdf": info.urdf,
        "joints": len(model.joint_names),
        "drake_actuators": plant.num_actuators(),
        "nq": model.nq,
        "nv": model.nv,
        "mass_kg": model.total_mass,
        "drake_mass_kg": plant.CalcTotalMass(ctx),
        "waist_height_m": float(q[2] - soles[0][2]),
        "com_m": com.tolist(),
        "com_height_m": float(com[2] - soles[0][2]),
        "sole_y_m": [float(soles[0][1]), float(soles[1][1])],
        "sole_shape_m": model.sole_shape,
        "configurations": 1 + CONFIGURATIONS,
        "half_sitting_rust_drake_diff": worst_half_sitting,
        "max_rust_drake_diff": worst,
    }


def mismatches(s: dict) -> list[str]:
    out = []
    if s["max_rust_drake_diff"] > TOLERANCE:
        out.append(f"poses or CoM differ by {s['max_rust_drake_diff']:.2e} (> {TOLERANCE:g})")
    if abs(s["mass_kg"] - s["drake_mass_kg"]) > TOLERANCE:
        out.append(f"mass {s['mass_kg']:.6f} kg in Rust, {s['drake_mass_kg']:.6f} kg in Drake")
    if s["joints"] != s["drake_actuators"]:
        out.append(f"{s['joints']} joints in Rust, {s['drake_actuators']} actuators in Drake")
    return out


def main(robot: str = robots.DEFAULT_ROBOT) -> int:
    s = summary(robot)
    print(f"robot      {s['robot']}: {s['urdf']}")
    print(f"joints     {s['joints']} actuated (Drake: {s['drake_actuators']} actuators), nq={s['nq']} nv={s['nv']}")
    print(f"mass       {s['mass_kg']:.4f} kg (Drake: {s['drake_mass_kg']:.4f} kg)")
    print(f"half-sit   waist {s['waist_height_m']:.4f} m, CoM {s['com_height_m']:.4f} m above the soles")
    print(f"CoM        {np.round(s['com_m'], 4).tolist()} m")
    print(
        f"soles      y = {s['sole_y_m'][0]:+.3f} / {s['sole_y_m'][1]:+.3f} m; front/rear/inner/outer "
        f"{s['sole_shape_m']} m"
    )
    print(
        f"Rust-Drake max |diff|: {s['half_sitting_rust_drake_diff']:.2e} at half-sitting, "
        f"{s['max_rust_drake_diff']:.2e} over {s['configurations']} configurations"
    )
    bad = mismatches(s)
    for b in bad:
        print(f"MISMATCH: {b}")
    return 1 if bad else 0
