//! The paper's closed-loop correction (§IV, Algorithm 1): at a double
//! support, at most once per two steps, the SE(2) error between the planned
//! and the estimated waist pose rewrites every future footstep, and the CoM
//! and swing feet are reshaped to follow.
//!
//! Frames. Three frames are in play:
//! - the world, where the plan was made and motion capture measures x̂;
//! - the controller's own frame, in which it executes its plan open loop.
//!   The real robot is that frame moved by an unknown drift D: real = D·own;
//! - the robot's waist frame at the estimate, where forward and lateral mean
//!   something.
//!
//! The paper's error is δx = x·x̂⁻¹ (x the planned waist pose, world). We
//! bound it in the waist frame: e = x̂⁻¹·x, whose (x, y, θ) are the forward,
//! lateral and yaw errors; δx = x̂·e·x̂⁻¹. With e_b the bounded e, the robot
//! should head for x_b = x̂·e_b, i.e. the rest of the original path moved by
//! G = x_b·x⁻¹ (G = I when nothing is clipped). In the controller's frame,
//! with w its own planned waist at the estimate's time (D = x̂·w⁻¹), the
//! future footsteps become
//!
//!   s_own = D⁻¹·G·s = w·e_b·x⁻¹·s    for every original future footstep s.
//!
//! Before any correction w = x and this is s ← δx·s of the paper, with δx
//! bounded. After earlier corrections it stays exact, where composing the
//! paper's δx on the already corrected footsteps would count them twice.
//!
//! Swing feet. A correction is decided in double support, before the next
//! swing starts, and rewrites that swing's target: the swing trajectory
//! (swing.rs) then interpolates from where the foot stands to the corrected
//! footstep with a quintic, which meets the paper's cubic constraints (zero
//! offset and velocity at lift-off, the full offset and zero velocity at
//! landing) and also starts and ends with zero acceleration. The other foot
//! gets its corrected target on the next step the same way.
//!
//! Which waist. w is the controller's own waist, the base of its own
//! configuration, not the pose the plan derives from the CoM: while walking
//! the two differ by several millimetres, in phase with the gait, and that
//! difference would be read as drift. The original plan's own waist is
//! C⁻¹·w, C being the correction map in force (own ← original).
//!
//! Filtering (beyond the paper, which took one estimate). Every estimate
//! gives a sample of the inverse drift M = D⁻¹ = w·x̂⁻¹, which stays constant
//! while the robot follows its own plan, even in the middle of a correction's
//! transition. The decision uses the component-wise median of the samples of
//! the last two steps, so 1 cm of noise becomes under 1 mm, and a
//! sample far from the running median is discarded as an outlier before it
//! enters the window. The filtered pose estimate at time t is x̂ = M⁻¹·w(t).

use crate::footstep::{Side, SoleShape};
use crate::plan::{PhaseKind, PlanError, WalkingPlan};
use crate::se2::Se2;
use crate::support::{convex_hull, signed_distance};
use nalgebra::Vector2;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Validator {
    /// The paper's heuristic: a corrected foot may only move outward.
    Paper,
    /// Reach and sole clearance of every corrected step, and the ZMP the
    /// correction induces kept inside the support polygon with a margin.
    Full,
}

