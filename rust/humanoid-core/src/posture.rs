//! Named reference postures shipped with a model (half-sitting).

use crate::error::ModelError;
use crate::model::RobotModel;
use crate::se3::{rotation_from_rpy, Se3};
use nalgebra::Vector3;
use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PostureFile {
    waist: WaistPose,
    joints: BTreeMap<String, f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WaistPose {
    #[serde(deserialize_with = "crate::exact_arrays::array")]
    xyz: [f64; 3],
    #[serde(deserialize_with = "crate::exact_arrays::array")]
    rpy: [f64; 3],
}

/// Reads a posture TOML (`[waist] xyz, rpy` and `[joints] NAME = angle`) into a
/// full configuration q. Every actuated joint must be listed, and no others.
pub fn load_posture(model: &RobotModel, path: &str) -> Result<Vec<f64>, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        path: path.to_string(),
        reason: e.to_string(),
    })?;
    parse_posture(model, &text, path)
}

pub fn parse_posture(model: &RobotModel, text: &str, path: &str) -> Result<Vec<f64>, ModelError> {
    let bad = |reason: String| ModelError::MalformedPosture {
        path: path.to_string(),
        reason,
    };
    let file: PostureFile = toml::from_str(text).map_err(|e| bad(e.message().to_string()))?;
    let mut joints = vec![f64::NAN; model.njoints()];
    for (name, value) in &file.joints {
        let j = model
            .joint(name)
            .map_err(|_| bad(format!("joint '{name}' is not in the model")))?;
        joints[j] = *value;
    }
    if let Some(j) = joints.iter().position(|x| x.is_nan()) {
        return Err(bad(format!("joint '{}' is missing", model.joints[j].name)));
    }
    let [r, p, y] = file.waist.rpy;
    let base = Se3::new(rotation_from_rpy(r, p, y), Vector3::from(file.waist.xyz));
    model.make_q(&base, &joints)
}

/// What the planner needs from the model's reference posture, in the
/// *stance frame*: the ground frame midway between the two sole frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StanceGeometry {
    /// Lateral offset of each sole frame from the stance frame.
    pub half_spacing: f64,
    /// CoM ground projection in the stance frame.
    pub com_in_stance: nalgebra::Vector2<f64>,
    /// CoM minus waist origin, in the waist frame.
    pub waist_to_com: nalgebra::Vector2<f64>,
    /// CoM height above the soles.
    pub com_height: f64,
    /// Waist origin in the stance frame (x, y, z above the soles).
    pub waist_in_stance: Vector3<f64>,
    /// The sole rectangle and the steps' reach, from the robot file.
    pub sole: crate::footstep::SoleShape,
    pub reach: crate::footstep::ReachLimits,
}

impl StanceGeometry {
    /// The stance of posture `q` on the robot file's soles.
    pub fn from_posture(model: &RobotModel, q: &[f64]) -> Result<Self, ModelError> {
        use crate::kinematics::Kinematics;
        let robot = model.robot()?;
        let k = Kinematics::compute(model, q)?;
        let r = k.pose(robot.legs[0].sole).translation;
        let l = k.pose(robot.legs[1].sole).translation;
        let mid = (r + l) / 2.0;
        let com = k.com(model);
        let waist = k.pose(0);
        let w2c = waist.rotation.inverse() * (com - waist.translation);
        Ok(StanceGeometry {
            half_spacing: (l - r).norm() / 2.0,
            com_in_stance: nalgebra::Vector2::new(com.x - mid.x, com.y - mid.y),
            waist_to_com: nalgebra::Vector2::new(w2c.x, w2c.y),
            com_height: com.z - mid.z,
            waist_in_stance: waist.translation - mid,
            sole: robot.sole,
            reach: robot.reach,
        })
    }
}

impl StanceGeometry {
    /// The posture `q` moved so that its stance frame lies at `stance` on the ground.
    pub fn place(&self, q: &[f64], stance: &crate::se2::Se2) -> Vec<f64> {
        let base = RobotModel::base_pose(q);
        let lift = stance.to_se3(0.0);
        let rot = lift.rotation * base.rotation;
        let pos = lift.transform_point(&self.waist_in_stance);
        let mut out = q.to_vec();
        let uq = nalgebra::UnitQuaternion::from_rotation_matrix(&rot);
        out[0..3].copy_from_slice(pos.as_slice());
        out[3..7].copy_from_slice(&[uq.w, uq.i, uq.j, uq.k]);
        out
    }
}

/// The robot file's half-sitting, the posture every run starts from.
#[cfg(test)]
pub(crate) fn test_half_sitting(model: &RobotModel) -> Vec<f64> {
    let path = model
        .robot()
        .expect("a robot file")
        .half_sitting
        .to_string_lossy()
        .into_owned();
    load_posture(model, &path).expect("half-sitting")
}

#[cfg(test)]
pub(crate) fn test_stance() -> StanceGeometry {
    let model = crate::model::tests::hrp2();
    StanceGeometry::from_posture(&model, &test_half_sitting(&model)).expect("stance")
}
