//! A description no one here wrote: JVRC-1's public URDF
//! (`models/jvrc1/PROVENANCE.md`) loads as it is, meshes, fixed sensor
//! frames, fingers and all, and its kinematics put the robot on the ground
//! at mc_rtc's half-sitting stance.

use humanoid_core::kinematics::Kinematics;
use humanoid_core::RobotModel;
use humanoid_core::Se3;
use nalgebra::Vector3;

const URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/jvrc1/urdf/jvrc1.urdf");
const LEG: [&str; 6] = ["HIP_P", "HIP_R", "HIP_Y", "KNEE", "ANKLE_R", "ANKLE_P"];

fn model() -> RobotModel {
    RobotModel::from_urdf_file(URDF).expect("JVRC-1 loads")
}

#[test]
fn the_public_description_loads_with_its_joints_mass_and_sensor_frames() {
    let m = model();
    assert_eq!(m.njoints(), 44);
    assert!((m.total_mass - 62.4).abs() < 1e-9, "{}", m.total_mass);
    for (s, side) in ["R", "L"].iter().enumerate() {
        for (k, j) in LEG.iter().enumerate() {
            assert_eq!(m.joint(&format!("{side}_{j}")).unwrap(), 6 * s + k, "{side}_{j}");
        }
    }
    for frame in [
        "rfsensor",
        "lfsensor",
        "gsensor",
        "gyrometer",
        "R_ANKLE_P_S",
        "L_ANKLE_P_S",
    ] {
        m.body(frame).unwrap_or_else(|e| panic!("{frame}: {e}"));
    }
}

/// mc_rtc's half-sitting (its robot module for JVRC-1) with the base at
/// 0.8275 m: each rsdf sole (0.1077 m below its ankle frame) is on the
/// ground within 2 mm, and level within 0.03 rad.
#[test]
fn half_sitting_stands_the_soles_on_the_ground() {
    let m = model();
    let mut joints = vec![0.0; m.njoints()];
    let stance = [
        ("R", [-0.38, -0.01, 0.0, 0.72, -0.01, -0.33]),
        ("L", [-0.38, 0.02, 0.0, 0.72, -0.02, -0.33]),
    ];
    for (side, angles) in stance {
        for (j, a) in LEG.iter().zip(angles) {
            joints[m.joint(&format!("{side}_{j}")).unwrap()] = a;
        }
    }
    for (j, a) in [
        ("WAIST_P", 0.13),
        ("R_SHOULDER_P", -0.052),
        ("L_SHOULDER_P", -0.052),
        ("R_SHOULDER_R", -0.17),
        ("L_SHOULDER_R", 0.17),
        ("R_ELBOW_P", -0.52),
        ("L_ELBOW_P", -0.52),
    ] {
        joints[m.joint(j).unwrap()] = a;
    }
    let base = Se3::new(nalgebra::Rotation3::identity(), Vector3::new(0.0, 0.0, 0.8275));
    let q = m.make_q(&base, &joints).unwrap();
    let k = Kinematics::compute(&m, &q).unwrap();
    for ankle in ["R_ANKLE_P_S", "L_ANKLE_P_S"] {
        let pose = k.pose(m.body(ankle).unwrap());
        let sole = pose.transform_point(&Vector3::new(0.0303, -0.0012, -0.10774));
        assert!(sole.z.abs() < 0.002, "{ankle}: sole at z = {}", sole.z);
        let tilt = pose.rotation.matrix()[(2, 2)].clamp(-1.0, 1.0).acos();
        assert!(tilt < 0.03, "{ankle}: tilt {tilt}");
    }
}
