//! The whole-body model: a floating base plus a tree of revolute joints,
//! built at run time from the URDF file.
//!
//! Generalised coordinates (the layout every API in this crate uses):
//! - `q` (nq = 7 + n): base position (x, y, z) in world, base orientation as a
//!   unit quaternion (w, x, y, z), then the actuated joint angles in URDF
//!   file order.
//! - `v` (nv = 6 + n): base angular velocity ω then linear velocity of the
//!   base origin, both expressed in the world frame, then joint rates. This is
//!   Drake's quaternion floating joint layout, so Jacobian columns compare 1:1.

use crate::error::{check_vector, ModelError};
use crate::se3::Se3;
use crate::urdf::{parse_urdf, UrdfBox, UrdfJointKind, UrdfRobot, UrdfSphere};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use std::collections::HashMap;

pub const BASE_NQ: usize = 7;
pub const BASE_NV: usize = 6;

#[derive(Clone, Debug)]
pub struct Body {
    pub name: String,
    /// Parent body index; `None` only for the floating base.
    pub parent: Option<usize>,
    /// Pose of the joint frame in the parent body frame (the URDF origin).
    pub joint_origin: Se3,
    /// Unit joint axis in the joint frame; meaningful when `joint` is `Some`.
    pub axis: Vector3<f64>,
    /// Index into [`RobotModel::joints`] for a revolute joint; `None` when welded.
    pub joint: Option<usize>,
    pub mass: f64,
    /// Centre of mass in the body frame.
    pub com: Vector3<f64>,
    /// Rotational inertia about the CoM, in the body frame.
    pub inertia: Matrix3<f64>,
    /// The URDF's box and mesh visuals and sphere collisions, in the body frame.
    pub boxes: Vec<UrdfBox>,
    pub meshes: Vec<crate::urdf::UrdfMesh>,
    pub spheres: Vec<UrdfSphere>,
}

#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    /// The body this joint moves.
    pub body: usize,
    pub lower: f64,
    pub upper: f64,
    pub velocity_limit: f64,
    pub effort_limit: f64,
}

#[derive(Clone, Debug)]
pub struct RobotModel {
    pub name: String,
    pub source: String,
    /// Topologically ordered: every parent comes before its children.
    pub bodies: Vec<Body>,
    /// Actuated joints in URDF file order; joint i is q[7 + i] and v[6 + i].
    pub joints: Vec<Joint>,
    body_index: HashMap<String, usize>,
    joint_index: HashMap<String, usize>,
    pub total_mass: f64,
    /// The robot file's roles, when the model was loaded from one ([`crate::robot::Robot::load`]).
    pub robot: Option<std::sync::Arc<crate::robot::Robot>>,
}

