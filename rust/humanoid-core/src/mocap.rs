//! `[mocap]` of a scenario: the motion capture that gives the closed-loop
//! modes their estimate x̂ of the waist SE(2) pose. The harness simulates it
//! (`harness/sim/mocap.py`, whose docstring gives each figure's source); the
//! controller is told these published figures, never a run's draws (its
//! marker offset, its noise), from which the correction computes its
//! estimate's 1σ (`correction::uncertainty`) for its opt-in deadband and
//! obstacle band.

use crate::correction::filter::FilterKind;
use crate::correction::CorrectionSettings;
use crate::naive::{NaiveLaw, NaiveSettings};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct MocapSettings {
    /// Frames per second, on the cameras' own clock ...
    pub rate: f64,
    /// ... free-running (its phase against the controller's clock is drawn
    /// per seed), or with frames at tick times.
    pub synchronized: bool,
    /// Nominal capture-to-controller delay, s: all the controller knows ...
    pub latency: f64,
    /// ... the real delay being `latency` ± this (uniform), s.
    pub latency_jitter: f64,
    /// White noise per frame (1σ): m on x and y, rad on the yaw.
    pub sigma_xy: f64,
    pub sigma_yaw: f64,
    /// A first-order Gauss-Markov error (stationary 1σ, m and rad) and its
    /// correlation time, s.
    pub correlated_sigma_xy: f64,
    pub correlated_sigma_yaw: f64,
    pub correlation_time: f64,
    /// The per-run marker-to-waist offset, drawn per seed (1σ per axis in
    /// the waist frame, m; its yaw, rad).
    pub bias_xy: f64,
    pub bias_yaw: f64,
    /// Probability that a frame is missing.
    pub dropout: f64,
    /// Probability that a frame is aberrant, off by `outlier_magnitude` (m
    /// in a random direction, and ± rad in yaw).
    pub outlier_rate: f64,
    pub outlier_magnitude: f64,
    /// No frame at all over [start, end), s.
    #[serde(
        deserialize_with = "crate::exact_arrays::optional_array",
        skip_serializing_if = "Option::is_none"
    )]
    pub blackout: Option<[f64; 2]>,
    /// False: no estimates at all.
    pub enabled: bool,
}

impl Default for MocapSettings {
    fn default() -> Self {
        MocapSettings {
            rate: 100.0,
            synchronized: false,
            latency: 0.02,
            latency_jitter: 0.005,
            sigma_xy: 0.001,
            sigma_yaw: 0.003,
            correlated_sigma_xy: 0.002,
            correlated_sigma_yaw: 0.003,
            correlation_time: 1.0,
            bias_xy: 0.003,
            bias_yaw: 0.005,
            dropout: 0.10,
            outlier_rate: 0.02,
            outlier_magnitude: 0.3,
            blackout: None,
            enabled: true,
        }
    }
}

fn in_range(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), String> {
    if !v.is_finite() {
        return Err(format!("mocap.{key} = {v} must be a finite number"));
    }
    if v < lo || v > hi {
        return Err(format!("mocap.{key} = {v} is out of range ([{lo}, {hi}])"));
    }
    Ok(())
}

impl MocapSettings {
    /// Range checks; the message names the key under `mocap`.
    pub fn validate(&self) -> Result<(), String> {
        // A metre of error is no motion capture; a yaw error's 1σ stays below
        // 0.5 rad so that a draw past ±π (6σ) never folds the normal law over
        // the circle. An outlier's magnitude is both metres and radians: past
        // π its yaw folds back to a smaller error.
        for (k, v, hi) in [
            ("sigma_xy", self.sigma_xy, 1.0),
            ("correlated_sigma_xy", self.correlated_sigma_xy, 1.0),
            ("bias_xy", self.bias_xy, 1.0),
            ("sigma_yaw", self.sigma_yaw, 0.5),
            ("correlated_sigma_yaw", self.correlated_sigma_yaw, 0.5),
            ("bias_yaw", self.bias_yaw, 0.5),
            ("outlier_magnitude", self.outlier_magnitude, std::f64::consts::PI),
            ("outlier_rate", self.outlier_rate, 1.0),
            ("dropout", self.dropout, 1.0),
            ("latency", self.latency, 1.0),
            ("latency_jitter", self.latency_jitter, 1.0),
        ] {
            in_range(k, v, 0.0, hi)?;
        }
        in_range("rate", self.rate, 1.0, 10000.0)?;
        in_range("correlation_time", self.correlation_time, 1e-3, 1e4)?;
        if self.dropout == 1.0 {
            return Err("mocap.dropout = 1 drops every frame, so a corrected walk would quietly walk open loop; it must be below 1 (for no estimates at all, say mocap.enabled = false)".into());
        }
        if self.latency_jitter > self.latency {
            return Err(format!(
                "mocap.latency_jitter = {} s exceeds mocap.latency = {} s: a frame cannot arrive before it is taken",
                self.latency_jitter, self.latency
            ));
        }
        if let Some([t0, t1]) = self.blackout {
            in_range("blackout[0]", t0, 0.0, f64::INFINITY)?;
            in_range("blackout[1]", t1, 0.0, f64::INFINITY)?;
            if t1 <= t0 {
                return Err(format!(
                    "mocap.blackout = [{t0}, {t1}]: the end must come after the start"
                ));
            }
        }
        Ok(())
    }

