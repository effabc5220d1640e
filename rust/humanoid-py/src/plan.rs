//! `harness._core.Scenario` and `Plan`: scenario files and their reference walks.

use crate::convert::py_to_toml;
use crate::mocap::PyMocapSettings;
use crate::model::PyModel;
use crate::plant::PyPlantSettings;
use humanoid_core::controller::Mode;
use humanoid_core::expect::Sense;
use humanoid_core::plan::{PhaseKind, WalkingPlan};
use humanoid_core::posture::StanceGeometry;
use humanoid_core::scenario::{Scenario, ScenarioError};
use humanoid_core::se2::Se2;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// The robot a scenario file names (`robot = "jvrc1"`), or None: read
/// before the model it is parsed against is chosen.
#[pyfunction]
pub fn scenario_robot(path: &str) -> PyResult<Option<String>> {
    Scenario::robot_of(path).map_err(scenario_err)
}

pub fn scenario_err(e: ScenarioError) -> PyErr {
    match e {
        ScenarioError::Io { .. } => PyFileNotFoundError::new_err(e.to_string()),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// One bound of `[expect]`: `key` (its unit in its name), `at_least`
/// (a floor; otherwise a ceiling) and `value`.
#[pyclass(name = "Bound", module = "harness._core", frozen, get_all)]
#[derive(Clone)]
pub struct PyBound {
    pub key: &'static str,
    pub at_least: bool,
    pub value: f64,
}

#[pyclass(name = "Scenario", module = "harness._core", frozen)]
pub struct PyScenario {
    pub inner: Arc<Scenario>,
    pub stance: StanceGeometry,
}

#[pymethods]
impl PyScenario {
    /// Loads a scenario TOML once, as the model's robot walks it: its
    /// half-sitting gives the stance geometry, its robot file's defaults lie
    /// under the file's tables. `overrides` maps dotted keys under plant.,
    /// mocap., controller. or expect. to values, applied before anything
    /// is checked.
    #[new]
    #[pyo3(signature = (path, model, overrides = None))]
    fn new(path: &str, model: &PyModel, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut ov = Vec::new();
        if let Some(d) = overrides {
            for (k, v) in d.iter() {
                let k: String = k
                    .extract()
                    .map_err(|_| PyValueError::new_err("override keys must be strings"))?;
                let v = py_to_toml(&k, &v)?;
                ov.push((k, v));
            }
        }
        let (inner, stance) = Scenario::for_robot(path, &model.inner, &ov).map_err(scenario_err)?;
        Ok(PyScenario {
            inner: Arc::new(inner),
            stance,
        })
    }

    /// The `[plant]` settings (overrides applied), checked against the model.
    #[getter]
    fn plant(&self) -> PyPlantSettings {
        PyPlantSettings {
            inner: self.inner.plant.clone(),
        }
    }

    /// The `[mocap]` settings (overrides applied), checked.
    #[getter]
    fn mocap(&self) -> PyMocapSettings {
        PyMocapSettings {
            inner: self.inner.mocap,
        }
    }

    /// The bounds of `[expect]` that `mode` is held to: the common ones,
    /// each replaced by `[expect.MODE]`'s own.
    fn expect(&self, mode: &str) -> PyResult<Vec<PyBound>> {
        if !Mode::NAMES.contains(&mode) {
            return Err(PyValueError::new_err(format!(
                "mode '{mode}' must be one of {}",
                Mode::NAMES.join(", ")
            )));
        }
        Ok(self
            .inner
            .expect
            .for_mode(mode)
            .into_iter()
            .map(|b| PyBound {
                key: b.key,
                at_least: b.sense == Sense::AtLeast,
                value: b.value,
            })
            .collect())
    }

    /// The modes `[expect]` has a table of their own for.
    #[getter]
    fn expect_modes(&self) -> Vec<&'static str> {
        self.inner.expect.named_modes()
    }

    /// The controller settings in force, defaults filled in: {"naive": {...}, "correction": {...}}.
    #[getter]
    fn controller<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = &self.inner.controller;
        let n = PyDict::new(py);
        n.set_item("law", c.naive.law.name())?;
        n.set_item("rate_gain", c.naive.rate_gain)?;
        n.set_item("gain", c.naive.gain)?;
        n.set_item("time_constant", c.naive.time_constant)?;
        let s = &c.correction;
        let k = PyDict::new(py);
        for (name, v) in [
            ("max_forward", s.max_forward),
            ("max_lateral", s.max_lateral),
            ("max_yaw", s.max_yaw),
            ("period_steps", s.period_steps),
            ("window_steps", s.window_steps),
            ("max_age", s.max_age),
            ("outlier_gate_distance", s.outlier_gate_distance),
            ("outlier_gate_yaw", s.outlier_gate_yaw),
            ("zmp_margin", s.zmp_margin),
            ("obstacle_margin", s.obstacle_margin),
            ("sigma_k", s.sigma_k),
        ] {
            k.set_item(name, v)?;
        }
        k.set_item("min_samples", s.min_samples)?;
        k.set_item("validator", s.validator.name())?;
        k.set_item("filter", s.filter.name())?;
        k.set_item("com_blend", s.com_blend.name())?;
        k.set_item("deadband", s.deadband.name())?;
        k.set_item("obstacle_band", s.obstacle_band.name())?;
        let d = PyDict::new(py);
        d.set_item("naive", n)?;
        d.set_item("correction", k)?;
        Ok(d)
    }

    /// The robot the file names, if it names one.
    #[getter]
    fn robot(&self) -> Option<String> {
        self.inner.robot.clone()
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    #[getter]
    fn description(&self) -> String {
        self.inner.description.clone()
    }
    #[getter]
    fn start(&self) -> (f64, f64, f64) {
        (self.inner.start.x, self.inner.start.y, self.inner.start.theta)
    }

    /// (n, 4) array: side (0 right, 1 left), x, y, yaw of every sole frame,
    /// the two initial feet first.
    #[getter]
    fn footsteps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        footsteps_array(&self.inner.footsteps).into_pyarray(py)
    }

    /// Obstacles as dicts: name, center (x, y), size (x, y, z), yaw, step_over.
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .obstacles
            .iter()
            .map(|o| {
                let d = PyDict::new(py);
                d.set_item("name", &o.name)?;
                d.set_item("center", o.center.to_vec())?;
                d.set_item("size", o.size.to_vec())?;
                d.set_item("yaw", o.yaw)?;
                d.set_item("step_over", o.step_over)?;
                Ok(d)
            })
            .collect()
    }

    pub fn plan(&self) -> PyResult<PyPlan> {
        Ok(PyPlan {
            inner: Arc::new(self.inner.plan(&self.stance).map_err(scenario_err)?),
        })
    }
}

