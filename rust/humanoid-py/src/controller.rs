//! `harness._core.Controller`: the whole control tick (plan + inverse
//! geometry) in one call.

use crate::convert::{model_err, to_vec, Vec1};
use crate::model::PyModel;
use crate::plan::{scenario_err, PyPlan, PyScenario};
use humanoid_core::controller::{Controller, ControllerError, Measurements};
use humanoid_core::stabilizer::FootForceSettings;
use humanoid_core::ik::{IkError, IkSettings};
use humanoid_core::plan::PhaseKind;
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
    #[new]
    fn new(model: &PyModel, scenario: &PyScenario, posture: Vec1<'_>, actuated: Vec<String>) -> PyResult<Self> {
        let plan = scenario.inner.plan(&scenario.stance).map_err(scenario_err)?;
        let settings = IkSettings { dt: plan.gait.dt, ..IkSettings::default() };
        let inner = Controller::new((*model.inner).clone(), plan, &to_vec(&posture), &scenario.stance, &actuated, settings, FootForceSettings::default()).map_err(controller_err)?;
        Ok(PyController { inner })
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
    /// (right, left) in N, or None without force sensing.
    /// Returns a dict: t, targets, velocities (actuator order), status,
    /// errors (6), active_limits (count), qp_solves, phase (0 standing /
    /// 1 double / 2 single), support (−1/0 right/1 left), step, com (3),
    /// zmp (2), waist (planned x, y, yaw), foot_dz (m).
    #[pyo3(signature = (foot_forces = None))]
    fn tick<'py>(&mut self, py: Python<'py>, foot_forces: Option<(f64, f64)>) -> PyResult<Bound<'py, PyDict>> {
        let measured = Measurements { foot_normal_forces: foot_forces.map(|(r, l)| [r, l]) };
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
        Ok(d)
    }
}

