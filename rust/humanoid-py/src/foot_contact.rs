//! `harness._core.FootContacts`: each foot's contact wrench, the centre of
//! pressure and the support hull from the plant's generalized contact
//! forces, one call per plant step.

use crate::model::PyModel;
use humanoid_core::sim::foot_contact::{Chain, Foot, FootContacts};
use humanoid_core::support::GroundPlane;
use humanoid_core::Se3;
use nalgebra::{Matrix3, Rotation3, Vector3};
use numpy::ndarray::{Array2, ArrayView2};
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayLike3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

pub(crate) type Poses<'py> = PyArrayLike3<'py, f64, AllowTypeChange>;
type Array1<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;
pub(crate) type Indices<'py> = PyArrayLike2<'py, i64, AllowTypeChange>;
/// A foot's contact spheres: centre (body frame) and radius.
type Spheres = Vec<(Vector3<f64>, f64)>;
/// One read of the feet after a plant step. `force` (2, 3): each foot's
/// ground force, world; `wrench` (2, 6): at its ankle sensor, sensor frame,
/// force then moment; `cop` (2,), `margin` (m) and `hull` (m, 2): the
/// centre of pressure on the ground plane, its margin to the hull of the
/// sole points in the ground at both ends of the step, and that hull, all
/// None below the minimum normal force; `soles` (2, 3): the soles' (x, y,
/// yaw); `ground_contacts`: sole points in the ground as the step began;
/// `uncertain`: one entered or left the ground, or rose fast, in the step.
#[pyclass(name = "FootReading", module = "harness._core", frozen, get_all)]
pub struct PyFootReading {
    pub force: Py<PyArray2<f64>>,
    pub wrench: Py<PyArray2<f64>>,
    pub cop: Option<Py<PyArray1<f64>>>,
    pub margin: Option<f64>,
    pub hull: Option<Py<PyArray2<f64>>>,
    pub soles: Py<PyArray2<f64>>,
    pub ground_contacts: usize,
    pub uncertain: bool,
}

#[pyclass(name = "FootContacts", module = "harness._core")]
pub struct PyFootContacts {
    inner: FootContacts,
    needs: (usize, usize),
}

pub(crate) fn poses(what: &str, a: &Poses<'_>) -> PyResult<[Se3; 2]> {
    let a = a.as_array();
    if a.shape() != [2, 4, 4] {
        return Err(PyValueError::new_err(format!(
            "{what} {:?} must be (2, 4, 4), a pose per foot",
            a.shape()
        )));
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{what} are not finite")));
    }
    Ok([0, 1].map(|s| {
        Se3::new(
            Rotation3::from_matrix_unchecked(Matrix3::from_fn(|i, j| a[[s, i, j]])),
            Vector3::new(a[[s, 0, 3]], a[[s, 1, 3]], a[[s, 2, 3]]),
        )
    }))
}

pub(crate) fn indices(what: &str, a: &Indices<'_>) -> PyResult<[[usize; 6]; 2]> {
    let a = a.as_array();
    if a.shape() != [2, 6] {
        return Err(PyValueError::new_err(format!(
            "{what} {:?} must be (2, 6), six joints per foot",
            a.shape()
        )));
    }
    let mut out = [[0; 6]; 2];
    for ((s, j), v) in a.indexed_iter() {
        out[s][j] = usize::try_from(*v)
            .map_err(|_| PyValueError::new_err(format!("{what}[{s}, {j}] = {v} is not an index")))?;
    }
    Ok(out)
}

pub(crate) fn index_list(what: &str, a: &PyArrayLike1<'_, i64, AllowTypeChange>) -> PyResult<Vec<usize>> {
    a.as_array()
        .iter()
        .map(|&i| usize::try_from(i).map_err(|_| PyValueError::new_err(format!("{what} holds {i}, not an index"))))
        .collect()
}

/// Each foot's spheres, an (n, 4) array of centre (body frame) and radius.
fn sphere_tables(a: &[PyArrayLike2<'_, f64, AllowTypeChange>]) -> PyResult<[Spheres; 2]> {
    if a.len() != 2 {
        return Err(PyValueError::new_err(format!(
            "spheres has {} entries: one (n, 4) array per foot",
            a.len()
        )));
    }
    let one = |v: ArrayView2<'_, f64>| -> PyResult<Spheres> {
        if v.ncols() != 4 || v.iter().any(|x| !x.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "spheres {:?} must be (n, 4) and finite: centre x, y, z and radius",
                v.shape()
            )));
        }
        Ok(v.rows()
            .into_iter()
            .map(|r| (Vector3::new(r[0], r[1], r[2]), r[3]))
            .collect())
    };
    Ok([one(a[0].as_array())?, one(a[1].as_array())?])
}

