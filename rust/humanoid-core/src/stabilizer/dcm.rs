//! DCM tracking: the desired ZMP that brings the divergent component of
//! motion ξ = c + ċ/ω back onto the reference's (Kajita et al., IROS 2010,
//! §III-A, in the DCM form of Englsberger et al. and of Caron et al.,
//! ICRA 2019, lipm_walking_controller).
//!
//! The LIPM has ξ̇ = ω(ξ − p): the DCM runs away from the ZMP p. With the
//! error e = ξ − ξ_ref, the desired ZMP
//!
//!   p_d = p_ref + (1 + k_p/ω)·e + k_i·I,   İ = e − I/T_i
//!
//! makes ė = −k_p·e − ω·k_i·I when the ZMP follows p_d: the error decays at
//! rate k_p, and the leaky integral I removes a steady error (a mass model
//! error, a slope) without winding up for ever.

use super::leaky::Leaky;
use nalgebra::Vector2;
use serde::Deserialize;

/// `[controller.stabilizer.dcm]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DcmSettings {
    /// Off on rigid ankles (see `cop`).
    pub enabled: bool,
    /// k_p, 1/s. lipm_walking_controller ships 4 (HRP-2 DRC) and 5 (HRP-4)
    /// for its equivalent gain; 4 walks `straight` on the HRP-2 bush here.
    pub gain_p: f64,
    /// k_i, 1/s.
    pub gain_i: f64,
    /// T_i, s (10–15 s in lipm_walking_controller).
    pub integral_time: f64,
    /// |p_d − p_ref| never exceeds this, m: past it the error is not one
    /// the ankles can fix.
    pub max_offset: f64,
}

impl Default for DcmSettings {
    fn default() -> Self {
        DcmSettings {
            enabled: true,
            gain_p: 4.0,
            gain_i: 1.0,
            integral_time: 10.0,
            max_offset: 0.1,
        }
    }
}