fn footsteps_array(f: &[humanoid_core::footstep::Footstep]) -> Array2<f64> {
    Array2::from_shape_fn((f.len(), 4), |(i, j)| match j {
        0 => f[i].side.index() as f64,
        1 => f[i].pose.x,
        2 => f[i].pose.y,
        _ => f[i].pose.theta,
    })
}

#[pyclass(name = "Plan", module = "harness._core", frozen)]
pub struct PyPlan {
    pub inner: Arc<WalkingPlan>,
}

#[pymethods]
impl PyPlan {
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration
    }
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.gait.dt
    }
    #[getter]
    fn step_duration(&self) -> f64 {
        self.inner.gait.step_duration
    }
    #[getter]
    fn n_ticks(&self) -> usize {
        self.inner.n_ticks()
    }
    #[getter]
    fn com_height(&self) -> f64 {
        self.inner.com.height
    }
    #[getter]
    fn footsteps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        footsteps_array(&self.inner.footsteps).into_pyarray(py)
    }

    /// The ZMP polyline's knots: (times (m,), points (m, 2)).
    fn zmp_knots<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>) {
        let z = &self.inner.com.lipm.zmp;
        let pts = Array2::from_shape_fn((z.points.len(), 2), |(i, j)| z.points[i][j]);
        (PyArray1::from_slice(py, &z.times), pts.into_pyarray(py))
    }

    /// Planned waist SE(2) pose (x, y, yaw) at time t.
    fn waist_pose(&self, t: f64) -> PyResult<(f64, f64, f64)> {
        if !t.is_finite() {
            return Err(PyValueError::new_err(format!("time {t} is not finite")));
        }
        let p: Se2 = self.inner.waist_pose(t);
        Ok((p.x, p.y, p.theta))
    }

    /// Every tick sampled into arrays: t, zmp (n,2), com/com_vel/com_acc (n,3),
    /// feet (n,2,4) as x, y, z, yaw for right then left, feet_vel (n,2,6) as
    /// linear then angular, waist (n,3) planned SE(2), phase (n,) 0 standing /
    /// 1 double / 2 single support, support (n,) −1 none / 0 right / 1 left, step (n,).
    fn arrays<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = &self.inner;
        let n = p.n_ticks();
        let mut t = Array1::zeros(n);
        let mut zmp = Array2::zeros((n, 2));
        let (mut com, mut comv, mut coma) = (Array2::zeros((n, 3)), Array2::zeros((n, 3)), Array2::zeros((n, 3)));
        let mut feet = Array3::zeros((n, 2, 4));
        let mut feetv = Array3::zeros((n, 2, 6));
        let mut waist = Array2::zeros((n, 3));
        let (mut phase, mut support, mut step) = (
            Array1::<i64>::zeros(n),
            Array1::<i64>::zeros(n),
            Array1::<i64>::zeros(n),
        );
        for k in 0..n {
            let tk = k as f64 * p.gait.dt;
            let r = p.sample(tk);
            t[k] = tk;
            for j in 0..2 {
                zmp[[k, j]] = r.zmp[j];
            }
            for j in 0..3 {
                com[[k, j]] = r.com[j];
                comv[[k, j]] = r.com_velocity[j];
                coma[[k, j]] = r.com_acceleration[j];
            }
            for (s, f) in r.feet.iter().enumerate() {
                for j in 0..3 {
                    feet[[k, s, j]] = f.pose.translation[j];
                    feetv[[k, s, j]] = f.linear_velocity[j];
                    feetv[[k, s, 3 + j]] = f.angular_velocity[j];
                }
                feet[[k, s, 3]] = Se2::from_se3(&f.pose).theta;
            }
            let w = p.waist_of(&r);
            waist[[k, 0]] = w.x;
            waist[[k, 1]] = w.y;
            waist[[k, 2]] = w.theta;
            phase[k] = match r.phase {
                PhaseKind::Standing => 0,
                PhaseKind::DoubleSupport => 1,
                PhaseKind::SingleSupport => 2,
            };
            support[k] = r.support.map_or(-1, |s| s.index() as i64);
            step[k] = r.step as i64;
        }
        let d = PyDict::new(py);
        d.set_item("t", t.into_pyarray(py))?;
        d.set_item("zmp", zmp.into_pyarray(py))?;
        d.set_item("com", com.into_pyarray(py))?;
        d.set_item("com_vel", comv.into_pyarray(py))?;
        d.set_item("com_acc", coma.into_pyarray(py))?;
        d.set_item("feet", feet.into_pyarray(py))?;
        d.set_item("feet_vel", feetv.into_pyarray(py))?;
        d.set_item("waist", waist.into_pyarray(py))?;
        d.set_item("phase", phase.into_pyarray(py))?;
        d.set_item("support", support.into_pyarray(py))?;
        d.set_item("step", step.into_pyarray(py))?;
        Ok(d)
    }
}
