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
//! The pieces, one module each: the drift [`filter`] pools the estimates,
//! the [`gate`] says when a decision is due, the [`proposal`] bounds the
//! error and rewrites the footsteps, and [`validation`] accepts or refuses
//! the new plan. [`CorrectionLoop`] runs them once per tick.

pub mod filter;
pub mod gate;
pub mod proposal;
pub mod uncertainty;
pub mod validation;

use crate::footstep::Footstep;
use crate::lipm::ComBlend;
use crate::mocap::MocapSettings;
use crate::obstacle::Obstacle;
use crate::plan::WalkingPlan;
use crate::se2::Se2;
use filter::{DriftFilter, FilterKind, FilterParams};
use gate::{Gate, Opening};
use serde::Deserialize;
use uncertainty::{Pool, Sigma};
pub use validation::{induced_zmp_margin, Validator};

/// `[controller.correction]` of a scenario.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CorrectionSettings {
    /// Bounds of one correction in the waist frame (paper §IV): m, m, rad.
    pub max_forward: f64,
    pub max_lateral: f64,
    pub max_yaw: f64,
    /// After a correction the next waits this many step durations.
    pub period_steps: f64,
    /// The estimate a decision acts on ([`filter`]): `median` over a window,
    /// or `paper`, the newest sample as Algorithm 1 takes it.
    pub filter: FilterKind,
    /// Estimates older than this many step durations leave the median's
    /// window: two steps are one full left-right sway of the waist, which
    /// then averages out of the median instead of biasing it ...
    pub window_steps: f64,
    /// ... which needs this many samples to decide (the paper filter, one),
    /// the newest at most `max_age` seconds old: without a fresh estimate
    /// there is no correction ("no estimate"), however many old ones the
    /// window holds.
    pub min_samples: usize,
    pub max_age: f64,
    /// A sample further than this from the window's median (m, rad) is held
    /// aside: an outlier unless `min_samples` such samples agree. Far wider
    /// than the noise (a gate at 2.5σ of 2 cm noise clipped one tail and
    /// biased the median by 1 cm), far narrower than an aberrant estimate
    /// (0.3 m).
    pub outlier_gate_distance: f64,
    pub outlier_gate_yaw: f64,
    /// How the CoM follows a correction: `lipm` re-solves the corrected
    /// footsteps, `paper` adds Eq. 7's cubic to the old CoM.
    pub com_blend: ComBlend,
    pub validator: Validator,
    /// The `full` validator's ZMP margin to the support polygon, m.
    pub zmp_margin: f64,
    /// The `full` validator keeps the next two corrected footsteps and their
    /// swings this far from every obstacle, m, beyond the band
    /// `obstacle_band` adds for the estimate's own error.
    pub obstacle_margin: f64,
    /// Which part of the estimated drift of the uncorrected plan is
    /// corrected. Within `sigma_k`·σ on an axis (σ the estimate's 1σ,
    /// [`uncertainty`]) the localization cannot tell the drift from its own
    /// noise and marker offset, and nothing is corrected; beyond it `soft`
    /// corrects the drift less k·σ, so a correction moves the robot by no
    /// more than the drift it is sure of, and `garrote` the drift less
    /// (k·σ)²/drift, nearly all of a large one, but more than the drift
    /// where a marker offset beyond k·σ makes up most of the estimate;
    /// `scad` is soft up to 2k·σ and corrects all of a drift beyond 3.7k·σ.
    /// `none` corrects it all, as the paper does. See [`proposal::shrink`].
    /// `soft` is the default: on `paper` without a drift source, the
    /// garrote ended seed 1 (a 2.4σ marker offset) 0.31 cm worse than open
    /// loop, soft 0.16 cm (README, the correction's uncertainty).
    pub deadband: Deadband,
    /// The obstacle margin of the `full` validator for the next two steps:
    /// `fixed` keeps `obstacle_margin` alone, and makes no correction while
    /// the plan itself passes closer; `uncertainty` (the default) keeps a
    /// step `obstacle_margin` + `sigma_k`·σ from every obstacle (σ at the
    /// step's distance from the waist, the yaw's lever arm included) unless
    /// the correction brings it no nearer than the plan in force or open
    /// loop's.
    pub obstacle_band: ObstacleBand,
    /// k of the k·σ bands. At 2, a pure-noise error passes one axis's
    /// deadband in 4.6 % of decisions (two-sided normal), and then moves the
    /// feet by its excess over 2σ alone, a fraction of a σ.
    pub sigma_k: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Deadband {
    Garrote,
    Scad,
    Soft,
    None,
}

crate::keyword::keyword!(Deadband { Garrote => "garrote", Scad => "scad", Soft => "soft", None => "none" });

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObstacleBand {
    Uncertainty,
    Fixed,
}

crate::keyword::keyword!(ObstacleBand { Uncertainty => "uncertainty", Fixed => "fixed" });

impl Default for CorrectionSettings {
    fn default() -> Self {
        CorrectionSettings {
            max_forward: 0.05,
            max_lateral: 0.04,
            max_yaw: 0.1,
            period_steps: 2.0,
            window_steps: 2.0,
            min_samples: 10,
            max_age: 0.25,
            outlier_gate_distance: 0.1,
            outlier_gate_yaw: 0.1,
            filter: FilterKind::Median,
            com_blend: ComBlend::Lipm,
            validator: Validator::Full,
            zmp_margin: 0.02,
            obstacle_margin: 0.01,
            deadband: Deadband::Soft,
            obstacle_band: ObstacleBand::Uncertainty,
            sigma_k: 2.0,
        }
    }
}

impl CorrectionSettings {
    /// Range checks; the message names the key under `controller.correction`.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("max_forward", self.max_forward),
            ("max_lateral", self.max_lateral),
            ("max_yaw", self.max_yaw),
            ("period_steps", self.period_steps),
            ("window_steps", self.window_steps),
            ("max_age", self.max_age),
            ("outlier_gate_distance", self.outlier_gate_distance),
            ("outlier_gate_yaw", self.outlier_gate_yaw),
        ];
        for (k, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "controller.correction.{k} = {v} must be a positive finite number"
                ));
            }
        }
        for (k, v) in [
            ("zmp_margin", self.zmp_margin),
            ("obstacle_margin", self.obstacle_margin),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "controller.correction.{k} = {v} must be a non-negative finite number (m)"
                ));
            }
        }
        if !(self.sigma_k.is_finite() && (0.0..=10.0).contains(&self.sigma_k)) {
            return Err(format!(
                "controller.correction.sigma_k = {} must be in [0, 10] (a multiple of the estimate's 1σ)",
                self.sigma_k
            ));
        }
        if self.min_samples == 0 {
            return Err("controller.correction.min_samples = 0 must be at least 1".into());
        }
        Ok(())
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    Applied,
    NotDoubleSupport,
    InProgress,
    NoEstimate,
    /// Every axis of the error is within the deadband: nothing the
    /// localization can tell from its own error.
    WithinDeadband,
    /// The drift is within the deadband but a correction is in force: the
    /// walk is put back on open loop's plan, by the bounds, since where the
    /// estimate cannot tell the drift from its own error, the plan is the
    /// better guess.
    Withdrawn,
    /// Which check refused it, and why.
    Rejected {
        check: &'static str,
        detail: String,
    },
}

impl Verdict {
    pub fn reason(&self) -> &'static str {
        match self {
            Verdict::Applied => "applied",
            Verdict::NotDoubleSupport => "not-double-support",
            Verdict::InProgress => "in-progress",
            Verdict::NoEstimate => "no-estimate",
            Verdict::WithinDeadband => "within-deadband",
            Verdict::Withdrawn => "withdrawn",
            Verdict::Rejected { .. } => "rejected-by-validator",
        }
    }
}

