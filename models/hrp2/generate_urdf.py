"""Generate models/hrp2/hrp2.urdf, the HRP-2-class primitive robot.

Run `python models/hrp2/generate_urdf.py` after editing a figure here; the
URDF is committed so Drake and Rust read the same file without running this.
Every figure and its source is listed in models/hrp2/README.md
for the source of each and which ones are estimates.
"""

from __future__ import annotations

from pathlib import Path

HERE = Path(__file__).resolve().parent

# Sole geometry (README: sole, [S1a, S1c, S8]): the sole frame sits 0.105 m below the
# ankle; the 0.24 x 0.138 m sole is centred 0.015 m forward and 0.01 m
# outward of it.
SOLE_DEPTH = 0.105
SOLE_LEN, SOLE_WID = 0.24, 0.138
SOLE_CX, SOLE_CY_OUT = 0.015, 0.01
# The contact points at the sole's corners are the robot file's
# (robot.toml, [sole]): the plant places them, not this URDF.


def box_inertia(m, x, y, z):
    return (m * (y * y + z * z) / 12.0, m * (x * x + z * z) / 12.0, m * (x * x + y * y) / 12.0, 0.0)


class Link:
    def __init__(self, name, mass, com, box, inertia=None, visual=None):
        self.name, self.mass, self.com, self.box = name, mass, com, box
        self.inertia = inertia or box_inertia(mass, *box)
        self.visual = visual  # (xyz, size) of the visual box; defaults to box around com
        self.collisions = []


class Joint:
    def __init__(self, name, axis, parent, child, xyz, lower, upper, vmax, effort):
        self.name, self.axis, self.parent, self.child, self.xyz = name, axis, parent, child, xyz
        self.lower, self.upper, self.vmax, self.effort = lower, upper, vmax, effort


AXES = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}


