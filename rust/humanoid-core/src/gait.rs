//! Timing and height parameters of a walk, with HRP-2 defaults.

use serde::Deserialize;
use thiserror::Error;

pub const GRAVITY: f64 = 9.81;

#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaitParams {
    /// Single + double support, s. 0.8 s was "tested on the real robot" (hrp2-data.md §5).
    pub step_duration: f64,
    /// Fraction of a step spent in double support; 0.125 is jrl-walkgen's 0.7/0.1.
    pub double_support_ratio: f64,
    /// Swing apex above the ground, m; 0.05–0.07 m on HRP-2.
    pub swing_height: f64,
    /// Constant CoM height of the LIPM, m. 0 means "take it from the model's half-sitting".
    pub com_height: f64,
    /// Standing before the first ZMP shift; longer than the 1.6 s preview horizon (drake-notes #9).
    pub standing_start: f64,
    pub standing_end: f64,
    /// Duration of the first ZMP shift onto the support foot and of the last one back to the middle.
    pub shift_duration: f64,
    /// Control period, s.
    pub dt: f64,
    /// ZMP position in the support sole frame: x forward, y toward the other foot.
    pub zmp_offset: [f64; 2],
}

impl Default for GaitParams {
    fn default() -> Self {
        GaitParams {
            step_duration: 0.8,
            double_support_ratio: 0.125,
            swing_height: 0.06,
            com_height: 0.0,
            standing_start: 2.0,
            standing_end: 2.0,
            shift_duration: 0.8,
            dt: 0.005,
            zmp_offset: [0.0, 0.0],
        }
    }
}

#[derive(Debug, Error, Clone, PartialEq)]
pub enum GaitError {
    #[error("gait parameter {name} = {value} must be {rule}")]
    Invalid { name: &'static str, value: f64, rule: &'static str },
}

impl GaitParams {
    pub fn double_support(&self) -> f64 {
        self.step_duration * self.double_support_ratio
    }
    pub fn single_support(&self) -> f64 {
        self.step_duration - self.double_support()
    }
    pub fn omega(&self) -> f64 {
        (GRAVITY / self.com_height).sqrt()
    }

    pub fn validate(&self) -> Result<(), GaitError> {
        let bad = |name, value, rule| Err(GaitError::Invalid { name, value, rule });
        let positive = [
            ("step_duration", self.step_duration),
            ("swing_height", self.swing_height),
            ("com_height", self.com_height),
            ("shift_duration", self.shift_duration),
            ("dt", self.dt),
        ];
        for (name, v) in positive {
            if !v.is_finite() || v <= 0.0 {
                return bad(name, v, "a positive finite number");
            }
        }
        for (name, v) in [("standing_start", self.standing_start), ("standing_end", self.standing_end)] {
            if !v.is_finite() || v < 0.0 {
                return bad(name, v, "a non-negative finite number");
            }
        }
        let r = self.double_support_ratio;
        if !r.is_finite() || r <= 0.0 || r >= 1.0 {
            return bad("double_support_ratio", r, "strictly between 0 and 1");
        }
        for (i, v) in self.zmp_offset.iter().enumerate() {
            if !v.is_finite() {
                return bad(if i == 0 { "zmp_offset[0]" } else { "zmp_offset[1]" }, *v, "finite");
            }
        }
        if self.dt > self.double_support() {
            return bad("dt", self.dt, "no longer than the double-support time");
        }
        Ok(())
    }
}

impl GaitParams {
    /// Swings with the default height start moving forward after 10 % of the swing.
    pub fn lift_fraction(&self) -> f64 {
        0.1
    }
    /// Step-over swings (a footstep with its own height) lift for the first
    /// 15 % before moving forward: with the sextic height profile the toe
    /// reaches a bar 1.5 cm ahead at 53 % of the apex (6.4 cm for a 12 cm
    /// apex). A quarter would clear more but needs a 1.6 m/s foot, past the
    /// knee's 4 rad/s.
    pub fn step_over_lift_fraction(&self) -> f64 {
        0.15
    }
}