impl Validator {
    pub fn name(self) -> &'static str {
        match self {
            Validator::Paper => "paper",
            Validator::Full => "full",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CorrectionSettings {
    /// Bounds of one correction in the waist frame (paper §IV): m, m, rad.
    pub max_forward: f64,
    pub max_lateral: f64,
    pub max_yaw: f64,
    /// An estimate further than this from the plan (m, rad) is aberrant and
    /// rejected, not clamped: the real drift between two corrections is a
    /// few centimetres.
    pub outlier_distance: f64,
    pub outlier_yaw: f64,
    /// After a correction the next waits this many step durations.
    pub period_steps: f64,
    /// Estimates older than this many step durations leave the filter
    /// window: two steps are one full left-right sway of the waist, which
    /// then averages out of the median instead of biasing it ...
    pub window_steps: f64,
    /// ... which needs this many samples to decide, the newest at most
    /// `max_age` seconds old: without a fresh estimate there is no
    /// correction ("no estimate"), however many old ones the window holds.
    pub min_samples: usize,
    pub max_age: f64,
    /// A sample further than this from the window's median (m, rad) is an
    /// outlier and never enters the window. Far wider than the noise (a gate
    /// at 2.5σ of 2 cm noise clipped one tail and biased the median by 1 cm),
    /// far narrower than an aberrant estimate (0.3 m).
    pub sample_gate_distance: f64,
    pub sample_gate_yaw: f64,
    pub validator: Validator,
    /// The `full` validator's ZMP margin to the support polygon, m.
    pub zmp_margin: f64,
}

impl Default for CorrectionSettings {
    fn default() -> Self {
        CorrectionSettings {
            max_forward: 0.05,
            max_lateral: 0.04,
            max_yaw: 0.1,
            outlier_distance: 0.25,
            outlier_yaw: 0.35,
            period_steps: 2.0,
            window_steps: 2.0,
            min_samples: 10,
            max_age: 0.25,
            sample_gate_distance: 0.1,
            sample_gate_yaw: 0.1,
            validator: Validator::Full,
            zmp_margin: 0.02,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    Applied,
    NotDoubleSupport,
    InProgress,
    NoEstimate,
    Outlier,
    /// Which check refused it, and why.
    Rejected { check: &'static str, detail: String },
}

impl Verdict {
    pub fn reason(&self) -> &'static str {
        match self {
            Verdict::Applied => "applied",
            Verdict::NotDoubleSupport => "not-double-support",
            Verdict::InProgress => "in-progress",
            Verdict::NoEstimate => "no-estimate",
            Verdict::Outlier => "outlier",
            Verdict::Rejected { .. } => "rejected-by-validator",
        }
    }
}

/// One logged decision. `raw` and `bounded` are e and e_b in the waist frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    pub t: f64,
    pub step: usize,
    pub raw: Option<Se2>,
    pub bounded: Option<Se2>,
    pub verdict: Verdict,
}

/// The correction loop's state: the original plan, the gate time, and the
/// log. It never sees the plant, only estimates.
#[derive(Clone, Debug)]
pub struct CorrectionLoop {
    pub settings: CorrectionSettings,
    original: WalkingPlan,
    t_next: f64,
    /// Phase index already decided, so each phase logs once.
    decided_phase: Option<usize>,
    /// (time measured, M = w·x̂⁻¹) of the accepted estimates in the window.
    samples: std::collections::VecDeque<(f64, Se2)>,
    /// Estimates discarded by the sample gate so far.
    pub discarded: usize,
    gate_centre: Option<Se2>,
    since_gate_centre: usize,
    /// The controller's own waist, (tick time, pose), for the last 5 s
    /// (longer than any motion-capture latency).
    own: std::collections::VecDeque<(f64, Se2)>,
    /// The correction map in force: own footsteps = map · original footsteps.
    map: Se2,
    pub log: Vec<Decision>,
}

impl CorrectionLoop {
    pub fn new(original: WalkingPlan, settings: CorrectionSettings) -> Self {
        CorrectionLoop { settings, original, t_next: 0.0, decided_phase: None, samples: Default::default(), discarded: 0, gate_centre: None, since_gate_centre: 0, own: Default::default(), map: Se2::IDENTITY, log: Vec::new() }
    }

    pub fn original(&self) -> &WalkingPlan {
        &self.original
    }

    /// The bounded waist-frame error of an estimate against the original plan.
    pub fn bound(&self, e: &Se2) -> Se2 {
        let s = &self.settings;
        Se2::new(e.x.clamp(-s.max_forward, s.max_forward), e.y.clamp(-s.max_lateral, s.max_lateral), e.theta.clamp(-s.max_yaw, s.max_yaw))
    }

    /// The component-wise median of the window's inverse-drift samples.
    pub fn filtered(&self) -> Option<Se2> {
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

    /// Records the controller's own waist at tick time `t` (after its
    /// inverse geometry): the w of the module's formulas.
    pub fn record_own_waist(&mut self, t: f64, waist: Se2) {
        self.own.push_back((t, waist));
        while self.own.len() > 1 && self.own.front().is_some_and(|(t0, _)| *t0 < t - 5.0) {
            self.own.pop_front();
        }
    }

    /// The own waist at the last tick at or before `t`.
    fn own_at(&self, t: f64) -> Option<Se2> {
        self.own.iter().rev().find(|(ti, _)| *ti <= t + 1e-9).or(self.own.front()).map(|(_, w)| *w)
    }

    /// Takes one estimate (time measured, pose).
    fn observe(&mut self, t: f64, step_duration: f64, estimate: Option<(f64, Se2)>) {
        let window = self.settings.window_steps * step_duration;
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
                self.gate_centre = self.filtered();
                self.since_gate_centre = 0;
            }
            let d = self.gate_centre.expect("refreshed above").relative(&m);
            if d.translation().norm() > self.settings.sample_gate_distance || d.theta.abs() > self.settings.sample_gate_yaw {
                self.discarded += 1;
                return;
            }
        }
        self.samples.push_back((t_meas, m));
        self.since_gate_centre += 1;
    }

    /// One control tick at time `t` with the current plan and the latest
    /// estimate (its measurement time, pose). Returns the corrected plan when
    /// a correction is applied, and the decision when one is logged.
    pub fn tick(&mut self, t: f64, plan: &WalkingPlan, estimate: Option<(f64, Se2)>) -> (Option<WalkingPlan>, Option<Decision>) {
        self.observe(t, plan.gait.step_duration, estimate);
        let p = plan.phase_index(t);
        let phase = plan.phases[p];
        let n = plan.footsteps.len();
        let step = phase.step;
        if self.decided_phase == Some(p) {
            return (None, None);
        }
        let correctable = phase.kind == PhaseKind::DoubleSupport && step < n;
        let log = |this: &mut Self, verdict: Verdict, raw, bounded| {
            let d = Decision { t, step, raw, bounded, verdict };
            this.log.push(d.clone());
            Some(d)
        };
        // Tick times are k·dt and t_next is t + 2·T_step: without the
        // tolerance 17.6 + 1.6 > 19.2 in floating point and a due double
        // support is skipped.
        if t + 1e-9 < self.t_next {
            if correctable {
                self.decided_phase = Some(p);
                return (None, log(self, Verdict::InProgress, None, None));
            }
            return (None, None);
        }
        if !correctable {
            self.decided_phase = Some(p);
            return (None, log(self, Verdict::NotDoubleSupport, None, None));
        }
        let last_tick = t + plan.gait.dt >= phase.t1;
        let fresh = self.samples.back().is_some_and(|(tm, _)| *tm >= t - self.settings.max_age);
        if self.samples.len() < self.settings.min_samples || !fresh {
            if last_tick {
                self.decided_phase = Some(p);
                return (None, log(self, Verdict::NoEstimate, None, None));
            }
            return (None, None);
        }
        let Some(w) = self.own_at(t) else { return (None, None) };
        self.decided_phase = Some(p);
        let m = self.filtered().expect("enough samples");
        let x_hat = m.inverse().compose(&w);
        let x = self.map.inverse().compose(&w);
        let e = x_hat.relative(&x);
        if e.translation().norm() > self.settings.outlier_distance || e.theta.abs() > self.settings.outlier_yaw {
            return (None, log(self, Verdict::Outlier, Some(e), None));
        }
        let eb = self.bound(&e);
        let map = w.compose(&eb).compose(&x.inverse());
        let poses: Vec<Se2> = self.original.footsteps[step..].iter().map(|s| map.compose(&s.pose)).collect();
        match self.validate(t, plan, step, &poses) {
            Ok(new_plan) => {
                self.t_next = t + self.settings.period_steps * plan.gait.step_duration;
                self.map = map;
                (Some(new_plan), log(self, Verdict::Applied, Some(e), Some(eb)))
            }
            Err(verdict) => (None, log(self, verdict, Some(e), Some(eb))),
        }
    }

    /// The CoM transition runs from now to the end of the step after next:
    /// "applied during the next two steps" (paper §IV-C).
    fn window(plan: &WalkingPlan, t: f64, step: usize) -> (f64, f64) {
        let end_of = |s: usize| plan.phases.iter().find(|ph| ph.kind == PhaseKind::SingleSupport && ph.step == s).map(|ph| ph.t1);
        let t2 = end_of(step + 1).or_else(|| end_of(step)).unwrap_or(plan.duration);
        (t, t2.max(t + plan.gait.step_duration))
    }

    fn validate(&self, t: f64, plan: &WalkingPlan, step: usize, poses: &[Se2]) -> Result<WalkingPlan, Verdict> {
        if self.settings.validator == Validator::Paper {
            // The next flying foot may only move away from the other foot.
            let f = &plan.footsteps[step];
            let rel = f.pose.relative(&poses[0]);
            let ok = match f.side {
                Side::Left => rel.y >= 0.0,
                Side::Right => rel.y <= 0.0,
            };
            if !ok {
                return Err(Verdict::Rejected { check: "paper-inward", detail: format!("the {} foot would move {:.4} m inward", f.side.name(), rel.y.abs()) });
            }
        }
        let (t1, t2) = Self::window(plan, t, step);
        let new_plan = plan.with_footsteps_from(step, poses, t1, t2).map_err(|e| match e {
            PlanError::Step(s) => Verdict::Rejected { check: step_check(&s), detail: s.to_string() },
            other => Verdict::Rejected { check: "plan", detail: other.to_string() },
        })?;
        if self.settings.validator == Validator::Full {
            let (worst, at) = induced_zmp_margin(&new_plan, t1, t2);
            if worst < self.settings.zmp_margin {
                return Err(Verdict::Rejected {
                    check: "zmp",
                    detail: format!("induced ZMP {:.4} m from the support polygon's edge at t = {at:.3} s (need {:.3})", worst, self.settings.zmp_margin),
                });
            }
        }
        Ok(new_plan)
    }
}

fn step_check(e: &crate::footstep::StepError) -> &'static str {
    use crate::footstep::StepError::*;
    match e {
        OutOfReach { .. } => "reach",
        Overlap { .. } => "sole-clearance",
        _ => "footstep",
    }
}

/// The worst margin, over [t1, t2], of the ZMP the corrected CoM implies,
/// c − (z_c/g)·c̈ = z_ref + δz with δz = Δ − (z_c/g)·Δ̈ (Eq. 4), to the
/// support polygon of the corrected plan. Returns (margin, time).
pub fn induced_zmp_margin(plan: &WalkingPlan, t1: f64, t2: f64) -> (f64, f64) {
    let sole = SoleShape::HRP2;
    let k = 1.0 / (plan.gait.omega() * plan.gait.omega());
    let dt = plan.gait.dt;
    let (mut worst, mut at) = (f64::INFINITY, t1);
    let mut t = t1;
    while t <= t2 + 1e-9 {
        let (c, _, cdd) = plan.com.eval(t);
        let zmp = c - cdd * k;
        let r = plan.sample(t);
        let mut corners: Vec<Vector2<f64>> = Vec::with_capacity(8);
        for side in [Side::Right, Side::Left] {
            if r.support.is_none() || r.support == Some(side) {
                corners.extend(sole.corners(side, &Se2::from_se3(&r.feet[side.index()].pose)));
            }
        }
        let m = signed_distance(&zmp, &convex_hull(&corners));
        if m < worst {
            worst = m;
            at = t;
        }
        t += dt;
    }
    (worst, at)
}

/// ZMP perturbation of Eq. 4 for a CoM offset Δ with second derivative Δ̈.
pub fn zmp_perturbation(delta: Vector2<f64>, delta_acc: Vector2<f64>, com_height: f64, gravity: f64) -> Vector2<f64> {
    delta - delta_acc * (com_height / gravity)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::footstep::Footstep;
    use crate::gait::GaitParams;

    /// Eight 0.2 m steps straight ahead from the origin, left foot first.
    fn plan() -> WalkingPlan {
        let f = |side, x: f64| Footstep { side, pose: Se2::new(x, side_y(side), 0.0), swing_height: None };
        let mut steps = vec![f(Side::Left, 0.0), f(Side::Right, 0.0)];
        let mut side = Side::Left;
        for k in 1..=8 {
            steps.push(f(side, 0.2 * k as f64));
            side = side.other();
        }
        steps.push(f(side, 1.6));
        let gait = GaitParams { com_height: 0.8, ..GaitParams::default() };
        WalkingPlan::new(steps, gait, Vector2::new(0.0, 0.0), 0.8, Vector2::zeros()).unwrap()
    }

    fn side_y(side: Side) -> f64 {
        side.sign() * 0.095
    }

    /// Runs the loop from t0 to t1 as the controller would, with the robot
    /// really at drift·(own waist) and an estimate of it every tick (`None`
    /// for no estimates). Returns the plan in force and the decisions.
    fn run(lp: &mut CorrectionLoop, mut plan: WalkingPlan, t0: f64, t1: f64, drift: Option<Se2>) -> (WalkingPlan, Vec<Decision>) {
        let dt = plan.gait.dt;
        let mut out = Vec::new();
        let mut k = (t0 / dt).round() as usize;
        while (k as f64) * dt <= t1 {
            let t = k as f64 * dt;
            let est = drift.map(|d| (t - dt, d.compose(&plan.waist_pose(t - dt))));
            let (new_plan, d) = lp.tick(t, &plan, est);
            if let Some(p) = new_plan {
                plan = p;
            }
            out.extend(d);
            lp.record_own_waist(t, plan.waist_pose(t));
            k += 1;
        }
        (plan, out)
    }

    fn first_ds(plan: &WalkingPlan, step: usize) -> (f64, f64) {
        let ph = plan.phases.iter().find(|p| p.kind == PhaseKind::DoubleSupport && p.step == step).unwrap();
        (ph.t0, ph.t1)
    }

    #[test]
    fn frames_a_known_drift_is_undone_exactly() {
        let p = plan();
        let drift = Se2::new(0.02, -0.015, 0.03);
        let mut lp = CorrectionLoop::new(p.clone(), CorrectionSettings::default());
        let (t0, t1) = first_ds(&p, 4);
        let (new_plan, log) = run(&mut lp, p.clone(), t0 - 0.6, t1, Some(drift));
        let applied: Vec<_> = log.iter().filter(|d| d.verdict == Verdict::Applied).collect();
        assert_eq!(applied.len(), 1, "{log:?}");
        // Real footsteps = drift · own footsteps must be the original plan.
        for j in 4..p.footsteps.len() {
            let real = drift.compose(&new_plan.footsteps[j].pose);
            let want = p.footsteps[j].pose;
            assert!((real.translation() - want.translation()).norm() < 1e-9 && (real.theta - want.theta).abs() < 1e-9, "step {j}");
        }
        // Past footsteps stay where they are.
        for j in 0..4 {
            assert_eq!(new_plan.footsteps[j].pose, p.footsteps[j].pose);
        }
    }

    #[test]
    fn a_correction_is_bounded_in_the_waist_frame() {
        let p = plan();
        let mut lp = CorrectionLoop::new(p.clone(), CorrectionSettings::default());
        let (t0, t1) = first_ds(&p, 4);
        // The robot is 0.1 m behind and 0.08 m right of where it should be: e = (0.1, 0.08, 0).
        let (_, log) = run(&mut lp, p.clone(), t0 - 0.6, t1, Some(Se2::new(-0.1, -0.08, 0.0)));
        let d = log.iter().find(|d| d.verdict == Verdict::Applied).unwrap();
        let (raw, b) = (d.raw.unwrap(), d.bounded.unwrap());
        assert!((raw.x - 0.1).abs() < 1e-3 && (raw.y - 0.08).abs() < 1e-3);
        assert_eq!((b.x, b.y), (0.05, 0.04));
    }

    #[test]
    fn not_double_support() {
        let p = plan();
        let mut lp = CorrectionLoop::new(p.clone(), CorrectionSettings::default());
        let ss = p.phases.iter().find(|ph| ph.kind == PhaseKind::SingleSupport).unwrap();
        let (_, log) = run(&mut lp, p.clone(), ss.t0, ss.t0 + 0.1, Some(Se2::IDENTITY));
        assert_eq!(log.iter().map(|d| d.verdict.reason()).collect::<Vec<_>>(), ["not-double-support"]);
    }

    #[test]
    fn in_progress_until_two_steps_have_passed() {
        let p = plan();
        let mut lp = CorrectionLoop::new(p.clone(), CorrectionSettings::default());
        let (t0, _) = first_ds(&p, 4);
        let (_, t1) = first_ds(&p, 5);
        let (_, log) = run(&mut lp, p.clone(), t0 - 0.6, t1, Some(Se2::new(0.01, 0.0, 0.0)));
        let reasons: Vec<_> = log.iter().map(|d| d.verdict.reason()).collect();
        assert_eq!(reasons, ["not-double-support", "applied", "in-progress"], "{log:?}");
    }

    #[test]
    fn a_double_support_due_at_t_next_is_not_skipped() {
        // With `paper`'s timing (2.5 s of standing, 0.8 s steps) double
        // supports start at 17.6 s and 19.2 s, and 17.6 + 1.6 > 3840 · 0.005
        // in floating point.
        let f = |side, x: f64| Footstep { side, pose: Se2::new(x, side_y(side), 0.0), swing_height: None };
        let mut steps = vec![f(Side::Left, 0.0), f(Side::Right, 0.0)];
        let mut side = Side::Left;
        for k in 1..=24 {
            steps.push(f(side, 0.1 * k as f64));
            side = side.other();
        }
        let gait = GaitParams { com_height: 0.8, standing_start: 2.5, ..GaitParams::default() };
        let p = WalkingPlan::new(steps, gait, Vector2::zeros(), 0.8, Vector2::zeros()).unwrap();
        let dt = p.gait.dt;
        assert!(3520.0 * dt + 2.0 * p.gait.step_duration > 3840.0 * dt, "the case this test is about");
        assert_eq!(p.phase_at(3840.0 * dt).kind, PhaseKind::DoubleSupport);
        let mut lp = CorrectionLoop::new(p.clone(), CorrectionSettings::default());
        lp.t_next = 3520.0 * dt + 2.0 * p.gait.step_duration;
        let (_, log) = run(&mut lp, p, 3700.0 * dt, 3850.0 * dt, Some(Se2::new(0.01, 0.0, 0.0)));
        let d = log.iter().find(|d| d.t >= 3840.0 * dt - 1e-9).expect("a decision at 19.2 s");
        assert_eq!(d.verdict, Verdict::Applied, "{log:?}");
    }

    #[test]
    fn no_estimate() {
        let p = plan();
        let mut lp = CorrectionLoop::new(p.clone(), CorrectionSettings::default());
        let (t0, t1) = first_ds(&p, 4);
        let (_, log) = run(&mut lp, p.clone(), t0, t1, None);
        assert_eq!(log.iter().map(|d| d.verdict.reason()).collect::<Vec<_>>(), ["no-estimate"]);
    }

    #[test]
    fn only_stale_estimates_are_no_estimate() {
        // Estimates through the single support before, until 0.3 s before
        // the double support; then a blackout.
        let p = plan();
        let mut lp = CorrectionLoop::new(p.clone(), CorrectionSettings::default());
        let (t0, t1) = first_ds(&p, 4);
        let (p, _) = run(&mut lp, p, t0 - 0.65, t0 - 0.3, Some(Se2::new(0.01, 0.0, 0.0)));
        let (_, log) = run(&mut lp, p, t0 - 0.3 + 0.005, t1, None);
        let reasons: Vec<_> = log.iter().map(|d| d.verdict.reason()).collect();
        assert_eq!(reasons.last(), Some(&"no-estimate"), "{reasons:?}");
        assert!(lp.samples.len() >= 10, "the window still holds old samples");
    }

    #[test]
    fn outlier() {
        let p = plan();
        let mut lp = CorrectionLoop::new(p.clone(), CorrectionSettings::default());
        let (t0, t1) = first_ds(&p, 4);
        // Every estimate 0.4 m off: aberrant, rejected rather than clamped to 5 cm.
        let (new_plan, log) = run(&mut lp, p.clone(), t0 - 0.6, t1, Some(Se2::new(0.4, 0.0, 0.0)));
        let d = log.iter().find(|d| d.verdict.reason() != "not-double-support").unwrap();
        assert_eq!(d.verdict, Verdict::Outlier);
        assert_eq!(new_plan.footsteps[4].pose, p.footsteps[4].pose);
    }

    #[test]
    fn single_aberrant_samples_never_reach_the_decision() {
        let p = plan();
        let mut lp = CorrectionLoop::new(p.clone(), CorrectionSettings::default());
        let (t0, t1) = first_ds(&p, 4);
        let dt = p.gait.dt;
        let drift = Se2::new(0.01, 0.0, 0.0);
        let mut k = ((t0 - 0.6) / dt).round() as usize;
        let mut applied = None;
        while k as f64 * dt <= t1 {
            let t = k as f64 * dt;
            let d = if k % 10 == 0 { Se2::new(0.5, 0.5, 0.3) } else { drift };
            let (np, dec) = lp.tick(t, &p, Some((t - dt, d.compose(&p.waist_pose(t - dt)))));
            if np.is_some() {
                applied = dec;
            }
            lp.record_own_waist(t, p.waist_pose(t));
            k += 1;
        }
        let raw = applied.expect("applied").raw.unwrap();
        assert!((raw.x + 0.01).abs() < 1e-9 && raw.y.abs() < 1e-9, "{raw:?}");
        assert!(lp.discarded > 5);
    }

    fn rejected_check(settings: CorrectionSettings, drift: Se2) -> (&'static str, String) {
        let p = plan();
        let mut lp = CorrectionLoop::new(p.clone(), settings);
        let (t0, t1) = first_ds(&p, 4);
        let (_, log) = run(&mut lp, p, t0 - 0.6, t1, Some(drift));
        match &log.iter().find(|d| d.verdict.reason() != "not-double-support").unwrap().verdict {
            Verdict::Rejected { check, detail } => (check, detail.clone()),
            other => panic!("expected a rejection, got {other:?}"),
        }
    }

    #[test]
    fn rejected_by_the_papers_inward_rule() {
        // Step 4 is a left step; the robot is 2 cm left of the plan, so the
        // correction moves the left foot 2 cm inward (towards the right).
        let s = CorrectionSettings { validator: Validator::Paper, ..Default::default() };
        let (check, detail) = rejected_check(s, Se2::new(0.0, 0.02, 0.0));
        assert_eq!(check, "paper-inward", "{detail}");
        assert_eq!(plan().footsteps[4].side, Side::Left);
    }

    #[test]
    fn rejected_for_reach() {
        let s = CorrectionSettings { max_forward: 1.0, outlier_distance: 1.0, sample_gate_distance: 1.0, ..Default::default() };
        let (check, detail) = rejected_check(s, Se2::new(-0.3, 0.0, 0.0));
        assert_eq!(check, "reach", "{detail}");
    }

    #[test]
    fn rejected_for_sole_clearance() {
        // Hand-made corrected steps: the left foot 0.2 m ahead and 0.14 m left
        // of the right one, within reach, but turned 0.4 rad toe-out so its
        // heel's inner corner lands on the right sole.
        let p = plan();
        let lp = CorrectionLoop::new(p.clone(), CorrectionSettings::default());
        let (t1, _) = first_ds(&p, 4);
        let support = p.footsteps[3].pose;
        let mut poses: Vec<Se2> = p.footsteps[4..].iter().map(|s| s.pose).collect();
        poses[0] = support.compose(&Se2::new(0.2, 0.14, 0.4));
        match lp.validate(t1, &p, 4, &poses) {
            Err(Verdict::Rejected { check, detail }) => assert_eq!(check, "sole-clearance", "{detail}"),
            other => panic!("expected a rejection, got {other:?}"),
        }
    }

    #[test]
    fn rejected_for_the_induced_zmp() {
        // No support polygon has 0.2 m of margin: any correction's ZMP fails.
        let s = CorrectionSettings { zmp_margin: 0.2, ..Default::default() };
        let (check, detail) = rejected_check(s, Se2::new(0.01, 0.0, 0.0));
        assert_eq!(check, "zmp", "{detail}");
    }

    #[test]
    fn com_transition_is_continuous_and_induces_the_eq4_zmp() {
        let p = plan();
        let (t1, _) = first_ds(&p, 4);
        let t2 = t1 + 1.6;
        let delta = Vector2::new(0.03, -0.02);
        let poses: Vec<Se2> = p.footsteps[4..].iter().map(|s| Se2::new(s.pose.x + delta.x, s.pose.y + delta.y, s.pose.theta)).collect();
        let q = p.with_footsteps_from(4, &poses, t1, t2).unwrap();
        let h = 1e-6;
        // No jump at t1: value and velocity equal the old trajectory's.
        let (c_old, cd_old, _) = p.com.eval(t1);
        let (c_new, cd_new, _) = q.com.eval(t1);
        assert!((c_old - c_new).norm() < 1e-12 && (cd_old - cd_new).norm() < 1e-9);
        // After t2 the CoM is the new footsteps' LIPM, Δ = Δ' = 0 ...
        let (d2, dd2, _) = q.com.delta(t2 + h);
        assert!(d2.norm() == 0.0 && dd2.norm() == 0.0);
        let (d2m, dd2m, _) = q.com.delta(t2 - h);
        assert!(d2m.norm() < 1e-9 && dd2m.norm() < 1e-5);
        // ... which moves by δ from the old solution once the LIPM has
        // forgotten the unmoved past: the ZMP reaches the first moved
        // footstep about 0.9 s after t1, and the rest decays as ½e^{−ωτ}.
        let moved = q.com.eval(t2 + 1.0).0 - p.com.eval(t2 + 1.0).0;
        assert!((moved - delta).norm() < 0.01 * delta.norm(), "{moved:?}");
        // Eq. 4: the corrected CoM's ZMP is the new reference plus δz = Δ − (z_c/g)·Δ̈.
        let k = 1.0 / (q.gait.omega() * q.gait.omega());
        let mut t = t1;
        while t < t2 {
            let (c, _, cdd) = q.com.eval(t);
            let (d, _, ddd) = q.com.delta(t);
            let dz = zmp_perturbation(d, ddd, q.gait.com_height, crate::gait::GRAVITY);
            assert!(((c - cdd * k) - (q.com.lipm.zmp.eval(t) + dz)).norm() < 1e-9, "t = {t}");
            t += 0.01;
        }
    }
}