    /// Refuses a `[controller.correction]` this motion capture can never
    /// satisfy: the corrected walk would wait for an estimate it never gets
    /// and quietly walk open loop.
    pub fn check_supply(&self, c: &CorrectionSettings, step_duration: f64) -> Result<(), String> {
        if !self.enabled {
            return Ok(()); // no estimates at all is a stress case of its own
        }
        if c.max_age <= self.latency {
            return Err(format!(
                "controller.correction.max_age = {} s must exceed mocap.latency = {} s: a frame is stamped that old when it arrives, so no estimate would be fresh enough to correct on",
                c.max_age, self.latency
            ));
        }
        if c.filter == FilterKind::Median {
            let window = c.window_steps * step_duration;
            let most = (window * self.rate).floor() as usize + 1;
            if most < c.min_samples {
                return Err(format!(
                    "controller.correction.window_steps = {} ({} s of {} s steps) holds at most {most} frame{} at mocap.rate = {} Hz, fewer than min_samples = {}: no correction could be decided",
                    c.window_steps,
                    (window * 1e3).round() / 1e3,
                    step_duration,
                    if most == 1 { "" } else { "s" },
                    self.rate,
                    c.min_samples
                ));
            }
        }
        Ok(())
    }

    /// Refuses a velocity-law gain that is not that law at this frame rate:
    /// the offset moves by K·δx·T on each frame (T = 1/rate), so at K·T ≥ 1
    /// one frame moves it by more than the error it measured, and it
    /// oscillates instead of integrating ẋ = ẋ_ref + K·δx.
    pub fn check_naive(&self, n: &NaiveSettings) -> Result<(), String> {
        if !self.enabled || n.law != NaiveLaw::Velocity {
            return Ok(());
        }
        let period = 1.0 / self.rate;
        if n.rate_gain * period >= 1.0 {
            return Err(format!(
                "controller.naive.rate_gain = {:e} 1/s must be below mocap.rate = {} Hz: the offset moves by rate_gain × error × {} s on each frame, by more than the error itself once that factor reaches 1",
                n.rate_gain, self.rate, period
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<MocapSettings, String> {
        let m: MocapSettings = toml::from_str(text).map_err(|e| e.to_string())?;
        m.validate().map(|_| m)
    }

    #[test]
    fn every_bad_value_names_its_key() {
        for (text, named) in [
            ("sigma_xy = -0.01", "mocap.sigma_xy = -0.01 is out of range ([0, 1])"),
            ("sigma_yaw = 0.6", "mocap.sigma_yaw = 0.6 is out of range ([0, 0.5])"),
            ("rate = 0", "mocap.rate = 0 is out of range ([1, 10000])"),
            ("dropout = 1.0", "mocap.dropout = 1 drops every frame"),
            (
                "latency_jitter = 0.05",
                "latency_jitter = 0.05 s exceeds mocap.latency = 0.02 s",
            ),
            ("blackout = [5.0, 4.0]", "the end must come after the start"),
            ("blackout = [5.0]", "invalid length 1"),
            ("frobnicate = 1", "unknown field `frobnicate`"),
        ] {
            let e = parse(text).unwrap_err();
            assert!(e.contains(named), "{text}: {e}");
        }
        assert_eq!(parse("blackout = [1.0, 2.0]").unwrap().blackout, Some([1.0, 2.0]));
        assert_eq!(parse("").unwrap(), MocapSettings::default());
    }

    #[test]
    fn a_correction_that_could_never_get_an_estimate_is_refused() {
        let m = MocapSettings::default();
        let mut c = CorrectionSettings::default();
        m.check_supply(&c, 0.8).unwrap();
        c.max_age = 0.02;
        assert!(m
            .check_supply(&c, 0.8)
            .unwrap_err()
            .contains("max_age = 0.02 s must exceed"));
        c.max_age = 0.25;
        c.window_steps = 0.1;
        let e = m.check_supply(&c, 0.8).unwrap_err();
        assert!(e.contains("holds at most 9 frames at mocap.rate = 100 Hz"), "{e}");
        let off = MocapSettings { enabled: false, ..m };
        off.check_supply(&c, 0.8).unwrap();
        let n = NaiveSettings {
            rate_gain: 1e9,
            ..NaiveSettings::default()
        };
        assert!(m.check_naive(&n).unwrap_err().contains("rate_gain = 1e9 1/s"));
        assert!(e.contains("window_steps = 0.1 (0.08 s of 0.8 s steps)"), "{e}");
    }
}
