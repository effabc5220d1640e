//! `harness._core.Controller`: the whole control tick (correction, plan
//! sample, state estimate, stabilizer, inverse geometry) in one call, and its
//! typed results `Tick`, `TaskErrors` and `Decision`.

use crate::convert::{model_err, to_vec, Vec1};
use crate::mocap::PyMocapFrame;
use crate::model::PyModel;
use crate::plan::{scenario_err, PyPlan, PyScenario};
use humanoid_core::controller::{Controller, ControllerError, Measurements};
use humanoid_core::correction::{Decision, Verdict};
use humanoid_core::footstep::Side;
use humanoid_core::ik::{IkError, IkSettings, TaskErrors};
use humanoid_core::plan::PhaseKind;
use humanoid_core::se2::Se2;
use humanoid_core::sensors::{FootWrench, ImuReading};
use nalgebra::Vector3;
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

fn controller_err(e: ControllerError) -> PyErr {
    match e {
        ControllerError::Ik(IkError::Model(m)) => model_err(m),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// Where the walk is at a tick.
#[pyclass(name = "Phase", module = "harness._core", eq, eq_int, frozen, hash)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PyPhase {
    #[pyo3(name = "STANDING")]
    Standing,
    #[pyo3(name = "DOUBLE_SUPPORT")]
    DoubleSupport,
    #[pyo3(name = "SINGLE_SUPPORT")]
    SingleSupport,
}

impl From<PhaseKind> for PyPhase {
    fn from(p: PhaseKind) -> Self {
        match p {
            PhaseKind::Standing => PyPhase::Standing,
            PhaseKind::DoubleSupport => PyPhase::DoubleSupport,
            PhaseKind::SingleSupport => PyPhase::SingleSupport,
        }
    }
}

/// A foot: the support foot in single support, a footstep's side.
#[pyclass(name = "Side", module = "harness._core", eq, eq_int, frozen, hash)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PySide {
    #[pyo3(name = "RIGHT")]
    Right,
    #[pyo3(name = "LEFT")]
    Left,
}

impl From<Side> for PySide {
    fn from(s: Side) -> Self {
        match s {
            Side::Right => PySide::Right,
            Side::Left => PySide::Left,
        }
    }
}

/// The achieved residual of each walking task (m, rad).
#[pyclass(name = "TaskErrors", module = "harness._core", frozen, get_all)]
#[derive(Clone)]
pub struct PyTaskErrors {
    pub com: f64,
    pub right_position: f64,
    pub left_position: f64,
    pub right_rotation: f64,
    pub left_rotation: f64,
    pub waist_rotation: f64,
}

impl From<&TaskErrors> for PyTaskErrors {
    fn from(e: &TaskErrors) -> Self {
        PyTaskErrors {
            com: e.com,
            right_position: e.right_position,
            left_position: e.left_position,
            right_rotation: e.right_rotation,
            left_rotation: e.left_rotation,
            waist_rotation: e.waist_rotation,
        }
    }
}

/// What became of a correction at a double support.
#[pyclass(name = "Verdict", module = "harness._core", eq, eq_int, frozen, hash)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PyVerdict {
    #[pyo3(name = "APPLIED")]
    Applied,
    #[pyo3(name = "NOT_DOUBLE_SUPPORT")]
    NotDoubleSupport,
    #[pyo3(name = "IN_PROGRESS")]
    InProgress,
    #[pyo3(name = "NO_ESTIMATE")]
    NoEstimate,
    #[pyo3(name = "WITHIN_DEADBAND")]
    WithinDeadband,
    #[pyo3(name = "WITHDRAWN")]
    Withdrawn,
    #[pyo3(name = "REJECTED_BY_VALIDATOR")]
    RejectedByValidator,
}

impl From<&Verdict> for PyVerdict {
    fn from(v: &Verdict) -> Self {
        match v {
            Verdict::Applied => PyVerdict::Applied,
            Verdict::NotDoubleSupport => PyVerdict::NotDoubleSupport,
            Verdict::InProgress => PyVerdict::InProgress,
            Verdict::NoEstimate => PyVerdict::NoEstimate,
            Verdict::WithinDeadband => PyVerdict::WithinDeadband,
            Verdict::Withdrawn => PyVerdict::Withdrawn,
            Verdict::Rejected { .. } => PyVerdict::RejectedByValidator,
        }
    }
}

