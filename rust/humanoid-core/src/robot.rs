//! The robot file, `models/<robot>/robot.toml`: what the controller and
//! the harness know of a humanoid beyond its URDF, in the spirit of
//! mc_rtc's `RobotModule`. It names the legs' joints by their role, the
//! sole, force sensor and IMU frames, the sole's contact rectangle, the
//! half-sitting posture, the servo gains, and the robot's defaults for a
//! scenario's `[gait]`, `[plant]` and `[controller]`. Nothing outside a robot's folder
//! names its joints or links: they all come from here.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde::Deserialize;

use crate::error::ModelError;
use crate::footstep::{ReachLimits, Side, SoleShape};
use crate::model::RobotModel;
use crate::se3::{rotation_from_rpy, Se3};
use crate::sim::plant::{BushPresets, SoleContact};

/// A leg joint's role, hip to ankle as HRP-class legs are built; a scenario
/// names a joint `right_hip_yaw`, `left_knee`, ... on any robot.
pub const LEG_ROLES: [&str; 6] = ["hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"];

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    name: String,
    #[serde(default)]
    description: String,
    /// Relative to the robot file's folder, as every path here.
    urdf: String,
    half_sitting: String,
    imu: String,
    #[serde(default)]
    frames: BTreeMap<String, FrameFile>,
    legs: LegsFile,
    sole: SoleFile,
    reach: ReachLimits,
    servo: Servo,
    ankle_compliance: Option<BushPresets>,
    #[serde(default)]
    defaults: toml::Table,
    #[serde(default)]
    rigid_ankles: toml::Table,
}

/// A frame the URDF lacks, welded to a link (a sole under its ankle).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameFile {
    parent: String,
    #[serde(deserialize_with = "crate::exact_arrays::array")]
    xyz: [f64; 3],
    #[serde(default, deserialize_with = "crate::exact_arrays::array")]
    rpy: [f64; 3],
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LegsFile {
    right: LegFile,
    left: LegFile,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LegFile {
    hip_yaw: String,
    hip_roll: String,
    hip_pitch: String,
    knee: String,
    ankle_pitch: String,
    ankle_roll: String,
    sole: String,
    force_sensor: String,
}

impl LegFile {
    fn by_role(&self) -> [&str; 6] {
        [
            &self.hip_yaw,
            &self.hip_roll,
            &self.hip_pitch,
            &self.knee,
            &self.ankle_pitch,
            &self.ankle_roll,
        ]
    }
}

#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SoleFile {
    front: f64,
    rear: f64,
    inner: f64,
    outer: f64,
    radius: f64,
    /// Spheres along x and y of a grid contact (`SoleContact::Grid`).
    grid: [usize; 2],
    foot: Option<FootFile>,
}

/// The foot's own extent in the sole frame, where it reaches past the
/// contact spheres.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FootFile {
    front: f64,
    rear: f64,
    inner: f64,
    outer: f64,
}

/// PD gains of a position servo: N·m/rad and N·m·s/rad.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoGains {
    pub kp: f64,
    pub kd: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Servo {
    pub legs: ServoGains,
    /// Every joint that is not a leg's.
    pub upper: ServoGains,
}

/// One leg, resolved against the model.
#[derive(Clone, Debug, PartialEq)]
pub struct Leg {
    /// Joint indices in the model, hip to ankle: the tree's order.
    pub joints: [usize; 6],
    /// The same joints by role ([`LEG_ROLES`]).
    pub by_role: [usize; 6],
    /// The body the last joint moves: the sole and the sensor are on it.
    pub ankle: usize,
    pub sole: usize,
    pub force_sensor: usize,
}

