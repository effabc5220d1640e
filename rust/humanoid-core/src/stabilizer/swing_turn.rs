//! The swing foot turned with the stance foot's tilt.
//!
//! In single support the CoP damping (`cop`) tilts the stance foot's
//! target, but the real sole stays flat on the floor: the body turns about
//! it instead, by the tilt the stance foot gained since lift-off (before
//! it, the other foot held the body). The inverse geometry places the
//! swing foot in its own model, where the body did not turn, so the real
//! swing foot moves off its path by the tilt times its distance from the
//! stance sole. The tilt builds up over the step: on JVRC-1's `straight`
//! with the dynamics filter, the swing foot was 1.7 mm low at the end of
//! single support and landed 50 ms early (measured).
//!
//! Here the swing foot's target turns by that tilt about the stance sole,
//! so the real one keeps its path. Over the next double support the
//! landed foot's turn fades out with the transfer's progress: the feet's
//! own CoP loops carry the body from then on.

use crate::footstep::Side;
use crate::plan::TickReference;
use crate::se3::Se3;
use nalgebra::{Rotation3, Vector2};
use serde::Deserialize;

/// `[controller.stabilizer.swing_turn]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SwingTurnSettings {
    pub enabled: bool,
}

impl Default for SwingTurnSettings {
    fn default() -> Self {
        SwingTurnSettings { enabled: true }
    }
}

/// One tick's turn: the other foot's target turned by `tilt` (roll, pitch,
/// in the pivot sole's axes, as the CoP damping's tilts) about the pivot's sole.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwingTurn {
    pub pivot: Side,
    pub tilt: Vector2<f64>,
}

impl SwingTurn {
    /// Turns the other foot's target in `feet` (sole targets by
    /// [`Side::index`], the pivot's already tilted) about the pivot's.
    pub fn apply(&self, feet: &mut [Se3; 2]) {
        let pivot = feet[self.pivot.index()];
        let turn =
            pivot.rotation * Rotation3::from_euler_angles(self.tilt.x, self.tilt.y, 0.0) * pivot.rotation.inverse();
        let other = &mut feet[1 - self.pivot.index()];
        other.translation = pivot.translation + turn * (other.translation - pivot.translation);
        other.rotation = turn * other.rotation;
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SwingTurnControl {
    pub settings: SwingTurnSettings,
    /// The stance foot and its tilt at lift-off, in single support.
    lift_off: Option<(Side, Vector2<f64>)>,
    /// The last single support's final turn, which the double support fades.
    last: Option<SwingTurn>,
}

impl SwingTurnControl {
    pub fn new(settings: SwingTurnSettings) -> Self {
        SwingTurnControl {
            settings,
            ..Default::default()
        }
    }

    /// This tick's turn, from the reference's phase and the CoP damping's tilts.
    pub fn update(&mut self, r: &TickReference, tilts: [Vector2<f64>; 2]) -> Option<SwingTurn> {
        if !self.settings.enabled {
            return None;
        }
        match r.support {
            Some(side) => {
                let tilt = tilts[side.index()];
                let start = match self.lift_off {
                    Some((s, t0)) if s == side => t0,
                    _ => {
                        self.lift_off = Some((side, tilt));
                        tilt
                    }
                };
                let turn = SwingTurn {
                    pivot: side,
                    tilt: tilt - start,
                };
                self.last = Some(turn);
                Some(turn)
            }
            None => {
                self.lift_off = None;
                let last = self.last?;
                let progress = r.transfer.map_or(1.0, |t| t.progress);
                Some(SwingTurn {
                    pivot: last.pivot,
                    tilt: last.tilt * (1.0 - progress),
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::Transfer;
    use crate::se3::log_so3;
    use nalgebra::Vector3;

    fn reference(support: Option<Side>, progress: f64) -> TickReference {
        let plan = crate::correction::tests::plan();
        let mut r = plan.sample(0.0);
        r.support = support;
        r.transfer = support.is_none().then_some(Transfer {
            progress,
            from: Some(Side::Right),
            to: Some(Side::Left),
        });
        r
    }

    #[test]
    fn the_turn_is_the_stance_tilt_gained_since_lift_off_and_fades_in_double_support() {
        let mut c = SwingTurnControl::new(SwingTurnSettings::default());
        let right = Some(Side::Right);
        let tilt = |roll: f64, pitch: f64| [Vector2::new(roll, pitch), Vector2::new(0.5, 0.5)];
        let first = c.update(&reference(right, 0.0), tilt(0.01, -0.02)).unwrap();
        assert_eq!(first.tilt, Vector2::zeros(), "no turn at lift-off");
        let later = c.update(&reference(right, 0.0), tilt(0.014, -0.01)).unwrap();
        assert_eq!(later.pivot, Side::Right);
        assert!((later.tilt - Vector2::new(0.004, 0.01)).norm() < 1e-15, "{later:?}");
        let half = c.update(&reference(None, 0.5), tilt(0.0, 0.0)).unwrap();
        assert!((half.tilt - Vector2::new(0.002, 0.005)).norm() < 1e-15, "{half:?}");
        let done = c.update(&reference(None, 1.0), tilt(0.0, 0.0)).unwrap();
        assert_eq!(done.tilt, Vector2::zeros());
        // The next single support starts from its own stance foot's tilt.
        let next = c.update(&reference(Some(Side::Left), 0.0), tilt(0.0, 0.0)).unwrap();
        assert_eq!((next.pivot, next.tilt), (Side::Left, Vector2::zeros()));
        let mut off = SwingTurnControl::new(SwingTurnSettings { enabled: false });
        off.update(&reference(right, 0.0), tilt(0.0, 0.0));
        assert_eq!(off.update(&reference(right, 0.0), tilt(0.1, 0.1)), None);
    }

    #[test]
    fn the_body_turned_back_flat_puts_the_swing_foot_on_its_target() {
        let yaw = Rotation3::from_euler_angles(0.0, 0.0, 0.3);
        let stance = Se3::new(yaw, Vector3::new(0.1, -0.1, 0.0));
        let swing = Se3::new(
            Rotation3::from_euler_angles(0.0, 0.0, 0.5),
            Vector3::new(0.35, 0.12, 0.04),
        );
        let turn = SwingTurn {
            pivot: Side::Right,
            tilt: Vector2::new(0.004, -0.006),
        };
        let tilted = Se3::new(
            stance.rotation * Rotation3::from_euler_angles(turn.tilt.x, turn.tilt.y, 0.0),
            stance.translation,
        );
        let mut feet = [tilted, swing];
        turn.apply(&mut feet);
        // The real robot is the model turned so that the stance sole lies flat.
        let flatten = stance.compose(&tilted.inverse());
        let real = flatten.compose(&feet[1]);
        assert!((real.translation - swing.translation).norm() < 1e-12, "{real:?}");
        assert!(log_so3(&(real.rotation * swing.rotation.inverse())).norm() < 1e-12);
        assert!(
            (feet[1].translation - swing.translation).norm() > 1e-3,
            "the target moved"
        );
    }
}