/// One logged decision. `raw` and `bounded` are e and e_b in the waist
/// frame, `drift` the estimated error of the uncorrected plan; `sigma` is
/// the 1σ of the estimate they were measured with, and `deadband` the band
/// of `drift` on each axis that is not corrected (k·σ, or zero).
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    pub t: f64,
    pub step: usize,
    pub raw: Option<Se2>,
    pub bounded: Option<Se2>,
    pub drift: Option<Se2>,
    pub sigma: Option<Sigma>,
    pub deadband: Option<Sigma>,
    pub verdict: Verdict,
}

/// The correction loop's state. It never sees the plant, only estimates.
#[derive(Clone, Debug)]
pub struct CorrectionLoop {
    pub settings: CorrectionSettings,
    /// The original footsteps, which every correction rewrites from, and
    /// their plan: what open loop walks.
    original: Vec<Footstep>,
    original_plan: WalkingPlan,
    /// The scenario's obstacles, known to the controller as to the planner,
    /// in the world frame.
    obstacles: Vec<Obstacle>,
    /// What the controller is told of its motion capture.
    mocap: MocapSettings,
    gate: Gate,
    pub filter: DriftFilter,
    /// The correction map in force: own footsteps = map · original footsteps.
    map: Se2,
    pub log: Vec<Decision>,
}

impl CorrectionLoop {
    pub fn new(
        original: &WalkingPlan,
        obstacles: Vec<Obstacle>,
        settings: CorrectionSettings,
        mocap: MocapSettings,
    ) -> Self {
        CorrectionLoop {
            settings,
            mocap,
            original: original.footsteps.clone(),
            original_plan: original.clone(),
            obstacles,
            gate: Gate::default(),
            filter: DriftFilter::default(),
            map: Se2::IDENTITY,
            log: Vec::new(),
        }
    }

    /// Records the controller's own waist at tick time `t`.
    pub fn record_own_waist(&mut self, t: f64, waist: Se2) {
        self.filter.record_own_waist(t, waist);
    }

    fn log(&mut self, d: Decision) -> Option<Decision> {
        self.log.push(d.clone());
        Some(d)
    }

    /// A decision taken without looking at an estimate.
    fn log_blind(&mut self, t: f64, step: usize, verdict: Verdict) -> Option<Decision> {
        self.log(Decision {
            t,
            step,
            raw: None,
            bounded: None,
            drift: None,
            sigma: None,
            deadband: None,
            verdict,
        })
    }

    /// One control tick at time `t` with the current plan and the latest
    /// estimate (its measurement time, pose). Returns the corrected plan when
    /// a correction is applied, and the decision when one is logged.
    pub fn tick(
        &mut self,
        t: f64,
        plan: &WalkingPlan,
        estimate: Option<(f64, Se2)>,
    ) -> (Option<WalkingPlan>, Option<Decision>) {
        let s = self.settings;
        let params = FilterParams {
            kind: s.filter,
            window: s.window_steps * plan.gait.step_duration,
            gate_distance: s.outlier_gate_distance,
            gate_yaw: s.outlier_gate_yaw,
            min_samples: s.min_samples,
        };
        self.filter.observe(t, &params, estimate);
        let step_now = plan.phase_at(t).step;
        let (phase, step, last_tick) = match self.gate.check(t, plan) {
            Opening::Closed => return (None, None),
            Opening::NotDoubleSupport => return (None, self.log_blind(t, step_now, Verdict::NotDoubleSupport)),
            Opening::InProgress => return (None, self.log_blind(t, step_now, Verdict::InProgress)),
            Opening::Open { phase, step, last_tick } => (phase, step, last_tick),
        };
        let needed = if s.filter == FilterKind::Paper {
            1
        } else {
            s.min_samples
        };
        if self.filter.len() < needed || !self.filter.has_sample_since(t - s.max_age) {
            // Wait for a fresh estimate until the double support's last tick.
            if last_tick {
                self.gate.settle(phase);
                return (None, self.log_blind(t, step, Verdict::NoEstimate));
            }
            return (None, None);
        }
        let Some(w) = self.filter.own_at(t) else {
            return (None, None);
        };
        self.gate.settle(phase);
        let m = self.filter.estimate(s.filter).expect("enough samples");
        let x_hat = m.inverse().compose(&w);
        // However large, an error the estimates agree on is corrected, one
        // bounded step at a time, as the paper's bound alone would. The
        // footsteps are the controller's own; the obstacles are where the
        // world has them. m, own ← world, is the estimate's own view of the
        // drift: a step the correction puts back on the plan in the world
        // sits off it in the controller's frame, and so do the obstacles.
        let seen: Vec<Obstacle> = self.obstacles.iter().map(|o| o.transformed(&m)).collect();
        let times = self.filter.pooled_times(s.filter);
        let sigma = uncertainty::estimate_sigma(
            &self.mocap,
            &Pool {
                kind: s.filter,
                times: &times,
                speed: self.filter.own_speed(t - params.window),
                dt: plan.gait.dt,
            },
        );
        let deadband = match s.deadband {
            Deadband::None => Sigma::default(),
            _ => sigma.scaled(s.sigma_k),
        };
        let decision = |verdict, p: &proposal::Proposal| Decision {
            t,
            step,
            raw: Some(p.raw),
            bounded: Some(p.bounded),
            drift: Some(p.drift),
            sigma: Some(sigma),
            deadband: Some(deadband),
            verdict,
        };
        let mut refused = None;
        let in_force = self.map.translation().norm() > 1e-9 || self.map.theta.abs() > 1e-9;
        for &fraction in s.validator.fractions() {
            let p = proposal::propose(&s, &x_hat, &w, &self.map, &self.original[step..], &deadband, fraction);
            if p.within && !in_force {
                let kept = proposal::Proposal {
                    bounded: Se2::IDENTITY,
                    ..p
                };
                return (None, self.log(decision(Verdict::WithinDeadband, &kept)));
            }
            let band = validation::Band {
                waist: w,
                sigma: sigma.scaled(s.sigma_k),
                open_loop: Some(&self.original_plan),
            };
            match validation::validate(&s, &seen, &band, t, plan, step, &p.poses) {
                Ok(new_plan) => {
                    self.gate.applied(t, s.period_steps * plan.gait.step_duration);
                    self.map = p.map;
                    let verdict = if p.within { Verdict::Withdrawn } else { Verdict::Applied };
                    return (Some(new_plan), self.log(decision(verdict, &p)));
                }
                Err(verdict) => {
                    refused.get_or_insert(decision(verdict, &p));
                }
            }
        }
        (None, self.log(refused.expect("at least one fraction is tried")))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::footstep::Side;
    use crate::gait::GaitParams;
    use crate::plan::PhaseKind;
    use nalgebra::Vector2;

    /// Eight 0.2 m steps straight ahead from the origin, left foot first.
    pub(crate) fn plan() -> WalkingPlan {
        let f = |side, x: f64| Footstep {
            side,
            pose: Se2::new(x, side_y(side), 0.0),
            swing_height: None,
        };
        let mut steps = vec![f(Side::Left, 0.0), f(Side::Right, 0.0)];
        let mut side = Side::Left;
        for k in 1..=8 {
            steps.push(f(side, 0.2 * k as f64));
            side = side.other();
        }
        steps.push(f(side, 1.6));
        let gait = GaitParams {
            com_height: 0.8,
            ..GaitParams::default()
        };
        WalkingPlan::new(
            steps,
            gait,
            Vector2::new(0.0, 0.0),
            0.8,
            Vector2::zeros(),
            crate::footstep::test_sole(),
            crate::footstep::test_reach(),
        )
        .unwrap()
    }

    /// A motion capture that is exact: every estimate is the truth at its
    /// stamp, so the deadband is zero.
    pub(crate) fn exact_mocap() -> MocapSettings {
        MocapSettings {
            synchronized: true,
            latency_jitter: 0.0,
            sigma_xy: 0.0,
            sigma_yaw: 0.0,
            correlated_sigma_xy: 0.0,
            correlated_sigma_yaw: 0.0,
            bias_xy: 0.0,
            bias_yaw: 0.0,
            ..MocapSettings::default()
        }
    }

    fn side_y(side: Side) -> f64 {
        side.sign() * 0.095
    }

    /// Runs the loop from t0 to t1 as the controller would, with the robot
    /// really at drift·(own waist) and an estimate of it every tick (`None`
    /// for no estimates). Returns the plan in force and the decisions.
    fn run(
        lp: &mut CorrectionLoop,
        mut plan: WalkingPlan,
        t0: f64,
        t1: f64,
        drift: Option<Se2>,
    ) -> (WalkingPlan, Vec<Decision>) {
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
        let ph = plan
            .phases
            .iter()
            .find(|p| p.kind == PhaseKind::DoubleSupport && p.step == step)
            .unwrap();
        (ph.t0, ph.t1)
    }

    fn reasons(log: &[Decision]) -> Vec<&'static str> {
        log.iter().map(|d| d.verdict.reason()).collect()
    }

