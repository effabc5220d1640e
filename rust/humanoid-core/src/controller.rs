//! The per-tick controller: the walking plan sampled at the tick, turned into
//! joint targets by inverse geometry from the controller's own configuration.
//!
//! Like the real HRP-2's, the controller never sees the true robot state: it
//! integrates its own configuration `q` from its own inverse geometry, and the
//! joint servos (the plant's PD actuators) close the loop on the encoders.
//! Its outside measurements are explicit sensors: the ankle force sensors'
//! normal forces (for the foot force control) and, in closed loop, the
//! motion-capture waist estimate.

use crate::correction::{CorrectionLoop, CorrectionSettings, Decision};
use crate::ik::{IkError, IkResult, IkSettings, IkTargets, InverseGeometry};
use crate::model::RobotModel;
use crate::plan::{TickReference, WalkingPlan};
use crate::posture::StanceGeometry;
use crate::se2::Se2;
use crate::stabilizer::{FootForceControl, FootForceSettings};
use thiserror::Error;

/// What the robot's sensors report at one tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measurements {
    /// Normal force on each sole, [right, left], N; `None` with no sensors.
    pub foot_normal_forces: Option<[f64; 2]>,
    /// The latest motion-capture estimate of the waist: (time it was
    /// measured, pose in the world); `None` when there is none.
    pub waist_estimate: Option<(f64, Se2)>,
}

/// How the controller uses motion capture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    /// Ignores it: the plan is executed as planned.
    OpenLoop,
    /// The mobile-robot scheme of the paper's Fig. 2: the CoM and waist yaw
    /// targets get gain·(planned − estimated), low-pass filtered with
    /// `time_constant`; the footsteps stay as planned.
    Naive { gain: f64, time_constant: f64 },
    /// The paper's scheme (§IV): bounded SE(2) corrections of the footsteps.
    Corrected(CorrectionSettings),
}

impl Mode {
    pub fn name(&self) -> &'static str {
        match self {
            Mode::OpenLoop => "open-loop",
            Mode::Naive { .. } => "naive",
            Mode::Corrected(_) => "corrected",
        }
    }
}

