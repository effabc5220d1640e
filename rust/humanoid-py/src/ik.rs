//! `harness._core.InverseGeometry`: one call per control tick.

use crate::convert::{model_err, to_vec, Vec1};
use crate::model::PyModel;
use humanoid_core::footstep::Side;
use humanoid_core::ik::{IkError, IkSettings, IkTargets, InverseGeometry};
use humanoid_core::se3::Se3;
use nalgebra::{Matrix3, Rotation3, Vector3};
use numpy::{AllowTypeChange, PyArray1, PyArrayLike2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

fn ik_err(e: IkError) -> PyErr {
    match e {
        IkError::Model(m) => model_err(m),
        other => PyValueError::new_err(other.to_string()),
    }
}

fn pose_from(name: &str, m: &PyArrayLike2<'_, f64, AllowTypeChange>) -> PyResult<Se3> {
    let a = m.as_array();
    if a.shape() != [4, 4] {
        return Err(PyValueError::new_err(format!(
            "{name} must be a 4x4 homogeneous matrix, got shape {:?}",
            a.shape()
        )));
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("IK target {name} is not finite")));
    }
    let r = Matrix3::from_fn(|i, j| a[[i, j]]);
    if (r.transpose() * r - Matrix3::identity()).norm() > 1e-6 {
        return Err(PyValueError::new_err(format!(
            "{name}: the rotation block is not orthonormal"
        )));
    }
    Ok(Se3::new(
        Rotation3::from_matrix_unchecked(r),
        Vector3::new(a[[0, 3]], a[[1, 3]], a[[2, 3]]),
    ))
}

/// One tick of the inverse geometry: `status` (solved,
/// solved-limits-active, unreachable, solver-failed), `q` (nq), `joint_targets` and
/// `joint_velocities` (one per joint), the task `errors`, the
/// `active_limits` as (joint name, kind), `iterations` and `qp_solves`.
#[pyclass(name = "IkSolution", module = "harness._core", frozen, get_all)]
pub struct PyIkSolution {
    pub status: &'static str,
    pub q: Py<PyArray1<f64>>,
    pub joint_targets: Py<PyArray1<f64>>,
    pub joint_velocities: Py<PyArray1<f64>>,
    pub errors: crate::controller::PyTaskErrors,
    pub active_limits: Vec<(String, &'static str)>,
    pub iterations: usize,
    pub qp_solves: usize,
}

#[pyclass(name = "InverseGeometry", module = "harness._core", unsendable)]
pub struct PyInverseGeometry {
    inner: InverseGeometry,
}

#[pymethods]
impl PyInverseGeometry {
    /// `posture` (nq) gives the upper body's reference; `dt` is the control period.
    #[new]
    #[pyo3(signature = (model, posture, dt = 0.005, always_qp = false))]
    fn new(model: &PyModel, posture: Vec1<'_>, dt: f64, always_qp: bool) -> PyResult<Self> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PyValueError::new_err(format!("dt = {dt} must be positive")));
        }
        let settings = IkSettings {
            dt,
            always_qp,
            ..IkSettings::default()
        };
        let inner = InverseGeometry::new((*model.inner).clone(), &to_vec(&posture), settings).map_err(ik_err)?;
        Ok(PyInverseGeometry { inner })
    }

    /// One tick. `support`: None (double support), "right" or "left".
    /// Returns an IkSolution.
    #[pyo3(signature = (q, com, right_sole, left_sole, waist_yaw, support = None))]
    #[allow(clippy::too_many_arguments)]
    fn solve<'py>(
        &mut self,
        py: Python<'py>,
        q: Vec1<'py>,
        com: Vec1<'py>,
        right_sole: PyArrayLike2<'py, f64, AllowTypeChange>,
        left_sole: PyArrayLike2<'py, f64, AllowTypeChange>,
        waist_yaw: f64,
        support: Option<&str>,
    ) -> PyResult<PyIkSolution> {
        let com = to_vec(&com);
        if com.len() != 3 {
            return Err(PyValueError::new_err(format!(
                "com has length {}, expected 3",
                com.len()
            )));
        }
        let support = match support {
            None => None,
            Some("right") => Some(Side::Right),
            Some("left") => Some(Side::Left),
            Some(other) => {
                return Err(PyValueError::new_err(format!(
                    "support '{other}' must be None, 'right' or 'left'"
                )))
            }
        };
        let targets = IkTargets {
            com: Vector3::new(com[0], com[1], com[2]),
            feet: [
                pose_from("right_sole", &right_sole)?,
                pose_from("left_sole", &left_sole)?,
            ],
            waist_yaw,
            support,
        };
        let r = self.inner.solve(&to_vec(&q), &targets).map_err(ik_err)?;
        let active_limits = r
            .active_limits
            .iter()
            .map(|(j, k)| (self.inner.model().joints[*j].name.clone(), k.name()))
            .collect();
        Ok(PyIkSolution {
            status: r.status.name(),
            q: PyArray1::from_vec(py, r.q).unbind(),
            joint_targets: PyArray1::from_vec(py, r.joint_targets).unbind(),
            joint_velocities: PyArray1::from_vec(py, r.joint_velocities).unbind(),
            errors: crate::controller::PyTaskErrors::from(&r.errors),
            active_limits,
            iterations: r.iterations,
            qp_solves: r.qp_solves,
        })
    }
}