fn ground(normal: (f64, f64, f64), point: (f64, f64, f64)) -> PyResult<GroundPlane> {
    let n = Vector3::new(normal.0, normal.1, normal.2);
    let p = Vector3::new(point.0, point.1, point.2);
    if !(n.iter().chain(p.iter()).all(|x| x.is_finite()) && n.norm() > 1e-9) {
        return Err(PyValueError::new_err(format!(
            "ground normal {normal:?} must be finite and non-zero, ground point {point:?} finite"
        )));
    }
    Ok(GroundPlane { point: p, normal: n })
}

impl PyFootContacts {
    pub(crate) fn inner(&self) -> &FootContacts {
        &self.inner
    }

    /// The parts both kinds of feet share, checked.
    #[allow(clippy::too_many_arguments)]
    fn build(
        model: &PyModel,
        q_map: PyArrayLike1<'_, i64, AllowTypeChange>,
        ankles: [String; 2],
        sensors: Poses<'_>,
        chains: [Chain; 2],
        tau_index: Indices<'_>,
        spheres: Vec<PyArrayLike2<'_, f64, AllowTypeChange>>,
        soles: Poses<'_>,
        plane: GroundPlane,
        min_force: f64,
        rise: f64,
    ) -> PyResult<Self> {
        if !(min_force.is_finite() && rise.is_finite() && rise > 0.0) {
            return Err(PyValueError::new_err(format!(
                "min_force {min_force} must be finite and rise {rise} positive"
            )));
        }
        let rm = model.inner.clone();
        let map = index_list("q_map", &q_map)?;
        if map.len() != rm.nq() {
            return Err(PyValueError::new_err(format!(
                "q_map has {} entries: the model has {} positions",
                map.len(),
                rm.nq()
            )));
        }
        let (se, t, sp, so) = (
            poses("sensors", &sensors)?,
            indices("tau_index", &tau_index)?,
            sphere_tables(&spheres)?,
            poses("soles", &soles)?,
        );
        let mut feet = Vec::new();
        for ((s, chain), spheres) in chains.into_iter().enumerate().zip(sp) {
            let ankle = rm
                .body(&ankles[s])
                .map_err(|e| PyValueError::new_err(format!("ankles: {e}")))?;
            feet.push(Foot {
                ankle,
                sensor: se[s],
                chain,
                tau: t[s],
                spheres,
                sole: so[s],
            });
        }
        let [f0, f1]: [Foot; 2] = feet.try_into().expect("two feet");
        let inner = FootContacts::new([f0, f1], rm, map, plane, min_force, rise);
        let needs = inner.needs();
        Ok(PyFootContacts { inner, needs })
    }
}

#[pymethods]
impl PyFootContacts {
    /// Feet on bushes under the ankle links `ankles` of `model`: `q_map`
    /// (nq of the model) each model position's index in the plant's
    /// positions; `sensors` (2, 4, 4) each ankle sensor's frame and
    /// `mounts` each bush's mount in its ankle link; `q_index` (2, 6) the
    /// bush joints' indices in the plant's positions (x, y, z, yaw, roll,
    /// pitch), `tau_index` in its velocities; `spheres` each pad's (n, 4)
    /// contact spheres and `soles` (2, 4, 4) each sole frame, in the pad's
    /// frame.
    #[staticmethod]
    #[pyo3(signature = (model, q_map, ankles, sensors, mounts, q_index, tau_index, spheres, soles, ground_normal = (0.0, 0.0, 1.0), ground_point = (0.0, 0.0, 0.0), min_force = 1.0, rise = 1e-4))]
    #[allow(clippy::too_many_arguments)]
    fn on_bushes(
        model: &PyModel,
        q_map: PyArrayLike1<'_, i64, AllowTypeChange>,
        ankles: [String; 2],
        sensors: Poses<'_>,
        mounts: Poses<'_>,
        q_index: Indices<'_>,
        tau_index: Indices<'_>,
        spheres: Vec<PyArrayLike2<'_, f64, AllowTypeChange>>,
        soles: Poses<'_>,
        ground_normal: (f64, f64, f64),
        ground_point: (f64, f64, f64),
        min_force: f64,
        rise: f64,
    ) -> PyResult<Self> {
        let (m, q) = (poses("mounts", &mounts)?, indices("q_index", &q_index)?);
        let chains = [0, 1].map(|s| Chain::Bush { mount: m[s], q: q[s] });
        Self::build(
            model,
            q_map,
            ankles,
            sensors,
            chains,
            tau_index,
            spheres,
            soles,
            ground(ground_normal, ground_point)?,
            min_force,
            rise,
        )
    }