#[derive(Debug, Error, Clone, PartialEq)]
pub enum ControllerError {
    #[error(transparent)]
    Ik(#[from] IkError),
    #[error("the plan's control period {plan} s differs from the inverse geometry's {ik} s")]
    PeriodMismatch { plan: f64, ik: f64 },
    #[error("actuated joint '{0}' is not a joint of the model")]
    UnknownJoint(String),
    #[error("measured {what} is not finite")]
    NonFiniteMeasurement { what: &'static str },
}

/// One tick's output.
#[derive(Clone, Debug)]
pub struct TickOutput {
    pub reference: TickReference,
    /// The planned waist SE(2) pose at this tick (of the current, possibly corrected, plan).
    pub planned_waist: Se2,
    pub ik: IkResult,
    /// Joint targets and velocities in the caller's actuator order.
    pub targets: Vec<f64>,
    pub velocities: Vec<f64>,
    /// The foot force control's sole height offset z_R − z_L, m.
    pub foot_height_offset: f64,
    /// The correction decision logged at this tick, if any.
    pub decision: Option<Decision>,
    /// The naive mode's current CoM/yaw offset (x, y, yaw).
    pub naive_offset: [f64; 3],
}

pub struct Controller {
    plan: WalkingPlan,
    ik: InverseGeometry,
    q: Vec<f64>,
    tick: usize,
    /// actuator k drives model joint `order[k]`.
    order: Vec<usize>,
    foot_force: FootForceControl,
    mode: Mode,
    correction: Option<CorrectionLoop>,
    naive: [f64; 3],
}

impl Controller {
    /// Starts in `posture` placed on the plan's initial stance. `actuated`
    /// names the joints in the order the plant takes its targets.
    #[allow(clippy::too_many_arguments)]
    pub fn new(model: RobotModel, plan: WalkingPlan, posture: &[f64], stance: &StanceGeometry, actuated: &[String], ik: IkSettings, foot_force: FootForceSettings, mode: Mode) -> Result<Self, ControllerError> {
        if (plan.gait.dt - ik.dt).abs() > 1e-12 {
            return Err(ControllerError::PeriodMismatch { plan: plan.gait.dt, ik: ik.dt });
        }
        let order = actuated.iter().map(|n| model.joint(n).map_err(|_| ControllerError::UnknownJoint(n.clone()))).collect::<Result<Vec<_>, _>>()?;
        let ik = InverseGeometry::new(model, posture, ik)?;
        let q = stance.place(posture, &plan.start_stance());
        let correction = match mode {
            Mode::Corrected(s) => Some(CorrectionLoop::new(plan.clone(), s)),
            _ => None,
        };
        Ok(Controller { plan, ik, q, tick: 0, order, foot_force: FootForceControl::new(foot_force), mode, correction, naive: [0.0; 3] })
    }

    pub fn plan(&self) -> &WalkingPlan {
        &self.plan
    }

    pub fn mode(&self) -> &Mode {
        &self.mode
    }

    /// Every correction decision so far (corrected mode; empty otherwise).
    pub fn decisions(&self) -> &[Decision] {
        self.correction.as_ref().map_or(&[], |c| &c.log)
    }

    pub fn model(&self) -> &RobotModel {
        self.ik.model()
    }

    /// The controller's own configuration (what it believes the robot is doing).
    pub fn configuration(&self) -> &[f64] {
        &self.q
    }

    pub fn tick_index(&self) -> usize {
        self.tick
    }

    pub fn time(&self) -> f64 {
        self.tick as f64 * self.plan.gait.dt
    }

    /// Past the plan's end the controller holds the final stance.
    pub fn finished(&self) -> bool {
        self.tick >= self.plan.n_ticks()
    }

    /// Joint angles of `q` in actuator order.
    pub fn in_actuator_order(&self, joints: &[f64]) -> Vec<f64> {
        self.order.iter().map(|&j| joints[j]).collect()
    }

    /// Advances one control period: the reference at the current tick, the
    /// foot force control from the measured forces, then inverse geometry
    /// from the controller's configuration.
    pub fn tick(&mut self, measured: &Measurements) -> Result<TickOutput, ControllerError> {
        if let Some(f) = measured.foot_normal_forces {
            if !f.iter().all(|x| x.is_finite()) {
                return Err(ControllerError::NonFiniteMeasurement { what: "foot normal force" });
            }
        }
        if let Some((tm, x)) = measured.waist_estimate {
            if !(tm.is_finite() && x.is_finite()) {
                return Err(ControllerError::NonFiniteMeasurement { what: "waist estimate" });
            }
        }
        let t = self.time().min(self.plan.duration);
        let mut decision = None;
        if let Some(corr) = self.correction.as_mut() {
            let (new_plan, d) = corr.tick(t, &self.plan, measured.waist_estimate);
            if let Some(p) = new_plan {
                self.plan = p;
            }
            decision = d;
        }
        let mut reference = self.plan.sample(t);
        if let Mode::Naive { gain, time_constant } = self.mode {
            if let Some((tm, x_hat)) = measured.waist_estimate {
                let x = self.plan.waist_pose(tm);
                let target = [gain * (x.x - x_hat.x), gain * (x.y - x_hat.y), gain * crate::se2::wrap_angle(x.theta - x_hat.theta)];
                let a = (self.plan.gait.dt / time_constant).min(1.0);
                for (u, g) in self.naive.iter_mut().zip(target) {
                    *u += a * (g - *u);
                }
            }
            reference.com.x += self.naive[0];
            reference.com.y += self.naive[1];
            reference.waist_yaw += self.naive[2];
        }
        let dz = self.foot_force.update(&reference, measured.foot_normal_forces, self.plan.gait.dt);
        let mut feet = [reference.feet[0].pose, reference.feet[1].pose];
        feet[0].translation.z += dz / 2.0;
        feet[1].translation.z -= dz / 2.0;
        let targets = IkTargets {
            com: reference.com,
            feet,
            waist_yaw: reference.waist_yaw,
            support: reference.support,
        };
        let ik = self.ik.solve(&self.q, &targets)?;
        self.q.clone_from(&ik.q);
        if let Some(corr) = self.correction.as_mut() {
            corr.record_own_waist(t, Se2::from_se3(&RobotModel::base_pose(&self.q)));
        }
        self.tick += 1;
        let targets = self.in_actuator_order(&ik.joint_targets);
        let velocities = self.in_actuator_order(&ik.joint_velocities);
        Ok(TickOutput { planned_waist: self.plan.waist_of(&reference), reference, ik, targets, velocities, foot_height_offset: dz, decision, naive_offset: self.naive })
    }
}