/// A robot file, resolved against its model: body and joint indices.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    pub name: String,
    pub description: String,
    pub file: PathBuf,
    pub urdf: PathBuf,
    pub half_sitting: PathBuf,
    /// Right, left ([`Side::index`]).
    pub legs: [Leg; 2],
    pub imu: usize,
    /// The rectangle of the contact points' centres in the sole frame.
    pub sole: SoleShape,
    /// Spheres along x and y of a grid contact.
    pub sole_grid: [usize; 2],
    /// How far a step may go ([`ReachLimits`]).
    pub reach: ReachLimits,
    pub servo: Servo,
    /// The bushes under its soles, if the robot has one (HRP-2); a plant
    /// without one has rigid ankles unless the scenario gives one.
    pub bushes: Option<BushPresets>,
    /// Frames the robot file welds on the URDF's links: (name, parent, pose).
    pub frames: Vec<(String, String, Se3)>,
    /// `[gait]`, `[plant]` and `[controller]` as this robot runs them
    /// unless the scenario says otherwise.
    pub defaults: toml::Table,
    /// `[controller]` settings on a plant without the robot's bush (HRP-2
    /// on `--plant rigid`): dotted keys, under any the caller gives.
    pub rigid_ankles: Vec<(String, toml::Value)>,
}

