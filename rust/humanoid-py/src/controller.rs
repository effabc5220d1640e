//! `harness._core.Controller`: the whole control tick (plan + inverse
//! geometry) in one call.

use crate::convert::{model_err, to_vec, Vec1};
use crate::model::PyModel;
use crate::plan::{scenario_err, PyPlan, PyScenario};
use humanoid_core::controller::{Controller, ControllerError, Measurements, Mode};
use humanoid_core::correction::{CorrectionSettings, Decision, Validator, Verdict};
use humanoid_core::se2::Se2;
use humanoid_core::stabilizer::FootForceSettings;
use humanoid_core::ik::{IkError, IkSettings};
use humanoid_core::plan::PhaseKind;
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};
use std::sync::Arc;

fn controller_err(e: ControllerError) -> PyErr {
    match e {
        ControllerError::Ik(IkError::Model(m)) => model_err(m),
        other => PyValueError::new_err(other.to_string()),
    }
}

pub fn phase_code(p: PhaseKind) -> i64 {
    match p {
        PhaseKind::Standing => 0,
        PhaseKind::DoubleSupport => 1,
        PhaseKind::SingleSupport => 2,
    }
}

#[pyclass(name = "Controller", module = "harness._core", unsendable)]
pub struct PyController {
    inner: Controller,
}

#[pymethods]
impl PyController {
    /// `posture` (nq): the reference posture, placed on the scenario's start
    /// stance. `actuated`: joint names in the plant's actuator order; targets
    /// come back in that order.
    /// `mode`: "open-loop", "naive" or "corrected". `settings` (optional
    /// dict) overrides the mode's defaults: naive_gain (0.5), naive_time_constant
    /// (0.5 s); max_forward (0.05 m), max_lateral (0.04 m), max_yaw (0.1 rad),
    /// outlier_distance (0.25 m), outlier_yaw (0.35 rad), period_steps (2),
    /// zmp_margin (0.02 m), window_steps (2), sample_gate_distance (0.1 m),
    /// sample_gate_yaw (0.1 rad), validator ("full" or "paper").
    #[new]
    #[pyo3(signature = (model, scenario, posture, actuated, mode = "open-loop", settings = None))]
    fn new(model: &PyModel, scenario: &PyScenario, posture: Vec1<'_>, actuated: Vec<String>, mode: &str, settings: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let plan = scenario.inner.plan(&scenario.stance).map_err(scenario_err)?;
        let ik = IkSettings { dt: plan.gait.dt, ..IkSettings::default() };
        let mode = parse_mode(mode, settings)?;
        let inner = Controller::new((*model.inner).clone(), plan, &to_vec(&posture), &scenario.stance, &actuated, ik, FootForceSettings::default(), mode).map_err(controller_err)?;
        Ok(PyController { inner })
    }

    #[getter]
    fn mode(&self) -> &'static str {
        self.inner.mode().name()
    }

    /// Every correction decision so far, as dicts (see `tick`).
    fn decisions<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner.decisions().iter().map(|d| decision_dict(py, d)).collect()
    }

    /// The plan as it stands now (a copy).
    fn plan(&self) -> PyPlan {
        PyPlan { inner: Arc::new(self.inner.plan().clone()) }
    }

    #[getter]
    fn dt(&self) -> f64 {
        self.inner.plan().gait.dt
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

    /// One control tick. `foot_forces`: the ankle sensors' normal forces
    /// (right, left) in N, or None without force sensing. `waist_estimate`:
    /// the latest motion-capture estimate (t measured, x, y, yaw), or None.
    /// Returns a dict: t, targets, velocities (actuator order), status,
    /// errors (6), active_limits (count), qp_solves, phase (0 standing /
    /// 1 double / 2 single), support (−1/0 right/1 left), step, com (3),
    /// zmp (2), waist (planned x, y, yaw), foot_dz (m).
    #[pyo3(signature = (foot_forces = None, waist_estimate = None))]
    fn tick<'py>(&mut self, py: Python<'py>, foot_forces: Option<(f64, f64)>, waist_estimate: Option<(f64, f64, f64, f64)>) -> PyResult<Bound<'py, PyDict>> {
        let measured = Measurements {
            foot_normal_forces: foot_forces.map(|(r, l)| [r, l]),
            waist_estimate: waist_estimate.map(|(t, x, y, yaw)| (t, Se2 { x, y, theta: yaw })),
        };
        let out = self.inner.tick(&measured).map_err(controller_err)?;
        let r = &out.reference;
        let d = PyDict::new(py);
        d.set_item("t", r.t)?;
        d.set_item("targets", PyArray1::from_vec(py, out.targets))?;
        d.set_item("velocities", PyArray1::from_vec(py, out.velocities))?;
        d.set_item("status", out.ik.status.name())?;
        d.set_item("errors", PyArray1::from_slice(py, &out.ik.errors))?;
        d.set_item("active_limits", out.ik.active_limits.len())?;
        d.set_item("qp_solves", out.ik.qp_solves)?;
        d.set_item("phase", phase_code(r.phase))?;
        d.set_item("support", r.support.map_or(-1, |s| s.index() as i64))?;
        d.set_item("step", r.step)?;
        d.set_item("com", PyArray1::from_slice(py, r.com.as_slice()))?;
        d.set_item("zmp", PyArray1::from_slice(py, r.zmp.as_slice()))?;
        let w = out.planned_waist;
        d.set_item("waist", (w.x, w.y, w.theta))?;
        d.set_item("foot_dz", out.foot_height_offset)?;
        d.set_item("naive_offset", out.naive_offset.to_vec())?;
        match &out.decision {
            Some(dec) => d.set_item("decision", decision_dict(py, dec)?)?,
            None => d.set_item("decision", py.None())?,
        }
        Ok(d)
    }
}


