//! The drift filter: turns motion-capture estimates into the estimate of the
//! inverse drift a correction acts on.
//!
//! Every estimate x̂ taken at time t_m gives a sample M = w(t_m)·x̂⁻¹ of the
//! inverse drift, w being the controller's own waist at t_m. M stays
//! constant while the robot follows its own plan, even in the middle of a
//! correction's transition, so samples can be pooled. Two filters
//! (`[controller.correction] filter`):
//! - `paper`: the newest sample alone, as Algorithm 1 takes the estimate at
//!   hand; the correction's bound is its only low-pass.
//! - `median`: the component-wise median of the samples of the last
//!   `window` seconds, which turns white noise into a fraction of itself
//!   (it cannot remove a bias or an error correlated over longer than the
//!   window). A sample far from the window's median is held aside: alone it
//!   is an outlier, but once `min_samples` held-aside samples agree with one
//!   another, the robot really has moved (a push, a slip) and they replace
//!   the window.

use super::uncertainty::Sigma;
use crate::se2::{wrap_angle, Se2};
use std::collections::VecDeque;
use std::f64::consts::PI;

/// How long the controller's own waist history reaches back, s: longer
/// than any motion-capture latency.
const OWN_HISTORY_S: f64 = 5.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilterKind {
    Paper,
    Median,
}

crate::keyword::keyword!(FilterKind { Paper => "paper", Median => "median" });

/// What the filter is told each tick.
#[derive(Clone, Copy, Debug)]
pub struct FilterParams {
    pub kind: FilterKind,
    /// Samples older than this (s) leave the window.
    pub window: f64,
    /// The gate around the window's median: (m, rad).
    pub gate_distance: f64,
    pub gate_yaw: f64,
    /// Held-aside samples that must agree before they count as a real move.
    pub min_samples: usize,
}

#[derive(Clone, Debug, Default)]
pub struct DriftFilter {
    /// (time measured, M) of the accepted samples in the window.
    samples: VecDeque<(f64, Se2)>,
    /// Samples outside the gate, held aside in case they agree.
    aside: VecDeque<(f64, Se2)>,
    /// Samples the gate has held aside so far.
    pub discarded_outliers: usize,
    /// How often agreeing held-aside samples replaced the window.
    pub jumps: usize,
    gate_centre: Option<Se2>,
    since_gate_centre: usize,
    /// The controller's own waist, (tick time, pose).
    own: VecDeque<(f64, Se2)>,
}

