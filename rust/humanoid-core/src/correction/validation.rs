//! Validation of a proposed correction (paper §IV-D): is the new step
//! feasible? `paper` is the paper's heuristic; `full` replans and checks
//! reach, sole clearance, obstacles and the ZMP the reshaped CoM induces.

use super::uncertainty::Sigma;
use super::{CorrectionSettings, ObstacleBand, Verdict};
use crate::footstep::{Side, StepError};
use crate::obstacle::{check_clearance, gaps, Obstacle};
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

crate::keyword::keyword!(Validator { Paper => "paper", Full => "full" });

impl Validator {
    /// The fractions of the bounded error tried in turn at one decision. An
    /// error beyond the bounds on every axis at once asks for a step the
    /// reach or ZMP checks refuse, at every double support while the error
    /// grows; the full validator then tries half and a quarter of it. The
    /// paper's scheme waits for the next double support.
    pub fn fractions(self) -> &'static [f64] {
        match self {
            Validator::Paper => &[1.0],
            Validator::Full => &[1.0, 0.5, 0.25],
        }
    }
}

/// The CoM transition runs from now to the end of the step after next:
/// "applied during the next two steps" (paper §IV-C).
pub fn transition_window(plan: &WalkingPlan, t: f64, step: usize) -> (f64, f64) {
    let end_of = |s: usize| {
        plan.phases
            .iter()
            .find(|ph| ph.kind == PhaseKind::SingleSupport && ph.step == s)
            .map(|ph| ph.t1)
    };
    let t2 = end_of(step + 1).or_else(|| end_of(step)).unwrap_or(plan.duration);
    (t, t2.max(t + plan.gait.step_duration))
}

/// Where the estimate's error puts the obstacles, for the `uncertainty`
/// band: the own waist now, k·σ of the estimate, and the original plan
/// (what open loop walks), if any.
#[derive(Clone, Copy, Debug)]
pub struct Band<'a> {
    pub waist: Se2,
    pub sigma: Sigma,
    pub open_loop: Option<&'a WalkingPlan>,
}

/// The corrected plan, or the verdict that refuses it.
pub fn validate(
    s: &CorrectionSettings,
    obstacles: &[Obstacle],
    band: &Band,
    t: f64,
    plan: &WalkingPlan,
    step: usize,
    poses: &[Se2],
) -> Result<WalkingPlan, Verdict> {
    if s.validator == Validator::Paper {
        // The next flying foot may only move away from the other foot.
        let f = &plan.footsteps[step];
        let rel = f.pose.relative(&poses[0]);
        let ok = match f.side {
            Side::Left => rel.y >= 0.0,
            Side::Right => rel.y <= 0.0,
        };
        if !ok {
            return Err(Verdict::Rejected {
                check: "paper-inward",
                detail: format!("the {} foot would move {:.4} m inward", f.side.name(), rel.y.abs()),
            });
        }
    }
    let (t1, t2) = transition_window(plan, t, step);
    let new_plan = plan
        .with_footsteps_from(step, poses, t1, t2, s.com_blend)
        .map_err(|e| match e {
            PlanError::Step(s) => Verdict::Rejected {
                check: step_check(&s),
                detail: s.to_string(),
            },
            other => Verdict::Rejected {
                check: "plan",
                detail: other.to_string(),
            },
        })?;
    if s.validator == Validator::Full {
        // The next two steps land before the next correction can undo this
        // one: they keep the localization's uncertainty from the obstacles.
        let guarded = match s.obstacle_band {
            ObstacleBand::Fixed => step..step + 2,
            ObstacleBand::Uncertainty => step..step, // checked against the band below
        };
        check_clearance(&new_plan, obstacles, step, guarded, s.obstacle_margin).map_err(|e| Verdict::Rejected {
            check: "obstacle",
            detail: e.to_string(),
        })?;
        if s.obstacle_band == ObstacleBand::Uncertainty {
            within_band(s, obstacles, band, plan, &new_plan, step)?;
        }
        let (worst, at) = induced_zmp_margin(&new_plan, t1, t2);
        if worst < s.zmp_margin {
            return Err(Verdict::Rejected {
                check: "zmp",
                detail: format!(
                    "induced ZMP {:.4} m from the support polygon's edge at t = {at:.3} s (need {:.3})",
                    worst, s.zmp_margin
                ),
            });
        }
    }
    Ok(new_plan)
}

/// The next two corrected steps and their swings keep `obstacle_margin` +
/// k·σ from every obstacle (σ where the step is, seen from the waist), or
/// come no nearer to it than in the plan in force or in the original plan:
/// a correction that does not approach an obstacle beyond where the walk
/// already goes, or where open loop would go, cannot make the walk worse
/// near it, whatever the estimate's error, since all three plans see the
/// obstacle through the same estimate. The next two land before the next
/// decision; the steps after them are checked when they are next. (Every
/// step at once refused every correction of `paper-late`'s turn, whose
/// rotation moves the late bar's steps by millimetres, and open loop then
/// met the bar.)
fn within_band(
    s: &CorrectionSettings,
    obstacles: &[Obstacle],
    band: &Band,
    plan: &WalkingPlan,
    new_plan: &WalkingPlan,
    step: usize,
) -> Result<(), Verdict> {
    let steps = step..(step + 2).min(new_plan.footsteps.len());
    let mut before = gaps(plan, obstacles, steps.clone());
    if let Some(open) = band.open_loop {
        for (b, o) in before.iter_mut().zip(gaps(open, obstacles, steps.clone())) {
            b.gap = b.gap.min(o.gap);
        }
    }
    for (b, a) in before.iter().zip(gaps(new_plan, obstacles, steps)) {
        let f = &new_plan.footsteps[a.step];
        let r = band.waist.relative(&f.pose).translation().norm();
        let need = s.obstacle_margin + band.sigma.at_distance(r);
        if a.gap < need && a.gap < b.gap - 1e-9 {
            return Err(Verdict::Rejected {
                check: "obstacle",
                detail: format!(
                    "footstep {} ({} foot) would come {:.4} m from obstacle '{}', nearer than the plan's {:.4} m (in force or open loop) and inside the {:.4} m the estimate's uncertainty needs (margin {:.3} + k·σ {:.4} at {:.2} m from the waist)",
                    a.step,
                    f.side.name(),
                    a.gap,
                    obstacles[a.obstacle].name,
                    b.gap,
                    need,
                    s.obstacle_margin,
                    need - s.obstacle_margin,
                    r
                ),
            });
        }
    }
    Ok(())
}

fn step_check(e: &StepError) -> &'static str {
    match e {
        StepError::OutOfReach { .. } | StepError::TooClose { .. } | StepError::Crossed { .. } => "reach",
        StepError::Overlap { .. } => "sole-clearance",
        _ => "footstep",
    }
}

/// The worst margin, over [t1, t2], of the ZMP the corrected CoM implies,
/// c − (z_c/g)·c̈ = z_ref + δz with δz = Δ − (z_c/g)·Δ̈ (Eq. 4), to the
/// support polygon of the corrected plan. Returns (margin, time).
pub fn induced_zmp_margin(plan: &WalkingPlan, t1: f64, t2: f64) -> (f64, f64) {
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
                corners.extend(plan.sole.corners(side, &Se2::from_se3(&r.feet[side.index()].pose)));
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
