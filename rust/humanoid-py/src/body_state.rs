//! `harness._core.BodyState`: the robot's true waist, IMU frame and centre
//! of mass from the plant's positions and velocities, one call per read.

use crate::convert::matrix_to_py;
use crate::foot_contact::{index_list, indices, poses, Indices, Poses, PyFootContacts};
use crate::model::PyModel;
use humanoid_core::sim::body_state::{BodyState, BushLinks};
use nalgebra::Vector3;
use numpy::ndarray::{ArrayView1, ArrayView2, Axis};
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayLike3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

type Array1<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;
/// The body at one instant, world frame: `waist` and `imu` (4, 4) poses,
/// the IMU frame's `imu_angular_velocity` and its origin's
/// `imu_linear_velocity` (3,), the centre of mass `com` and `com_velocity` (3,).
#[pyclass(name = "BodyReading", module = "harness._core", frozen, get_all)]
pub struct PyBodyReading {
    pub waist: Py<PyArray2<f64>>,
    pub imu: Py<PyArray2<f64>>,
    pub imu_angular_velocity: Py<PyArray1<f64>>,
    pub imu_linear_velocity: Py<PyArray1<f64>>,
    pub com: Py<PyArray1<f64>>,
    pub com_velocity: Py<PyArray1<f64>>,
}

#[pyclass(name = "BodyState", module = "harness._core")]
pub struct PyBodyState {
    inner: BodyState,
    needs: (usize, usize),
}

/// `n` masses (non-negative) and centres of mass (n, 3), finite.
fn inertia(what: &str, n: usize, m: ArrayView1<'_, f64>, c: ArrayView2<'_, f64>) -> PyResult<Vec<(f64, Vector3<f64>)>> {
    if m.len() != n || c.shape() != [n, 3] {
        return Err(PyValueError::new_err(format!(
            "{what}: {} masses and centres of mass {:?}, where ({n},) and ({n}, 3) are due",
            m.len(),
            c.shape()
        )));
    }
    if m.iter().any(|x| !(x.is_finite() && *x >= 0.0)) || c.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{what}: masses must be finite and non-negative, centres of mass finite"
        )));
    }
    Ok((0..n)
        .map(|i| (m[i], Vector3::new(c[[i, 0]], c[[i, 1]], c[[i, 2]])))
        .collect())
}

impl PyBodyState {
    fn build(
        model: &PyModel,
        q_map: PyArrayLike1<'_, i64, AllowTypeChange>,
        v_map: PyArrayLike1<'_, i64, AllowTypeChange>,
        masses: Array1<'_>,
        coms: PyArrayLike2<'_, f64, AllowTypeChange>,
        imu: &str,
        bushes: Vec<BushLinks>,
    ) -> PyResult<Self> {
        let rm = &model.inner;
        let (qm, vm) = (index_list("q_map", &q_map)?, index_list("v_map", &v_map)?);
        if qm.len() != rm.nq() || vm.len() != rm.nv() {
            return Err(PyValueError::new_err(format!(
                "q_map and v_map have {} and {} entries: the model has {} positions and {} velocities",
                qm.len(),
                vm.len(),
                rm.nq(),
                rm.nv()
            )));
        }
        let inertia = inertia(
            "the model's bodies",
            rm.bodies.len(),
            masses.as_array(),
            coms.as_array(),
        )?;
        let imu = rm.body(imu).map_err(|e| PyValueError::new_err(format!("imu: {e}")))?;
        let inner = BodyState::new(rm.clone(), inertia, qm, vm, imu, bushes);
        if inner.total_mass() <= 0.0 {
            return Err(PyValueError::new_err("the robot's masses sum to zero"));
        }
        let needs = inner.needs();
        Ok(PyBodyState { inner, needs })
    }

    pub(crate) fn inner(&self) -> &BodyState {
        &self.inner
    }
}

#[pymethods]
impl PyBodyState {
    /// The robot on rigid ankles: `q_map` (nq), `v_map` (nv) each model
    /// position's and velocity's index in the plant's; `masses` (bodies,)
    /// and `coms` (bodies, 3) the plant's mass and centre of mass (body
    /// frame) of each model body, in the model's body order; `imu` the
    /// model body that is the IMU's frame.
    #[staticmethod]
    fn rigid(
        model: &PyModel,
        q_map: PyArrayLike1<'_, i64, AllowTypeChange>,
        v_map: PyArrayLike1<'_, i64, AllowTypeChange>,
        masses: Array1<'_>,
        coms: PyArrayLike2<'_, f64, AllowTypeChange>,
        imu: &str,
    ) -> PyResult<Self> {
        Self::build(model, q_map, v_map, masses, coms, imu, Vec::new())
    }