impl RobotModel {
    pub fn from_urdf_file(path: &str) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
            path: path.to_string(),
            reason: e.to_string(),
        })?;
        Self::from_urdf_str(&text, path)
    }

    pub fn from_urdf_str(text: &str, source: &str) -> Result<Self, ModelError> {
        let urdf = parse_urdf(text, source)?;
        Self::from_urdf(&urdf, source)
    }

    pub fn from_urdf(urdf: &UrdfRobot, source: &str) -> Result<Self, ModelError> {
        let bad = |reason: String| ModelError::MalformedUrdf {
            path: source.to_string(),
            reason,
        };
        let mut parent_joint: HashMap<&str, usize> = HashMap::new();
        for (i, j) in urdf.joints.iter().enumerate() {
            if parent_joint.insert(j.child.as_str(), i).is_some() {
                return Err(bad(format!("link '{}' is the child of more than one joint", j.child)));
            }
        }
        let roots: Vec<&str> = urdf
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|n| !parent_joint.contains_key(n))
            .collect();
        if roots.len() != 1 {
            return Err(bad(format!(
                "expected exactly one root link (the floating base), found {}: {:?}",
                roots.len(),
                roots
            )));
        }

        // Breadth-first from the root keeps parents before children.
        let mut order: Vec<(&str, Option<usize>)> = vec![(roots[0], None)];
        let mut k = 0;
        while k < order.len() {
            let name = order[k].0;
            for (ji, j) in urdf.joints.iter().enumerate() {
                if j.parent == name {
                    order.push((j.child.as_str(), Some(ji)));
                }
            }
            k += 1;
        }
        if order.len() != urdf.links.len() {
            return Err(bad(
                "the joints do not form a tree: some links are unreachable from the root (a cycle?)".into(),
            ));
        }

        let link_of: HashMap<&str, &crate::urdf::UrdfLink> = urdf.links.iter().map(|l| (l.name.as_str(), l)).collect();
        let mut body_index = HashMap::new();
        let mut bodies = Vec::with_capacity(order.len());
        for (name, ji) in &order {
            let link = link_of[name];
            let (mass, com, inertia) = match &link.inertial {
                Some(i) => {
                    let r = i.origin.rotation.matrix();
                    (i.mass, i.origin.translation, r * i.inertia * r.transpose())
                }
                None => (0.0, Vector3::zeros(), Matrix3::zeros()),
            };
            let (parent, joint_origin, axis) = match ji {
                None => (None, Se3::identity(), Vector3::x()),
                Some(ji) => {
                    let j = &urdf.joints[*ji];
                    (Some(body_index[j.parent.as_str()]), j.origin, j.axis)
                }
            };
            body_index.insert(name.to_string(), bodies.len());
            bodies.push(Body {
                name: name.to_string(),
                parent,
                joint_origin,
                axis,
                joint: None,
                mass,
                com,
                inertia,
                boxes: link.boxes.clone(),
                meshes: link.meshes.clone(),
                spheres: link.spheres.clone(),
            });
        }

        let mut joints = Vec::new();
        let mut joint_index = HashMap::new();
        for j in urdf.joints.iter().filter(|j| j.kind == UrdfJointKind::Revolute) {
            let b = body_index[j.child.as_str()];
            bodies[b].joint = Some(joints.len());
            joint_index.insert(j.name.clone(), joints.len());
            joints.push(Joint {
                name: j.name.clone(),
                body: b,
                lower: j.lower,
                upper: j.upper,
                velocity_limit: j.velocity,
                effort_limit: j.effort,
            });
        }
        let total_mass = bodies.iter().map(|b| b.mass).sum();
        if total_mass <= 0.0 {
            return Err(bad("total mass is zero".into()));
        }
        Ok(RobotModel {
            name: urdf.name.clone(),
            source: source.to_string(),
            bodies,
            joints,
            body_index,
            joint_index,
            total_mass,
            robot: None,
        })
    }

    /// The robot file's roles; an error for a model read from its URDF alone.
    pub fn robot(&self) -> Result<&crate::robot::Robot, ModelError> {
        self.robot
            .as_deref()
            .ok_or_else(|| ModelError::NoRobotFile(self.source.clone()))
    }

    /// Welds a massless frame `name` to body `parent` at `pose`; refused if
    /// the name is taken.
    pub fn add_frame(&mut self, name: &str, parent: usize, pose: Se3) -> Result<usize, ModelError> {
        if self.body_index.contains_key(name) {
            return Err(ModelError::MalformedUrdf {
                path: self.source.clone(),
                reason: format!("frame '{name}' is already a link"),
            });
        }
        let b = self.bodies.len();
        self.bodies.push(Body {
            name: name.to_string(),
            parent: Some(parent),
            joint_origin: pose,
            axis: Vector3::x(),
            joint: None,
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
            boxes: Vec::new(),
            meshes: Vec::new(),
            spheres: Vec::new(),
        });
        self.body_index.insert(name.to_string(), b);
        Ok(b)
    }

    pub fn nq(&self) -> usize {
        BASE_NQ + self.joints.len()
    }

    pub fn nv(&self) -> usize {
        BASE_NV + self.joints.len()
    }

    pub fn njoints(&self) -> usize {
        self.joints.len()
    }

    pub fn body(&self, name: &str) -> Result<usize, ModelError> {
        self.body_index
            .get(name)
            .copied()
            .ok_or_else(|| ModelError::UnknownFrame(name.to_string()))
    }

    pub fn joint(&self, name: &str) -> Result<usize, ModelError> {
        self.joint_index
            .get(name)
            .copied()
            .ok_or_else(|| ModelError::UnknownJoint(name.to_string()))
    }

    pub fn base_name(&self) -> &str {
        &self.bodies[0].name
    }

    /// Validates a configuration and returns it with a normalised quaternion.
    pub fn checked_q<'a>(&self, what: &str, q: &'a [f64]) -> Result<std::borrow::Cow<'a, [f64]>, ModelError> {
        check_vector(what, q, self.nq())?;
        let n = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
        if n < 1e-9 {
            return Err(ModelError::ZeroQuaternion { what: what.to_string() });
        }
        if (n - 1.0).abs() < 1e-14 {
            return Ok(std::borrow::Cow::Borrowed(q));
        }
        let mut q = q.to_vec();
        for x in &mut q[3..7] {
            *x /= n;
        }
        Ok(std::borrow::Cow::Owned(q))
    }

    /// Builds q from a base pose and joint angles.
    pub fn make_q(&self, base: &Se3, joints: &[f64]) -> Result<Vec<f64>, ModelError> {
        check_vector("joint angles", joints, self.njoints())?;
        let uq = UnitQuaternion::from_rotation_matrix(&base.rotation);
        let mut q = Vec::with_capacity(self.nq());
        q.extend_from_slice(base.translation.as_slice());
        q.extend_from_slice(&[uq.w, uq.i, uq.j, uq.k]);
        q.extend_from_slice(joints);
        Ok(q)
    }

    pub fn base_pose(q: &[f64]) -> Se3 {
        let uq = UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[4], q[5], q[6]));
        Se3::new(uq.to_rotation_matrix(), Vector3::new(q[0], q[1], q[2]))
    }

    pub fn lower_limits(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.lower).collect()
    }

    pub fn upper_limits(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.upper).collect()
    }

    pub fn velocity_limits(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.velocity_limit).collect()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub fn hrp2() -> RobotModel {
        crate::robot::shipped("hrp2")
    }

    pub fn jvrc1() -> RobotModel {
        crate::robot::shipped("jvrc1")
    }

    #[test]
    fn hrp2_layout() {
        let m = hrp2();
        assert_eq!(m.njoints(), 30);
        assert_eq!(m.nq(), 37);
        assert_eq!(m.nv(), 36);
        assert_eq!(m.base_name(), "WAIST");
        assert_eq!(m.joints[0].name, "RLEG_JOINT0");
        assert_eq!(m.joints[6].name, "LLEG_JOINT0");
        assert_eq!(m.joints[12].name, "CHEST_JOINT0");
        assert_eq!(m.joints[16].name, "RARM_JOINT0");
        assert_eq!(m.joints[29].name, "LARM_JOINT6");
        assert!((m.total_mass - 56.868).abs() < 1e-3);
        for (i, b) in m.bodies.iter().enumerate() {
            if let Some(p) = b.parent {
                assert!(p < i, "parent of {} after it", b.name);
            }
        }
    }

    #[test]
    fn bad_files_are_named() {
        let e = RobotModel::from_urdf_file("/nonexistent/x.urdf")
            .unwrap_err()
            .to_string();
        assert!(e.contains("/nonexistent/x.urdf"), "{e}");
        let two_roots = "<robot><link name='a'/><link name='b'/></robot>";
        let e = RobotModel::from_urdf_str(two_roots, "t").unwrap_err().to_string();
        assert!(e.contains("exactly one root"), "{e}");
        let m = hrp2();
        assert!(m.body("NOPE").unwrap_err().to_string().contains("'NOPE'"));
        assert!(m
            .joint("NOPE")
            .unwrap_err()
            .to_string()
            .contains("unknown joint 'NOPE'"));
        let mut q = vec![0.0; 37];
        q[3] = 1.0;
        q[10] = f64::NAN;
        let e = m.checked_q("q", &q).unwrap_err().to_string();
        assert!(e.contains("index 10"), "{e}");
        assert!(m
            .checked_q("q", &[0.0; 5])
            .unwrap_err()
            .to_string()
            .contains("length 5, expected 37"));
    }
}
