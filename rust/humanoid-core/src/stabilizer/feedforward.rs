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
//! The stiffness is the controller's model of its bush (`crate::bush`).

use serde::Deserialize;

/// `[controller.stabilizer.feedforward]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FeedforwardSettings {
    /// Off on rigid ankles, which do not compress.
    pub enabled: bool,
}

impl Default for FeedforwardSettings {
    fn default() -> Self {
        FeedforwardSettings { enabled: true }
    }
}

impl FeedforwardSettings {
    /// z_R − z_L, m, for the desired normal forces [right, left], N, on
    /// bushes of vertical stiffness `stiffness_z` (N/m; none without a
    /// bush): the heavier foot goes down by what its bush will give.
    pub fn height_difference(&self, forces: [f64; 2], stiffness_z: Option<f64>) -> f64 {
        match (self.enabled, stiffness_z) {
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
        let ff = FeedforwardSettings { enabled: true };
        let k = Some(4e4);
        assert!((ff.height_difference([400.0, 160.0], k) + 240.0 / 4e4).abs() < 1e-15);
        assert!((ff.height_difference([0.0, 560.0], k) - 0.014).abs() < 1e-15);
        assert_eq!(
            FeedforwardSettings { enabled: false }.height_difference([400.0, 160.0], k),
            0.0
        );
        assert_eq!(ff.height_difference([400.0, 160.0], None), 0.0);
    }
}