/// One correction decision: `raw` and `bounded` are the error e and its
/// bounded e_b in the waist frame (x, y, yaw), or None; `drift` the
/// estimated error of the uncorrected plan, `sigma` the 1σ of the estimate
/// and `deadband` the band of `drift` not corrected on each axis (x, y,
/// yaw), or None; `verdict` what
/// became of it, `reason` its word in corrections.jsonl; `check` and
/// `detail` say why a validator refused it.
#[pyclass(name = "Decision", module = "harness._core", frozen)]
#[derive(Clone)]
pub struct PyDecision {
    #[pyo3(get)]
    pub t: f64,
    #[pyo3(get)]
    pub step: usize,
    #[pyo3(get)]
    pub raw: Option<(f64, f64, f64)>,
    #[pyo3(get)]
    pub bounded: Option<(f64, f64, f64)>,
    #[pyo3(get)]
    pub drift: Option<(f64, f64, f64)>,
    #[pyo3(get)]
    pub sigma: Option<(f64, f64, f64)>,
    #[pyo3(get)]
    pub deadband: Option<(f64, f64, f64)>,
    #[pyo3(get)]
    pub verdict: PyVerdict,
    #[pyo3(get)]
    pub reason: &'static str,
    #[pyo3(get)]
    pub check: Option<&'static str>,
    #[pyo3(get)]
    pub detail: Option<String>,
}

#[pymethods]
impl PyDecision {
    /// As a plain dict, for JSON.
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("t", self.t)?;
        d.set_item("step", self.step)?;
        d.set_item("raw", self.raw)?;
        d.set_item("bounded", self.bounded)?;
        d.set_item("drift", self.drift)?;
        d.set_item("sigma", self.sigma)?;
        d.set_item("deadband", self.deadband)?;
        d.set_item("verdict", self.reason)?;
        d.set_item("check", self.check)?;
        d.set_item("detail", self.detail.clone())?;
        Ok(d)
    }
}

fn se2_tuple(p: &Option<Se2>) -> Option<(f64, f64, f64)> {
    p.map(|p| (p.x, p.y, p.theta))
}

impl From<&Decision> for PyDecision {
    fn from(d: &Decision) -> Self {
        let (check, detail) = match &d.verdict {
            Verdict::Rejected { check, detail } => (Some(*check), Some(detail.clone())),
            _ => (None, None),
        };
        PyDecision {
            t: d.t,
            step: d.step,
            raw: se2_tuple(&d.raw),
            bounded: se2_tuple(&d.bounded),
            drift: se2_tuple(&d.drift),
            sigma: d.sigma.map(|s| (s.x, s.y, s.yaw)),
            deadband: d.deadband.map(|s| (s.x, s.y, s.yaw)),
            verdict: PyVerdict::from(&d.verdict),
            reason: d.verdict.reason(),
            check,
            detail,
        }
    }
}

/// What one control tick returns. `targets`, `velocities`: joint targets in
/// the actuator order the controller was built with. `phase`: a Phase;
/// `support`: the support foot (a Side), None in double support; `step`:
/// the footstep being swung to or next. `com`, `zmp`, `planned_waist`: the
/// plan in force (corrections included, the naive offset not);
/// `naive_offset`: the naive mode's CoM/yaw offset; `foot_dz`: the foot
/// force control's z_R − z_L, m. The stabilizer's: `zmp_desired`,
/// `dcm_ref`, `dcm_est` (None without IMU and encoders),
/// `com_est`, `tilt_est` (the base's roll and pitch), `zmp_measured`
/// (from the ankle sensors; None without them or in the air), `foot_tilts`
/// (right roll, pitch, left roll, pitch, rad), `com_offset`, `foot_shifts`
/// (the shear feedforward's, right x, y, left x, y, m, world axes);
/// `feet_xy`: the planned soles (right x, y, left x, y) its estimate is
/// anchored at.
#[pyclass(name = "Tick", module = "harness._core", frozen, get_all)]
pub struct PyTick {
    pub t: f64,
    pub targets: Py<PyArray1<f64>>,
    pub velocities: Py<PyArray1<f64>>,
    pub status: &'static str,
    pub errors: PyTaskErrors,
    pub active_limits: usize,
    pub qp_solves: usize,
    pub phase: PyPhase,
    pub support: Option<PySide>,
    pub step: usize,
    pub com: (f64, f64, f64),
    pub zmp: (f64, f64),
    pub planned_waist: (f64, f64, f64),
    pub foot_dz: f64,
    pub naive_offset: (f64, f64, f64),
    pub decision: Option<PyDecision>,
    pub zmp_desired: (f64, f64),
    pub dcm_ref: (f64, f64),
    pub dcm_est: Option<(f64, f64)>,
    pub com_est: Option<(f64, f64, f64)>,
    pub tilt_est: Option<(f64, f64)>,
    pub zmp_measured: Option<(f64, f64)>,
    pub foot_tilts: (f64, f64, f64, f64),
    pub com_offset: (f64, f64),
    pub foot_shifts: (f64, f64, f64, f64),
    pub feet_xy: (f64, f64, f64, f64),
}