fn within(a: &Se2, b: &Se2, p: &FilterParams) -> bool {
    let d = a.relative(b);
    d.translation().norm() <= p.gate_distance && d.theta.abs() <= p.gate_yaw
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
        self.own
            .iter()
            .rev()
            .find(|(ti, _)| *ti <= t + 1e-9)
            .or(self.own.front())
            .map(|(_, w)| *w)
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

    /// Drops samples older than the window at time `t`, then takes one
    /// estimate (time measured, pose), if any.
    pub fn observe(&mut self, t: f64, p: &FilterParams, estimate: Option<(f64, Se2)>) {
        let old = |q: &VecDeque<(f64, Se2)>| q.front().is_some_and(|(tm, _)| *tm < t - p.window);
        while old(&self.samples) {
            self.samples.pop_front();
        }
        while old(&self.aside) {
            self.aside.pop_front();
        }
        let Some((t_meas, x_hat)) = estimate.filter(|(tm, x)| tm.is_finite() && x.is_finite() && *tm <= t) else {
            return;
        };
        let Some(w) = self.own_at(t_meas) else { return };
        let m = w.compose(&x_hat.inverse());
        if p.kind == FilterKind::Paper {
            self.samples.clear();
            self.samples.push_back((t_meas, m));
            return;
        }
        if self.samples.len() >= 5 {
            // The gate needs a rough centre, not the decision's median: a
            // median refreshed every 10 accepted samples is well inside a
            // 0.1 m gate and spares sorting the window every tick.
            if self.gate_centre.is_none() || self.since_gate_centre >= 10 {
                self.gate_centre = self.median();
                self.since_gate_centre = 0;
            }
            if !within(&self.gate_centre.expect("refreshed above"), &m, p) {
                self.hold_aside(t_meas, m, p);
                return;
            }
        }
        self.samples.push_back((t_meas, m));
        self.since_gate_centre += 1;
    }

    /// A sample outside the gate. Aberrant samples point every which way;
    /// after a real move every new sample lands in the same place, so
    /// `min_samples` of them within the gate of the newest is a move.
    fn hold_aside(&mut self, t_meas: f64, m: Se2, p: &FilterParams) {
        self.aside.push_back((t_meas, m));
        self.discarded_outliers += 1;
        let agreeing = self.aside.iter().filter(|(_, a)| within(&m, a, p)).count();
        if agreeing < p.min_samples.max(2) {
            return;
        }
        self.samples = self.aside.drain(..).filter(|(_, a)| within(&m, a, p)).collect();
        self.gate_centre = None;
        self.jumps += 1;
    }

    /// The component-wise median of the window's inverse-drift samples, the
    /// yaw's taken on the circle.
    pub fn median(&self) -> Option<Se2> {
        if self.samples.is_empty() {
            return None;
        }
        let middle = |key: &dyn Fn(f64) -> f64, f: fn(&Se2) -> f64| {
            let mut v: Vec<f64> = self.samples.iter().map(|(_, m)| f(m)).collect();
            v.sort_by(|a, b| key(*a).total_cmp(&key(*b)));
            let n = v.len();
            if n % 2 == 1 {
                (v[n / 2], v[n / 2])
            } else {
                (v[n / 2 - 1], v[n / 2])
            }
        };
        let mean = |(a, b): (f64, f64)| (a + b) / 2.0;
        // Yaws are on a circle: samples either side of ±π are neighbours.
        // The yaw is the median of the offsets from the first sample, taken
        // on the raw angles when the two middle ones are not across ±π (the
        // same arithmetic as a plain median, bit for bit).
        let yaw0 = self.samples[0].1.theta;
        let offset = |th: f64| wrap_angle(th - yaw0);
        let (a, b) = middle(&offset, |m| m.theta);
        let yaw = if (b - a).abs() <= PI {
            mean((a, b))
        } else {
            yaw0 + mean((offset(a), offset(b)))
        };
        Some(Se2::new(
            mean(middle(&|v| v, |m| m.x)),
            mean(middle(&|v| v, |m| m.y)),
            yaw,
        ))
    }

    /// The times the samples a decision pools were measured: the newest
    /// alone (`paper`) or the window's.
    pub fn pooled_times(&self, kind: FilterKind) -> Vec<f64> {
        match kind {
            FilterKind::Paper => self.samples.back().map(|(t, _)| *t).into_iter().collect(),
            FilterKind::Median => self.samples.iter().map(|(t, _)| *t).collect(),
        }
    }

    /// The RMS velocity of the own waist from `since` on, each tick's in its
    /// own frame: forward, lateral (m/s) and yaw rate (rad/s).
    pub fn own_speed(&self, since: f64) -> Sigma {
        let (mut sum, mut n) = ([0.0; 3], 0usize);
        let recent = self
            .own
            .iter()
            .zip(self.own.iter().skip(1))
            .filter(|((t0, _), _)| *t0 >= since);
        for ((t0, a), (t1, b)) in recent {
            let h = t1 - t0;
            if h <= 0.0 {
                continue;
            }
            let d = a.relative(b);
            for (s, v) in sum.iter_mut().zip([d.x / h, d.y / h, d.theta / h]) {
                *s += v * v;
            }
            n += 1;
        }
        if n == 0 {
            return Sigma::default();
        }
        let rms = |s: f64| (s / n as f64).sqrt();
        Sigma {
            x: rms(sum[0]),
            y: rms(sum[1]),
            yaw: rms(sum[2]),
        }
    }

    /// The estimate a decision acts on: the newest sample (`paper`) or the
    /// window's median.
    pub fn estimate(&self, kind: FilterKind) -> Option<Se2> {
        match kind {
            FilterKind::Paper => self.samples.back().map(|(_, m)| *m),
            FilterKind::Median => self.median(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(window: f64) -> FilterParams {
        FilterParams {
            kind: FilterKind::Median,
            window,
            gate_distance: 0.1,
            gate_yaw: 0.1,
            min_samples: 10,
        }
    }

    /// The controller's own waist at the origin from t = 0: an estimate
    /// x̂ = M⁻¹ then gives the sample M.
    fn still() -> DriftFilter {
        let mut f = DriftFilter::default();
        f.record_own_waist(0.0, Se2::new(0.0, 0.0, 0.0));
        f
    }

    fn take(f: &mut DriftFilter, t: f64, p: &FilterParams, m: Se2) {
        f.observe(t, p, Some((t, m.inverse())));
    }

    #[test]
    fn the_own_waist_is_the_last_at_or_before_the_stamp_and_reaches_back_five_seconds() {
        let mut f = DriftFilter::default();
        for k in 0..=2000 {
            let t = k as f64 * 0.005;
            f.record_own_waist(t, Se2::new(t, 0.0, 0.0));
        }
        assert_eq!(f.own_at(7.3021).unwrap().x, 7.3);
        assert_eq!(f.own_at(20.0).unwrap().x, 10.0);
        // An estimate stamped before the history answers with its oldest
        // waist, 5 s before the newest: older ones were let go.
        assert_eq!(f.own_at(4.0).unwrap().x, 5.0);
        assert_eq!(DriftFilter::default().own_at(1.0), None);
    }

    #[test]
    fn the_median_is_taken_per_component_over_odd_and_even_counts() {
        let mut f = still();
        let p = params(10.0);
        assert!(f.is_empty() && f.median().is_none());
        for (i, (x, y, th)) in [(0.03, -0.01, 0.02), (0.01, 0.02, -0.01), (0.02, 0.00, 0.00)]
            .into_iter()
            .enumerate()
        {
            take(&mut f, 0.1 * i as f64, &p, Se2::new(x, y, th));
        }
        let m = f.median().unwrap();
        assert_eq!((f.len(), m.x, m.y, m.theta), (3, 0.02, 0.0, 0.0));
        take(&mut f, 0.3, &p, Se2::new(0.05, 0.01, 0.01));
        let m = f.median().unwrap();
        assert!(!f.is_empty());
        assert!(
            (m.x - 0.025).abs() < 1e-15 && (m.y - 0.005).abs() < 1e-15 && (m.theta - 0.005).abs() < 1e-15,
            "{m:?}"
        );
        // The paper filter acts on the newest sample, not the median.
        assert_eq!(f.estimate(FilterKind::Paper).unwrap().x, 0.05);
    }

    /// A drift of about π in yaw: the samples straddle ±π, and their median
    /// is near ±π, not the mean of the two halves near 0.
    #[test]
    fn the_yaw_median_is_taken_on_the_circle() {
        let p = FilterParams {
            gate_yaw: 0.5,
            ..params(10.0)
        };
        let mut f = still();
        for (i, th) in [PI - 0.02, -PI + 0.01, PI - 0.01, -PI + 0.03].into_iter().enumerate() {
            take(&mut f, 0.1 * i as f64, &p, Se2::new(0.0, 0.0, th));
        }
        let m = f.median().unwrap();
        assert!(wrap_angle(m.theta - PI).abs() < 1e-12, "{m:?}");
        take(&mut f, 0.4, &p, Se2::new(0.0, 0.0, -PI + 0.02));
        let m = f.median().unwrap();
        assert!((m.theta - (-PI + 0.01)).abs() < 1e-12, "{m:?}");
        // None was taken for an outlier on the way.
        assert_eq!((f.len(), f.discarded_outliers), (5, 0));
    }

    #[test]
    fn the_window_keeps_a_sample_exactly_its_length_old_and_drops_older_ones() {
        for window in [0.4, 2.0] {
            let p = params(window);
            let mut f = still();
            take(&mut f, 1.0, &p, Se2::new(0.01, 0.0, 0.0));
            f.observe(1.0 + window, &p, None);
            assert_eq!(f.len(), 1, "window {window}");
            f.observe(1.0 + window + 1e-6, &p, None);
            assert_eq!(f.len(), 0, "window {window}");
        }
    }

    #[test]
    fn estimates_with_a_non_finite_or_future_stamp_or_pose_are_ignored() {
        let p = params(10.0);
        let mut f = still();
        let good = Se2::new(0.01, 0.0, 0.0);
        f.observe(1.0, &p, Some((f64::NAN, good)));
        f.observe(1.0, &p, Some((0.9, Se2::new(f64::NAN, 0.0, 0.0))));
        f.observe(1.0, &p, Some((1.1, good)));
        assert!(f.is_empty());
        f.observe(1.0, &p, Some((1.0, good)));
        assert_eq!(f.len(), 1);
        assert!(f.has_sample_since(1.0) && !f.has_sample_since(1.01));
    }

    /// The drift grows as the robot walks: 2 mm per 100 Hz sample is 0.2 m/s,
    /// faster than any drift the robot has. The gate's centre must follow
    /// it, or after 0.1 m every new sample would be held aside as an outlier.
    #[test]
    fn a_drift_that_grows_steadily_stays_inside_the_gate() {
        let p = params(0.5);
        let mut f = still();
        for k in 0..200 {
            take(&mut f, 0.01 * k as f64, &p, Se2::new(0.002 * k as f64, 0.0, 0.0));
        }
        assert_eq!((f.discarded_outliers, f.jumps), (0, 0));
        // The median lags the newest sample (0.398 m) by half the window.
        let m = f.median().unwrap();
        assert!((m.x - 0.348).abs() < 1e-9, "{m:?}");
    }
}