    #[test]
    fn frames_a_known_drift_is_undone_exactly() {
        let p = plan();
        let drift = Se2::new(0.02, -0.015, 0.03);
        let mut lp = CorrectionLoop::new(&p, Vec::new(), CorrectionSettings::default(), exact_mocap());
        let (t0, t1) = first_ds(&p, 4);
        let (new_plan, log) = run(&mut lp, p.clone(), t0 - 0.6, t1, Some(drift));
        let applied: Vec<_> = log.iter().filter(|d| d.verdict == Verdict::Applied).collect();
        assert_eq!(applied.len(), 1, "{log:?}");
        // Real footsteps = drift · own footsteps must be the original plan.
        for j in 4..p.footsteps.len() {
            let real = drift.compose(&new_plan.footsteps[j].pose);
            let want = p.footsteps[j].pose;
            assert!(
                (real.translation() - want.translation()).norm() < 1e-9 && (real.theta - want.theta).abs() < 1e-9,
                "step {j}"
            );
        }
        // Past footsteps stay where they are.
        for j in 0..4 {
            assert_eq!(new_plan.footsteps[j].pose, p.footsteps[j].pose);
        }
    }

    #[test]
    fn only_the_drift_beyond_the_deadband_is_corrected() {
        // Told of a 5 mm marker offset (1σ, nothing else), the loop leaves
        // drift within 2σ = 1 cm on an axis alone: 8 mm forward is held back
        // and logged so. 3 cm forward and 0.03 rad are corrected less k·σ
        // with the soft threshold, less (k·σ)²/drift with the garrote
        // (2.67 cm, 0.0267 rad).
        let told = MocapSettings {
            bias_xy: 0.005,
            bias_yaw: 0.005,
            ..exact_mocap()
        };
        let p = plan();
        let (t0, t1) = first_ds(&p, 4);
        let decide = |drift: Se2, s: CorrectionSettings| {
            let mut lp = CorrectionLoop::new(&p, Vec::new(), s, told);
            let (_, log) = run(&mut lp, p.clone(), t0 - 0.6, t1, Some(drift));
            log.into_iter()
                .find(|d| d.raw.is_some())
                .expect("a decision on an estimate")
        };
        let s = aware();
        let small = decide(Se2::new(-0.008, 0.0, 0.0), s);
        assert_eq!(small.verdict, Verdict::WithinDeadband, "{small:?}");
        let sigma = small.sigma.unwrap();
        assert!(
            (sigma.x - 0.005).abs() < 1e-12 && (sigma.yaw - 0.005).abs() < 1e-12,
            "{sigma:?}"
        );
        assert_eq!(small.deadband, Some(sigma.scaled(2.0)));
        for (rule, x, yaw) in [
            (Deadband::Garrote, 0.03 * (1.0 - 1.0 / 9.0), 0.03 * (1.0 - 1.0 / 9.0)),
            (Deadband::Soft, 0.02, 0.02),
        ] {
            // The drift about the waist at the decision, so that its yaw
            // moves nothing sideways.
            let w = p.waist_pose(t0);
            let about_waist = w.compose(&Se2::new(-0.03, 0.0, -0.03)).compose(&w.inverse());
            let large = decide(about_waist, CorrectionSettings { deadband: rule, ..s });
            assert_eq!(large.verdict, Verdict::Applied, "{large:?}");
            let (drift, b) = (large.drift.unwrap(), large.bounded.unwrap());
            assert!(
                (drift.x - 0.03).abs() < 1e-3 && drift.y.abs() < 1e-3 && (drift.theta - 0.03).abs() < 1e-9,
                "{drift:?}"
            );
            let want = proposal::shrink(rule, &drift, &large.deadband.unwrap());
            assert!(
                (b.x - want.x).abs() < 1e-9 && (b.y - want.y).abs() < 1e-9 && (b.theta - want.theta).abs() < 1e-9,
                "{rule:?} {b:?} {want:?}"
            );
            assert!(
                (want.x - x).abs() < 1e-3 && (want.theta - yaw).abs() < 1e-9,
                "{rule:?} {want:?}"
            );
        }
        // `deadband = "none"`: the paper's scheme corrects it all.
        let paper = decide(
            Se2::new(-0.008, 0.0, 0.0),
            CorrectionSettings {
                deadband: Deadband::None,
                ..s
            },
        );
        assert_eq!(paper.verdict, Verdict::Applied, "{paper:?}");
        assert_eq!(paper.bounded, paper.raw);
        assert_eq!(paper.deadband, Some(Sigma::default()));
    }

    #[test]
    fn what_the_deadband_leaves_does_not_pile_up_over_corrections() {
        // A drift that grows by 1.5 cm forward every two steps, told of a
        // 5 mm offset: each correction heads for open loop's error less its
        // deadband, so what is left is the deadband of the whole drift (soft:
        // k·σ = 1 cm; garrote: (k·σ)²/drift, which shrinks as the drift
        // grows), not a deadband left by every correction in turn.
        let told = MocapSettings {
            bias_xy: 0.005,
            ..exact_mocap()
        };
        let p0 = plan();
        for (rule, leaves) in [
            (Deadband::Soft, [0.01, 0.01, 0.01]),
            (
                Deadband::Garrote,
                [0.01f64.powi(2) / 0.03, 0.01f64.powi(2) / 0.045, 0.01f64.powi(2) / 0.06],
            ),
        ] {
            let s = CorrectionSettings {
                deadband: rule,
                ..aware()
            };
            let mut lp = CorrectionLoop::new(&p0, Vec::new(), s, told);
            let mut p = p0.clone();
            let mut left = Vec::new();
            for (k, step) in [4usize, 6, 8].into_iter().enumerate() {
                let (t0, t1) = first_ds(&p0, step);
                let drift = Se2::new(-0.015 * (k + 2) as f64, 0.0, 0.0);
                let (np, log) = run(&mut lp, p.clone(), t0 - 0.6, t1, Some(drift));
                p = np;
                let d = log.iter().rev().find(|d| d.raw.is_some()).expect("a decision");
                assert_eq!(d.verdict, Verdict::Applied, "{d:?}");
                let open = d.drift.unwrap().x;
                assert!((open + drift.x).abs() < 1e-9, "{open} {drift:?}");
                left.push(d.raw.unwrap().x - d.bounded.unwrap().x);
            }
            for (l, want) in left.iter().zip(leaves) {
                assert!((l - want).abs() < 1e-9, "{rule:?}: {left:?}");
            }
        }
    }