fn vec3(a: &[f64]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn sized<'a>(what: &str, a: &'a [f64], n: usize) -> PyResult<&'a [f64]> {
    if a.len() == n {
        Ok(a)
    } else {
        Err(PyValueError::new_err(format!(
            "{what} must hold {n} numbers, not {}",
            a.len()
        )))
    }
}

/// A motion-capture estimate: a delivered frame, or (t measured, x, y, yaw).
#[derive(FromPyObject)]
pub enum Estimate<'py> {
    Frame(PyRef<'py, PyMocapFrame>),
    Tuple((f64, f64, f64, f64)),
}

#[pyclass(name = "Controller", module = "harness._core", unsendable)]
pub struct PyController {
    inner: Controller,
}

#[pymethods]
impl PyController {
    /// `posture` (nq): the reference posture, placed on the scenario's start
    /// stance. `actuated`: every joint name once, in the plant's actuator
    /// order; targets come back in that order. `mode`: "open-loop", "naive"
    /// or "corrected", with the scenario's `[controller]` settings. `plan`:
    /// another controller's plan of this scenario (`Controller.plan()`),
    /// whose dynamics filter is then not run again.
    #[new]
    #[pyo3(signature = (model, scenario, posture, actuated, mode = "open-loop", plan = None))]
    fn new(
        model: &PyModel,
        scenario: &PyScenario,
        posture: Vec1<'_>,
        actuated: Vec<String>,
        mode: &str,
        plan: Option<PyRef<'_, PyPlan>>,
    ) -> PyResult<Self> {
        let own = scenario.plan()?.inner.as_ref().clone();
        let plan = match plan {
            None => own,
            Some(p) if p.inner.footsteps == own.footsteps && p.inner.gait == own.gait => p.inner.as_ref().clone(),
            Some(_) => {
                return Err(PyValueError::new_err(
                    "plan: not this scenario's plan (its footsteps or gait differ)",
                ))
            }
        };
        let ik = IkSettings {
            dt: plan.gait.dt,
            ..IkSettings::default()
        };
        let mode = scenario.inner.mode(mode).map_err(scenario_err)?;
        let settings = scenario.inner.controller;
        let inner = Controller::new(
            (*model.inner).clone(),
            plan,
            &scenario.inner.obstacles,
            &to_vec(&posture),
            &scenario.stance,
            &actuated,
            ik,
            &settings,
            mode,
        )
        .map_err(controller_err)?;
        Ok(PyController { inner })
    }