    /// Feet that are the ankle links `ankles` of `model`, at the end of its
    /// legs: `joints` (2 × 6 names) each leg's hinges hip to ankle,
    /// `tau_index` (2, 6) their indices in the plant's velocities; the rest
    /// as `on_bushes`, the spheres and soles in the ankle links' frames.
    #[staticmethod]
    #[pyo3(signature = (model, q_map, ankles, sensors, joints, tau_index, spheres, soles, ground_normal = (0.0, 0.0, 1.0), ground_point = (0.0, 0.0, 0.0), min_force = 1.0, rise = 1e-4))]
    #[allow(clippy::too_many_arguments)]
    fn on_legs(
        model: &PyModel,
        q_map: PyArrayLike1<'_, i64, AllowTypeChange>,
        ankles: [String; 2],
        sensors: Poses<'_>,
        joints: [[String; 6]; 2],
        tau_index: Indices<'_>,
        spheres: Vec<PyArrayLike2<'_, f64, AllowTypeChange>>,
        soles: Poses<'_>,
        ground_normal: (f64, f64, f64),
        ground_point: (f64, f64, f64),
        min_force: f64,
        rise: f64,
    ) -> PyResult<Self> {
        let rm = &model.inner;
        let mut chains = Vec::new();
        for leg in &joints {
            let mut js = [0; 6];
            for (k, name) in leg.iter().enumerate() {
                js[k] = rm
                    .joint(name)
                    .map_err(|e| PyValueError::new_err(format!("joints: {e}")))?;
            }
            chains.push(Chain::Leg { joints: js });
        }
        let [c0, c1]: [Chain; 2] = chains.try_into().expect("two legs");
        Self::build(
            model,
            q_map,
            ankles,
            sensors,
            [c0, c1],
            tau_index,
            spheres,
            soles,
            ground(ground_normal, ground_point)?,
            min_force,
            rise,
        )
    }

    /// After a plant step: `tau` the plant's generalized contact forces,
    /// `q` its positions. Returns each foot's force (2, 3), world, and
    /// wrench (2, 6) in its sensor's frame (force, then moment about the
    /// sensor's origin); the centre of pressure on the ground plane, its
    /// margin to the hull of the sole points in the ground and that hull
    /// (None below min_force); the soles' (x, y, yaw) (2, 3); how many sole
    /// points were in the ground when the step began; and whether one
    /// entered or left the ground during the step, or rose by `rise` m or
    /// more in it (the hull, of the points in the ground at both ends, may
    /// then miss one that carried load, or hold one that did not).
    #[allow(clippy::type_complexity)]
    fn update<'py>(&mut self, py: Python<'py>, tau: Array1<'py>, q: Array1<'py>) -> PyResult<PyFootReading> {
        let (t, qa) = (tau.as_array(), q.as_array());
        let (nt, nq) = self.needs;
        if t.len() < nt || qa.len() < nq {
            return Err(PyValueError::new_err(format!(
                "tau ({}) and q ({}) must have at least {nt} and {nq} entries",
                t.len(),
                qa.len()
            )));
        }
        if t.iter().chain(qa.iter()).any(|x| !x.is_finite()) {
            return Err(PyValueError::new_err("tau or q is not finite"));
        }
        let (ts, qs) = (t.to_vec(), qa.to_vec());
        if !self.inner.is_configuration(&qs) {
            return Err(PyValueError::new_err(
                "q is not a configuration: its base quaternion is zero",
            ));
        }
        let r = self.inner.update(&ts, &qs);
        let force = PyArray2::from_owned_array(py, Array2::from_shape_fn((2, 3), |(i, j)| r.force[i][j]));
        let wrench = PyArray2::from_owned_array(py, Array2::from_shape_fn((2, 6), |(i, j)| r.wrench[i][j]));
        let soles = PyArray2::from_owned_array(py, Array2::from_shape_fn((2, 3), |(i, j)| r.soles[i][j]));
        let (cop, margin, hull) = match r.zmp {
            Some(z) => (
                Some(PyArray1::from_slice(py, z.cop.as_slice()).unbind()),
                Some(z.margin),
                Some(crate::support::polygon_array(py, &z.hull).unbind()),
            ),
            None => (None, None, None),
        };
        Ok(PyFootReading {
            force: force.unbind(),
            wrench: wrench.unbind(),
            cop,
            margin,
            hull,
            soles: soles.unbind(),
            ground_contacts: r.ground_contacts,
            uncertain: r.uncertain,
        })
    }
}
