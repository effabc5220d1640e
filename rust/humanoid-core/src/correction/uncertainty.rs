//! How well the correction sees: the 1σ error of the filtered drift
//! estimate a decision acts on, per axis of the waist frame and in yaw,
//! from what the controller is told of its motion capture (`[mocap]`'s
//! published figures, never a run's draws) and from what its filter pooled.
//!
//! The error of one frame's sample is the sum of independent parts:
//! - white noise σ_w, which pooling n samples divides: the median of n
//!   normal draws has a 1σ of σ_w·√(π/2n) (its asymptotic efficiency);
//! - a first-order Gauss-Markov error of stationary σ_c and correlation
//!   time τ, which a window averages only where it is longer than τ: the
//!   mean of samples at t_i has variance σ_c²·Σ_ij e^(−|t_i − t_j|/τ)/n²
//!   (the median is taken as the mean here, for which this is exact);
//! - the per-run marker offset σ_b, which nothing pooled removes;
//! - the timestamp: a frame is stamped with its arrival tick minus the
//!   nominal latency, late by the tick's quantisation (free-running frames:
//!   uniform over one period dt, mean dt/2) and off by the latency's jitter
//!   (uniform ± J); the own waist the sample is aligned with is then off by
//!   its velocity v times that error: v·dt/2 for the mean, and
//!   v·√(J²/3 + dt²/12) per frame, which pooling divides like white noise.
//!
//! The paper's filter acts on the newest sample alone, so nothing is divided.

use super::filter::FilterKind;
use crate::mocap::MocapSettings;
use std::f64::consts::PI;

/// A 1σ in the waist frame: forward and lateral (m) and yaw (rad).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sigma {
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
}

impl Sigma {
    pub fn scaled(&self, k: f64) -> Sigma {
        Sigma {
            x: self.x * k,
            y: self.y * k,
            yaw: self.yaw * k,
        }
    }

    /// The 1σ, along any horizontal direction, of where the estimate puts a
    /// point `r` metres from the waist: the worse axis and the yaw's lever
    /// arm.
    pub fn at_distance(&self, r: f64) -> f64 {
        self.x.max(self.y).hypot(r * self.yaw)
    }
}

/// What the filter pooled for one decision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pool<'a> {
    pub kind: FilterKind,
    /// The times the pooled samples were measured, s.
    pub times: &'a [f64],
    /// The RMS velocity of the controller's own waist over those times, in
    /// its frame: forward and lateral (m/s), yaw rate (rad/s).
    pub speed: Sigma,
    /// The control period, s.
    pub dt: f64,
}

/// The variance factor Σ_ij ρ_ij/n² of the mean of correlated samples,
/// ρ_ij = e^(−|t_i − t_j|/τ). In time order, the sum over i < j of
/// e^(−(t_j − t_i)/τ) is e^(−(t_j − t_(j−1))/τ)·(its value at j − 1, + 1).
fn correlated_factor(times: &[f64], tau: f64) -> f64 {
    let n = times.len();
    if n == 0 {
        return 1.0;
    }
    let mut sorted = times.to_vec();
    sorted.sort_by(f64::total_cmp);
    let (mut sum, mut earlier) = (n as f64, 0.0);
    for w in sorted.windows(2) {
        earlier = (-(w[1] - w[0]) / tau).exp() * (earlier + 1.0);
        sum += 2.0 * earlier;
    }
    sum / (n * n) as f64
}