def build():
    links: list[Link] = []
    joints: list[Joint] = []
    fixed: list[tuple[str, str, str, tuple]] = []  # (joint, parent, child, xyz)

    links.append(Link("WAIST", 15.0295, (-0.01, 0.0, 0.19), (0.22, 0.28, 0.34)))

    # Legs: right first, then left (HRP-2 joint order). Left mirrors y and
    # the roll/yaw limits (README: position limits, [S3]).
    # EST effort limits: peak leg torque in our first Drake walk was 98 N·m;
    # these leave about 2-3x headroom, sized with the gear ratios.
    leg = [
        # name  axis  xyz(right)          lower_R     upper_R    vmax  effort  mass     com(right)            box
        ("0", "z", (0.0, -0.060, 0.0), -0.785398, 0.523599, 3.49, 150.0, 1.23548, (0, 0, 0), (0.09, 0.09, 0.09)),
        ("1", "x", (0.0, 0.0, 0.0), -0.610865, 0.349066, 3.84, 250.0, 0.80553, (0, 0, 0), (0.08, 0.08, 0.08)),
        ("2", "y", (0.0, -0.035, 0.0), -2.18166, 0.733038, 4.36, 300.0, 2.07632, (0, 0, -0.15), (0.10, 0.10, 0.30)),
        ("3", "y", (0.0, 0.0, -0.300), -0.0349066, 2.61799, 4.01, 300.0, 1.74762, (0, 0, -0.15), (0.09, 0.09, 0.30)),
        ("4", "y", (0.0, 0.0, -0.300), -1.309, 0.733038, 5.06, 250.0, 0.65375, (0, 0, 0), (0.07, 0.07, 0.07)),
        (
            "5",
            "x",
            (0.0, 0.0, 0.0),
            -0.349066,
            0.610865,
            9.08,
            150.0,
            1.63877,
            (0.015, -0.01, -0.075),
            (0.24, 0.138, 0.04),
        ),
    ]
    for side, sy in (("R", 1.0), ("L", -1.0)):
        parent = "WAIST"
        for idx, axis, xyz, lo, up, vmax, eff, mass, com, box in leg:
            if side == "L" and axis in ("x", "z"):
                lo, up = -up, -lo
            name = f"{side}LEG_LINK{idx}"
            c = (com[0], sy * com[1], com[2])
            lk = Link(name, mass, c, box)
            if idx == "5":
                lk.visual = ((SOLE_CX, -sy * SOLE_CY_OUT, -SOLE_DEPTH + 0.01), (SOLE_LEN, SOLE_WID, 0.02))
            links.append(lk)
            joints.append(
                Joint(f"{side}LEG_JOINT{idx}", axis, parent, name, (xyz[0], sy * xyz[1], xyz[2]), lo, up, vmax, eff)
            )
            parent = name
        sole = f"{side}LEG_SOLE"
        fixed.append((f"{side}LEG_SOLE_JOINT", parent, sole, (0.0, 0.0, -SOLE_DEPTH)))

    # Chest and head ([S10] figures including published efforts).
    links.append(Link("CHEST_LINK0", 0.786369, (0, 0, 0), (0.1, 0.1, 0.1)))
    joints.append(
        Joint("CHEST_JOINT0", "z", "WAIST", "CHEST_LINK0", (0.032, 0.0, 0.3507), -0.785398, 0.785398, 4.402, 151.1)
    )
    links.append(Link("CHEST_LINK1", 11.5246, (-0.04, 0.0, 0.21), (0.25, 0.32, 0.30)))
    joints.append(Joint("CHEST_JOINT1", "y", "CHEST_LINK0", "CHEST_LINK1", (0, 0, 0), -0.0872665, 1.0472, 2.396, 278.9))
    links.append(
        Link(
            "HEAD_LINK0",
            0.374766,
            (-0.00088, 0.00426, -0.00803),
            (0.05, 0.05, 0.05),
            inertia=(3.99e-4, 2.26e-4, 3.62e-4, 0.0),
        )
    )
    joints.append(
        Joint("HEAD_JOINT0", "z", "CHEST_LINK1", "HEAD_LINK0", (-0.007, 0.0, 0.2973), -0.785398, 0.785398, 6.877, 9.6)
    )
    links.append(
        Link(
            "HEAD_LINK1",
            0.993355,
            (0.01299, 0.00009, 0.07876),
            (0.2, 0.16, 0.2),
            inertia=(5.40e-3, 4.57e-3, 5.91e-3, 6.9e-4),
        )
    )
    joints.append(Joint("HEAD_JOINT1", "y", "HEAD_LINK0", "HEAD_LINK1", (0, 0, 0), -0.523599, 0.785398, 6.877, 9.6))

    # Arms ([S1a, S1c]; shoulder origin, wrist split, gripper axis EST).
    # EST effort limits: shoulder 100, elbow 60, wrist 30, gripper 10 N·m.
    arm = [
        ("0", "y", (0.008, -0.25, 0.181), -3.14159, 1.0472, 4.19, 100.0, 0.810076, (0, 0, 0), (0.08, 0.08, 0.08)),
        ("1", "x", (0, 0, 0), -1.65806, 0.174533, 2.44, 100.0, 1.03448, (0, 0, 0), (0.08, 0.08, 0.08)),
        ("2", "z", (0, 0, 0), -1.6057, 1.6057, 4.19, 60.0, 1.59929, (0, 0, -0.125), (0.08, 0.08, 0.25)),
        ("3", "y", (0, 0, -0.25), -2.3911, 0.0349066, 2.27, 60.0, 0.77725, (0, 0, -0.12), (0.07, 0.07, 0.22)),
        ("4", "z", (0, 0, -0.25), -1.6057, 1.6057, 4.71, 30.0, 0.554669, (0, 0, 0), (0.06, 0.06, 0.06)),
        ("5", "y", (0, 0, 0), -1.6057, 1.6057, 3.14, 30.0, 0.573818, (0, 0, -0.04), (0.06, 0.08, 0.08)),
        ("6", "y", (0, 0, 0), -1.0, 1.0, 5.76, 10.0, 0.572648, (0, 0, -0.12), (0.06, 0.08, 0.08)),
    ]
    for side, sy in (("R", 1.0), ("L", -1.0)):
        parent = "CHEST_LINK1"
        for idx, axis, xyz, lo, up, vmax, eff, mass, com, box in arm:
            if side == "L" and axis in ("x", "z"):
                lo, up = -up, -lo
            name = f"{side}ARM_LINK{idx}"
            links.append(Link(name, mass, (com[0], sy * com[1], com[2]), box))
            joints.append(
                Joint(f"{side}ARM_JOINT{idx}", axis, parent, name, (xyz[0], sy * xyz[1], xyz[2]), lo, up, vmax, eff)
            )
            parent = name
    # Sensor frames (README: sensors): the ankle F/T sensors 0.085 m below
    # the ankles [S3], the IMU in the chest [S2].
    for side in "RL":
        fixed.append(
            (f"{side}LEG_FORCE_SENSOR_JOINT", f"{side}LEG_LINK5", f"{side}LEG_FORCE_SENSOR", (0.0, 0.0, -0.085))
        )
    fixed.append(("CHEST_IMU_JOINT", "CHEST_LINK1", "CHEST_IMU", (-0.13, 0.0, 0.118)))
    return links, joints, fixed


