//! The reference walk: footsteps → ZMP polyline → LIPM CoM, swing feet,
//! waist yaw and support phases, sampled at every control tick.

use crate::dynamics_filter::ComCorrection;
use crate::footstep::{validate_sequence, Footstep, ReachLimits, Side, SoleShape, StepError};
use crate::gait::{GaitError, GaitParams};
use crate::lipm::{ComBlend, ComTrajectory, ComTransition, LipmSolution, ZmpPolyline};
use crate::se2::{wrap_angle, Se2};
use crate::swing::{FootState, SwingTrajectory};
use nalgebra::{Vector2, Vector3};
use std::sync::Arc;
use thiserror::Error;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhaseKind {
    /// Both feet down, ZMP still (start and end of the walk).
    Standing,
    /// Both feet down, ZMP moving to the next support foot.
    DoubleSupport,
    SingleSupport,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phase {
    pub kind: PhaseKind,
    pub t0: f64,
    pub t1: f64,
    /// Index of the footstep being swung to (single support) or about to be
    /// (double support); 0 while standing at the start, n at the end.
    pub step: usize,
    /// Footstep index each foot stands on, or leaves from, by [`Side::index`].
    pub feet: [usize; 2],
}

impl Phase {
    pub fn support(&self, footsteps: &[Footstep]) -> Option<Side> {
        match self.kind {
            PhaseKind::SingleSupport => Some(footsteps[self.step].side.other()),
            _ => None,
        }
    }
}

#[derive(Debug, Error, Clone, PartialEq)]
pub enum PlanError {
    #[error(transparent)]
    Step(#[from] StepError),
    #[error(transparent)]
    Gait(#[from] GaitError),
    #[error("{what} is not finite")]
    NonFinite { what: &'static str },
    #[error("the CoM height changes from {from:.4} m to {to:.4} m, which needs standing_start > 0")]
    HeightChangeNeedsStanding { from: f64, to: f64 },
    #[error("gait.zmp_offset = [{x}, {y}] puts the planned ZMP off the sole (x from {xmin} to {xmax} m, y toward the other foot from {ymin} to {ymax} m)")]
    ZmpOffOfSole {
        x: f64,
        y: f64,
        xmin: f64,
        xmax: f64,
        ymin: f64,
        ymax: f64,
    },
    #[error("the walk lasts {duration:.1} s; a plan may last at most {max} s")]
    TooLong { duration: f64, max: f64 },
}

/// The longest plan, s: half an hour of walking, 360 000 ticks.
pub const MAX_DURATION: f64 = 1800.0;

/// Everything a control tick needs from the plan at one instant.
#[derive(Clone, Copy, Debug)]
pub struct TickReference {
    pub t: f64,
    pub phase: PhaseKind,
    pub support: Option<Side>,
    pub step: usize,
    pub zmp: Vector2<f64>,
    pub com: Vector3<f64>,
    pub com_velocity: Vector3<f64>,
    pub com_acceleration: Vector3<f64>,
    /// By [`Side::index`]: right, left.
    pub feet: [FootState; 2],
    pub waist_yaw: f64,
    /// In double support: how far through it the walk is, and the support
    /// foot of the single support before and after it (none next to
    /// standing). None in the other phases.
    pub transfer: Option<Transfer>,
}

/// A double support between two phases, as the force split needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transfer {
    /// From 0 at its start to 1 at its end.
    pub progress: f64,
    pub from: Option<Side>,
    pub to: Option<Side>,
}

#[derive(Clone, Debug)]
pub struct WalkingPlan {
    pub gait: GaitParams,
    pub footsteps: Vec<Footstep>,
    pub phases: Vec<Phase>,
    pub com: ComTrajectory,
    /// CoM minus waist origin, in the waist frame (from half-sitting): how the
    /// planned waist pose follows from the planned CoM.
    pub waist_to_com: Vector2<f64>,
    pub duration: f64,
    /// The robot's sole, for the footstep checks and support polygons.
    pub sole: SoleShape,
    /// How far its steps may go.
    pub reach: ReachLimits,
    /// The dynamics filter's move of the CoM off the pendulum's, which
    /// [`WalkingPlan::sample`] adds; None until the controller filters the
    /// plan. Corrections keep it: it is a function of time, and a corrected
    /// step moves the footsteps by centimetres, not the sway it answers.
    pub com_correction: Option<Arc<ComCorrection>>,
}

impl WalkingPlan {
    /// `footsteps[0]`, `[1]` are where the feet start; `initial_com` is the
    /// CoM's ground projection at t = 0.
    /// `start_height` is the CoM height of the posture at t = 0.
    pub fn new(
        footsteps: Vec<Footstep>,
        gait: GaitParams,
        initial_com: Vector2<f64>,
        start_height: f64,
        waist_to_com: Vector2<f64>,
        sole: SoleShape,
        reach: ReachLimits,
    ) -> Result<Self, PlanError> {
        gait.validate()?;
        if !(initial_com.iter().chain(waist_to_com.iter()).all(|x| x.is_finite())) || !start_height.is_finite() {
            return Err(PlanError::NonFinite {
                what: "initial CoM or waist-to-CoM offset",
            });
        }
        validate_sequence(&footsteps, &reach, &sole)?;
        let [ox, oy] = gait.zmp_offset;
        if !(-sole.rear < ox && ox < sole.front && -sole.outer < oy && oy < sole.inner) {
            return Err(PlanError::ZmpOffOfSole {
                x: ox,
                y: oy,
                xmin: -sole.rear,
                xmax: sole.front,
                ymin: -sole.outer,
                ymax: sole.inner,
            });
        }
        let n = footsteps.len();
        let zf = |f: &Footstep| {
            let off = Vector2::new(gait.zmp_offset[0], -f.side.sign() * gait.zmp_offset[1]);
            f.pose.transform_point(off)
        };
        let mut times = vec![0.0];
        let mut points = vec![initial_com];
        let mut phases = Vec::new();
        let mut feet = [0usize; 2];
        feet[footsteps[0].side.index()] = 0;
        feet[footsteps[1].side.index()] = 1;
        let mut t = 0.0;
        let mut push = |kind, dur: f64, step, feet: [usize; 2], zmp_end: Vector2<f64>, t: &mut f64| {
            phases.push(Phase {
                kind,
                t0: *t,
                t1: *t + dur,
                step,
                feet,
            });
            *t += dur;
            times.push(*t);
            points.push(zmp_end);
        };
        push(PhaseKind::Standing, gait.standing_start, 0, feet, initial_com, &mut t);
        push(
            PhaseKind::DoubleSupport,
            gait.shift_duration,
            2,
            feet,
            zf(&footsteps[1]),
            &mut t,
        );
        for i in 2..n {
            if i > 2 {
                push(
                    PhaseKind::DoubleSupport,
                    gait.double_support(),
                    i,
                    feet,
                    zf(&footsteps[i - 1]),
                    &mut t,
                );
            }
            push(
                PhaseKind::SingleSupport,
                gait.single_support(),
                i,
                feet,
                zf(&footsteps[i - 1]),
                &mut t,
            );
            feet[footsteps[i].side.index()] = i;
        }
        let mid = (zf(&footsteps[n - 1]) + zf(&footsteps[n - 2])) / 2.0;
        push(PhaseKind::DoubleSupport, gait.shift_duration, n, feet, mid, &mut t);
        push(PhaseKind::Standing, gait.standing_end, n, feet, mid, &mut t);
        if t > MAX_DURATION {
            return Err(PlanError::TooLong {
                duration: t,
                max: MAX_DURATION,
            });
        }
        // Zero-length standing phases would give repeated knots.
        let keep: Vec<usize> = (0..times.len())
            .filter(|&k| k == 0 || times[k] > times[k - 1] + 1e-12)
            .collect();
        let zmp = ZmpPolyline {
            times: keep.iter().map(|&k| times[k]).collect(),
            points: keep.iter().map(|&k| points[k]).collect(),
        };
        phases.retain(|p| p.t1 > p.t0 + 1e-12);
        let lipm = LipmSolution::solve(zmp, gait.omega(), initial_com);
        let settle_time = if (start_height - gait.com_height).abs() > 1e-9 {
            0.75 * gait.standing_start
        } else {
            0.0
        };
        if settle_time == 0.0 && (start_height - gait.com_height).abs() > 1e-9 {
            return Err(PlanError::HeightChangeNeedsStanding {
                from: start_height,
                to: gait.com_height,
            });
        }
        let com = ComTrajectory {
            lipm,
            transition: None,
            height: gait.com_height,
            start_height,
            settle_time,
        };
        Ok(WalkingPlan {
            gait,
            footsteps,
            phases,
            com,
            waist_to_com,
            duration: t,
            sole,
            reach,
            com_correction: None,
        })
    }

    /// The stance frame at t = 0: midway between the two initial feet.
    pub fn start_stance(&self) -> Se2 {
        let (a, b) = (self.footsteps[0].pose, self.footsteps[1].pose);
        Se2::new(
            (a.x + b.x) / 2.0,
            (a.y + b.y) / 2.0,
            a.theta + wrap_angle(b.theta - a.theta) / 2.0,
        )
    }

    pub fn n_ticks(&self) -> usize {
        (self.duration / self.gait.dt + 1e-9).floor() as usize + 1
    }

    pub fn phase_index(&self, t: f64) -> usize {
        self.phases.partition_point(|p| p.t1 <= t).min(self.phases.len() - 1)
    }

    pub fn phase_at(&self, t: f64) -> &Phase {
        &self.phases[self.phase_index(t)]
    }

    pub fn swing_of(&self, phase: &Phase) -> SwingTrajectory {
        let target = &self.footsteps[phase.step];
        let from = &self.footsteps[phase.feet[target.side.index()]];
        let (height, lift) = match target.swing_height {
            Some(h) => (h, self.gait.step_over_lift_fraction()),
            None => (self.gait.swing_height, self.gait.lift_fraction()),
        };
        SwingTrajectory {
            t0: phase.t0,
            t1: phase.t1,
            from: from.pose,
            to: target.pose,
            height,
            lift_fraction: lift,
        }
    }

    pub fn foot_state(&self, side: Side, t: f64) -> FootState {
        let phase = self.phase_at(t);
        if phase.kind == PhaseKind::SingleSupport && self.footsteps[phase.step].side == side {
            return self.swing_of(phase).eval(t);
        }
        FootState::resting(&self.footsteps[phase.feet[side.index()]].pose)
    }

    /// The planned waist SE(2) pose: yaw between the feet, origin placed so
    /// the CoM sits where the plan wants it.
    pub fn waist_pose(&self, t: f64) -> Se2 {
        self.waist_of(&self.sample(t))
    }

    /// [`WalkingPlan::waist_pose`] from an already sampled tick.
    pub fn waist_of(&self, r: &TickReference) -> Se2 {
        let off = Se2::new(0.0, 0.0, r.waist_yaw).rotate(self.waist_to_com);
        Se2::new(r.com.x - off.x, r.com.y - off.y, r.waist_yaw)
    }

    pub fn sample(&self, t: f64) -> TickReference {
        let i = self.phase_index(t);
        let phase = self.phases[i];
        let support_of = |j: Option<usize>| {
            j.and_then(|j| self.phases.get(j))
                .and_then(|p| p.support(&self.footsteps))
        };
        let transfer = (phase.kind == PhaseKind::DoubleSupport).then(|| Transfer {
            progress: if phase.t1 > phase.t0 {
                ((t - phase.t0) / (phase.t1 - phase.t0)).clamp(0.0, 1.0)
            } else {
                1.0
            },
            from: support_of(i.checked_sub(1)),
            to: support_of(Some(i + 1)),
        });
        let (mut c, mut cd, mut cdd) = self.com.eval(t);
        if let Some(f) = &self.com_correction {
            let (d, dd, ddd) = f.eval(t);
            (c, cd, cdd) = (c + d, cd + dd, cdd + ddd);
        }
        let (z, zd, zdd) = self.com.height_at(t);
        let feet = [self.foot_state(Side::Right, t), self.foot_state(Side::Left, t)];
        TickReference {
            t,
            phase: phase.kind,
            support: phase.support(&self.footsteps),
            step: phase.step,
            zmp: self.com.lipm.zmp.eval(t),
            com: Vector3::new(c.x, c.y, z),
            com_velocity: Vector3::new(cd.x, cd.y, zd),
            com_acceleration: Vector3::new(cdd.x, cdd.y, zdd),
            feet,
            waist_yaw: mean_yaw(&feet),
            transfer,
        }
    }

    /// The same walk with `footsteps[from..]` moved to `poses`: the ZMP and
    /// LIPM are solved again for the new footsteps (same timing), and the
    /// CoM passes from this plan's trajectory to the new one over [t1, t2]
    /// (see [`ComTrajectory`]). Fails, naming the step, if a new footstep is
    /// out of reach or its sole would overlap the other.
    pub fn with_footsteps_from(
        &self,
        from: usize,
        poses: &[Se2],
        t1: f64,
        t2: f64,
        blend: ComBlend,
    ) -> Result<WalkingPlan, PlanError> {
        let mut steps = self.footsteps.clone();
        for (s, p) in steps[from..].iter_mut().zip(poses) {
            s.pose = *p;
        }
        let mut plan = WalkingPlan::new(
            steps,
            self.gait,
            self.com.lipm.zmp.points[0],
            self.com.start_height,
            self.waist_to_com,
            self.sole,
            self.reach,
        )?;
        plan.com_correction.clone_from(&self.com_correction);
        let mut previous = self.com.clone();
        // A finished transition is never evaluated again: drop it so chains of
        // corrections do not nest.
        if previous.transition.as_ref().is_some_and(|tr| t1 >= tr.t2) {
            previous.transition = None;
        }
        let offset = plan.com.lipm.eval(t2).0 - previous.eval(t2).0;
        plan.com.transition = Some(Box::new(ComTransition {
            t1,
            t2,
            previous,
            blend,
            offset,
        }));
        Ok(plan)
    }
}

/// The yaw halfway between the two feet's, taken the short way round.
fn mean_yaw(feet: &[FootState; 2]) -> f64 {
    let yr = Se2::from_se3(&feet[0].pose).theta;
    let yl = Se2::from_se3(&feet[1].pose).theta;
    wrap_angle(yr + wrap_angle(yl - yr) / 2.0)
}
