//! `harness._core.TruthReader` and `PlantSample`: the plant's true state
//! after a step, read in one call from its positions, velocities and
//! generalized contact forces, for the sensor models and the scoring. The
//! sample keeps its values in Rust: the observers written in Rust read them
//! without a Python object in between, and Python builds an array only for
//! the field it asks for.

use crate::body_state::PyBodyState;
use crate::foot_contact::{index_list, indices, Indices, PyFootContacts};
use crate::support::{polygon_array, xy_rows};
use humanoid_core::sim::body_state::{BodyState, TrueState};
use humanoid_core::sim::foot_contact::{FootContacts, FootReading};
use nalgebra::Vector2;
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyFrozenSet;

type Array1<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;

fn rows<'py, const N: usize>(py: Python<'py>, a: &[[f64; N]; 2]) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(py, Array2::from_shape_fn((2, N), |(i, j)| a[i][j]))
}

/// The plant's true state after a step, world frame unless said: the
/// waist's `waist` (x, y, yaw), `waist_height` (m) and `tilt` from upright
/// (rad); the feet's `foot_forces` (2, 3) and their `wrenches` (2, 6) at the
/// ankle sensors, sensor frame (the mean over the control period's plant
/// steps); the centre of pressure `cop` (2,) and the support `hull` (m, 2),
/// None in the air; the `obstacle_contacts` touched (names); the IMU
/// frame's `imu_rotation` (3, 3), `imu_angular_velocity` and
/// `imu_linear_velocity` (3,); the actuated `joints`' true angles; the
/// centre of mass `com` and `com_velocity` (3,); the `bush` deflection
/// (2, 6: x, y, z m, yaw, roll, pitch rad), None on rigid ankles; the
/// `soles` (2, 3: x, y, yaw); `ground_contacts` and `uncertain` as
/// `FootReading` has them.
#[pyclass(name = "PlantSample", module = "harness._core")]
pub struct PyPlantSample {
    pub feet: FootReading,
    pub body: TrueState,
    pub joints: Vec<f64>,
    pub bush: Option<[[f64; 6]; 2]>,
    /// The loaded contacts' hull, when the harness read them one by one;
    /// otherwise the support is the feet's own (`support`).
    pub loaded_hull: Option<Vec<Vector2<f64>>>,
    pub touched: Py<PyFrozenSet>,
}

impl PyPlantSample {
    pub fn waist_pose(&self) -> [f64; 3] {
        let w = &self.body.waist;
        let r = w.rotation.matrix();
        [w.translation.x, w.translation.y, r[(1, 0)].atan2(r[(0, 0)])]
    }

    pub fn cop_point(&self) -> Option<Vector2<f64>> {
        self.feet.zmp.as_ref().map(|z| z.cop)
    }

    /// The support the CoP is scored against; None in the air.
    pub fn support(&self) -> Option<&Vec<Vector2<f64>>> {
        self.feet
            .zmp
            .as_ref()
            .map(|z| self.loaded_hull.as_ref().unwrap_or(&z.hull))
    }
}

#[pymethods]
impl PyPlantSample {
    #[getter]
    fn waist<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.waist_pose())
    }
    #[getter]
    fn waist_height(&self) -> f64 {
        self.body.waist.translation.z
    }
    #[getter]
    fn tilt(&self) -> f64 {
        self.body.waist.rotation.matrix()[(2, 2)].clamp(-1.0, 1.0).acos()
    }
    #[getter]
    fn foot_forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let f = &self.feet.force;
        rows(py, &[[f[0].x, f[0].y, f[0].z], [f[1].x, f[1].y, f[1].z]])
    }
    #[getter]
    fn wrenches<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows(py, &self.feet.wrench)
    }
    #[getter]
    fn cop<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.cop_point().map(|c| PyArray1::from_slice(py, c.as_slice()))
    }
    #[getter]
    fn hull<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.support().map(|h| polygon_array(py, h))
    }
    /// Replaces the support the CoP is scored against (m, 2), as read from
    /// the plant's contacts one by one.
    #[setter]
    fn set_hull(&mut self, hull: PyArrayLike2<'_, f64, AllowTypeChange>) -> PyResult<()> {
        let h = hull.as_array();
        if h.ncols() != 2 || h.iter().any(|x| !x.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "hull {:?} must be (m, 2) and finite",
                h.shape()
            )));
        }
        self.loaded_hull = Some(xy_rows(&h));
        Ok(())
    }
    #[getter]
    fn obstacle_contacts(&self, py: Python<'_>) -> Py<PyFrozenSet> {
        self.touched.clone_ref(py)
    }
    #[setter]
    fn set_obstacle_contacts(&mut self, names: Bound<'_, PyFrozenSet>) {
        self.touched = names.unbind();
    }
    #[getter]
    fn imu_rotation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        crate::convert::matrix_to_py(py, self.body.imu.rotation.matrix())
    }
    #[getter]
    fn imu_angular_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.body.imu_velocity.0.as_slice())
    }
    #[getter]
    fn imu_linear_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.body.imu_velocity.1.as_slice())
    }
    #[getter]
    fn joints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.joints)
    }
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.body.com.as_slice())
    }
    #[getter]
    fn com_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.body.com_velocity.as_slice())
    }
    #[getter]
    fn bush<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.bush.as_ref().map(|b| rows(py, b))
    }
    #[getter]
    fn soles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows(py, &self.feet.soles)
    }
    #[getter]
    fn ground_contacts(&self) -> usize {
        self.feet.ground_contacts
    }
    #[getter]
    fn uncertain(&self) -> bool {
        self.feet.uncertain
    }
}