    #[test]
    fn scad_is_soft_near_the_band_and_whole_far_from_it() {
        // A 1 cm band: 1.5 cm is soft (0.5 cm), 3 cm between (2.7·3 −
        // 3.7)/1.7 = 2.588 cm, 5 cm whole; continuous at 2 and 3.7 cm.
        let band = Sigma {
            x: 0.01,
            y: 0.01,
            yaw: 0.01,
        };
        let at = |v: f64| proposal::shrink(Deadband::Scad, &Se2::new(v, -v, v), &band);
        for (v, want) in [
            (0.008, 0.0),
            (0.015, 0.005),
            (0.02, 0.01),
            (0.025, (2.7 * 0.025 - 0.037) / 1.7),
            (0.03, (2.7 * 0.03 - 0.037) / 1.7),
            (0.037, 0.037),
            (0.05, 0.05),
        ] {
            let got = at(v);
            assert!(
                (got.x - want).abs() < 1e-12 && (got.y + want).abs() < 1e-12 && (got.theta - want).abs() < 1e-12,
                "{v}: {got:?}, want {want}"
            );
        }
        for edge in [0.02, 0.037] {
            let (below, above) = (at(edge - 1e-9), at(edge + 1e-9));
            assert!((below.x - above.x).abs() < 1e-8, "{edge}");
        }
    }

    #[test]
    fn a_correction_whose_drift_falls_within_the_deadband_is_withdrawn() {
        // 3 cm forward is corrected (garrote: 2.67 cm); two steps later the
        // estimate says the uncorrected plan is 4 mm off, within 2σ = 1 cm:
        // the estimate can no longer tell that drift from its own error, so
        // the walk goes back to open loop's footsteps, and once there the
        // next decision within the deadband changes nothing.
        let told = MocapSettings {
            bias_xy: 0.005,
            ..exact_mocap()
        };
        let p0 = plan();
        let mut lp = CorrectionLoop::new(&p0, Vec::new(), aware(), told);
        let mut p = p0.clone();
        let mut verdicts = Vec::new();
        for (step, x) in [(4usize, -0.03), (6, -0.004), (8, -0.004)] {
            let (t0, t1) = first_ds(&p0, step);
            let (np, log) = run(&mut lp, p.clone(), t0 - 0.6, t1, Some(Se2::new(x, 0.0, 0.0)));
            p = np;
            verdicts.push(
                log.iter()
                    .rev()
                    .find(|d| d.raw.is_some())
                    .expect("a decision")
                    .verdict
                    .clone(),
            );
        }
        assert_eq!(
            verdicts,
            [Verdict::Applied, Verdict::Withdrawn, Verdict::WithinDeadband]
        );
        for j in 8..p0.footsteps.len() {
            let (own, open) = (p.footsteps[j].pose, p0.footsteps[j].pose);
            assert!(
                (own.translation() - open.translation()).norm() < 1e-9 && (own.theta - open.theta).abs() < 1e-9,
                "step {j}: {own:?} against open loop's {open:?}"
            );
        }
    }

    #[test]
    fn a_correction_is_bounded_in_the_waist_frame() {
        let p = plan();
        let mut lp = CorrectionLoop::new(&p, Vec::new(), CorrectionSettings::default(), exact_mocap());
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
        let mut lp = CorrectionLoop::new(&p, Vec::new(), CorrectionSettings::default(), exact_mocap());
        let ss = p.phases.iter().find(|ph| ph.kind == PhaseKind::SingleSupport).unwrap();
        let (_, log) = run(&mut lp, p.clone(), ss.t0, ss.t0 + 0.1, Some(Se2::IDENTITY));
        assert_eq!(reasons(&log), ["not-double-support"]);
    }

    #[test]
    fn in_progress_until_two_steps_have_passed() {
        let p = plan();
        let mut lp = CorrectionLoop::new(&p, Vec::new(), CorrectionSettings::default(), exact_mocap());
        let (t0, _) = first_ds(&p, 4);
        let (_, t1) = first_ds(&p, 5);
        let (_, log) = run(&mut lp, p.clone(), t0 - 0.6, t1, Some(Se2::new(0.01, 0.0, 0.0)));
        assert_eq!(
            reasons(&log),
            ["not-double-support", "applied", "in-progress"],
            "{log:?}"
        );
    }

    #[test]
    fn a_double_support_due_at_t_next_is_not_skipped() {
        // With `paper`'s timing (2.5 s of standing, 0.8 s steps) double
        // supports start at 17.6 s and 19.2 s, and 17.6 + 1.6 > 3840 · 0.005
        // in floating point.
        let f = |side, x: f64| Footstep {
            side,
            pose: Se2::new(x, side_y(side), 0.0),
            swing_height: None,
        };
        let mut steps = vec![f(Side::Left, 0.0), f(Side::Right, 0.0)];
        let mut side = Side::Left;
        for k in 1..=24 {
            steps.push(f(side, 0.1 * k as f64));
            side = side.other();
        }
        let gait = GaitParams {
            com_height: 0.8,
            standing_start: 2.5,
            ..GaitParams::default()
        };
        let p = WalkingPlan::new(
            steps,
            gait,
            Vector2::zeros(),
            0.8,
            Vector2::zeros(),
            crate::footstep::test_sole(),
            crate::footstep::test_reach(),
        )
        .unwrap();
        let dt = p.gait.dt;
        assert!(
            3520.0 * dt + 2.0 * p.gait.step_duration > 3840.0 * dt,
            "the case this test is about"
        );
        assert_eq!(p.phase_at(3840.0 * dt).kind, PhaseKind::DoubleSupport);
        let mut lp = CorrectionLoop::new(&p, Vec::new(), CorrectionSettings::default(), exact_mocap());
        lp.gate.set_next(3520.0 * dt + 2.0 * p.gait.step_duration);
        let (_, log) = run(&mut lp, p, 3700.0 * dt, 3850.0 * dt, Some(Se2::new(0.01, 0.0, 0.0)));
        let d = log
            .iter()
            .find(|d| d.t >= 3840.0 * dt - 1e-9)
            .expect("a decision at 19.2 s");
        assert_eq!(d.verdict, Verdict::Applied, "{log:?}");
    }

    #[test]
    fn no_estimate() {
        let p = plan();
        let mut lp = CorrectionLoop::new(&p, Vec::new(), CorrectionSettings::default(), exact_mocap());
        let (t0, t1) = first_ds(&p, 4);
        let (_, log) = run(&mut lp, p.clone(), t0, t1, None);
        assert_eq!(reasons(&log), ["no-estimate"]);
    }

    #[test]
    fn only_stale_estimates_are_no_estimate() {
        // Estimates through the single support before, until 0.3 s before
        // the double support; then a blackout.
        let p = plan();
        let mut lp = CorrectionLoop::new(&p, Vec::new(), CorrectionSettings::default(), exact_mocap());
        let (t0, t1) = first_ds(&p, 4);
        let (p, _) = run(&mut lp, p, t0 - 0.65, t0 - 0.3, Some(Se2::new(0.01, 0.0, 0.0)));
        let (_, log) = run(&mut lp, p, t0 - 0.3 + 0.005, t1, None);
        assert_eq!(reasons(&log).last(), Some(&"no-estimate"), "{log:?}");
        assert!(lp.filter.len() >= 10, "the window still holds old samples");
    }

    #[test]
    fn a_large_error_the_samples_agree_on_is_corrected_one_bound_at_a_time() {
        let p = plan();
        let mut lp = CorrectionLoop::new(
            &p,
            Vec::new(),
            CorrectionSettings {
                validator: Validator::Paper,
                ..Default::default()
            },
            exact_mocap(),
        );
        let (t0, t1) = first_ds(&p, 4);
        // Every estimate 0.4 m behind: a real error, clamped to the 5 cm bound.
        let (new_plan, log) = run(&mut lp, p.clone(), t0 - 0.6, t1, Some(Se2::new(-0.4, 0.0, 0.0)));
        let d = log.iter().find(|d| d.verdict.reason() != "not-double-support").unwrap();
        assert_eq!(d.verdict, Verdict::Applied, "{log:?}");
        assert!((d.raw.unwrap().x - 0.4).abs() < 1e-9 && (d.bounded.unwrap().x - 0.05).abs() < 1e-12);
        assert!((new_plan.footsteps[4].pose.x - p.footsteps[4].pose.x - 0.05).abs() < 1e-9);
    }