impl Robot {
    /// The model of the robot file at `path`: its URDF with the file's
    /// frames, and the file's roles resolved. Every error names the file.
    pub fn load(path: &str) -> Result<RobotModel, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
            path: path.to_string(),
            reason: e.to_string(),
        })?;
        let bad = |reason: String| ModelError::MalformedRobot {
            path: path.to_string(),
            reason,
        };
        let file: RobotFile = toml::from_str(&text).map_err(|e| bad(crate::error::describe_toml(&text, &e)))?;
        let dir = Path::new(path).parent().unwrap_or(Path::new("."));
        let urdf = dir.join(&file.urdf);
        let mut model = RobotModel::from_urdf_file(&urdf.to_string_lossy())?;
        let mut frames = Vec::new();
        for (name, f) in &file.frames {
            if [f.xyz, f.rpy].iter().flatten().any(|x| !x.is_finite()) {
                return Err(bad(format!("frames.{name} is not finite")));
            }
            let parent = model.body(&f.parent).map_err(|_| {
                bad(format!(
                    "frames.{name}.parent = '{}' is not a link of {}",
                    f.parent,
                    urdf.display()
                ))
            })?;
            let [r, p, y] = f.rpy;
            let pose = Se3::new(rotation_from_rpy(r, p, y), Vector3::from(f.xyz));
            model
                .add_frame(name, parent, pose)
                .map_err(|_| bad(format!("frames.{name} is already a link of {}", urdf.display())))?;
            frames.push((name.clone(), f.parent.clone(), pose));
        }
        let body = |key: String, name: &str| {
            model
                .body(name)
                .map_err(|_| bad(format!("{key} = '{name}' is not a frame of {}", urdf.display())))
        };
        let imu = body("imu".into(), &file.imu)?;
        let mut legs = Vec::with_capacity(2);
        for (side, leg) in [("right", &file.legs.right), ("left", &file.legs.left)] {
            let mut by_role = [0; 6];
            for (k, (role, name)) in LEG_ROLES.iter().zip(leg.by_role()).enumerate() {
                by_role[k] = model.joint(name).map_err(|_| {
                    bad(format!(
                        "legs.{side}.{role} = '{name}' is not a joint of {}",
                        urdf.display()
                    ))
                })?;
            }
            let mut joints = by_role;
            joints.sort_unstable_by_key(|&j| model.joints[j].body);
            let chain: Vec<usize> = joints.iter().map(|&j| model.joints[j].body).collect();
            for w in chain.windows(2) {
                if model.bodies[w[1]].parent != Some(w[0]) {
                    return Err(bad(format!(
                        "legs.{side}: '{}' does not move the link '{}' carries: the six joints must be one chain",
                        model.joints[model.bodies[w[1]].joint.unwrap_or(0)].name,
                        model.bodies[w[0]].name
                    )));
                }
            }
            let ankle = chain[5];
            let on_ankle = |key: &str, name: &str| -> Result<usize, ModelError> {
                let b = body(format!("legs.{side}.{key}"), name)?;
                if b != ankle && welded_parent(&model, b) != Some(ankle) {
                    return Err(bad(format!(
                        "legs.{side}.{key} = '{name}' must be welded to '{}', the link the ankle joint moves",
                        model.bodies[ankle].name
                    )));
                }
                Ok(b)
            };
            let (sole, force_sensor) = (
                on_ankle("sole", &leg.sole)?,
                on_ankle("force_sensor", &leg.force_sensor)?,
            );
            // The sensor's wrench is read in the sole's axes.
            let turn = welded_pose(&model, sole).rotation.inverse() * welded_pose(&model, force_sensor).rotation;
            if turn.angle() > 1e-9 {
                return Err(bad(format!(
                    "legs.{side}: the force sensor '{}' is turned {:.3} rad from the sole '{}': their axes must be the same",
                    leg.force_sensor,
                    turn.angle(),
                    leg.sole
                )));
            }
            legs.push(Leg {
                joints,
                by_role,
                ankle,
                sole,
                force_sensor,
            });
        }
        let s = file.sole;
        if [s.front, s.rear, s.inner, s.outer, s.radius]
            .iter()
            .any(|&x| !(x.is_finite() && x > 0.0 && x < 0.5))
        {
            return Err(bad(format!("every figure of [sole] must be in (0, 0.5) m: {s:?}")));
        }
        if s.grid.iter().any(|&n| !(2..=15).contains(&n)) {
            return Err(bad(format!(
                "sole.grid = {:?}: a grid contact needs from 2 to 15 spheres along each side",
                s.grid
            )));
        }
        if let Some(f) = s.foot {
            let spheres = [s.front, s.rear, s.inner, s.outer].map(|x| x + s.radius);
            let foot = [f.front, f.rear, f.inner, f.outer];
            if foot
                .iter()
                .zip(spheres)
                .any(|(&x, sp)| !(x.is_finite() && x >= sp && x < 0.5))
            {
                return Err(bad(format!(
                    "[sole.foot] {f:?} must reach at least as far as the contact spheres, {spheres:?} m, and less than 0.5 m"
                )));
            }
        }
        file.reach.validate().map_err(bad)?;
        if let Some(b) = &file.ankle_compliance {
            b.validate().map_err(bad)?;
        }
        for (key, g) in [("legs", file.servo.legs), ("upper", file.servo.upper)] {
            if !(g.kp.is_finite() && g.kp > 0.0 && g.kd.is_finite() && g.kd >= 0.0) {
                return Err(bad(format!("servo.{key} needs kp > 0 and kd >= 0: {g:?}")));
            }
        }
        if let Some(k) = file
            .defaults
            .keys()
            .find(|k| !["gait", "plant", "controller"].contains(&k.as_str()))
        {
            return Err(bad(format!(
                "defaults.{k}: a robot gives defaults for [gait], [plant] and [controller] only"
            )));
        }
        if let Some(k) = file.rigid_ankles.keys().find(|k| k.as_str() != "controller") {
            return Err(bad(format!(
                "rigid_ankles.{k}: the rigid ankles' settings are [controller] ones"
            )));
        }
        let mut rigid_ankles = Vec::new();
        dotted("", &toml::Value::Table(file.rigid_ankles.clone()), &mut rigid_ankles);
        let [right, left]: [Leg; 2] = legs.try_into().expect("two legs");
        model.robot = Some(std::sync::Arc::new(Robot {
            name: file.name,
            description: file.description,
            file: PathBuf::from(path),
            urdf,
            half_sitting: dir.join(&file.half_sitting),
            legs: [right, left],
            imu,
            sole: SoleShape {
                front: s.front,
                rear: s.rear,
                inner: s.inner,
                outer: s.outer,
                radius: s.radius,
                foot: s.foot.map(|f| [f.front, f.rear, f.inner, f.outer]),
            },
            sole_grid: s.grid,
            reach: file.reach,
            servo: file.servo,
            bushes: file.ankle_compliance,
            frames,
            defaults: file.defaults,
            rigid_ankles,
        }));
        Ok(model)
    }

    pub fn leg(&self, side: Side) -> &Leg {
        &self.legs[side.index()]
    }

    /// The twelve leg joints, right leg then left, each hip to ankle.
    pub fn leg_joints(&self) -> [usize; 12] {
        std::array::from_fn(|k| self.legs[k / 6].joints[k % 6])
    }

    /// The joint a role name (`right_hip_yaw`) stands for.
    pub fn joint_by_role(&self, role: &str) -> Option<usize> {
        let (side, rest) = role.split_once('_')?;
        let leg = match side {
            "right" => &self.legs[0],
            "left" => &self.legs[1],
            _ => return None,
        };
        LEG_ROLES.iter().position(|r| *r == rest).map(|k| leg.by_role[k])
    }

    /// The links a mass error falls on by default: the base, the massive
    /// links from it to the IMU's (the torso), and the legs' links.
    pub fn mass_links(&self, model: &RobotModel) -> Vec<usize> {
        let mut torso = Vec::new();
        let mut b = self.imu;
        while let Some(p) = model.bodies[b].parent {
            if model.bodies[b].mass > 0.0 {
                torso.push(b);
            }
            b = p;
        }
        torso.reverse();
        let mut out = vec![0];
        out.extend(torso);
        out.extend(self.leg_joints().iter().map(|&j| model.joints[j].body));
        out
    }

    /// Each sole's contact points in its sole frame, each sphere's bottom on
    /// the sole's plane, with the share of the sole's stiffness it carries
    /// (they sum to 1). Corners: one at each corner of the rectangle. Grid:
    /// `sole_grid` spheres over it, corners included, weighted as the
    /// trapezoid rule weighs its nodes, so that a flat sole's load spreads
    /// as a uniform pressure would: its torsional grip is μ·N times the
    /// mean distance from the centre: 0.0747 m on HRP-2's 5 x 3, where its
    /// uniformly pressed 0.24 x 0.138 m sole's is 0.0739 m, and 0.1316 m on
    /// four corners.
    pub fn contact_points(&self, side: Side, contact: SoleContact) -> Vec<(Vector3<f64>, f64)> {
        let s = &self.sole;
        let (lo, hi) = match side {
            Side::Right => (-s.outer, s.inner),
            Side::Left => (-s.inner, s.outer),
        };
        let [nx, ny] = match contact {
            SoleContact::Corners => {
                return [(-s.rear, lo), (-s.rear, hi), (s.front, lo), (s.front, hi)]
                    .map(|(x, y)| (Vector3::new(x, y, s.radius), 0.25))
                    .to_vec();
            }
            SoleContact::Grid => self.sole_grid,
        };
        // Trapezoid weights: half at an edge, a quarter at a corner.
        let node = |a: f64, b: f64, n: usize, i: usize| {
            let w = if i == 0 || i + 1 == n { 0.5 } else { 1.0 };
            (a + (b - a) * i as f64 / (n - 1) as f64, w)
        };
        let total = ((nx - 1) * (ny - 1)) as f64;
        (0..nx)
            .flat_map(|i| (0..ny).map(move |j| (i, j)))
            .map(|(i, j)| {
                let (x, wx) = node(-s.rear, s.front, nx, i);
                let (y, wy) = node(lo, hi, ny, j);
                (Vector3::new(x, y, s.radius), wx * wy / total)
            })
            .collect()
    }
}

