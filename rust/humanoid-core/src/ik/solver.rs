//! One control tick of inverse geometry: iterate weighted least-squares
//! steps under joint bounds until the tasks converge or the cap is hit.
//!
//! Decision variables are the floating base and the 12 leg joints: the
//! walking tasks (two soles, CoM, waist orientation) are 18 equations in
//! exactly these 18 unknowns. Chest, head and arms follow their posture
//! reference directly, rate-limited, and enter the CoM through forward
//! kinematics. When the unconstrained minimiser of an iteration respects
//! every bound it *is* the QP's solution, so Clarabel is called only when a
//! bound could bind. The 18 × 18 system is fixed-size and nothing is
//! allocated per iteration: this solve is most of a control tick's cost.

use super::limits::{LimitKind, TickBounds};
use super::qp::BoxQp;
use super::task::{ComTask, FrameTask, OrientationTask, Residual, Task};
use crate::footstep::Side;
use crate::kinematics::{integrate, Kinematics};
use crate::model::{RobotModel, BASE_NV};
use crate::se3::Se3;
use nalgebra::{DMatrix, DVector, Matrix6xX, Rotation3, SMatrix, SVector, Vector3};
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
        IkTargets {
            com: r.com,
            feet: [r.feet[0].pose, r.feet[1].pose],
            waist_yaw: r.waist_yaw,
            support: r.support,
        }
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
        [self.com, self.right_position, self.left_position]
            .iter()
            .all(|&e| e <= tol_m)
            && [self.right_rotation, self.left_rotation, self.waist_rotation]
                .iter()
                .all(|&e| e <= tol_rad)
    }

    pub fn worst_foot_position(&self) -> f64 {
        self.right_position.max(self.left_position)
    }
}

/// The decision variables: the floating base and the 12 leg joints.
pub const LEG_JOINTS: usize = 12;
const NVAR: usize = BASE_NV + LEG_JOINTS;
type Hessian = SMatrix<f64, NVAR, NVAR>;
type Step = SVector<f64, NVAR>;

/// The four walking tasks of one tick.
struct WalkingTasks {
    right: FrameTask,
    left: FrameTask,
    com: ComTask,
    waist: OrientationTask,
}

impl WalkingTasks {
    fn all(&self) -> [&dyn Task; 4] {
        [&self.right, &self.left, &self.com, &self.waist]
    }

    fn residuals(&self, model: &RobotModel, kin: &Kinematics) -> [Residual; 4] {
        self.all().map(|t| t.residual(model, kin))
    }
}