    /// Runs the loop over [t0, t1] with estimates of the robot at `before`
    /// drift until `t_jump` and at `after` from then on.
    fn run_jump(
        lp: &mut CorrectionLoop,
        p: &WalkingPlan,
        t0: f64,
        t1: f64,
        t_jump: f64,
        before: Se2,
        after: Se2,
    ) -> Vec<Decision> {
        let dt = p.gait.dt;
        let mut k = (t0 / dt).round() as usize;
        let mut log = Vec::new();
        while k as f64 * dt <= t1 {
            let t = k as f64 * dt;
            let d = if t < t_jump { before } else { after };
            log.extend(lp.tick(t, p, Some((t - dt, d.compose(&p.waist_pose(t - dt))))).1);
            lp.record_own_waist(t, p.waist_pose(t));
            k += 1;
        }
        log
    }

    #[test]
    fn a_real_jump_replaces_the_window_once_enough_samples_agree() {
        let p = plan();
        let (t0, t1) = first_ds(&p, 4);
        let s = CorrectionSettings {
            validator: Validator::Paper,
            ..Default::default()
        };
        // A push moves the robot 0.15 m to the right 0.3 s before the double
        // support: every sample after it is outside the gate of the window.
        let mut lp = CorrectionLoop::new(&p, Vec::new(), s, exact_mocap());
        let log = run_jump(
            &mut lp,
            &p,
            t0 - 0.6,
            t1,
            t0 - 0.3,
            Se2::new(0.0, 0.0, 0.0),
            Se2::new(0.0, -0.15, 0.0),
        );
        let d = log
            .iter()
            .find(|d| d.verdict.reason() == "applied")
            .unwrap_or_else(|| panic!("{log:?}"));
        assert!((d.raw.unwrap().y - 0.15).abs() < 1e-9, "{d:?}");
        assert_eq!(lp.filter.jumps, 1);
        // With min_samples above the samples a 0.3 s run gives, the move is
        // not yet believed and the decision acts on the old window.
        let mut lp = CorrectionLoop::new(
            &p,
            Vec::new(),
            CorrectionSettings { min_samples: 100, ..s },
            exact_mocap(),
        );
        let log = run_jump(
            &mut lp,
            &p,
            t0 - 0.6,
            t1,
            t0 - 0.3,
            Se2::new(0.0, 0.0, 0.0),
            Se2::new(0.0, -0.15, 0.0),
        );
        assert_eq!(lp.filter.jumps, 0, "{log:?}");
    }

    #[test]
    fn the_paper_filter_acts_on_the_newest_estimate_alone() {
        let p = plan();
        let (t0, t1) = first_ds(&p, 4);
        let s = CorrectionSettings {
            filter: FilterKind::Paper,
            validator: Validator::Paper,
            ..Default::default()
        };
        // One estimate, at the double support's first tick: the median
        // filter would need ten.
        let single = |s: CorrectionSettings| {
            let mut lp = CorrectionLoop::new(&p, Vec::new(), s, exact_mocap());
            let dt = p.gait.dt;
            let mut k = ((t0 - 0.6) / dt).round() as usize;
            let mut decided = None;
            while k as f64 * dt <= t1 {
                let t = k as f64 * dt;
                let est = ((t - t0).abs() < 1e-9)
                    .then(|| (t - dt, Se2::new(-0.01, -0.02, 0.0).compose(&p.waist_pose(t - dt))));
                let (_, d) = lp.tick(t, &p, est);
                decided = decided.or(d.filter(|d| d.verdict.reason() != "not-double-support"));
                lp.record_own_waist(t, p.waist_pose(t));
                k += 1;
            }
            decided.expect("a decision")
        };
        assert_eq!(
            single(CorrectionSettings {
                filter: FilterKind::Median,
                ..s
            })
            .verdict,
            Verdict::NoEstimate
        );
        let applied = Some(single(s)).filter(|d| d.verdict == Verdict::Applied);
        let raw = applied.unwrap_or_else(|| panic!("{:?}", single(s))).raw.unwrap();
        assert!((raw.x - 0.01).abs() < 1e-9 && (raw.y - 0.02).abs() < 1e-9, "{raw:?}");
    }

    #[test]
    fn single_aberrant_samples_never_reach_the_decision() {
        let p = plan();
        let mut lp = CorrectionLoop::new(&p, Vec::new(), CorrectionSettings::default(), exact_mocap());
        let (t0, t1) = first_ds(&p, 4);
        let dt = p.gait.dt;
        let drift = Se2::new(0.01, 0.0, 0.0);
        let mut k = ((t0 - 0.6) / dt).round() as usize;
        let mut applied = None;
        while k as f64 * dt <= t1 {
            let t = k as f64 * dt;
            let d = if k.is_multiple_of(10) {
                Se2::new(0.5, 0.5, 0.3)
            } else {
                drift
            };
            let (np, dec) = lp.tick(t, &p, Some((t - dt, d.compose(&p.waist_pose(t - dt)))));
            if np.is_some() {
                applied = dec;
            }
            lp.record_own_waist(t, p.waist_pose(t));
            k += 1;
        }
        let raw = applied.expect("applied").raw.unwrap();
        assert!((raw.x + 0.01).abs() < 1e-9 && raw.y.abs() < 1e-9, "{raw:?}");
        assert!(lp.filter.discarded_outliers > 5);
    }

    fn rejected_check(settings: CorrectionSettings, drift: Se2) -> (&'static str, String) {
        let p = plan();
        let mut lp = CorrectionLoop::new(&p, Vec::new(), settings, exact_mocap());
        let (t0, t1) = first_ds(&p, 4);
        let (_, log) = run(&mut lp, p, t0 - 0.6, t1, Some(drift));
        match &log
            .iter()
            .find(|d| d.verdict.reason() != "not-double-support")
            .unwrap()
            .verdict
        {
            Verdict::Rejected { check, detail } => (check, detail.clone()),
            other => panic!("expected a rejection, got {other:?}"),
        }
    }

    #[test]
    fn rejected_by_the_papers_inward_rule() {
        // Step 4 is a left step; the robot is 2 cm left of the plan, so the
        // correction moves the left foot 2 cm inward (towards the right).
        let s = CorrectionSettings {
            validator: Validator::Paper,
            ..Default::default()
        };
        let (check, detail) = rejected_check(s, Se2::new(0.0, 0.02, 0.0));
        assert_eq!(check, "paper-inward", "{detail}");
        assert_eq!(plan().footsteps[4].side, Side::Left);
    }

    #[test]
    fn rejected_for_reach() {
        let s = CorrectionSettings {
            max_forward: 1.0,
            outlier_gate_distance: 1.0,
            ..Default::default()
        };
        let (check, detail) = rejected_check(s, Se2::new(-0.9, 0.0, 0.0));
        assert_eq!(check, "reach", "{detail}");
    }

    #[test]
    fn the_full_validator_applies_a_fraction_of_a_refused_correction() {
        // 0.3 m forward is out of reach; the paper's scheme refuses it and
        // waits, the full validator applies half or a quarter of it.
        let s = CorrectionSettings {
            max_forward: 1.0,
            outlier_gate_distance: 1.0,
            ..Default::default()
        };
        let (check, detail) = rejected_check(
            CorrectionSettings {
                validator: Validator::Paper,
                ..s
            },
            Se2::new(-0.3, 0.0, 0.0),
        );
        assert_eq!(check, "reach", "{detail}");
        let p = plan();
        let mut lp = CorrectionLoop::new(&p, Vec::new(), s, exact_mocap());
        let (t0, t1) = first_ds(&p, 4);
        let (_, log) = run(&mut lp, p, t0 - 0.6, t1, Some(Se2::new(-0.3, 0.0, 0.0)));
        let d = log
            .iter()
            .find(|d| d.verdict == Verdict::Applied)
            .unwrap_or_else(|| panic!("{log:?}"));
        let (raw, bounded) = (d.raw.unwrap().x, d.bounded.unwrap().x);
        assert!(
            (raw - 0.3).abs() < 1e-9 && [0.15, 0.075].iter().any(|f| (bounded - f).abs() < 1e-9),
            "{d:?}"
        );
    }