    /// The robot on bushes below the ankle links `ankles`, the rest as
    /// `rigid`: `mounts` (2, 4, 4) each bush's mount in its ankle link;
    /// `q_index`, `v_index` (2, 6) the bush joints (x, y, z, yaw, roll,
    /// pitch) in the plant's positions and velocities; `link_masses` (2, 6)
    /// and `link_coms` (2, 6, 3) each joint's child link's mass and centre
    /// of mass in its frame, mount to pad.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn on_bushes(
        model: &PyModel,
        q_map: PyArrayLike1<'_, i64, AllowTypeChange>,
        v_map: PyArrayLike1<'_, i64, AllowTypeChange>,
        masses: Array1<'_>,
        coms: PyArrayLike2<'_, f64, AllowTypeChange>,
        imu: &str,
        ankles: [String; 2],
        mounts: Poses<'_>,
        q_index: Indices<'_>,
        v_index: Indices<'_>,
        link_masses: PyArrayLike2<'_, f64, AllowTypeChange>,
        link_coms: PyArrayLike3<'_, f64, AllowTypeChange>,
    ) -> PyResult<Self> {
        let (m, qi, vi) = (
            poses("mounts", &mounts)?,
            indices("q_index", &q_index)?,
            indices("v_index", &v_index)?,
        );
        let (lm, lc) = (link_masses.as_array(), link_coms.as_array());
        if lm.shape() != [2, 6] || lc.shape() != [2, 6, 3] {
            return Err(PyValueError::new_err(format!(
                "link_masses {:?} and link_coms {:?} must be (2, 6) and (2, 6, 3): six links per foot",
                lm.shape(),
                lc.shape()
            )));
        }
        let mut bushes = Vec::new();
        for s in 0..2 {
            let ankle = model
                .inner
                .body(&ankles[s])
                .map_err(|e| PyValueError::new_err(format!("ankles: {e}")))?;
            let links = inertia(
                &format!("the bush links of foot {s}"),
                6,
                lm.row(s),
                lc.index_axis(Axis(0), s),
            )?;
            bushes.push(BushLinks {
                ankle,
                mount: m[s],
                q: qi[s],
                v: vi[s],
                links: links.try_into().expect("six links"),
            });
        }
        Self::build(model, q_map, v_map, masses, coms, imu, bushes)
    }

    /// The plant's total mass, bush links included.
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.total_mass()
    }

    /// At the plant's positions `q` and velocities `v`: the waist's pose
    /// (4, 4), the IMU frame's pose (4, 4), its angular velocity and its
    /// origin's linear velocity (3,), the centre of mass (3,) and its
    /// velocity (3,), all in world. `feet`: a FootContacts of the same
    /// model, whose kinematics are reused if its last update was at this q.
    #[pyo3(signature = (q, v, feet = None))]
    fn read<'py>(
        &self,
        py: Python<'py>,
        q: Array1<'py>,
        v: Array1<'py>,
        feet: Option<PyRef<'py, PyFootContacts>>,
    ) -> PyResult<PyBodyReading> {
        let (qa, va) = (q.as_array(), v.as_array());
        let (nq, nv) = self.needs;
        if qa.len() < nq || va.len() < nv {
            return Err(PyValueError::new_err(format!(
                "q ({}) and v ({}) must have at least {nq} and {nv} entries",
                qa.len(),
                va.len()
            )));
        }
        if qa.iter().chain(va.iter()).any(|x| !x.is_finite()) {
            return Err(PyValueError::new_err("q or v is not finite"));
        }
        let s = self.inner.read(
            &qa.to_vec(),
            &va.to_vec(),
            feet.as_ref().map(|f| f.inner().kinematics()),
        );
        if !s.is_finite() {
            return Err(PyValueError::new_err(
                "q is not a configuration: its base quaternion is zero",
            ));
        }
        let v3 = |x: &Vector3<f64>| PyArray1::from_slice(py, x.as_slice()).unbind();
        Ok(PyBodyReading {
            waist: matrix_to_py(py, &s.waist.to_homogeneous()).unbind(),
            imu: matrix_to_py(py, &s.imu.to_homogeneous()).unbind(),
            imu_angular_velocity: v3(&s.imu_velocity.0),
            imu_linear_velocity: v3(&s.imu_velocity.1),
            com: v3(&s.com),
            com_velocity: v3(&s.com_velocity),
        })
    }
}
