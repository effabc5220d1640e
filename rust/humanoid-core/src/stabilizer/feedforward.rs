//! The bush's compression, taken out before it happens.
//!
//! HRP-2's rubber bush is a spring between the ankle and the sole: a normal
//! force f compresses it by f/k_z. Which foot carries how much of the weight
//! in double support is then set by how far each bush is compressed, so a
//! position-controlled robot that ignores the bush shifts its weight only
//! as fast as the foot force feedback moves the feet. Measured on
//! `straight`, that left the ZMP 0.1 s and up to 16 cm behind the weight
//! transfer of each 0.1 s double support. The feedforward sets the feet's
//! height difference to the desired force difference over k_z, so the
//! feedback (`foot_force`) only trims the rest.
//!
//! The bush's tilt is left to the CoP feedback (`cop`): tilting the soles'
//! targets by the deflection their desired CoP would cause, either way,
//! made `straight` fall within two steps, the feedforward and the CoP loop
//! fighting over the same joints.
//!
//! The stiffness is the controller's model of its robot, a setting of its
//! own apart from the plant's bush: a real controller's model is never
//! exactly its robot. Unset, it is the scenario's plant's bush
//! (`Scenario::resolve_plant`), so a plant on another preset is walked by a
//! controller that knows it, and a mismatch is a choice the scenario writes.

use serde::Deserialize;

/// `[controller.stabilizer.feedforward]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FeedforwardSettings {
    /// Off on rigid ankles, which do not compress.
    pub enabled: bool,
    /// The bush's vertical stiffness per foot the controller assumes, N/m;
    /// none on a robot without a bush.
    pub stiffness_z: Option<f64>,
}

impl Default for FeedforwardSettings {
    fn default() -> Self {
        FeedforwardSettings {
            enabled: true,
            stiffness_z: None,
        }
    }
}

impl FeedforwardSettings {
    pub fn validate(&self) -> Result<(), String> {
        match self.stiffness_z {
            Some(k) => crate::error::check_positive("controller.stabilizer.feedforward", "stiffness_z", k, 1e9),
            None => Ok(()),
        }
    }

    /// z_R − z_L, m, for the desired normal forces [right, left], N: the
    /// heavier foot goes down by what its bush will give.
    pub fn height_difference(&self, forces: [f64; 2]) -> f64 {
        match (self.enabled, self.stiffness_z) {
            (true, Some(k)) => -(forces[0] - forces[1]) / k,
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_heavier_foot_goes_down_by_its_bush_compression() {
        let ff = FeedforwardSettings {
            enabled: true,
            stiffness_z: Some(4e4),
        };
        assert!((ff.height_difference([400.0, 160.0]) + 240.0 / 4e4).abs() < 1e-15);
        assert!((ff.height_difference([0.0, 560.0]) - 0.014).abs() < 1e-15);
        assert_eq!(
            FeedforwardSettings { enabled: false, ..ff }.height_difference([400.0, 160.0]),
            0.0
        );
        let unknown = FeedforwardSettings {
            stiffness_z: None,
            ..ff
        };
        assert_eq!(unknown.height_difference([400.0, 160.0]), 0.0);
    }
}