    #[test]
    fn rejected_for_sole_clearance() {
        // Hand-made corrected steps: the left foot 0.2 m ahead and 0.14 m left
        // of the right one, within reach, but turned 0.4 rad toe-out so its
        // heel's inner corner lands on the right sole.
        let p = plan();
        let lp = CorrectionLoop::new(&p, Vec::new(), CorrectionSettings::default(), exact_mocap());
        let (t1, _) = first_ds(&p, 4);
        let support = p.footsteps[3].pose;
        let mut poses: Vec<Se2> = p.footsteps[4..].iter().map(|s| s.pose).collect();
        poses[0] = support.compose(&Se2::new(0.2, 0.14, 0.4));
        match validation::validate(&lp.settings, &[], &no_band(), t1, &p, 4, &poses) {
            Err(Verdict::Rejected { check, detail }) => assert_eq!(check, "sole-clearance", "{detail}"),
            other => panic!("expected a rejection, got {other:?}"),
        }
    }

    #[test]
    fn rejected_where_the_corrected_step_lands_on_an_obstacle() {
        // A box 3 cm tall, 2 cm in front of the toe of the last footstep
        // (the sole reaches 0.135 m ahead of the ankle; no swing passes
        // there): the plan clears it, and a correction at step 4 of 5 cm
        // forward, within the paper's bounds, puts that sole over it. The
        // full validator knows the scenario's obstacles; the paper's
        // heuristic does not look.
        let p = plan();
        let (t1, _) = first_ds(&p, 4);
        let step = p.footsteps.last().unwrap().pose;
        let ahead = step.transform_point(Vector2::new(0.135 + 0.02 + 0.01, 0.0));
        let bar = Obstacle {
            name: "box".into(),
            center: [ahead.x, ahead.y],
            size: [0.02, 0.05, 0.03],
            yaw: step.theta,
            step_over: false,
        };
        let same: Vec<Se2> = p.footsteps[4..].iter().map(|s| s.pose).collect();
        let forward: Vec<Se2> = same.iter().map(|s| s.compose(&Se2::new(0.05, 0.0, 0.0))).collect();
        let full = CorrectionSettings::default();
        assert!(
            validation::validate(&full, std::slice::from_ref(&bar), &no_band(), t1, &p, 4, &same).is_ok(),
            "the plan itself clears the box"
        );
        match validation::validate(&full, std::slice::from_ref(&bar), &no_band(), t1, &p, 4, &forward) {
            Err(Verdict::Rejected { check, detail }) => assert_eq!(check, "obstacle", "{detail}"),
            other => panic!("expected a rejection, got {other:?}"),
        }
        let paper = CorrectionSettings {
            validator: Validator::Paper,
            ..full
        };
        assert!(validation::validate(&paper, std::slice::from_ref(&bar), &no_band(), t1, &p, 4, &forward).is_ok());
    }

    /// A 5 cm × 2 cm box 3 cm tall, `gap` outside footstep `k`'s sole,
    /// sideways, where no swing passes.
    fn box_beside(p: &WalkingPlan, k: usize, gap: f64) -> Obstacle {
        let f = &p.footsteps[k];
        let outer = p
            .sole
            .outline()
            .corners(f.side, &Se2::IDENTITY)
            .iter()
            .map(|c| f.side.sign() * c.y)
            .fold(f64::MIN, f64::max);
        let c = f
            .pose
            .transform_point(Vector2::new(0.0, f.side.sign() * (outer + gap + 0.01)));
        Obstacle {
            name: "box".into(),
            center: [c.x, c.y],
            size: [0.05, 0.02, 0.03],
            yaw: f.pose.theta,
            step_over: false,
        }
    }

    /// The correction that knows its uncertainty, with the garrote for its
    /// deadband: a large drift is corrected nearly whole, so the tests'
    /// figures are simple fractions.
    fn aware() -> CorrectionSettings {
        CorrectionSettings {
            deadband: Deadband::Garrote,
            obstacle_band: ObstacleBand::Uncertainty,
            ..CorrectionSettings::default()
        }
    }