fn se2_tuple(p: &Option<Se2>) -> Option<(f64, f64, f64)> {
    p.map(|p| (p.x, p.y, p.theta))
}

/// A decision as a dict: t, step, raw and bounded (x, y, yaw) in the waist
/// frame or None, verdict (the reason), check and detail for rejections.
fn decision_dict<'py>(py: Python<'py>, d: &Decision) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("t", d.t)?;
    out.set_item("step", d.step)?;
    out.set_item("raw", se2_tuple(&d.raw))?;
    out.set_item("bounded", se2_tuple(&d.bounded))?;
    out.set_item("verdict", d.verdict.reason())?;
    let (check, detail) = match &d.verdict {
        Verdict::Rejected { check, detail } => (Some(*check), Some(detail.clone())),
        _ => (None, None),
    };
    out.set_item("check", check)?;
    out.set_item("detail", detail)?;
    Ok(out)
}

fn parse_mode(mode: &str, settings: Option<&Bound<'_, PyDict>>) -> PyResult<Mode> {
    let mut naive = (0.5, 0.5);
    let mut corr = CorrectionSettings::default();
    if let Some(s) = settings {
        for (k, v) in s.iter() {
            let key: String = k.extract()?;
            if key == "validator" {
                let name: String = v.extract().map_err(|_| PyValueError::new_err("controller.validator must be a string"))?;
                corr.validator = match name.as_str() {
                    "full" => Validator::Full,
                    "paper" => Validator::Paper,
                    other => return Err(PyValueError::new_err(format!("controller.validator '{other}' must be 'full' or 'paper'"))),
                };
                continue;
            }
            let x: f64 = v.extract().map_err(|_| PyValueError::new_err(format!("controller.{key} must be a number")))?;
            if !(x.is_finite() && x > 0.0) {
                return Err(PyValueError::new_err(format!("controller.{key} = {x} must be positive")));
            }
            match key.as_str() {
                "naive_gain" => naive.0 = x,
                "naive_time_constant" => naive.1 = x,
                "max_forward" => corr.max_forward = x,
                "max_lateral" => corr.max_lateral = x,
                "max_yaw" => corr.max_yaw = x,
                "outlier_distance" => corr.outlier_distance = x,
                "outlier_yaw" => corr.outlier_yaw = x,
                "period_steps" => corr.period_steps = x,
                "zmp_margin" => corr.zmp_margin = x,
                "window_steps" => corr.window_steps = x,
                "sample_gate_distance" => corr.sample_gate_distance = x,
                "sample_gate_yaw" => corr.sample_gate_yaw = x,
                other => {
                    return Err(PyValueError::new_err(format!(
                        "unknown key controller.{other} (allowed: naive_gain, naive_time_constant, max_forward, max_lateral, max_yaw, outlier_distance, outlier_yaw, period_steps, zmp_margin, window_steps, sample_gate_distance, sample_gate_yaw, validator)"
                    )))
                }
            }
        }
    }
    match mode {
        "open-loop" => Ok(Mode::OpenLoop),
        "naive" => Ok(Mode::Naive { gain: naive.0, time_constant: naive.1 }),
        "corrected" => Ok(Mode::Corrected(corr)),
        other => Err(PyValueError::new_err(format!("mode '{other}' must be 'open-loop', 'naive' or 'corrected'"))),
    }
}