    #[getter]
    fn mode(&self) -> &'static str {
        self.inner.mode().name()
    }

    /// Runs the inverse geometry over the whole plan as planned; raises
    /// ValueError, with the first unreachable tick, if it cannot be tracked.
    fn check_reachable(&self) -> PyResult<()> {
        self.inner.check_reachable().map_err(controller_err)
    }

    /// Every correction decision so far.
    fn decisions(&self) -> Vec<PyDecision> {
        self.inner.decisions().iter().map(PyDecision::from).collect()
    }

    /// The plan as it stands now (a copy).
    fn plan(&self) -> PyPlan {
        PyPlan {
            inner: Arc::new(self.inner.plan().clone()),
        }
    }

    /// The control period, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.plan().gait.dt
    }
    /// The LIPM's ω = √(g / z_c) of the plan, 1/s.
    #[getter]
    fn omega(&self) -> f64 {
        self.inner.plan().gait.omega()
    }
    /// The estimator's minimum normal force of a support, N: below it in
    /// both feet, the plan's support anchors the estimate.
    #[getter]
    fn min_contact_force(&self) -> f64 {
        self.inner.estimator_settings().min_contact_force
    }
    #[getter]
    fn n_ticks(&self) -> usize {
        self.inner.plan().n_ticks()
    }
    #[getter]
    fn tick_index(&self) -> usize {
        self.inner.tick_index()
    }
    #[getter]
    fn finished(&self) -> bool {
        self.inner.finished()
    }

    /// The controller's own configuration q (nq).
    fn configuration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.configuration())
    }

    /// Joint angles of the controller's configuration in actuator order.
    fn joint_targets<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.in_actuator_order(&self.inner.configuration()[7..]))
    }

    /// One control tick: the correction's decision (corrected mode), the
    /// plan sampled at the tick, the naive offset (naive mode), the state
    /// estimate and the stabilizer, then inverse geometry from the
    /// controller's own configuration. `foot_wrenches` (12): the ankle force/torque sensors,
    /// right force, right moment, left force, left moment, N and N·m, in
    /// each sensor's frame; `imu` (6): gyro (rad/s) and accelerometer
    /// (m/s²) in the IMU frame; `encoders`: joint angles in actuator order;
    /// each None for a robot without that sensor. `waist_estimate`: the
    /// latest motion-capture estimate (t measured, x, y, yaw), or None.
    #[pyo3(signature = (foot_wrenches = None, imu = None, encoders = None, waist_estimate = None))]
    fn tick(
        &mut self,
        py: Python<'_>,
        foot_wrenches: Option<Vec1<'_>>,
        imu: Option<Vec1<'_>>,
        encoders: Option<Vec1<'_>>,
        waist_estimate: Option<Estimate<'_>>,
    ) -> PyResult<PyTick> {
        let waist_estimate = waist_estimate.map(|e| match e {
            Estimate::Frame(f) => (f.t, f.x, f.y, f.yaw),
            Estimate::Tuple(t) => t,
        });
        let w = foot_wrenches.map(|a| to_vec(&a));
        let wrenches = match &w {
            Some(a) => {
                let a = sized("foot_wrenches", a, 12)?;
                Some([
                    FootWrench {
                        force: vec3(&a[0..3]),
                        moment: vec3(&a[3..6]),
                    },
                    FootWrench {
                        force: vec3(&a[6..9]),
                        moment: vec3(&a[9..12]),
                    },
                ])
            }
            None => None,
        };
        let imu = match imu.map(|a| to_vec(&a)) {
            Some(a) => {
                let a = sized("imu", &a, 6)?;
                Some(ImuReading {
                    gyro: vec3(&a[0..3]),
                    accel: vec3(&a[3..6]),
                })
            }
            None => None,
        };
        let enc = encoders.map(|a| to_vec(&a));
        let measured = Measurements {
            foot_wrenches: wrenches,
            imu,
            encoders: enc.as_deref(),
            waist_estimate: waist_estimate.map(|(t, x, y, yaw)| (t, Se2 { x, y, theta: yaw })),
        };
        let out = self.inner.tick(&measured).map_err(controller_err)?;
        let r = &out.reference;
        let w = out.planned_waist;
        let st = out.stabilizer;
        Ok(PyTick {
            t: r.t,
            targets: PyArray1::from_vec(py, out.targets).unbind(),
            velocities: PyArray1::from_vec(py, out.velocities).unbind(),
            status: out.ik.status.name(),
            errors: PyTaskErrors::from(&out.ik.errors),
            active_limits: out.ik.active_limits.len(),
            qp_solves: out.ik.qp_solves,
            phase: r.phase.into(),
            support: r.support.map(PySide::from),
            step: r.step,
            com: (r.com.x, r.com.y, r.com.z),
            zmp: (r.zmp.x, r.zmp.y),
            planned_waist: (w.x, w.y, w.theta),
            foot_dz: out.foot_height_offset,
            naive_offset: (out.naive_offset[0], out.naive_offset[1], out.naive_offset[2]),
            decision: out.decision.as_ref().map(PyDecision::from),
            zmp_desired: (st.zmp_desired.x, st.zmp_desired.y),
            dcm_ref: (st.dcm_reference.x, st.dcm_reference.y),
            dcm_est: out.estimate.map(|e| (e.dcm.x, e.dcm.y)),
            com_est: out.estimate.map(|e| (e.com.x, e.com.y, e.com.z)),
            tilt_est: out.estimate.map(|e| (e.base_tilt.x, e.base_tilt.y)),
            zmp_measured: out.measured_zmp.map(|z| (z.x, z.y)),
            foot_tilts: (
                st.foot_tilts[0].x,
                st.foot_tilts[0].y,
                st.foot_tilts[1].x,
                st.foot_tilts[1].y,
            ),
            com_offset: (st.com_offset.x, st.com_offset.y),
            foot_shifts: (
                st.foot_shifts[0].x,
                st.foot_shifts[0].y,
                st.foot_shifts[1].x,
                st.foot_shifts[1].y,
            ),
            feet_xy: (
                r.feet[0].pose.translation.x,
                r.feet[0].pose.translation.y,
                r.feet[1].pose.translation.x,
                r.feet[1].pose.translation.y,
            ),
        })
    }
}

/// Whether the mode named `mode` reads the scenario setting `key` (dotted).
#[pyfunction]
pub fn mode_reads(mode: &str, key: &str) -> PyResult<bool> {
    humanoid_core::controller::Mode::reads(mode, key).map_err(pyo3::exceptions::PyValueError::new_err)
}