def f(v):
    return " ".join(f"{x:.9g}" for x in v)


def render(links, joints, fixed) -> str:
    out = [
        '<?xml version="1.0"?>',
        "<!-- GENERATED by models/hrp2/generate_urdf.py: edit that file, not this one. -->",
        '<robot name="hrp2" xmlns:drake="http://drake.mit.edu">',
    ]
    for lk in links:
        ixx, iyy, izz, ixz = lk.inertia
        out.append(f'  <link name="{lk.name}">')
        out.append("    <inertial>")
        out.append(f'      <origin xyz="{f(lk.com)}" rpy="0 0 0"/>')
        out.append(f'      <mass value="{lk.mass:.9g}"/>')
        out.append(f'      <inertia ixx="{ixx:.9g}" ixy="0" ixz="{ixz:.9g}" iyy="{iyy:.9g}" iyz="0" izz="{izz:.9g}"/>')
        out.append("    </inertial>")
        vxyz, vsize = lk.visual or (lk.com, lk.box)
        out.append(
            f'    <visual><origin xyz="{f(vxyz)}" rpy="0 0 0"/><geometry><box size="{f(vsize)}"/></geometry></visual>'
        )
        out.append("  </link>")
    for _, _, child, _ in fixed:
        out.append(f'  <link name="{child}"/>')
    for j in joints:
        out.append(f'  <joint name="{j.name}" type="revolute">')
        out.append(f'    <parent link="{j.parent}"/>')
        out.append(f'    <child link="{j.child}"/>')
        out.append(f'    <origin xyz="{f(j.xyz)}" rpy="0 0 0"/>')
        out.append(f'    <axis xyz="{f(AXES[j.axis])}"/>')
        out.append(
            f'    <limit lower="{j.lower:.9g}" upper="{j.upper:.9g}" velocity="{j.vmax:.9g}" effort="{j.effort:.9g}"/>'
        )
        out.append("  </joint>")
        out.append(f'  <transmission name="{j.name}_trans">')
        out.append("    <type>transmission_interface/SimpleTransmission</type>")
        out.append(f'    <joint name="{j.name}"><hardwareInterface>PositionJointInterface</hardwareInterface></joint>')
        out.append(f'    <actuator name="{j.name}_motor"><mechanicalReduction>1</mechanicalReduction></actuator>')
        out.append("  </transmission>")
    for name, parent, child, xyz in fixed:
        out.append(f'  <joint name="{name}" type="fixed">')
        out.append(f'    <parent link="{parent}"/>')
        out.append(f'    <child link="{child}"/>')
        out.append(f'    <origin xyz="{f(xyz)}" rpy="0 0 0"/>')
        out.append("  </joint>")
    out.append("</robot>")
    return "\n".join(out) + "\n"


def main():
    links, joints, fixed = build()
    (HERE / "hrp2.urdf").write_text(render(links, joints, fixed))
    total = sum(lk.mass for lk in links)
    print(f"wrote {HERE / 'hrp2.urdf'}: {len(joints)} actuated joints, {total:.4f} kg")


if __name__ == "__main__":
    main()
