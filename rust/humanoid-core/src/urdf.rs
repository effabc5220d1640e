//! A URDF reader for the subset a humanoid needs: links with inertials,
//! revolute/continuous/prismatic-free trees of revolute and fixed joints.
//! Our own parser (on roxmltree) so that every error names its element.

use crate::error::ModelError;
use crate::se3::{rotation_from_rpy, Se3};
use nalgebra::{Matrix3, Vector3};

#[derive(Clone, Debug)]
pub struct UrdfInertial {
    pub mass: f64,
    /// Pose of the inertial frame in the link frame.
    pub origin: Se3,
    /// Rotational inertia about the CoM, in the inertial frame.
    pub inertia: Matrix3<f64>,
}

/// A `<box>` visual: the robot's drawn hull, also used for obstacle contacts.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfBox {
    pub origin: Se3,
    pub size: Vector3<f64>,
}

/// A `<mesh>` visual: its file as the URDF writes it (relative to the
/// URDF's folder, or a `package://` URI), drawn by the replay; the core
/// computes nothing from it.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfMesh {
    pub origin: Se3,
    pub filename: String,
    pub scale: Vector3<f64>,
}

/// A `<sphere>` collision: the sole's contact points.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfSphere {
    pub origin: Se3,
    pub radius: f64,
}

#[derive(Clone, Debug)]
pub struct UrdfLink {
    pub name: String,
    pub inertial: Option<UrdfInertial>,
    /// Box and mesh visuals; other visual shapes are not read.
    pub boxes: Vec<UrdfBox>,
    pub meshes: Vec<UrdfMesh>,
    /// Sphere collisions; other collision shapes are not read.
    pub spheres: Vec<UrdfSphere>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UrdfJointKind {
    Revolute,
    Fixed,
}

#[derive(Clone, Debug)]
pub struct UrdfJoint {
    pub name: String,
    pub kind: UrdfJointKind,
    pub parent: String,
    pub child: String,
    pub origin: Se3,
    pub axis: Vector3<f64>,
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    pub effort: f64,
}

#[derive(Clone, Debug)]
pub struct UrdfRobot {
    pub name: String,
    pub links: Vec<UrdfLink>,
    /// In file order; the model keeps this order for the actuated joints.
    pub joints: Vec<UrdfJoint>,
}

struct Ctx<'a> {
    path: &'a str,
}

impl Ctx<'_> {
    fn err(&self, reason: impl Into<String>) -> ModelError {
        ModelError::MalformedUrdf {
            path: self.path.to_string(),
            reason: reason.into(),
        }
    }

    fn floats(&self, s: &str, n: usize, what: &str) -> Result<Vec<f64>, ModelError> {
        let v: Result<Vec<f64>, _> = s.split_whitespace().map(str::parse::<f64>).collect();
        let v = v.map_err(|_| self.err(format!("{what}: '{s}' is not a list of numbers")))?;
        if v.len() != n {
            return Err(self.err(format!("{what}: expected {n} numbers, got {}", v.len())));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(self.err(format!("{what}: '{s}' has a non-finite number")));
        }
        Ok(v)
    }

    fn attr_f64(&self, node: roxmltree::Node, name: &str, what: &str) -> Result<f64, ModelError> {
        let s = node
            .attribute(name)
            .ok_or_else(|| self.err(format!("{what}: missing attribute '{name}'")))?;
        Ok(self.floats(s, 1, &format!("{what} {name}"))?[0])
    }

    fn origin(&self, node: roxmltree::Node, what: &str) -> Result<Se3, ModelError> {
        let Some(o) = child(node, "origin") else {
            return Ok(Se3::identity());
        };
        let xyz = o
            .attribute("xyz")
            .map(|s| self.floats(s, 3, &format!("{what} origin xyz")))
            .transpose()?;
        let rpy = o
            .attribute("rpy")
            .map(|s| self.floats(s, 3, &format!("{what} origin rpy")))
            .transpose()?;
        let xyz = xyz.unwrap_or_else(|| vec![0.0; 3]);
        let rpy = rpy.unwrap_or_else(|| vec![0.0; 3]);
        Ok(Se3::new(
            rotation_from_rpy(rpy[0], rpy[1], rpy[2]),
            Vector3::new(xyz[0], xyz[1], xyz[2]),
        ))
    }
}