/// Reads a `PlantSample` after each control period from the plant's
/// positions and velocities `x` (nq + nv) and its generalized contact
/// forces `tau`: the feet as `feet` finds them, the body as `body` does at
/// the same configuration, the actuated joints at `joint_q_index` and the
/// bushes' at `bush_q_index` (2, 6) of the plant's positions.
#[pyclass(name = "TruthReader", module = "harness._core")]
pub struct PyTruthReader {
    feet: FootContacts,
    body: BodyState,
    nq: usize,
    joints: Vec<usize>,
    bush: Option<[[usize; 6]; 2]>,
    /// The wrenches of the control period's plant steps before its last.
    wrench_sum: [[f64; 6]; 2],
    substeps: usize,
}

impl PyTruthReader {
    fn check(&self, x: &[f64], tau: &[f64]) -> PyResult<()> {
        let (nt, nq) = self.feet.needs();
        let (bq, bv) = self.body.needs();
        if x.len() < self.nq + bv || self.nq < nq.max(bq) || tau.len() < nt {
            return Err(PyValueError::new_err(format!(
                "x ({}) must hold the plant's {} positions and its velocities, and tau ({}) at least {nt} entries",
                x.len(),
                self.nq,
                tau.len()
            )));
        }
        if x.iter().chain(tau).any(|v| !v.is_finite()) {
            return Err(PyValueError::new_err("x or tau is not finite"));
        }
        if !self.feet.is_configuration(x) {
            return Err(PyValueError::new_err(
                "x is not a configuration: its base quaternion is zero",
            ));
        }
        Ok(())
    }
}

#[pymethods]
impl PyTruthReader {
    /// `nq`: the plant's number of positions, where its velocities start in `x`.
    #[new]
    #[pyo3(signature = (feet, body, nq, joint_q_index, bush_q_index = None))]
    fn new(
        feet: &PyFootContacts,
        body: &PyBodyState,
        nq: usize,
        joint_q_index: PyArrayLike1<'_, i64, AllowTypeChange>,
        bush_q_index: Option<Indices<'_>>,
    ) -> PyResult<Self> {
        let joints = index_list("joint_q_index", &joint_q_index)?;
        let bush = bush_q_index.map(|b| indices("bush_q_index", &b)).transpose()?;
        let top = joints.iter().chain(bush.iter().flatten().flatten()).max();
        if top.is_some_and(|&i| i >= nq) {
            return Err(PyValueError::new_err(format!(
                "joint_q_index and bush_q_index must be below nq = {nq}"
            )));
        }
        Ok(PyTruthReader {
            feet: feet.inner().clone(),
            body: body.inner().clone(),
            nq,
            joints,
            bush,
            wrench_sum: [[0.0; 6]; 2],
            substeps: 0,
        })
    }

    /// After a plant step within the control period: the feet are read
    /// (every step must be, the next one's wrenches being found at the
    /// configuration this one ends in) and their wrenches summed, so that
    /// the sample the sensors see holds their mean over the period, as a
    /// sensor's anti-aliasing filter does.
    fn substep(&mut self, x: Array1<'_>, tau: Array1<'_>) -> PyResult<()> {
        let (x, tau) = (x.as_array().to_vec(), tau.as_array().to_vec());
        self.check(&x, &tau)?;
        let w = self.feet.update(&tau, &x[..self.nq]).wrench;
        for (sum, w) in self.wrench_sum.iter_mut().zip(w) {
            for (s, v) in sum.iter_mut().zip(w) {
                *s += v;
            }
        }
        self.substeps += 1;
        Ok(())
    }

    /// After the control period's last plant step.
    fn read(&mut self, py: Python<'_>, x: Array1<'_>, tau: Array1<'_>) -> PyResult<PyPlantSample> {
        let (x, tau) = (x.as_array().to_vec(), tau.as_array().to_vec());
        self.check(&x, &tau)?;
        let (q, v) = x.split_at(self.nq);
        let mut feet = self.feet.update(&tau, q);
        if self.substeps > 0 {
            let n = (self.substeps + 1) as f64;
            for (w, sum) in feet.wrench.iter_mut().zip(&self.wrench_sum) {
                for (a, s) in w.iter_mut().zip(sum) {
                    *a = (s + *a) / n;
                }
            }
            self.wrench_sum = [[0.0; 6]; 2];
            self.substeps = 0;
        }
        let body = self.body.read(q, v, Some(self.feet.kinematics()));
        if !body.is_finite() {
            return Err(PyValueError::new_err(
                "x is not a configuration: its base is not finite",
            ));
        }
        Ok(PyPlantSample {
            joints: self.joints.iter().map(|&i| q[i]).collect(),
            bush: self.bush.map(|b| b.map(|foot| foot.map(|i| q[i]))),
            loaded_hull: None,
            touched: PyFrozenSet::empty(py)?.unbind(),
            feet,
            body,
        })
    }
}
