//! One control tick of inverse geometry: iterate weighted least-squares
//! steps under joint bounds until the tasks converge or the cap is hit.
//!
//! Decision variables are the floating base and the 12 leg joints: the
//! walking tasks (two soles, CoM, waist orientation) are 18 equations in
//! exactly these 18 unknowns. Chest, head and arms follow their posture
//! reference directly, rate-limited, and enter the CoM through forward
//! kinematics. When the unconstrained minimiser of an iteration respects
//! every bound it *is* the QP's solution, so Clarabel is called only when a
//! bound could bind.

use super::limits::{LimitKind, TickBounds};
use super::qp::BoxQp;
use super::task::{ComTask, FrameTask, OrientationTask, Task, TaskTerm};
use crate::footstep::Side;
use crate::kinematics::{integrate, Kinematics};
use crate::model::{RobotModel, BASE_NV};
use crate::se3::Se3;
use nalgebra::{DMatrix, DVector, Rotation3, Vector3};
use thiserror::Error;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSettings {
    pub dt: f64,
    /// Distance kept from each position limit, rad.
    pub position_margin: f64,
    /// Gauss-Newton iterations per tick at most.
    pub max_iterations: usize,
    /// Converged when every position error is below this (m) ...
    pub tolerance_m: f64,
    /// ... and every rotation error below this (rad).
    pub tolerance_rad: f64,
    /// Levenberg-Marquardt damping: λ = damping + damping_error·‖e‖².
    pub damping: f64,
    pub damping_error: f64,
    pub weight_support_foot: f64,
    pub weight_swing_foot: f64,
    pub weight_com: f64,
    pub weight_waist: f64,
    /// Solve with Clarabel every iteration, even when no bound binds (for benchmarks).
    pub always_qp: bool,
}

impl Default for IkSettings {
    fn default() -> Self {
        IkSettings {
            dt: 0.005,
            position_margin: 0.01,
            max_iterations: 6,
            tolerance_m: 1e-6,
            tolerance_rad: 1e-5,
            damping: 1e-9,
            damping_error: 1e-3,
            weight_support_foot: 1e4,
            weight_swing_foot: 1e2,
            weight_com: 1e3,
            weight_waist: 10.0,
            always_qp: false,
        }
    }
}

/// What the walking plan asks of one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkTargets {
    pub com: Vector3<f64>,
    /// Sole frames, by [`Side::index`].
    pub feet: [Se3; 2],
    pub waist_yaw: f64,
    /// The foot that carries the robot; `None` in double support.
    pub support: Option<Side>,
}

impl IkTargets {
    /// The plan's reference as it stands.
    pub fn of(r: &crate::plan::TickReference) -> Self {
        IkTargets { com: r.com, feet: [r.feet[0].pose, r.feet[1].pose], waist_yaw: r.waist_yaw, support: r.support }
    }
}

/// The achieved residual of each walking task.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TaskErrors {
    /// m
    pub com: f64,
    pub right_position: f64,
    pub left_position: f64,
    /// rad
    pub right_rotation: f64,
    pub left_rotation: f64,
    pub waist_rotation: f64,
}

impl TaskErrors {
    pub fn within(&self, tol_m: f64, tol_rad: f64) -> bool {
        [self.com, self.right_position, self.left_position].iter().all(|&e| e <= tol_m)
            && [self.right_rotation, self.left_rotation, self.waist_rotation].iter().all(|&e| e <= tol_rad)
    }

    pub fn worst_foot_position(&self) -> f64 {
        self.right_position.max(self.left_position)
    }
}

/// The four walking tasks of one tick.
struct WalkingTasks {
    right: FrameTask,
    left: FrameTask,
    com: ComTask,
    waist: OrientationTask,
}

struct WalkingTerms {
    right: TaskTerm,
    left: TaskTerm,
    com: TaskTerm,
    waist: TaskTerm,
}

impl WalkingTasks {
    fn terms(&self, model: &RobotModel, kin: &Kinematics) -> WalkingTerms {
        WalkingTerms { right: self.right.term(model, kin), left: self.left.term(model, kin), com: self.com.term(model, kin), waist: self.waist.term(model, kin) }
    }
}

impl WalkingTerms {
    fn all(&self) -> [&TaskTerm; 4] {
        [&self.right, &self.left, &self.com, &self.waist]
    }

