//! `harness._core.Robot`: a model's robot file as the harness reads it,
//! every role by name.

use crate::convert::{matrix_to_py, model_err, toml_to_py};
use crate::plant::{sole_contact, PyAnkleCompliance};
use humanoid_core::footstep::Side;
use humanoid_core::RobotModel;
use numpy::PyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::BTreeMap;
use std::sync::Arc;

#[pyclass(name = "Robot", module = "harness._core", frozen)]
pub struct PyRobot {
    pub model: Arc<RobotModel>,
}

impl PyRobot {
    pub fn of(model: &Arc<RobotModel>) -> PyResult<Self> {
        model.robot().map_err(model_err)?;
        Ok(PyRobot { model: model.clone() })
    }

    fn robot(&self) -> &humanoid_core::robot::Robot {
        self.model.robot().expect("checked when made")
    }

    fn body_names(&self, pick: impl Fn(&humanoid_core::robot::Leg) -> usize) -> Vec<String> {
        self.robot()
            .legs
            .iter()
            .map(|l| self.model.bodies[pick(l)].name.clone())
            .collect()
    }
}

fn side(name: &str) -> PyResult<Side> {
    match name {
        "right" => Ok(Side::Right),
        "left" => Ok(Side::Left),
        _ => Err(PyValueError::new_err(format!(
            "side must be 'right' or 'left', not {name:?}"
        ))),
    }
}

#[pymethods]
impl PyRobot {
    #[getter]
    fn name(&self) -> String {
        self.robot().name.clone()
    }
    #[getter]
    fn description(&self) -> String {
        self.robot().description.clone()
    }
    #[getter]
    fn file(&self) -> String {
        self.robot().file.to_string_lossy().into_owned()
    }
    #[getter]
    fn urdf(&self) -> String {
        self.robot().urdf.to_string_lossy().into_owned()
    }
    #[getter]
    fn half_sitting(&self) -> String {
        self.robot().half_sitting.to_string_lossy().into_owned()
    }
    #[getter]
    fn base(&self) -> String {
        self.model.base_name().to_string()
    }
    /// Each leg's joints (right, left), hip to ankle.
    #[getter]
    fn leg_joints(&self) -> Vec<Vec<String>> {
        self.robot()
            .legs
            .iter()
            .map(|l| l.joints.iter().map(|&j| self.model.joints[j].name.clone()).collect())
            .collect()
    }
    #[getter]
    fn ankles(&self) -> Vec<String> {
        self.body_names(|l| l.ankle)
    }
    #[getter]
    fn soles(&self) -> Vec<String> {
        self.body_names(|l| l.sole)
    }
    #[getter]
    fn force_sensors(&self) -> Vec<String> {
        self.body_names(|l| l.force_sensor)
    }
    #[getter]
    fn imu(&self) -> String {
        self.model.bodies[self.robot().imu].name.clone()
    }
    /// (kp, kd) of the legs' servos.
    #[getter]
    fn leg_gains(&self) -> (f64, f64) {
        let g = self.robot().servo.legs;
        (g.kp, g.kd)
    }
    /// (kp, kd) of every other joint's servo.
    #[getter]
    fn upper_gains(&self) -> (f64, f64) {
        let g = self.robot().servo.upper;
        (g.kp, g.kd)
    }
    #[getter]
    fn contact_radius(&self) -> f64 {
        self.robot().sole.radius
    }
    /// The links a mass error falls on by default: the base, the torso, the legs.
    #[getter]
    fn mass_links(&self) -> Vec<String> {
        let r = self.robot();
        r.mass_links(&self.model)
            .into_iter()
            .map(|b| self.model.bodies[b].name.clone())
            .collect()
    }
    /// The controller's settings on a plant without the robot's bush, as
    /// dotted keys: the caller's own overrides go over them.
    #[getter]
    fn rigid_ankles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in &self.robot().rigid_ankles {
            d.set_item(k, toml_to_py(py, v)?)?;
        }
        Ok(d)
    }
    /// The frames the robot file welds on the URDF's links: (name, parent, 4x4 pose in the parent).
    fn frames<'py>(&self, py: Python<'py>) -> Vec<(String, String, Bound<'py, PyArray2<f64>>)> {
        self.robot()
            .frames
            .iter()
            .map(|(n, p, x)| (n.clone(), p.clone(), matrix_to_py(py, &x.to_homogeneous())))
            .collect()
    }
    /// A side's contact-sphere centres in its sole frame, (n, 3), for the
    /// sole contact "corners" or "grid".
    fn contact_points<'py>(
        &self,
        py: Python<'py>,
        side_name: &str,
        contact: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let pts = self.robot().contact_points(side(side_name)?, sole_contact(contact)?);
        let m = nalgebra::DMatrix::from_fn(pts.len(), 3, |i, j| pts[i].0[j]);
        Ok(matrix_to_py(py, &m))
    }
    /// The share of the sole's stiffness each of `contact_points` carries; they sum to 1.
    fn contact_weights(&self, contact: &str) -> PyResult<Vec<f64>> {
        let pts = self.robot().contact_points(Side::Right, sole_contact(contact)?);
        Ok(pts.iter().map(|(_, w)| *w).collect())
    }
    /// The robot's bush presets by name; empty on a robot without a bush.
    #[getter]
    fn bush_presets(&self) -> BTreeMap<String, PyAnkleCompliance> {
        self.robot()
            .bushes
            .iter()
            .flat_map(|b| &b.presets)
            .map(|(k, &inner)| (k.clone(), PyAnkleCompliance { inner }))
            .collect()
    }
    /// The preset a plant's bush is unless a scenario names another.
    #[getter]
    fn nominal_bush(&self) -> Option<String> {
        self.robot().bushes.as_ref().map(|b| b.nominal.clone())
    }
    /// The joint a role name (`right_hip_yaw`, `left_knee`, ...) stands for.
    fn joint_by_role(&self, role: &str) -> PyResult<String> {
        self.robot()
            .joint_by_role(role)
            .map(|j| self.model.joints[j].name.clone())
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "{role:?} is not a leg joint's role: right_ or left_ then one of {}",
                    humanoid_core::robot::LEG_ROLES.join(", ")
                ))
            })
    }
    fn __repr__(&self) -> String {
        format!("Robot('{}', {})", self.robot().name, self.robot().file.display())
    }
}
