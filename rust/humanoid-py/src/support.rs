//! Support-polygon geometry for the measured ZMP, vectorised in Rust so the
//! per-tick Python stays small.

use humanoid_core::support::{contact_zmp as core_contact_zmp, signed_distance, GroundPlane};
use nalgebra::{Vector2, Vector3};
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Centre of pressure of point contacts on the ground plane through
/// `ground_point` with normal `ground_normal` (default: z = 0), the convex
/// hull of the loaded contact points and the CoP's signed margin to it
/// (positive inside), in world x, y. `points`, `forces`: (n, 3) in world.
/// Returns None below `min_force` N normal to the ground.
#[pyfunction]
#[pyo3(signature = (points, forces, ground_normal = (0.0, 0.0, 1.0), ground_point = (0.0, 0.0, 0.0), min_force = 1.0))]
pub fn contact_zmp<'py>(
    py: Python<'py>,
    points: PyArrayLike2<'py, f64, AllowTypeChange>,
    forces: PyArrayLike2<'py, f64, AllowTypeChange>,
    ground_normal: (f64, f64, f64),
    ground_point: (f64, f64, f64),
    min_force: f64,
) -> PyResult<Option<(Bound<'py, PyArray1<f64>>, f64, Bound<'py, PyArray2<f64>>)>> {
    let (p, f) = (points.as_array(), forces.as_array());
    if p.ncols() != 3 || f.ncols() != 3 || p.nrows() != f.nrows() {
        return Err(PyValueError::new_err(format!("points {:?} and forces {:?} must both be (n, 3)", p.shape(), f.shape())));
    }
    if p.iter().chain(f.iter()).any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err("contact points or forces are not finite"));
    }
    let normal = Vector3::new(ground_normal.0, ground_normal.1, ground_normal.2);
    let point = Vector3::new(ground_point.0, ground_point.1, ground_point.2);
    if !(normal.iter().chain(point.iter()).all(|x| x.is_finite()) && normal.norm() > 1e-9) {
        return Err(PyValueError::new_err(format!("ground normal {ground_normal:?} must be finite and non-zero, ground point {ground_point:?} finite")));
    }
    let ground = GroundPlane { point, normal: normal.normalize() };
    let pts: Vec<Vector3<f64>> = p.rows().into_iter().map(|r| Vector3::new(r[0], r[1], r[2])).collect();
    let fs: Vec<Vector3<f64>> = f.rows().into_iter().map(|r| Vector3::new(r[0], r[1], r[2])).collect();
    Ok(core_contact_zmp(&pts, &fs, &ground, min_force).map(|z| {
        let hull = Array2::from_shape_fn((z.hull.len(), 2), |(i, j)| z.hull[i][j]);
        (PyArray1::from_slice(py, z.cop.as_slice()), z.margin, PyArray2::from_owned_array(py, hull))
    }))
}

/// Signed distance from `point` (2) to the convex polygon `hull` (m, 2),
/// either orientation: positive inside.
#[pyfunction]
pub fn polygon_margin(point: PyArrayLike1<'_, f64, AllowTypeChange>, hull: PyArrayLike2<'_, f64, AllowTypeChange>) -> PyResult<f64> {
    let (p, h) = (point.as_array(), hull.as_array());
    if p.len() != 2 || h.ncols() != 2 {
        return Err(PyValueError::new_err(format!("point {:?} must be (2,) and hull {:?} (m, 2)", p.shape(), h.shape())));
    }
    if p.iter().chain(h.iter()).any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err("point or hull is not finite"));
    }
    let hull: Vec<Vector2<f64>> = h.rows().into_iter().map(|r| Vector2::new(r[0], r[1])).collect();
    Ok(signed_distance(&Vector2::new(p[0], p[1]), &hull))
}