    fn errors(&self) -> TaskErrors {
        TaskErrors {
            com: self.com.position_error(),
            right_position: self.right.position_error(),
            left_position: self.left.position_error(),
            right_rotation: self.right.rotation_error(),
            left_rotation: self.left.rotation_error(),
            waist_rotation: self.waist.rotation_error(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IkStatus {
    Solved,
    SolvedLimitsActive,
    /// The tasks are not met within tolerance: the best effort is returned.
    Unreachable,
    /// Clarabel failed: the previous targets are held.
    SolverFailed,
}

impl IkStatus {
    pub fn name(self) -> &'static str {
        match self {
            IkStatus::Solved => "solved",
            IkStatus::SolvedLimitsActive => "solved-limits-active",
            IkStatus::Unreachable => "unreachable",
            IkStatus::SolverFailed => "solver-failed",
        }
    }
}

#[derive(Clone, Debug)]
pub struct IkResult {
    pub status: IkStatus,
    /// The next internal configuration (nq).
    pub q: Vec<f64>,
    /// The 30 joint targets and their velocities.
    pub joint_targets: Vec<f64>,
    pub joint_velocities: Vec<f64>,
    pub errors: TaskErrors,
    /// (joint index, which limit) for every joint sitting on a bound.
    pub active_limits: Vec<(usize, LimitKind)>,
    pub iterations: usize,
    pub qp_solves: usize,
    pub detail: String,
}

#[derive(Debug, Error, Clone, PartialEq)]
pub enum IkError {
    #[error(transparent)]
    Model(#[from] crate::error::ModelError),
    #[error("IK target {what} is not finite")]
    NonFiniteTarget { what: &'static str },
}

pub struct InverseGeometry {
    model: RobotModel,
    pub settings: IkSettings,
    posture: Vec<f64>,
    vars: Vec<usize>,
    leg_joints: Vec<usize>,
    upper_joints: Vec<usize>,
    soles: [usize; 2],
    qp: BoxQp,
}

impl InverseGeometry {
    /// `posture` is a full configuration whose joint angles are the upper
    /// body's reference (half-sitting).
    pub fn new(model: RobotModel, posture: &[f64], settings: IkSettings) -> Result<Self, IkError> {
        let posture = model.checked_q("posture", posture)?.into_owned();
        let soles = [model.body("RLEG_SOLE")?, model.body("LLEG_SOLE")?];
        let leg_joints: Vec<usize> = (0..model.njoints()).filter(|&j| model.joints[j].name.contains("LEG_JOINT")).collect();
        let upper_joints: Vec<usize> = (0..model.njoints()).filter(|j| !leg_joints.contains(j)).collect();
        let mut vars: Vec<usize> = (0..BASE_NV).collect();
        vars.extend(leg_joints.iter().map(|j| BASE_NV + j));
        let bounded: Vec<usize> = (BASE_NV..vars.len()).collect();
        let qp = BoxQp::new(vars.len(), bounded);
        Ok(InverseGeometry { model, settings, posture, vars, leg_joints, upper_joints, soles, qp })
    }

    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The upper body's reference posture (nq).
    pub fn posture(&self) -> &[f64] {
        &self.posture
    }

    fn tasks(&self, t: &IkTargets) -> WalkingTasks {
        let s = &self.settings;
        let w = |side: Side| match t.support {
            None => s.weight_support_foot,
            Some(sup) if sup == side => s.weight_support_foot,
            _ => s.weight_swing_foot,
        };
        WalkingTasks {
            right: FrameTask { body: self.soles[0], target: t.feet[0], weight: w(Side::Right) },
            left: FrameTask { body: self.soles[1], target: t.feet[1], weight: w(Side::Left) },
            com: ComTask { target: t.com, weight: s.weight_com },
            waist: OrientationTask { body: 0, target: Rotation3::from_axis_angle(&Vector3::z_axis(), t.waist_yaw), weight: s.weight_waist },
        }
    }

    fn converged(&self, err: &TaskErrors) -> bool {
        err.within(self.settings.tolerance_m, self.settings.tolerance_rad)
    }

    fn check_targets(t: &IkTargets) -> Result<(), IkError> {
        if !t.com.iter().all(|x| x.is_finite()) {
            return Err(IkError::NonFiniteTarget { what: "CoM" });
        }
        for (k, f) in t.feet.iter().enumerate() {
            if !f.is_finite() {
                return Err(IkError::NonFiniteTarget { what: if k == 0 { "right sole pose" } else { "left sole pose" } });
            }
        }
        if !t.waist_yaw.is_finite() {
            return Err(IkError::NonFiniteTarget { what: "waist yaw" });
        }
        Ok(())
    }

    /// One control tick from the controller's configuration `q_prev` (nq).
    pub fn solve(&mut self, q_prev: &[f64], targets: &IkTargets) -> Result<IkResult, IkError> {
        let q_prev = self.model.checked_q("current configuration", q_prev)?.into_owned();
        Self::check_targets(targets)?;
        let s = self.settings;
        let nj = self.model.njoints();
        let bounds = TickBounds::new(&self.model, &q_prev[7..], s.dt, s.position_margin);
        let mut q = q_prev.clone();
        for &j in &self.upper_joints {
            q[7 + j] = bounds.clamp(j, self.posture[7 + j]);
        }
        let tasks = self.tasks(targets);
        let terms = |q: &[f64]| tasks.terms(&self.model, &Kinematics::compute_unchecked(&self.model, q));
        let nvar = self.vars.len();
        let (mut iterations, mut qp_solves) = (0, 0);
        let mut current = terms(&q);
        let mut failure: Option<String> = None;
        while iterations < s.max_iterations && !self.converged(&current.errors()) {
            iterations += 1;
            let mut h = DMatrix::zeros(nvar, nvar);
            let mut g = DVector::zeros(nvar);
            let mut err2 = 0.0;
            for t in current.all() {
                let j = t.jacobian.select_columns(&self.vars);
                h += t.weight * j.transpose() * &j;
                g -= t.weight * j.transpose() * &t.error;
                err2 += t.weight * t.error.norm_squared();
            }
            let lambda = s.damping + s.damping_error * err2;
            for i in 0..nvar {
                h[(i, i)] += lambda;
            }
            let lo: Vec<f64> = self.leg_joints.iter().map(|&j| bounds.lower[j] - q[7 + j]).collect();
            let hi: Vec<f64> = self.leg_joints.iter().map(|&j| bounds.upper[j] - q[7 + j]).collect();
            let within = |dx: &DVector<f64>| (0..lo.len()).all(|k| dx[6 + k] >= lo[k] && dx[6 + k] <= hi[k]);
            let free = if s.always_qp { None } else { h.clone().cholesky().map(|c| c.solve(&(-&g))).filter(|dx| within(dx)) };
            let dx = match free {
                Some(dx) => dx,
                None => {
                    qp_solves += 1;
                    match self.qp.solve(&h, &g, &lo, &hi) {
                        Ok(dx) => dx,
                        Err(e) => {
                            failure = Some(format!("{e:?}"));
                            break;
                        }
                    }
                }
            };
            let mut v = vec![0.0; self.model.nv()];
            for (k, &var) in self.vars.iter().enumerate() {
                v[var] = dx[k];
            }
            q = integrate(&self.model, &q, &v, 1.0);
            // Interior-point solutions sit within ~1e-9 of a bound: clamp so
            // the targets never leave the admissible range.
            for &j in &self.leg_joints {
                q[7 + j] = bounds.clamp(j, q[7 + j]);
            }
            current = terms(&q);
        }
        if let Some(detail) = failure {
            let joints = q_prev[7..].to_vec();
            let errors = terms(&q_prev).errors();
            return Ok(IkResult { status: IkStatus::SolverFailed, q: q_prev, joint_targets: joints, joint_velocities: vec![0.0; nj], errors, active_limits: Vec::new(), iterations, qp_solves, detail });
        }
        let errors = current.errors();
        let mut active = Vec::new();
        for j in 0..nj {
            let x = q[7 + j];
            // Interior-point iterates stop short of a binding bound by ~1e-7.
            if x <= bounds.lower[j] + ACTIVE_TOLERANCE {
                active.push((j, bounds.lower_kind[j]));
            } else if x >= bounds.upper[j] - ACTIVE_TOLERANCE {
                active.push((j, bounds.upper_kind[j]));
            }
        }
        let status = if !self.converged(&errors) && !within_tracking(&errors) {
            IkStatus::Unreachable
        } else if active.is_empty() {
            IkStatus::Solved
        } else {
            IkStatus::SolvedLimitsActive
        };
        let joint_targets = q[7..].to_vec();
        let joint_velocities = (0..nj).map(|j| (q[7 + j] - q_prev[7 + j]) / s.dt).collect();
        Ok(IkResult { status, q, joint_targets, joint_velocities, errors, active_limits: active, iterations, qp_solves, detail: String::new() })
    }
}

const ACTIVE_TOLERANCE: f64 = 1e-6;

/// A tick that stops at the iteration cap slightly above the convergence
/// tolerance still tracks: the unreachable verdict is for real misses.
fn within_tracking(e: &TaskErrors) -> bool {
    e.within(1e-5, 1e-4)
}