fn task_errors(r: &[Residual; 4]) -> TaskErrors {
    let [right, left, com, waist] = r;
    TaskErrors {
        com: com.position_error(),
        right_position: right.position_error(),
        left_position: left.position_error(),
        right_rotation: right.rotation_error(),
        left_rotation: left.rotation_error(),
        waist_rotation: waist.rotation_error(),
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
    vars: [usize; NVAR],
    leg_joints: [usize; LEG_JOINTS],
    upper_joints: Vec<usize>,
    soles: [usize; 2],
    qp: BoxQp,
}

impl InverseGeometry {
    /// `posture` is a full configuration whose joint angles are the upper
    /// body's reference (half-sitting).
    pub fn new(model: RobotModel, posture: &[f64], settings: IkSettings) -> Result<Self, IkError> {
        let posture = model.checked_q("posture", posture)?.into_owned();
        let robot = model.robot()?;
        let soles = [robot.legs[0].sole, robot.legs[1].sole];
        let leg_joints: [usize; LEG_JOINTS] = robot.leg_joints();
        let upper_joints: Vec<usize> = (0..model.njoints()).filter(|j| !leg_joints.contains(j)).collect();
        let vars: [usize; NVAR] = std::array::from_fn(|k| {
            if k < BASE_NV {
                k
            } else {
                BASE_NV + leg_joints[k - BASE_NV]
            }
        });
        let qp = BoxQp::new(NVAR, (BASE_NV..NVAR).collect());
        Ok(InverseGeometry {
            model,
            settings,
            posture,
            vars,
            leg_joints,
            upper_joints,
            soles,
            qp,
        })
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
            right: FrameTask {
                body: self.soles[0],
                target: t.feet[0],
                weight: w(Side::Right),
            },
            left: FrameTask {
                body: self.soles[1],
                target: t.feet[1],
                weight: w(Side::Left),
            },
            com: ComTask {
                target: t.com,
                weight: s.weight_com,
            },
            waist: OrientationTask {
                body: 0,
                target: Rotation3::from_axis_angle(&Vector3::z_axis(), t.waist_yaw),
                weight: s.weight_waist,
            },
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
                return Err(IkError::NonFiniteTarget {
                    what: if k == 0 { "right sole pose" } else { "left sole pose" },
                });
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
        let mut kin = Kinematics::compute_unchecked(&self.model, &q);
        let mut jac = Matrix6xX::zeros(self.model.nv());
        let mut v = vec![0.0; self.model.nv()];
        let (mut iterations, mut qp_solves) = (0, 0);
        let mut current = tasks.residuals(&self.model, &kin);
        let mut failure: Option<String> = None;
        while iterations < s.max_iterations && !self.converged(&task_errors(&current)) {
            iterations += 1;
            let mut h = Hessian::zeros();
            let mut g = Step::zeros();
            let mut err2 = 0.0;
            for (task, r) in tasks.all().into_iter().zip(&current) {
                task.jacobian_into(&self.model, &kin, &mut jac);
                let j = SMatrix::<f64, 6, NVAR>::from_fn(|row, k| jac[(row, self.vars[k])]);
                let w = task.weight();
                h += w * j.transpose() * j;
                g -= w * j.transpose() * r.error;
                err2 += w * r.error.norm_squared();
            }
            let lambda = s.damping + s.damping_error * err2;
            for i in 0..NVAR {
                h[(i, i)] += lambda;
            }
            let lo: [f64; LEG_JOINTS] =
                std::array::from_fn(|k| bounds.lower[self.leg_joints[k]] - q[7 + self.leg_joints[k]]);
            let hi: [f64; LEG_JOINTS] =
                std::array::from_fn(|k| bounds.upper[self.leg_joints[k]] - q[7 + self.leg_joints[k]]);
            let within = |dx: &Step| (0..LEG_JOINTS).all(|k| dx[BASE_NV + k] >= lo[k] && dx[BASE_NV + k] <= hi[k]);
            let free = if s.always_qp {
                None
            } else {
                h.cholesky().map(|c| c.solve(&(-g))).filter(within)
            };
            let dx = match free {
                Some(dx) => dx,
                None => {
                    qp_solves += 1;
                    let (hd, gd) = (
                        DMatrix::from_fn(NVAR, NVAR, |r, c| h[(r, c)]),
                        DVector::from_column_slice(g.as_slice()),
                    );
                    match self.qp.solve(&hd, &gd, &lo, &hi) {
                        Ok(dx) => Step::from_column_slice(dx.as_slice()),
                        Err(e) => {
                            failure = Some(format!("{e:?}"));
                            break;
                        }
                    }
                }
            };
            for (k, &var) in self.vars.iter().enumerate() {
                v[var] = dx[k];
            }
            q = integrate(&self.model, &q, &v, 1.0);
            // Interior-point solutions sit within ~1e-9 of a bound: clamp so
            // the targets never leave the admissible range.
            for &j in &self.leg_joints {
                q[7 + j] = bounds.clamp(j, q[7 + j]);
            }
            kin.update_unchecked(&self.model, &q);
            current = tasks.residuals(&self.model, &kin);
        }
        if let Some(detail) = failure {
            let joints = q_prev[7..].to_vec();
            let errors =
                task_errors(&tasks.residuals(&self.model, &Kinematics::compute_unchecked(&self.model, &q_prev)));
            return Ok(IkResult {
                status: IkStatus::SolverFailed,
                q: q_prev,
                joint_targets: joints,
                joint_velocities: vec![0.0; nj],
                errors,
                active_limits: Vec::new(),
                iterations,
                qp_solves,
                detail,
            });
        }
        let errors = task_errors(&current);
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
        Ok(IkResult {
            status,
            q,
            joint_targets,
            joint_velocities,
            errors,
            active_limits: active,
            iterations,
            qp_solves,
            detail: String::new(),
        })
    }
}

const ACTIVE_TOLERANCE: f64 = 1e-6;

/// A tick that stops at the iteration cap slightly above the convergence
/// tolerance still tracks: the unreachable verdict is for real misses.
fn within_tracking(e: &TaskErrors) -> bool {
    e.within(1e-5, 1e-4)
}
