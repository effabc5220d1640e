//! CoM admittance (the "ZMP compensation" of Kajita et al., IROS 2010, and
//! the CoM admittance of lipm_walking_controller): the CoM target shifted
//! against the measured ZMP's error, so that the whole body, not only the
//! ankles, makes the ZMP track:
//!
//!   dΔc/dt = A·(p − p_d) − Δc/T
//!
//! Accelerating the CoM backwards pushes the ZMP forwards, so a ZMP that
//! lags behind its target moves the CoM target back. lipm_walking_controller
//! ships it off on HRP-2 (A = 0) and at (0.1, 0.5) on HRP-4; off by default.

use super::leaky::Leaky;
use nalgebra::Vector2;
use serde::Deserialize;

/// `[controller.stabilizer.com]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ComSettings {
    pub enabled: bool,
    /// A, 1/s, along (x, y) of the world.
    #[serde(deserialize_with = "crate::exact_arrays::array")]
    pub admittance: [f64; 2],
    /// T, s.
    pub leak_time: f64,
    /// |Δc| never exceeds this per axis, m.
    pub limit: f64,
}

impl Default for ComSettings {
    fn default() -> Self {
        ComSettings {
            enabled: false,
            admittance: [0.5, 0.5],
            leak_time: 1.0,
            limit: 0.03,
        }
    }
}

impl ComSettings {
    pub fn validate(&self) -> Result<(), String> {
        let w = "controller.stabilizer.com";
        crate::error::check(w, "admittance[0]", self.admittance[0], 0.0, 20.0)?;
        crate::error::check(w, "admittance[1]", self.admittance[1], 0.0, 20.0)?;
        crate::error::check_time_constant(w, "leak_time", self.leak_time, 1000.0)?;
        crate::error::check(w, "limit", self.limit, 0.0, 0.1)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComAdmittance {
    pub settings: ComSettings,
    offset: Leaky,
}

impl ComAdmittance {
    pub fn new(settings: ComSettings) -> Self {
        ComAdmittance {
            settings,
            offset: Leaky::default(),
        }
    }

    /// One period with the desired and the measured ZMP (none in the air).
    pub fn update(&mut self, desired: Vector2<f64>, measured: Option<Vector2<f64>>, dt: f64) -> Vector2<f64> {
        let s = self.settings;
        let input = match (s.enabled, measured) {
            (true, Some(p)) => (p - desired).component_mul(&Vector2::from(s.admittance)),
            _ => Vector2::zeros(),
        };
        let rate = self.offset.rate(input, s.leak_time);
        self.offset.advance(rate, dt, s.limit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lagging_zmp_moves_the_com_back_and_off_does_nothing() {
        let mut c = ComAdmittance::new(ComSettings {
            enabled: true,
            ..ComSettings::default()
        });
        let d = c.update(Vector2::new(0.02, 0.0), Some(Vector2::zeros()), 0.005);
        assert!(d.x < 0.0 && d.y == 0.0);
        for _ in 0..10_000 {
            c.update(Vector2::new(1.0, 0.0), Some(Vector2::zeros()), 0.005);
        }
        assert_eq!(
            c.update(Vector2::new(1.0, 0.0), Some(Vector2::zeros()), 0.005).x,
            -0.03,
            "limited"
        );
        let mut off = ComAdmittance::new(ComSettings::default());
        assert_eq!(
            off.update(Vector2::new(0.02, 0.0), Some(Vector2::zeros()), 0.005),
            Vector2::zeros()
        );
    }

    /// A steady ZMP error e settles Δc where the admittance and the leak
    /// balance, A·T·e, and with the robot in the air Δc leaks back as
    /// e^(−t/T).
    #[test]
    fn a_steady_error_settles_at_admittance_times_leak_time_and_leaks_back() {
        let s = ComSettings {
            enabled: true,
            admittance: [0.5, 0.25],
            leak_time: 2.0,
            limit: 0.03,
        };
        let mut c = ComAdmittance::new(s);
        let (desired, measured) = (Vector2::new(0.01, -0.02), Vector2::zeros());
        let mut d = Vector2::zeros();
        for _ in 0..6000 {
            d = c.update(desired, Some(measured), 0.005);
        }
        let settled = Vector2::new(0.5 * 2.0 * -0.01, 0.25 * 2.0 * 0.02);
        assert!((d - settled).norm() < 1e-5, "{d} vs {settled}");
        for _ in 0..400 {
            d = c.update(desired, None, 0.005);
        }
        assert!(
            (d - settled * (-1.0f64).exp()).norm() < 2e-5,
            "{d} vs {}",
            settled * (-1.0f64).exp()
        );
    }
}