fn child<'a, 'i>(node: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag && c.tag_name().namespace().is_none())
}

fn elements<'a, 'i>(node: roxmltree::Node<'a, 'i>, tag: &'a str) -> impl Iterator<Item = roxmltree::Node<'a, 'i>> + 'a {
    node.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == tag && c.tag_name().namespace().is_none())
}

/// Parses URDF text; `path` is only used in error messages.
pub fn parse_urdf(text: &str, path: &str) -> Result<UrdfRobot, ModelError> {
    let cx = Ctx { path };
    let doc = roxmltree::Document::parse(text).map_err(|e| cx.err(format!("XML error: {e}")))?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(cx.err(format!(
            "root element is <{}>, expected <robot>",
            root.tag_name().name()
        )));
    }
    let name = root.attribute("name").unwrap_or("robot").to_string();

    let mut links = Vec::new();
    for l in elements(root, "link") {
        let lname = l
            .attribute("name")
            .ok_or_else(|| cx.err("a <link> has no name"))?
            .to_string();
        let what = format!("link '{lname}'");
        let inertial = match child(l, "inertial") {
            None => None,
            Some(i) => {
                let m = child(i, "mass").ok_or_else(|| cx.err(format!("{what}: <inertial> has no <mass>")))?;
                let mass = cx.attr_f64(m, "value", &format!("{what} mass"))?;
                if mass < 0.0 {
                    return Err(cx.err(format!("{what}: negative mass {mass}")));
                }
                let it = child(i, "inertia").ok_or_else(|| cx.err(format!("{what}: <inertial> has no <inertia>")))?;
                let g = |k: &str| cx.attr_f64(it, k, &format!("{what} inertia"));
                let (ixx, ixy, ixz, iyy, iyz, izz) = (g("ixx")?, g("ixy")?, g("ixz")?, g("iyy")?, g("iyz")?, g("izz")?);
                let inertia = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
                Some(UrdfInertial {
                    mass,
                    origin: cx.origin(i, &what)?,
                    inertia,
                })
            }
        };
        if links.iter().any(|x: &UrdfLink| x.name == lname) {
            return Err(cx.err(format!("link '{lname}' is defined twice")));
        }
        let mut boxes = Vec::new();
        let mut meshes = Vec::new();
        for v in elements(l, "visual") {
            if let Some(m) = child(v, "geometry").and_then(|g| child(g, "mesh")) {
                let filename = m
                    .attribute("filename")
                    .ok_or_else(|| cx.err(format!("{what}: a visual <mesh> has no filename")))?;
                let scale = match m.attribute("scale") {
                    Some(s) => cx.floats(s, 3, &format!("{what} visual mesh scale"))?,
                    None => vec![1.0; 3],
                };
                if scale.iter().any(|&x| x <= 0.0) {
                    return Err(cx.err(format!("{what}: visual mesh scale {scale:?} must be positive")));
                }
                meshes.push(UrdfMesh {
                    origin: cx.origin(v, &format!("{what} visual"))?,
                    filename: filename.to_string(),
                    scale: Vector3::new(scale[0], scale[1], scale[2]),
                });
            }
            if let Some(b) = child(v, "geometry").and_then(|g| child(g, "box")) {
                let s = b
                    .attribute("size")
                    .ok_or_else(|| cx.err(format!("{what}: a visual <box> has no size")))?;
                let s = cx.floats(s, 3, &format!("{what} visual box size"))?;
                if s.iter().any(|&x| x <= 0.0) {
                    return Err(cx.err(format!("{what}: visual box size {s:?} must be positive")));
                }
                boxes.push(UrdfBox {
                    origin: cx.origin(v, &format!("{what} visual"))?,
                    size: Vector3::new(s[0], s[1], s[2]),
                });
            }
        }
        let mut spheres = Vec::new();
        for c in elements(l, "collision") {
            if let Some(s) = child(c, "geometry").and_then(|g| child(g, "sphere")) {
                let radius = cx.attr_f64(s, "radius", &format!("{what} collision sphere"))?;
                if radius <= 0.0 {
                    return Err(cx.err(format!("{what}: collision sphere radius {radius} must be positive")));
                }
                spheres.push(UrdfSphere {
                    origin: cx.origin(c, &format!("{what} collision"))?,
                    radius,
                });
            }
        }
        links.push(UrdfLink {
            name: lname,
            inertial,
            boxes,
            meshes,
            spheres,
        });
    }
    if links.is_empty() {
        return Err(cx.err("no <link> elements"));
    }

    let mut joints = Vec::new();
    for j in elements(root, "joint") {
        let jname = j
            .attribute("name")
            .ok_or_else(|| cx.err("a <joint> has no name"))?
            .to_string();
        let what = format!("joint '{jname}'");
        let kind = match j.attribute("type") {
            Some("revolute") | Some("continuous") => UrdfJointKind::Revolute,
            Some("fixed") => UrdfJointKind::Fixed,
            Some(t) => {
                return Err(cx.err(format!(
                    "{what}: joint type '{t}' is not supported (revolute, continuous, fixed)"
                )))
            }
            None => return Err(cx.err(format!("{what}: missing type"))),
        };
        let link_of = |tag: &str| -> Result<String, ModelError> {
            let n = child(j, tag).ok_or_else(|| cx.err(format!("{what}: missing <{tag}>")))?;
            let l = n
                .attribute("link")
                .ok_or_else(|| cx.err(format!("{what}: <{tag}> has no link")))?;
            if !links.iter().any(|x| x.name == l) {
                return Err(cx.err(format!("{what}: {tag} link '{l}' is not defined")));
            }
            Ok(l.to_string())
        };
        let (parent, child_name) = (link_of("parent")?, link_of("child")?);
        let mut axis = Vector3::x();
        if let Some(a) = child(j, "axis") {
            let v = cx.floats(a.attribute("xyz").unwrap_or("1 0 0"), 3, &format!("{what} axis"))?;
            axis = Vector3::new(v[0], v[1], v[2]);
        }
        let n = axis.norm();
        if kind == UrdfJointKind::Revolute && n < 1e-12 {
            return Err(cx.err(format!("{what}: zero axis")));
        }
        if n > 0.0 {
            axis /= n;
        }
        let (mut lower, mut upper, mut velocity, mut effort) =
            (f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY, f64::INFINITY);
        if let Some(l) = child(j, "limit") {
            let opt = |k: &str| {
                l.attribute(k)
                    .map(|_| cx.attr_f64(l, k, &format!("{what} limit")))
                    .transpose()
            };
            lower = opt("lower")?.unwrap_or(lower);
            upper = opt("upper")?.unwrap_or(upper);
            velocity = opt("velocity")?.unwrap_or(velocity);
            effort = opt("effort")?.unwrap_or(effort);
        }
        if kind == UrdfJointKind::Revolute && lower > upper {
            return Err(cx.err(format!("{what}: lower limit {lower} above upper limit {upper}")));
        }
        if velocity <= 0.0 {
            return Err(cx.err(format!("{what}: velocity limit {velocity} must be positive")));
        }
        joints.push(UrdfJoint {
            origin: cx.origin(j, &what)?,
            name: jname,
            kind,
            parent,
            child: child_name,
            axis,
            lower,
            upper,
            velocity,
            effort,
        });
    }
    Ok(UrdfRobot { name, links, joints })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err_of(text: &str) -> String {
        parse_urdf(text, "t.urdf").unwrap_err().to_string()
    }

    #[test]
    fn errors_name_the_problem() {
        assert!(err_of("<robot").contains("XML error"));
        assert!(err_of("<model/>").contains("expected <robot>"));
        assert!(err_of("<robot name='r'/>").contains("no <link>"));
        let bad_axis = "<robot><link name='a'/><link name='b'/><joint name='j' type='revolute'><parent link='a'/><child link='b'/><axis xyz='1 0'/></joint></robot>";
        assert!(err_of(bad_axis).contains("joint 'j' axis: expected 3 numbers"));
        let missing =
            "<robot><link name='a'/><joint name='j' type='fixed'><parent link='a'/><child link='zz'/></joint></robot>";
        assert!(err_of(missing).contains("child link 'zz' is not defined"));
        let mass = "<robot><link name='a'><inertial><mass value='abc'/></inertial></link></robot>";
        assert!(err_of(mass).contains("link 'a' mass"));
        let kind = "<robot><link name='a'/><link name='b'/><joint name='j' type='prismatic'><parent link='a'/><child link='b'/></joint></robot>";
        assert!(err_of(kind).contains("'prismatic' is not supported"));
    }
}
