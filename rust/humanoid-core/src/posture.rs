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
    xyz: [f64; 3],
    rpy: [f64; 3],
}

/// Reads a posture TOML (`[waist] xyz, rpy` and `[joints] NAME = angle`) into a
/// full configuration q. Every actuated joint must be listed, and no others.
pub fn load_posture(model: &RobotModel, path: &str) -> Result<Vec<f64>, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io { path: path.to_string(), reason: e.to_string() })?;
    parse_posture(model, &text, path)
}

pub fn parse_posture(model: &RobotModel, text: &str, path: &str) -> Result<Vec<f64>, ModelError> {
    let bad = |reason: String| ModelError::MalformedPosture { path: path.to_string(), reason };
    let file: PostureFile = toml::from_str(text).map_err(|e| bad(e.message().to_string()))?;
    let mut joints = vec![f64::NAN; model.njoints()];
    for (name, value) in &file.joints {
        let j = model.joint(name).map_err(|_| bad(format!("joint '{name}' is not in the model")))?;
        joints[j] = *value;
    }
    if let Some(j) = joints.iter().position(|x| x.is_nan()) {
        return Err(bad(format!("joint '{}' is missing", model.joints[j].name)));
    }
    let [r, p, y] = file.waist.rpy;
    let base = Se3::new(rotation_from_rpy(r, p, y), Vector3::from(file.waist.xyz));
    model.make_q(&base, &joints)
}
