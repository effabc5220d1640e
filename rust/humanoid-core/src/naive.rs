//! The naive scheme of the paper's Fig. 2, as a mobile robot would close
//! the loop: the CoM and waist-yaw targets get gain·(planned − estimated),
//! low-pass filtered, while the footsteps stay as planned. Moving the CoM
//! over fixed feet moves the ZMP (Eq. 4), which is why it falls.

use crate::plan::WalkingPlan;
use crate::se2::{wrap_angle, Se2};
use serde::Deserialize;

/// `[controller.naive]` of a scenario.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NaiveSettings {
    pub gain: f64,
    /// Low-pass time constant of the offset, s.
    pub time_constant: f64,
}

impl Default for NaiveSettings {
    fn default() -> Self {
        NaiveSettings { gain: 0.5, time_constant: 0.5 }
    }
}

impl NaiveSettings {
    pub fn validate(&self) -> Result<(), String> {
        for (k, v) in [("gain", self.gain), ("time_constant", self.time_constant)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("controller.naive.{k} = {v} must be a positive finite number"));
            }
        }
        Ok(())
    }
}

/// The naive scheme's state: its current CoM/yaw offset (x, y, yaw).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NaiveOffset {
    pub offset: [f64; 3],
}

impl NaiveOffset {
    /// Updates the offset from an estimate (time measured, pose) against
    /// the plan at the measurement time.
    pub fn update(&mut self, s: &NaiveSettings, plan: &WalkingPlan, estimate: Option<(f64, Se2)>) {
        let Some((tm, x_hat)) = estimate else { return };
        let x = plan.waist_pose(tm);
        let target = [s.gain * (x.x - x_hat.x), s.gain * (x.y - x_hat.y), s.gain * wrap_angle(x.theta - x_hat.theta)];
        let a = (plan.gait.dt / s.time_constant).min(1.0);
        for (u, g) in self.offset.iter_mut().zip(target) {
            *u += a * (g - *u);
        }
    }
}
