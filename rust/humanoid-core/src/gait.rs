//! Timing and height parameters of a walk, with HRP-2 defaults.

use serde::Deserialize;
use thiserror::Error;

pub const GRAVITY: f64 = 9.81;

#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaitParams {
    /// Single + double support, s. 0.8 s was "tested on the real robot" (jrl-walkgen, models/hrp2/README.md).
    pub step_duration: f64,
    /// Fraction of a step spent in double support; 0.125 is jrl-walkgen's 0.7/0.1.
    pub double_support_ratio: f64,
    /// Swing apex above the ground, m; 0.05–0.07 m on HRP-2.
    pub swing_height: f64,
    /// Constant CoM height of the LIPM, m. Left out (0 here), the model's
    /// half-sitting height.
    #[serde(deserialize_with = "written_height")]
    pub com_height: f64,
    /// Standing before the first ZMP shift; longer than HRP-2's 1.6 s preview
    /// horizon: shorter, and the planned ZMP jumps about 5 cm at t = 0.
    pub standing_start: f64,
    pub standing_end: f64,
    /// Duration of the first ZMP shift onto the support foot and of the last one back to the middle.
    pub shift_duration: f64,
    /// Control period, s: HRP-2's 5 ms (200 Hz), the only one supported,
    /// since the servo gains and the inverse geometry's rate limits are set
    /// for it.
    pub dt: f64,
    /// ZMP position in the support sole frame: x forward, y toward the other foot.
    #[serde(deserialize_with = "crate::exact_arrays::array")]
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
            dt: CONTROL_PERIOD,
            zmp_offset: [0.0, 0.0],
        }
    }
}

/// A written `com_height = 0` would silently mean the half-sitting height.
fn written_height<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    let v = f64::deserialize(d)?;
    if v == 0.0 {
        return Err(serde::de::Error::custom(
            "gait.com_height = 0 must be a positive finite number; leave it out for the model's half-sitting height",
        ));
    }
    Ok(v)
}

/// HRP-2's control period (models/hrp2/README.md).
pub const CONTROL_PERIOD: f64 = 0.005;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum GaitError {
    #[error("gait parameter {name} = {value} must be {rule}")]
    Invalid {
        name: &'static str,
        value: f64,
        rule: &'static str,
    },
    #[error("gait.step_duration = {step_duration} s with double_support_ratio = {ratio} gives a {ds:.4} s double support, shorter than one {dt} s control period: lengthen step_duration or raise double_support_ratio")]
    DoubleSupportTooShort {
        step_duration: f64,
        ratio: f64,
        ds: f64,
        dt: f64,
    },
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
        for (name, v) in [
            ("standing_start", self.standing_start),
            ("standing_end", self.standing_end),
        ] {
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
        if self.dt != CONTROL_PERIOD {
            return bad(
                "dt",
                self.dt,
                "0.005 (HRP-2's 5 ms control period, the only one supported)",
            );
        }
        if self.double_support() < self.dt {
            return Err(GaitError::DoubleSupportTooShort {
                step_duration: self.step_duration,
                ratio: r,
                ds: self.double_support(),
                dt: self.dt,
            });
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