/// The 1σ of the estimate the decision acts on.
pub fn estimate_sigma(m: &MocapSettings, pool: &Pool) -> Sigma {
    let (white, correlated) = match pool.kind {
        FilterKind::Paper => (1.0, 1.0),
        FilterKind::Median => {
            let n = pool.times.len().max(1) as f64;
            (PI / (2.0 * n), correlated_factor(pool.times, m.correlation_time))
        }
    };
    let dt = pool.dt;
    // Free-running frames arrive anywhere within a tick; synchronized ones
    // at tick times, so the latency's remainder past a whole tick is the
    // same lag on every frame.
    let (lag, spread) = if m.synchronized {
        let k = m.latency / dt;
        let lag = if (k - k.round()).abs() < 1e-9 {
            0.0
        } else {
            (k.ceil() - k) * dt
        };
        (lag, 0.0)
    } else {
        (dt / 2.0, dt * dt / 12.0)
    };
    let timing = lag * lag + (m.latency_jitter.powi(2) / 3.0 + spread) * white;
    let axis = |w: f64, c: f64, b: f64, v: f64| (w * w * white + c * c * correlated + b * b + v * v * timing).sqrt();
    Sigma {
        x: axis(m.sigma_xy, m.correlated_sigma_xy, m.bias_xy, pool.speed.x),
        y: axis(m.sigma_xy, m.correlated_sigma_xy, m.bias_xy, pool.speed.y),
        yaw: axis(m.sigma_yaw, m.correlated_sigma_yaw, m.bias_yaw, pool.speed.yaw),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool(kind: FilterKind, n: usize, span: f64) -> (Vec<f64>, FilterKind) {
        let times = (0..n).map(|i| span * i as f64 / (n.max(2) - 1) as f64).collect();
        (times, kind)
    }

    fn sigma(m: &MocapSettings, kind: FilterKind, n: usize, span: f64, speed: Sigma) -> Sigma {
        let (times, kind) = pool(kind, n, span);
        estimate_sigma(
            m,
            &Pool {
                kind,
                times: &times,
                speed,
                dt: 0.005,
            },
        )
    }

    #[test]
    fn each_source_adds_what_its_model_says() {
        // No error but the free-running frames' timestamps.
        let none = MocapSettings {
            synchronized: false,
            ..crate::correction::tests::exact_mocap()
        };
        let still = Sigma::default();
        assert_eq!(sigma(&none, FilterKind::Median, 100, 1.6, still), Sigma::default());
        // White noise: the median's √(π/2n).
        let white = MocapSettings {
            sigma_xy: 0.001,
            ..none
        };
        let s = sigma(&white, FilterKind::Median, 200, 1.6, still);
        assert!((s.x - 0.001 * (PI / 400.0).sqrt()).abs() < 1e-12 && s.x == s.y && s.yaw == 0.0);
        assert_eq!(sigma(&white, FilterKind::Paper, 200, 1.6, still).x, 0.001);
        // The bias: not divided by anything.
        let bias = MocapSettings {
            bias_yaw: 0.005,
            ..none
        };
        assert_eq!(sigma(&bias, FilterKind::Median, 200, 1.6, still).yaw, 0.005);
        // A correlated error much slower than the window stays whole; much
        // faster, it averages like white noise of n/(span/τ)... samples.
        let slow = MocapSettings {
            correlated_sigma_xy: 0.002,
            correlation_time: 1e4,
            ..none
        };
        assert!((sigma(&slow, FilterKind::Median, 160, 1.6, still).x - 0.002).abs() < 1e-6);
        let fast = MocapSettings {
            correlation_time: 1e-3,
            ..slow
        };
        let s = sigma(&fast, FilterKind::Median, 160, 1.6, still).x;
        assert!((s - 0.002 / 160f64.sqrt()).abs() < 1e-6, "{s}");
        // The continuous-time figure for τ = 1 s over 1.6 s: 2(x − 1 + e^−x)/x².
        let one = MocapSettings {
            correlation_time: 1.0,
            ..slow
        };
        let x: f64 = 1.6;
        let continuous = 0.002 * (2.0 * (x - 1.0 + (-x).exp()) / (x * x)).sqrt();
        let s = sigma(&one, FilterKind::Median, 1600, 1.6, still).x;
        assert!((s - continuous).abs() < 2e-5, "{s} {continuous}");
        // The timestamp: the mean lag of half a tick, times the velocity.
        let moving = Sigma {
            x: 0.2,
            y: 0.0,
            yaw: 0.0,
        };
        let s = sigma(&none, FilterKind::Median, 1_000_000, 1.6, moving);
        assert!((s.x - 0.2 * 0.0025).abs() < 1e-8 && s.y == 0.0, "{s:?}");
    }

    #[test]
    fn the_yaw_moves_distant_points_by_its_lever_arm() {
        let s = Sigma {
            x: 0.003,
            y: 0.004,
            yaw: 0.01,
        };
        assert_eq!(s.at_distance(0.0), 0.004);
        assert!((s.at_distance(0.3) - 0.005).abs() < 1e-12);
    }
}
