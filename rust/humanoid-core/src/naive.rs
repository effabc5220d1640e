//! The naive scheme of the paper's Fig. 2, as a mobile robot would close
//! the loop: the planned waist/CoM motion is rectified by the error δx =
//! planned − estimated, while the footsteps stay as planned. Moving the CoM
//! over fixed feet moves the ZMP (Eq. 4), which is why it falls.
//!
//! Two laws (`[controller.naive] law`):
//! - `velocity`, Fig. 2 as written: ẋ = ẋ_ref + K·δx. The offset u added to
//!   the CoM and waist-yaw targets integrates K·δx, so it grows until the
//!   estimate sits on the plan: the whole drift, not a fraction of it.
//! - `position`: u = gain·δx, low-pass filtered. It settles where u =
//!   gain·(drift − u), so at gain 0.5 it removes a third of the drift; kept
//!   as the weaker baseline earlier versions compared against.

use crate::plan::WalkingPlan;
use crate::se2::{wrap_angle, Se2};
use serde::Deserialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NaiveLaw {
    Velocity,
    Position,
}

crate::keyword::keyword!(NaiveLaw { Velocity => "velocity", Position => "position" });

/// `[controller.naive]` of a scenario.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NaiveSettings {
    pub law: NaiveLaw,
    /// The velocity law's K, 1/s: the error decays as e^{−K t} while the
    /// robot keeps its balance.
    pub rate_gain: f64,
    /// The position law's gain (dimensionless) ...
    pub gain: f64,
    /// ... and the low-pass time constant of its offset, s.
    pub time_constant: f64,
}

impl Default for NaiveSettings {
    fn default() -> Self {
        NaiveSettings {
            law: NaiveLaw::Velocity,
            rate_gain: 0.5,
            gain: 0.5,
            time_constant: 0.5,
        }
    }
}

impl NaiveSettings {
    pub fn validate(&self) -> Result<(), String> {
        for (k, v) in [
            ("rate_gain", self.rate_gain),
            ("gain", self.gain),
            ("time_constant", self.time_constant),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("controller.naive.{k} = {v} must be a positive finite number"));
            }
        }
        Ok(())
    }
}

/// Estimates further apart than this are not integrated across, s: after a
/// blackout the velocity law restarts from the new error instead of
/// applying it over the whole gap.
const MAX_GAP: f64 = 0.1;

/// The naive scheme's state: its current CoM/yaw offset (x, y, yaw).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NaiveOffset {
    pub offset: [f64; 3],
    last_stamp: Option<f64>,
}

impl NaiveOffset {
    /// Updates the offset from an estimate (time measured, pose) against
    /// the plan at the measurement time.
    pub fn update(&mut self, s: &NaiveSettings, plan: &WalkingPlan, estimate: Option<(f64, Se2)>) {
        let Some((tm, x_hat)) = estimate else { return };
        let x = plan.waist_pose(tm);
        let error = [x.x - x_hat.x, x.y - x_hat.y, wrap_angle(x.theta - x_hat.theta)];
        // Estimates come at the motion capture's rate, not the tick's.
        let dt = self.last_stamp.map_or(0.0, |t0| (tm - t0).clamp(0.0, MAX_GAP));
        match s.law {
            NaiveLaw::Velocity => {
                for (u, e) in self.offset.iter_mut().zip(error) {
                    *u += s.rate_gain * e * dt;
                }
            }
            NaiveLaw::Position => {
                let a = (dt / s.time_constant).min(1.0);
                for (u, e) in self.offset.iter_mut().zip(error) {
                    *u += a * (s.gain * e - *u);
                }
            }
        }
        self.last_stamp = Some(tm);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The robot really stands `drift` off its plan and moves one-for-one
    /// with the offset (no balance in the way): what is left of the drift
    /// after 20 s of 100 Hz estimates, per law.
    fn residual(s: NaiveSettings) -> [f64; 3] {
        let plan = crate::correction::tests::plan();
        let drift = [-0.06, 0.03, -0.05];
        let mut n = NaiveOffset::default();
        for k in 0..2000 {
            let t = 0.01 * k as f64;
            let x = plan.waist_pose(t);
            let u = n.offset;
            let real = Se2::new(x.x + drift[0] + u[0], x.y + drift[1] + u[1], x.theta + drift[2] + u[2]);
            n.update(&s, &plan, Some((t, real)));
        }
        std::array::from_fn(|i| drift[i] + n.offset[i])
    }

    #[test]
    fn the_velocity_law_removes_the_whole_drift_the_position_law_a_third() {
        let v = residual(NaiveSettings::default());
        assert!(v.iter().all(|r| r.abs() < 1e-4), "{v:?}");
        // u = g·(d − u) settles at u = d·g/(1 + g): at 0.5, a third of it.
        let p = residual(NaiveSettings {
            law: NaiveLaw::Position,
            ..NaiveSettings::default()
        });
        for (r, d) in p.iter().zip([-0.06, 0.03, -0.05]) {
            assert!((r - d * 2.0 / 3.0).abs() < 1e-6, "{p:?}");
        }
    }

    #[test]
    fn the_offset_moves_with_the_time_between_estimates_and_not_across_a_gap() {
        let plan = crate::correction::tests::plan();
        let s = NaiveSettings {
            rate_gain: 2.0,
            ..NaiveSettings::default()
        };
        // The robot 0.05 m behind its plan, estimated at t = 1.0, 1.02, then after a 3 s blackout.
        let behind = |t: f64| {
            let x = plan.waist_pose(t);
            Some((t, Se2::new(x.x - 0.05, x.y, x.theta)))
        };
        let mut n = NaiveOffset::default();
        n.update(&s, &plan, behind(1.0));
        assert_eq!(
            n.offset, [0.0; 3],
            "the first estimate has no interval to integrate over"
        );
        n.update(&s, &plan, None);
        n.update(&s, &plan, behind(1.02));
        assert!((n.offset[0] - 2.0 * 0.05 * 0.02).abs() < 1e-12, "{:?}", n.offset);
        n.update(&s, &plan, behind(4.02));
        assert!(
            (n.offset[0] - 2.0 * 0.05 * (0.02 + MAX_GAP)).abs() < 1e-12,
            "{:?}",
            n.offset
        );
        assert_eq!((n.offset[1], n.offset[2]), (0.0, 0.0));
        // The position law moves dt / time_constant of the way to gain × error.
        let s = NaiveSettings {
            law: NaiveLaw::Position,
            gain: 0.5,
            time_constant: 0.5,
            ..NaiveSettings::default()
        };
        let mut n = NaiveOffset::default();
        n.update(&s, &plan, behind(1.0));
        n.update(&s, &plan, behind(1.01));
        assert!((n.offset[0] - 0.01 / 0.5 * 0.5 * 0.05).abs() < 1e-12, "{:?}", n.offset);
    }
}
