//! The drift filter: turns motion-capture estimates into one filtered
//! estimate of the inverse drift, beyond the paper (which took the single
//! estimate at hand).
//!
//! Every estimate x̂ taken at time t_m gives a sample M = w(t_m)·x̂⁻¹ of the
//! inverse drift, w being the controller's own waist at t_m. M stays
//! constant while the robot follows its own plan, even in the middle of a
//! correction's transition, so the samples of the last `window` seconds can
//! be pooled: their component-wise median turns 1 cm of noise into about
//! 1 mm. A sample far from the running median is an outlier and never
//! enters the window.

use crate::se2::Se2;
use std::collections::VecDeque;

/// How long the controller's own waist history reaches back, s: longer
/// than any motion-capture latency.
const OWN_HISTORY_S: f64 = 5.0;

#[derive(Clone, Debug, Default)]
pub struct DriftFilter {
    /// (time measured, M) of the accepted samples in the window.
    samples: VecDeque<(f64, Se2)>,
    /// Samples the outlier gate has discarded so far.
    pub discarded_outliers: usize,
    gate_centre: Option<Se2>,
    since_gate_centre: usize,
    /// The controller's own waist, (tick time, pose).
    own: VecDeque<(f64, Se2)>,
}

/// The outlier gate around the window's median: (m, rad).
#[derive(Clone, Copy, Debug)]
pub struct SampleGate {
    pub distance: f64,
    pub yaw: f64,
}

impl DriftFilter {
    /// Records the controller's own waist at tick time `t` (after its
    /// inverse geometry): the w of the formulas.
    pub fn record_own_waist(&mut self, t: f64, waist: Se2) {
        self.own.push_back((t, waist));
        while self.own.len() > 1 && self.own.front().is_some_and(|(t0, _)| *t0 < t - OWN_HISTORY_S) {
            self.own.pop_front();
        }
    }

    /// The own waist at the last tick at or before `t`.
    pub fn own_at(&self, t: f64) -> Option<Se2> {
        self.own.iter().rev().find(|(ti, _)| *ti <= t + 1e-9).or(self.own.front()).map(|(_, w)| *w)
    }

    pub fn len(&self) -> usize {
        self.samples.len()
    }

    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Whether the newest sample was measured at or after `since`.
    pub fn has_sample_since(&self, since: f64) -> bool {
        self.samples.back().is_some_and(|(tm, _)| *tm >= since)
    }

    /// Drops samples older than `window` at time `t`, then takes one
    /// estimate (time measured, pose), if any.
    pub fn observe(&mut self, t: f64, window: f64, gate: SampleGate, estimate: Option<(f64, Se2)>) {
        while self.samples.front().is_some_and(|(tm, _)| *tm < t - window) {
            self.samples.pop_front();
        }
        let Some((t_meas, x_hat)) = estimate.filter(|(tm, x)| tm.is_finite() && x.is_finite() && *tm <= t) else { return };
        let Some(w) = self.own_at(t_meas) else { return };
        let m = w.compose(&x_hat.inverse());
        if self.samples.len() >= 5 {
            // The gate needs a rough centre, not the decision's median: a
            // median refreshed every 10 accepted samples (50 ms) is well
            // inside a 0.1 m gate and spares sorting the window every tick.
            if self.gate_centre.is_none() || self.since_gate_centre >= 10 {
                self.gate_centre = self.median();
                self.since_gate_centre = 0;
            }
            let d = self.gate_centre.expect("refreshed above").relative(&m);
            if d.translation().norm() > gate.distance || d.theta.abs() > gate.yaw {
                self.discarded_outliers += 1;
                return;
            }
        }
        self.samples.push_back((t_meas, m));
        self.since_gate_centre += 1;
    }

    /// The component-wise median of the window's inverse-drift samples.
    pub fn median(&self) -> Option<Se2> {
        if self.samples.is_empty() {
            return None;
        }
        let med = |f: fn(&Se2) -> f64| {
            let mut v: Vec<f64> = self.samples.iter().map(|(_, m)| f(m)).collect();
            v.sort_by(f64::total_cmp);
            let n = v.len();
            if n % 2 == 1 {
                v[n / 2]
            } else {
                (v[n / 2 - 1] + v[n / 2]) / 2.0
            }
        };
        Some(Se2::new(med(|m| m.x), med(|m| m.y), med(|m| m.theta)))
    }
}
