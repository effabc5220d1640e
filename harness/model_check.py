"""`harness model-check`: load the model in Rust and in Drake, print a
summary and the largest disagreement between the two at half-sitting.
Exits 1 if they disagree (any pose or the CoM beyond 1e-9, or the mass)."""

from __future__ import annotations

import numpy as np

from harness import HRP2_HALF_SITTING, HRP2_URDF
from harness._core import Model
from harness.sim.plant import kinematic_plant, set_configuration

#: What Rust and Drake may differ by: floating-point rounding, not modelling.
TOLERANCE = 1e-9


def summary(urdf=HRP2_URDF, posture=HRP2_HALF_SITTING) -> dict:
    model = Model(str(urdf))
    q = model.load_posture(str(posture))
    plant, _ = kinematic_plant(urdf)
    ctx = plant.CreateDefaultContext()
    set_configuration(plant, ctx, q, model.joint_names)
    world = plant.world_frame()
    worst = 0.0
    for name in model.body_names:
        x_drake = plant.GetBodyByName(name).body_frame().CalcPose(ctx, world).GetAsMatrix4()
        worst = max(worst, float(np.abs(x_drake - model.frame_pose(q, name)).max()))
    com_drake = plant.CalcCenterOfMassPositionInWorld(ctx)
    com = model.com(q)
    worst = max(worst, float(np.abs(com - com_drake).max()))
    soles = {s: model.frame_pose(q, f"{s}LEG_SOLE")[:3, 3] for s in "RL"}
    return {
        "urdf": str(urdf),
        "joints": len(model.joint_names),
        "drake_actuators": plant.num_actuators(),
        "nq": model.nq,
        "nv": model.nv,
        "mass_kg": model.total_mass,
        "drake_mass_kg": plant.CalcTotalMass(ctx),
        "waist_height_m": float(q[2] - soles["R"][2]),
        "com_m": com.tolist(),
        "com_height_m": float(com[2] - soles["R"][2]),
        "sole_y_m": [float(soles["R"][1]), float(soles["L"][1])],
        "sole_shape_m": model.sole_shape,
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


def main(urdf=HRP2_URDF, posture=HRP2_HALF_SITTING) -> int:
    s = summary(urdf, posture)
    print(f"model      {s['urdf']}")
    print(f"joints     {s['joints']} actuated (Drake: {s['drake_actuators']} actuators), nq={s['nq']} nv={s['nv']}")
    print(f"mass       {s['mass_kg']:.4f} kg (Drake: {s['drake_mass_kg']:.4f} kg)")
    print(f"half-sit   waist {s['waist_height_m']:.4f} m, CoM {s['com_height_m']:.4f} m above the soles")
    print(f"CoM        {np.round(s['com_m'], 4).tolist()} m")
    print(
        f"soles      y = {s['sole_y_m'][0]:+.3f} / {s['sole_y_m'][1]:+.3f} m; front/rear/inner/outer "
        f"{s['sole_shape_m']} m"
    )
    print(f"Rust-Drake max |diff| at half-sitting: {s['max_rust_drake_diff']:.2e}")
    bad = mismatches(s)
    for b in bad:
        print(f"MISMATCH: {b}")
    return 1 if bad else 0