/// A table's leaves as dotted keys (`controller.stabilizer.dcm.enabled`).
fn dotted(prefix: &str, v: &toml::Value, out: &mut Vec<(String, toml::Value)>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                dotted(&key, v, out);
            }
        }
        leaf => out.push((prefix.to_string(), leaf.clone())),
    }
}

/// The body that a chain of welds hangs `b` from: the nearest one above it
/// that a joint moves (or the base); `None` when a joint moves `b` itself.
fn welded_parent(model: &RobotModel, mut b: usize) -> Option<usize> {
    if model.bodies[b].joint.is_some() {
        return None;
    }
    loop {
        let p = model.bodies[b].parent?;
        if model.bodies[p].joint.is_some() || model.bodies[p].parent.is_none() {
            return Some(p);
        }
        b = p;
    }
}

/// Pose of body `b` in the body a chain of welds hangs it from.
fn welded_pose(model: &RobotModel, mut b: usize) -> Se3 {
    let mut pose = Se3::identity();
    while model.bodies[b].joint.is_none() {
        let Some(p) = model.bodies[b].parent else { break };
        pose = model.bodies[b].joint_origin.compose(&pose);
        b = p;
    }
    pose
}

/// The robot files shipped in `models/`, for tests.
#[cfg(test)]
pub(crate) fn shipped(name: &str) -> RobotModel {
    let path = format!("{}/../../models/{name}/robot.toml", env!("CARGO_MANIFEST_DIR"));
    Robot::load(&path).expect("the shipped robot file loads")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_robots_resolve_their_legs_in_the_trees_order() {
        for name in ["hrp2", "jvrc1"] {
            let m = shipped(name);
            let r = m.robot().unwrap();
            for leg in &r.legs {
                let bodies: Vec<usize> = leg.joints.iter().map(|&j| m.joints[j].body).collect();
                assert!(bodies.windows(2).all(|w| m.bodies[w[1]].parent == Some(w[0])), "{name}");
                assert_eq!(m.bodies[leg.ankle].joint, Some(leg.joints[5]));
            }
            assert_eq!(r.joint_by_role("left_knee"), Some(r.legs[1].by_role[3]));
            assert_eq!(r.joint_by_role("middle_knee"), None);
        }
    }

    #[test]
    fn hrp2s_contact_points_are_its_sole_corners() {
        let m = shipped("hrp2");
        let p = m.robot().unwrap().contact_points(Side::Right, SoleContact::Corners);
        assert_eq!(p[0], (Vector3::new(-0.1, -0.074, 0.005), 0.25));
        assert_eq!(p[3], (Vector3::new(0.13, 0.054, 0.005), 0.25));
    }

    /// The grid spans the corners' rectangle, its weights sum to one and
    /// centre the load on the rectangle's centre, and μ·N times the
    /// weighted mean distance from that centre, its grip in torsion, comes
    /// within 2 % of a uniformly pressed sole's (the spheres' rectangle
    /// grown by their radius; the mean over a fine midpoint grid); four
    /// corners' is 78 % over.
    #[test]
    fn a_grid_sole_grips_in_torsion_as_a_uniform_pad() {
        let m = shipped("hrp2");
        let r = m.robot().unwrap();
        let s = &r.sole;
        let (cx, cy) = ((s.front - s.rear) / 2.0, (s.inner - s.outer) / 2.0);
        let uniform = {
            let n = 400;
            let (a, b) = (s.front + s.rear + 2.0 * s.radius, s.inner + s.outer + 2.0 * s.radius);
            let mut sum = 0.0;
            for i in 0..n {
                for j in 0..n {
                    let x = -a / 2.0 + a * (i as f64 + 0.5) / n as f64;
                    let y = -b / 2.0 + b * (j as f64 + 0.5) / n as f64;
                    sum += x.hypot(y);
                }
            }
            sum / (n * n) as f64
        };
        let arm = |contact| {
            let pts = r.contact_points(Side::Right, contact);
            let total: f64 = pts.iter().map(|(_, w)| w).sum();
            let centre: Vector3<f64> = pts.iter().map(|(p, w)| p * *w).sum();
            assert!((total - 1.0).abs() < 1e-12);
            assert!(
                (centre.x - cx).abs() < 1e-12 && (centre.y - cy).abs() < 1e-12,
                "{centre}"
            );
            pts.iter().map(|(p, w)| w * (p.x - cx).hypot(p.y - cy)).sum::<f64>()
        };
        let grid = r.contact_points(Side::Right, SoleContact::Grid);
        assert_eq!(grid.len(), r.sole_grid[0] * r.sole_grid[1]);
        let corners = r.contact_points(Side::Right, SoleContact::Corners);
        for c in &corners {
            assert!(grid.iter().any(|(p, _)| (p - c.0).norm() < 1e-12), "{:?}", c.0);
        }
        let (g, c) = (arm(SoleContact::Grid), arm(SoleContact::Corners));
        assert!((g / uniform - 1.0).abs() < 0.02, "grid {g} vs uniform {uniform}");
        assert!(c / uniform > 1.7, "corners {c} vs uniform {uniform}");
    }

    fn load_text(text: &str) -> ModelError {
        let dir = std::env::temp_dir().join(format!("robot-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let urdf = format!("{}/../../models/hrp2/hrp2.urdf", env!("CARGO_MANIFEST_DIR"));
        let path = dir.join(format!(
            "{:x}.toml",
            text.len() * 7919 + text.bytes().map(usize::from).sum::<usize>()
        ));
        std::fs::write(&path, text.replace("URDF", &urdf)).unwrap();
        Robot::load(&path.to_string_lossy()).unwrap_err()
    }

    const GOOD: &str = r#"
name = "t"
urdf = "URDF"
half_sitting = "x.toml"
imu = "CHEST_IMU"
[legs.right]
hip_yaw = "RLEG_JOINT0"
hip_roll = "RLEG_JOINT1"
hip_pitch = "RLEG_JOINT2"
knee = "RLEG_JOINT3"
ankle_pitch = "RLEG_JOINT4"
ankle_roll = "RLEG_JOINT5"
sole = "RLEG_SOLE"
force_sensor = "RLEG_FORCE_SENSOR"
[legs.left]
hip_yaw = "LLEG_JOINT0"
hip_roll = "LLEG_JOINT1"
hip_pitch = "LLEG_JOINT2"
knee = "LLEG_JOINT3"
ankle_pitch = "LLEG_JOINT4"
ankle_roll = "LLEG_JOINT5"
sole = "LLEG_SOLE"
force_sensor = "LLEG_FORCE_SENSOR"
[sole]
front = 0.13
rear = 0.1
inner = 0.054
outer = 0.074
radius = 0.005
grid = [5, 3]
[reach]
forward = 0.34
backward = 0.17
lateral_min = 0.138
lateral_max = 0.36
yaw = 0.5235987755982988
clearance = 0.01
[servo]
legs = { kp = 1e5, kd = 1e3 }
upper = { kp = 3e3, kd = 30.0 }
"#;

    /// An `[ankle_compliance]` whose nominal preset is `nominal`, with one
    /// preset, "hard": every figure 1e4 but for `change`.
    fn bush(nominal: &str, change: &str) -> String {
        let mut figures: Vec<String> = ["x", "y", "z", "roll", "pitch", "yaw"]
            .iter()
            .flat_map(|a| [format!("stiffness_{a} = 1e4"), format!("damping_{a} = 10.0")])
            .collect();
        if let Some((key, _)) = change.split_once(" = ") {
            figures.retain(|f| !f.starts_with(key));
            figures.push(change.to_string());
        } else {
            figures.retain(|f| !f.starts_with("stiffness_x"));
        }
        format!(
            "[ankle_compliance]\nnominal = \"{nominal}\"\n[ankle_compliance.presets.hard]\n{}\n[sole]",
            figures.join("\n")
        )
    }

    #[test]
    fn each_refusal_names_the_key_and_the_value() {
        for (from, to, expected) in [
            (
                "knee = \"RLEG_JOINT3\"",
                "knee = \"RLEG_KNEE\"",
                "legs.right.knee = 'RLEG_KNEE' is not a joint",
            ),
            ("knee = \"LLEG_JOINT3\"", "knee = \"RLEG_JOINT3\"", "legs.left: "),
            (
                "sole = \"LLEG_SOLE\"",
                "sole = \"CHEST_IMU\"",
                "legs.left.sole = 'CHEST_IMU' must be welded to 'LLEG_LINK5'",
            ),
            ("imu = \"CHEST_IMU\"", "imu = \"CHEST\"", "imu = 'CHEST' is not a frame"),
            ("radius = 0.005", "radius = -0.005", "every figure of [sole]"),
            ("kp = 1e5", "kp = 0", "servo.legs needs kp > 0"),
            (
                "lateral_min = 0.138",
                "lateral_min = 0.5",
                "reach.lateral_min = 0.5 must be less than",
            ),
            ("[sole]", "[defaults.mocap]\n[sole]", "defaults.mocap"),
            (
                "[sole]",
                "[rigid_ankles.plant]\nfriction = 0.5\n[sole]",
                "rigid_ankles.plant",
            ),
            (
                "[sole]",
                "[frames.F]\nparent = \"NOWHERE\"\nxyz = [0, 0, 0]\n[sole]",
                "frames.F.parent = 'NOWHERE'",
            ),
            (
                "[sole]",
                "[frames.RLEG_SOLE]\nparent = \"RLEG_LINK5\"\nxyz = [0, 0, 0]\n[sole]",
                "frames.RLEG_SOLE is already",
            ),
            ("radius = 0.005", "radius = 0.005\nspin = 1", "unknown field `spin`"),
            ("radius = 0.005", "radius = 0.005\nspin = 1", "in [sole]: `spin = 1`"),
            ("grid = [5, 3]", "grid = [1, 3]", "sole.grid = [1, 3]"),
            (
                "[sole]",
                bush("soft", "stiffness_x = 1.0").as_str(),
                "ankle_compliance.nominal: no bush preset \"soft\"",
            ),
            (
                "[sole]",
                bush("hard", "stiffness_x = 0.0").as_str(),
                "ankle_compliance.presets.hard.stiffness_x = 0",
            ),
            ("[sole]", bush("hard", "").as_str(), "missing field `stiffness_x`"),
        ] {
            assert!(GOOD.contains(from), "{from}");
            let e = load_text(&GOOD.replacen(from, to, 1)).to_string();
            assert!(e.contains("malformed robot file") && e.contains(expected), "{e}");
        }
    }

    #[test]
    fn a_frame_the_file_adds_is_welded_where_it_says() {
        let dir = std::env::temp_dir().join(format!("robot-frame-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let urdf = format!("{}/../../models/hrp2/hrp2.urdf", env!("CARGO_MANIFEST_DIR"));
        let text = GOOD.replace("URDF", &urdf).replacen(
            "[sole]",
            "[frames.TOE]\nparent = \"RLEG_LINK5\"\nxyz = [0.1, 0, -0.1]\nrpy = [0, 0, 0.5]\n[sole]",
            1,
        );
        let path = dir.join("r.toml");
        std::fs::write(&path, text).unwrap();
        let m = Robot::load(&path.to_string_lossy()).unwrap();
        let toe = m.body("TOE").unwrap();
        assert_eq!(m.bodies[toe].parent, Some(m.body("RLEG_LINK5").unwrap()));
        assert!((m.bodies[toe].joint_origin.translation - Vector3::new(0.1, 0.0, -0.1)).norm() < 1e-15);
        assert_eq!(m.bodies[toe].mass, 0.0);
    }
}