    fn no_band() -> validation::Band<'static> {
        validation::Band {
            waist: Se2::IDENTITY,
            sigma: Sigma::default(),
            open_loop: None,
        }
    }

    #[test]
    fn the_next_two_steps_keep_the_fixed_margin_from_obstacles() {
        // A box 5 mm outside step k's sole, where no swing passes: the plan
        // clears it, but not by the 1 cm margin, so with the fixed band a
        // correction is refused while step k is one of the next two, and
        // made once it is not.
        let p = plan();
        let (t1, _) = first_ds(&p, 4);
        let near = |k: usize| box_beside(&p, k, 0.005);
        let same: Vec<Se2> = p.footsteps[4..].iter().map(|s| s.pose).collect();
        let full = CorrectionSettings {
            obstacle_band: ObstacleBand::Fixed,
            ..CorrectionSettings::default()
        };
        let verdict =
            |o: Obstacle, s: &CorrectionSettings| validation::validate(s, &[o], &no_band(), t1, &p, 4, &same).err();
        for k in [4, 5] {
            match verdict(near(k), &full) {
                Some(Verdict::Rejected {
                    check: "obstacle",
                    detail,
                }) => assert!(detail.contains("0.005 m from obstacle"), "{detail}"),
                other => panic!("step {k}: expected a rejection, got {other:?}"),
            }
            assert_eq!(
                verdict(
                    near(k),
                    &CorrectionSettings {
                        obstacle_margin: 0.0,
                        ..full
                    }
                ),
                None
            );
        }
        assert_eq!(verdict(near(6), &full), None, "step 6 lands after the next decision");
    }

    #[test]
    fn a_correction_toward_an_obstacle_keeps_the_uncertainty_band_from_it() {
        // A box 15 mm outside step 4's sole, sideways, and a 1σ of 5 mm at
        // k = 2: the band is 1 cm + 1 cm. A correction 3 mm toward the box
        // leaves 12 mm and is refused; 3 mm away, still inside the band, is
        // made (it comes no nearer than the plan); with the box 25 mm out, 3
        // mm toward it leaves 22 mm, outside the band, and is made.
        let p = plan();
        let (t1, _) = first_ds(&p, 4);
        let f = p.footsteps[4];
        let boxed = |gap: f64| box_beside(&p, 4, gap);
        let moved = |dy: f64| -> Vec<Se2> {
            p.footsteps[4..]
                .iter()
                .map(|s| s.pose.compose(&Se2::new(0.0, f.side.sign() * dy, 0.0)))
                .collect()
        };
        let s = aware();
        let band = validation::Band {
            waist: p.footsteps[3].pose,
            sigma: Sigma {
                x: 0.005,
                y: 0.005,
                yaw: 0.0,
            }
            .scaled(s.sigma_k),
            open_loop: None,
        };
        let verdict = |gap: f64, dy: f64| validation::validate(&s, &[boxed(gap)], &band, t1, &p, 4, &moved(dy)).err();
        match verdict(0.015, 0.003) {
            Some(Verdict::Rejected {
                check: "obstacle",
                detail,
            }) => assert!(
                detail
                    .contains("0.0120 m from obstacle 'box', nearer than the plan's 0.0150 m (in force or open loop)")
                    && detail.contains("inside the 0.0200 m"),
                "{detail}"
            ),
            other => panic!("expected a rejection, got {other:?}"),
        }
        assert_eq!(verdict(0.015, -0.003), None);
        assert_eq!(verdict(0.025, 0.003), None);
        // The yaw's lever arm widens the band with the distance from the
        // waist: 0.05 rad at k = 1 adds 0.05·r.
        let turning = validation::Band {
            sigma: Sigma {
                x: 0.005,
                y: 0.005,
                yaw: 0.05,
            }
            .scaled(s.sigma_k),
            ..band
        };
        let far = validation::validate(&s, &[boxed(0.025)], &turning, t1, &p, 4, &moved(0.003));
        assert!(
            matches!(far, Err(Verdict::Rejected { check: "obstacle", .. })),
            "{far:?}"
        );
    }

    #[test]
    fn obstacles_are_checked_where_the_world_has_them() {
        // The robot is 3 cm behind its own belief. The correction moves its
        // own footsteps 3 cm forward so they land on the plan in the world,
        // and a box 1.5 cm in front of the last toe in the world stays 1.5
        // cm in front of it, outside the 1 cm margin: the correction passes.
        // Checked in the controller's frame without the drift, that toe
        // would be 1.5 cm into the box.
        let p = plan();
        let last = p.footsteps.last().unwrap().pose;
        let ahead = last.transform_point(Vector2::new(0.135 + 0.015 + 0.01, 0.0));
        let bar = Obstacle {
            name: "box".into(),
            center: [ahead.x, ahead.y],
            size: [0.02, 0.05, 0.03],
            yaw: 0.0,
            step_over: false,
        };
        let mut lp = CorrectionLoop::new(&p, vec![bar.clone()], CorrectionSettings::default(), exact_mocap());
        let (t0, t1) = first_ds(&p, 4);
        let drift = Se2::new(-0.03, 0.0, 0.0);
        let (new_plan, log) = run(&mut lp, p.clone(), t0 - 0.6, t1, Some(drift));
        assert!(log.iter().any(|d| d.verdict == Verdict::Applied), "{log:?}");
        let moved = new_plan.footsteps.last().unwrap().pose.x - last.x;
        assert!((moved - 0.03).abs() < 1e-6, "{moved}");
        let own_frame = validation::validate(
            &lp.settings,
            &[bar],
            &no_band(),
            t1,
            &p,
            4,
            &new_plan.footsteps[4..].iter().map(|f| f.pose).collect::<Vec<_>>(),
        );
        assert!(
            matches!(own_frame, Err(Verdict::Rejected { check: "obstacle", .. })),
            "{own_frame:?}"
        );
    }

    #[test]
    fn rejected_for_the_induced_zmp() {
        // The margin the plan keeps on its own over the window of the
        // correction at step 4, and a required margin just below it: with no
        // drift the correction (a replan with the same footsteps) passes,
        // while a plausible one, 3 cm sideways and 0.05 rad, moves the ZMP
        // during the CoM's transition and is refused by the full check only.
        // (No deadband: within it, no drift would not be replanned at all.)
        let p = plan();
        let (t1, _) = first_ds(&p, 4);
        let (a, b) = validation::transition_window(&p, t1, 4);
        let same: Vec<Se2> = p.footsteps[4..].iter().map(|s| s.pose).collect();
        let (own, _) = induced_zmp_margin(&p.with_footsteps_from(4, &same, a, b, ComBlend::Lipm).unwrap(), a, b);
        let s = CorrectionSettings {
            zmp_margin: own - 0.002,
            deadband: Deadband::None,
            ..Default::default()
        };
        let mut lp = CorrectionLoop::new(&p, Vec::new(), s, exact_mocap());
        let (_, log) = run(&mut lp, p.clone(), t1 - 0.6, first_ds(&p, 4).1, Some(Se2::IDENTITY));
        assert!(
            log.iter().any(|d| d.verdict == Verdict::Applied),
            "no drift passes: {log:?}"
        );
        let drift = Se2::new(0.0, -0.03, -0.05);
        let (check, detail) = rejected_check(s, drift);
        assert_eq!(check, "zmp", "{detail}");
        let paper = CorrectionSettings {
            validator: Validator::Paper,
            ..s
        };
        let mut lp = CorrectionLoop::new(&p, Vec::new(), paper, exact_mocap());
        let (_, log) = run(&mut lp, p.clone(), t1 - 0.6, first_ds(&p, 4).1, Some(drift));
        assert!(
            !log.iter()
                .any(|d| matches!(&d.verdict, Verdict::Rejected { check: "zmp", .. })),
            "{log:?}"
        );
    }

    #[test]
    fn com_transition_is_continuous_and_ends_on_the_new_lipm() {
        let p = plan();
        let (t1, _) = first_ds(&p, 4);
        let t2 = t1 + 1.6;
        let delta = Vector2::new(0.03, -0.02);
        let poses: Vec<Se2> = p.footsteps[4..]
            .iter()
            .map(|s| Se2::new(s.pose.x + delta.x, s.pose.y + delta.y, s.pose.theta))
            .collect();
        let q = p.with_footsteps_from(4, &poses, t1, t2, ComBlend::Lipm).unwrap();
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
        // Cart-table check from positions alone (finite differences, not the
        // trajectory's own acceleration): after t2 the CoM's ZMP is the
        // corrected reference, and during the transition it stays inside the
        // corrected support polygons with the full validator's 2 cm.
        let k = 1.0 / (q.gait.omega() * q.gait.omega());
        let c = |t: f64| q.com.eval(t).0;
        let hd = 1e-3;
        let mut t = t2 + 0.01;
        while t < t2 + 1.0 {
            let zmp = c(t) - (c(t + hd) - 2.0 * c(t) + c(t - hd)) / (hd * hd) * k;
            assert!((zmp - q.com.lipm.zmp.eval(t)).norm() < 1e-4, "t = {t}: {zmp:?}");
            t += 0.05;
        }
        assert!(induced_zmp_margin(&q, t1, t2).0 >= 0.02);
    }

    /// Eq. 7 on the paper blend, from positions alone: the offset from the
    /// old CoM starts at zero with zero slope at t1 and reaches the constant
    /// the corrected footsteps need with zero slope at t2, where the CoM
    /// joins the new LIPM without a jump.
    #[test]
    fn the_paper_blend_meets_eq7_on_top_of_the_old_com() {
        let p = plan();
        let (t1, _) = first_ds(&p, 4);
        let t2 = t1 + 1.6;
        let poses: Vec<Se2> = p.footsteps[4..]
            .iter()
            .map(|s| Se2::new(s.pose.x + 0.03, s.pose.y - 0.02, s.pose.theta))
            .collect();
        let q = p.with_footsteps_from(4, &poses, t1, t2, ComBlend::Paper).unwrap();
        let offset = |t: f64| q.com.eval(t).0 - p.com.eval(t).0;
        let h = 1e-5;
        let slope = |t: f64| (offset(t + h) - offset(t - h)) / (2.0 * h);
        assert!(offset(t1).norm() < 1e-12 && slope(t1 + h).norm() < 1e-4);
        let delta = q.com.lipm.eval(t2).0 - p.com.eval(t2).0;
        assert!((offset(t2 - 1e-9) - delta).norm() < 1e-9 && slope(t2 - h).norm() < 1e-4);
        assert!((q.com.eval(t2 - 1e-9).0 - q.com.eval(t2 + 1e-9).0).norm() < 1e-8);
        // The blend's shape is the cubic's, not the LIPM re-solve's.
        let r = p.with_footsteps_from(4, &poses, t1, t2, ComBlend::Lipm).unwrap();
        assert!((r.com.eval(t1 + 0.8).0 - q.com.eval(t1 + 0.8).0).norm() > 1e-3);
    }

    #[test]
    fn the_papers_inward_rule_holds_for_the_right_foot_too() {
        // Step 5 is a right step. The robot 2 cm right of the plan moves the
        // right foot 2 cm left, inward: refused. 2 cm left moves it outward.
        let p = plan();
        assert_eq!(p.footsteps[5].side, Side::Right);
        let s = CorrectionSettings {
            validator: Validator::Paper,
            ..Default::default()
        };
        let (t0, t1) = first_ds(&p, 5);
        for (dy, verdict) in [(-0.02, "rejected-by-validator"), (0.02, "applied")] {
            let mut lp = CorrectionLoop::new(&p, Vec::new(), s, exact_mocap());
            let (_, log) = run(&mut lp, p.clone(), t0 - 0.6, t1, Some(Se2::new(0.0, dy, 0.0)));
            assert_eq!(reasons(&log), ["not-double-support", verdict], "{log:?}");
            if let Verdict::Rejected { check, .. } = &log[1].verdict {
                assert_eq!(*check, "paper-inward");
            }
        }
    }

    #[test]
    fn an_estimate_that_comes_late_in_the_double_support_is_still_acted_on() {
        // No estimate for the first 20 ms of the double support, then one
        // every tick: the gate stays open to its last tick, and the tenth
        // sample decides.
        let p = plan();
        let mut lp = CorrectionLoop::new(&p, Vec::new(), CorrectionSettings::default(), exact_mocap());
        let (t0, t1) = first_ds(&p, 4);
        let (p1, mut log) = run(&mut lp, p.clone(), t0 - 0.6, t0 + 0.02, None);
        let (_, later) = run(&mut lp, p1, t0 + 0.025, t1, Some(Se2::new(0.01, 0.0, 0.0)));
        log.extend(later);
        assert_eq!(reasons(&log), ["not-double-support", "applied"], "{log:?}");
        assert!((log[1].t - (t0 + 0.025 + 9.0 * p.gait.dt)).abs() < 1e-9, "{log:?}");
    }

    #[test]
    fn corrections_come_every_second_double_support_while_the_error_lasts() {
        // 0.12 m behind takes three bounded corrections of up to 0.05 m, at
        // the double supports before steps 2, 4 and 6: the period is two
        // steps from each applied one, not from the walk's start.
        let p = plan();
        let mut lp = CorrectionLoop::new(&p, Vec::new(), CorrectionSettings::default(), exact_mocap());
        let (t0, _) = first_ds(&p, 2);
        let (_, t1) = first_ds(&p, 7);
        let (_, log) = run(&mut lp, p.clone(), t0, t1, Some(Se2::new(-0.12, 0.0, 0.0)));
        let ds: Vec<_> = log
            .iter()
            .filter(|d| d.verdict != Verdict::NotDoubleSupport)
            .map(|d| (d.step, d.verdict.reason()))
            .collect();
        assert_eq!(
            ds,
            [
                (2, "applied"),
                (3, "in-progress"),
                (4, "applied"),
                (5, "in-progress"),
                (6, "applied"),
                (7, "in-progress")
            ],
            "{log:?}"
        );
    }

    #[test]
    fn the_double_support_after_the_last_step_decides_nothing() {
        // The shift to both feet once the last step has landed: no footstep is left to move.
        let p = plan();
        let (t0, t1) = first_ds(&p, p.footsteps.len());
        let mut lp = CorrectionLoop::new(&p, Vec::new(), CorrectionSettings::default(), exact_mocap());
        let (_, log) = run(&mut lp, p.clone(), t0 - 0.3, t1 + 0.3, Some(Se2::new(0.01, 0.0, 0.0)));
        assert_eq!(reasons(&log), ["not-double-support"; 3], "{log:?}");
    }

    #[test]
    fn the_com_transition_spans_the_next_two_steps() {
        let p = plan();
        let ss_end = |s: usize| {
            p.phases
                .iter()
                .find(|ph| ph.kind == PhaseKind::SingleSupport && ph.step == s)
                .unwrap()
                .t1
        };
        let same = |(a0, a1): (f64, f64), (b0, b1): (f64, f64)| (a0 - b0).abs() < 1e-12 && (a1 - b1).abs() < 1e-12;
        let (t, _) = first_ds(&p, 4);
        assert!(same(validation::transition_window(&p, t, 4), (t, ss_end(5))));
        // Before the last step, only it is left; the window is never
        // shorter than a step.
        let n = p.footsteps.len();
        let (t, _) = first_ds(&p, n - 1);
        assert!(same(validation::transition_window(&p, t, n - 1), (t, ss_end(n - 1))));
        let late = ss_end(n - 1);
        assert!(same(
            validation::transition_window(&p, late, n - 1),
            (late, late + p.gait.step_duration)
        ));
    }

    #[test]
    fn a_fraction_of_the_bounded_error_is_taken_on_every_axis() {
        let s = CorrectionSettings::default();
        let x = Se2::new(1.0, 2.0, 0.3);
        // The plan 0.2 m ahead, 0.1 m left and 0.3 rad to the left of the
        // estimate, in the estimate's frame: e = (0.2, 0.1, 0.3), beyond
        // every bound.
        let x_hat = x.compose(&Se2::new(0.2, 0.1, 0.3).inverse());
        let p = proposal::propose(&s, &x_hat, &x, &Se2::IDENTITY, &[], &Sigma::default(), 0.5);
        let e = p.raw;
        assert!(
            (e.x - 0.2).abs() < 1e-12 && (e.y - 0.1).abs() < 1e-12 && (e.theta - 0.3).abs() < 1e-12,
            "{e:?}"
        );
        assert_eq!((p.bounded.x, p.bounded.y, p.bounded.theta), (0.025, 0.02, 0.05));
    }

    #[test]
    fn the_median_window_is_window_steps_step_durations_long() {
        // Two steps of 0.8 s: an estimate every 5 ms tick leaves 320 in the window.
        let p = plan();
        let mut lp = CorrectionLoop::new(&p, Vec::new(), CorrectionSettings::default(), exact_mocap());
        run(&mut lp, p.clone(), 1.0, 4.0, Some(Se2::new(0.01, 0.0, 0.0)));
        let want = (CorrectionSettings::default().window_steps * p.gait.step_duration / p.gait.dt).round() as usize;
        assert_eq!(want, 320);
        assert!(lp.filter.len().abs_diff(want) <= 1, "{} samples", lp.filter.len());
    }

    #[test]
    fn settings_out_of_range_name_their_key() {
        let ok = CorrectionSettings::default();
        assert_eq!(ok.validate(), Ok(()));
        assert_eq!(
            CorrectionSettings {
                zmp_margin: 0.0,
                obstacle_margin: 0.0,
                ..ok
            }
            .validate(),
            Ok(())
        );
        for v in [0.0, -0.01, f64::NAN, f64::INFINITY] {
            for (key, bad) in [
                ("max_forward", CorrectionSettings { max_forward: v, ..ok }),
                ("max_lateral", CorrectionSettings { max_lateral: v, ..ok }),
                ("max_yaw", CorrectionSettings { max_yaw: v, ..ok }),
                ("period_steps", CorrectionSettings { period_steps: v, ..ok }),
                ("window_steps", CorrectionSettings { window_steps: v, ..ok }),
                ("max_age", CorrectionSettings { max_age: v, ..ok }),
                (
                    "outlier_gate_distance",
                    CorrectionSettings {
                        outlier_gate_distance: v,
                        ..ok
                    },
                ),
                (
                    "outlier_gate_yaw",
                    CorrectionSettings {
                        outlier_gate_yaw: v,
                        ..ok
                    },
                ),
            ] {
                let e = bad.validate().unwrap_err();
                assert!(
                    e.starts_with(&format!("controller.correction.{key} = "))
                        && e.ends_with("must be a positive finite number"),
                    "{e}"
                );
            }
        }
        for v in [-0.01, f64::NAN, f64::INFINITY] {
            for (key, bad) in [
                ("zmp_margin", CorrectionSettings { zmp_margin: v, ..ok }),
                (
                    "obstacle_margin",
                    CorrectionSettings {
                        obstacle_margin: v,
                        ..ok
                    },
                ),
            ] {
                let e = bad.validate().unwrap_err();
                assert!(e.starts_with(&format!("controller.correction.{key} = ")), "{e}");
            }
        }
    }
}