impl DcmSettings {
    pub fn validate(&self) -> Result<(), String> {
        let w = "controller.stabilizer.dcm";
        crate::error::check(w, "gain_p", self.gain_p, 0.0, 50.0)?;
        crate::error::check(w, "gain_i", self.gain_i, 0.0, 50.0)?;
        crate::error::check_time_constant(w, "integral_time", self.integral_time, 1000.0)?;
        crate::error::check_positive(w, "max_offset", self.max_offset, 0.5)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DcmTracking {
    pub settings: DcmSettings,
    integral: Leaky,
}

impl DcmTracking {
    pub fn new(settings: DcmSettings) -> Self {
        DcmTracking {
            settings,
            integral: Leaky::default(),
        }
    }

    /// The desired ZMP for the reference ZMP and DCM and the estimated DCM
    /// (none: the reference ZMP, and the integral only leaks).
    pub fn update(
        &mut self,
        reference_zmp: Vector2<f64>,
        reference_dcm: Vector2<f64>,
        estimated_dcm: Option<Vector2<f64>>,
        omega: f64,
        dt: f64,
    ) -> Vector2<f64> {
        let s = self.settings;
        let e = match (s.enabled, estimated_dcm) {
            (true, Some(xi)) => xi - reference_dcm,
            _ => {
                self.integral.decay(dt, s.integral_time);
                return reference_zmp;
            }
        };
        let rate = self.integral.rate(e, s.integral_time);
        let integral = self.integral.advance(rate, dt, f64::INFINITY);
        let offset = e * (1.0 + s.gain_p / omega) + integral * s.gain_i;
        let n = offset.norm();
        let offset = if n > s.max_offset {
            offset * (s.max_offset / n)
        } else {
            offset
        };
        reference_zmp + offset
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed loop on an ideal LIPM whose ZMP is whatever is asked:
    /// the DCM error must decay at the rate k_p.
    #[test]
    fn brings_a_displaced_dcm_back_at_rate_kp() {
        let omega = 3.5;
        let s = DcmSettings {
            enabled: true,
            gain_i: 0.0,
            ..DcmSettings::default()
        };
        let mut c = DcmTracking::new(s);
        let (p_ref, xi_ref) = (Vector2::zeros(), Vector2::zeros());
        let mut xi = Vector2::new(0.02, -0.01);
        let dt = 0.001;
        for _ in 0..1000 {
            let p = c.update(p_ref, xi_ref, Some(xi), omega, dt);
            xi += omega * (xi - p) * dt;
        }
        let expected = 0.02 * (-s.gain_p * 1.0f64).exp();
        assert!((xi.x - expected).abs() < 2e-4, "{} vs {expected}", xi.x);
        assert!(xi.y < 0.0 && xi.y > -0.01 * 0.2);
    }

    #[test]
    fn integral_removes_a_steady_disturbance() {
        // A constant push that shifts the true ZMP by 1 cm: without the
        // integral a steady DCM error remains; with it, it goes.
        let omega = 3.5;
        let run = |gain_i: f64| {
            let mut c = DcmTracking::new(DcmSettings {
                enabled: true,
                gain_i,
                integral_time: 1e3,
                ..DcmSettings::default()
            });
            let mut xi = Vector2::zeros();
            for _ in 0..20_000 {
                let p = c.update(Vector2::zeros(), Vector2::zeros(), Some(xi), omega, 0.001) - Vector2::new(0.01, 0.0);
                xi += omega * (xi - p) * 0.001;
            }
            xi.x
        };
        assert!(run(0.0).abs() > 2e-3, "a proportional law leaves an error");
        assert!(run(1.0).abs() < 1e-4, "the integral removes it: {}", run(1.0));
    }

    #[test]
    fn off_or_blind_gives_the_reference() {
        let p = Vector2::new(0.1, 0.2);
        let mut c = DcmTracking::new(DcmSettings {
            enabled: false,
            ..DcmSettings::default()
        });
        assert_eq!(
            c.update(p, Vector2::zeros(), Some(Vector2::new(0.05, 0.0)), 3.5, 0.005),
            p
        );
        let mut c = DcmTracking::new(DcmSettings {
            enabled: true,
            ..DcmSettings::default()
        });
        assert_eq!(c.update(p, Vector2::zeros(), None, 3.5, 0.005), p);
        let far = c.update(p, Vector2::zeros(), Some(Vector2::new(1.0, 0.0)), 3.5, 0.005);
        assert!(((far - p).norm() - 0.1).abs() < 1e-12, "clamped to max_offset");
    }

    /// The error is the estimate's from the reference DCM, wherever that
    /// is: on it, the reference ZMP; 1 cm ahead of it, p_d moves ahead by
    /// (1 + k_p/ω) cm and the integral's first step.
    #[test]
    fn the_error_is_measured_from_the_reference_dcm() {
        let (omega, dt) = (3.5, 0.005);
        let s = DcmSettings {
            enabled: true,
            ..DcmSettings::default()
        };
        let (p_ref, xi_ref) = (Vector2::new(0.3, -0.1), Vector2::new(0.35, -0.08));
        assert_eq!(
            DcmTracking::new(s).update(p_ref, xi_ref, Some(xi_ref), omega, dt),
            p_ref
        );
        let ahead = DcmTracking::new(s).update(p_ref, xi_ref, Some(xi_ref + Vector2::new(0.01, 0.0)), omega, dt);
        let expected = 0.01 * (1.0 + s.gain_p / omega) + s.gain_i * 0.01 * dt;
        assert!((ahead - p_ref - Vector2::new(expected, 0.0)).norm() < 1e-12, "{ahead}");
    }

    /// The integral is leaky: under a steady error e it settles at e·T_i
    /// (so p_d at (1 + k_p/ω)·e + k_i·T_i·e), and once the estimate is
    /// lost it leaks away as e^(−t/T_i).
    #[test]
    fn the_integral_settles_at_error_times_its_time_and_leaks_without_an_estimate() {
        let (omega, dt, e) = (3.5, 0.005, 0.004);
        let s = DcmSettings {
            enabled: true,
            gain_i: 1.0,
            integral_time: 2.0,
            ..DcmSettings::default()
        };
        let mut c = DcmTracking::new(s);
        let xi = Vector2::new(e, 0.0);
        let mut p = Vector2::zeros();
        for _ in 0..8000 {
            p = c.update(Vector2::zeros(), Vector2::zeros(), Some(xi), omega, dt);
        }
        let settled = e * (1.0 + s.gain_p / omega) + s.gain_i * e * s.integral_time;
        assert!((p.x - settled).abs() < 1e-6, "{} vs {settled}", p.x);
        for _ in 0..200 {
            assert_eq!(
                c.update(Vector2::zeros(), Vector2::zeros(), None, omega, dt),
                Vector2::zeros(),
                "blind: the reference"
            );
        }
        // Back on the reference DCM, what is left of the integral shows.
        let left = c
            .update(Vector2::zeros(), Vector2::zeros(), Some(Vector2::zeros()), omega, dt)
            .x
            / s.gain_i;
        let expected = e * s.integral_time * (-1.0f64 / s.integral_time).exp();
        assert!((left - expected).abs() < 2e-5, "{left} vs {expected}");
    }
}
