//! `harness._core.Model`: the URDF whole-body model and its kinematics.

use crate::convert::{matrices_to_py, matrix_to_py, model_err, to_vec, Vec1};
use humanoid_core::{posture, Kinematics, RobotModel};
use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use std::sync::Arc;

/// (link, 4x4 pose in the link frame, size).
type VisualBox<'py> = (String, Bound<'py, PyArray2<f64>>, (f64, f64, f64));
/// (link, 4x4 pose in the link frame, file, scale).
type VisualMesh<'py> = (String, Bound<'py, PyArray2<f64>>, String, (f64, f64, f64));

#[pyclass(name = "Model", module = "harness._core", frozen)]
pub struct PyModel {
    pub inner: Arc<RobotModel>,
}

impl PyModel {
    fn kin(&self, q: &Vec1<'_>) -> PyResult<Kinematics> {
        Kinematics::compute(&self.inner, &to_vec(q)).map_err(model_err)
    }
}

#[pymethods]
impl PyModel {
    /// A robot file (`models/<robot>/robot.toml`), or a bare URDF for its
    /// kinematics alone.
    #[new]
    fn new(path: &str) -> PyResult<Self> {
        let model = if path.ends_with(".toml") {
            humanoid_core::robot::Robot::load(path)
        } else {
            RobotModel::from_urdf_file(path)
        };
        Ok(PyModel {
            inner: Arc::new(model.map_err(model_err)?),
        })
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    #[getter]
    fn nq(&self) -> usize {
        self.inner.nq()
    }
    #[getter]
    fn nv(&self) -> usize {
        self.inner.nv()
    }
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.total_mass
    }
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joints.iter().map(|j| j.name.clone()).collect()
    }
    #[getter]
    fn body_names(&self) -> Vec<String> {
        self.inner.bodies.iter().map(|b| b.name.clone()).collect()
    }
    #[getter]
    fn lower_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.lower_limits())
    }
    #[getter]
    fn upper_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.upper_limits())
    }
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.velocity_limits())
    }
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.joints.iter().map(|j| j.effort_limit).collect())
    }

    /// Index of a joint in the 30 actuated joints (q[7 + i], v[6 + i]).
    fn joint_index(&self, name: &str) -> PyResult<usize> {
        self.inner.joint(name).map_err(model_err)
    }

    /// Loads a posture TOML (e.g. half_sitting.toml) into a configuration q.
    fn load_posture<'py>(&self, py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_vec(
            py,
            posture::load_posture(&self.inner, path).map_err(model_err)?,
        ))
    }

    /// 4x4 world pose of a body frame.
    fn frame_pose<'py>(&self, py: Python<'py>, q: Vec1<'py>, frame: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let b = self.inner.body(frame).map_err(model_err)?;
        Ok(matrix_to_py(py, &self.kin(&q)?.pose(b).to_homogeneous()))
    }

    /// (n_bodies, 4, 4) world poses of every body, in `body_names` order.
    fn body_poses<'py>(&self, py: Python<'py>, q: Vec1<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let k = self.kin(&q)?;
        let ms: Vec<_> = k.poses.iter().map(|p| p.to_homogeneous()).collect();
        Ok(matrices_to_py(py, &ms))
    }

    /// 6 x nv Jacobian, rows [ω; v] of the frame origin, in world.
    fn frame_jacobian<'py>(&self, py: Python<'py>, q: Vec1<'py>, frame: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let b = self.inner.body(frame).map_err(model_err)?;
        Ok(matrix_to_py(
            py,
            &self.kin(&q)?.frame_jacobian(&self.inner, b, &Vector3::zeros()),
        ))
    }

    fn com<'py>(&self, py: Python<'py>, q: Vec1<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_slice(py, self.kin(&q)?.com(&self.inner).as_slice()))
    }

    fn com_jacobian<'py>(&self, py: Python<'py>, q: Vec1<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(matrix_to_py(py, &self.kin(&q)?.com_jacobian(&self.inner)))
    }

    /// The sole's support rectangle around its frame, (front, rear, inner,
    /// outer) m: the hull of the URDF's contact-sphere centres.
    #[getter]
    fn sole_shape(&self) -> PyResult<(f64, f64, f64, f64)> {
        let s = humanoid_core::footstep::SoleShape::of_robot(&self.inner).map_err(model_err)?;
        Ok((s.front, s.rear, s.inner, s.outer))
    }

    /// The sole's outline (its physical extent, the support rectangle grown
    /// by the contact radius), (front, rear, inner, outer) m.
    #[getter]
    fn sole_outline(&self) -> PyResult<(f64, f64, f64, f64)> {
        let s = humanoid_core::footstep::SoleShape::of_robot(&self.inner)
            .map_err(model_err)?
            .outline();
        Ok((s.front, s.rear, s.inner, s.outer))
    }

    /// Every box visual of the URDF: (link, 4x4 pose in the link frame, size (3,)).
    fn visual_boxes<'py>(&self, py: Python<'py>) -> Vec<VisualBox<'py>> {
        let mut out = Vec::new();
        for b in &self.inner.bodies {
            for v in &b.boxes {
                out.push((
                    b.name.clone(),
                    matrix_to_py(py, &v.origin.to_homogeneous()),
                    (v.size.x, v.size.y, v.size.z),
                ));
            }
        }
        out
    }

    /// Every mesh visual of the URDF that names a file beside it: (link, 4x4
    /// pose in the link frame, the file's path, scale (3,)). A `package://`
    /// mesh is left out: no package is resolved here.
    fn visual_meshes<'py>(&self, py: Python<'py>) -> Vec<VisualMesh<'py>> {
        let dir = std::path::Path::new(&self.inner.source)
            .parent()
            .unwrap_or(std::path::Path::new("."));
        let mut out = Vec::new();
        for b in &self.inner.bodies {
            for m in b.meshes.iter().filter(|m| !m.filename.contains("://")) {
                out.push((
                    b.name.clone(),
                    matrix_to_py(py, &m.origin.to_homogeneous()),
                    dir.join(&m.filename).to_string_lossy().into_owned(),
                    (m.scale.x, m.scale.y, m.scale.z),
                ));
            }
        }
        out
    }

    /// The robot file's roles; a ValueError for a model read from its URDF alone.
    #[getter]
    fn robot(&self) -> PyResult<crate::robot::PyRobot> {
        crate::robot::PyRobot::of(&self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "Model('{}', {} joints, {:.3} kg)",
            self.inner.source,
            self.inner.njoints(),
            self.inner.total_mass
        )
    }
}
