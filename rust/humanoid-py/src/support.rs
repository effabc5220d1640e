//! The plant's contacts summed and the support-polygon geometry of the
//! measured ZMP, vectorised in Rust so the per-tick Python stays small.

use humanoid_core::support::{contact_zmp as core_contact_zmp, convex_hull, foot_loads, signed_distance, GroundPlane};
use nalgebra::{Matrix3, Vector2, Vector3};
use numpy::ndarray::{Array2, ArrayView2};
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayLike3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// What the plant's point contacts on the ground add up to, in one call per
/// tick: each foot's total force (world) and its wrench at its ankle
/// sensor, in the sensor's frame (force, then moment about the sensor's
/// origin; summed in contact order), and the centre of pressure on the ground plane through `ground_point`
/// with normal `ground_normal`, the convex hull of the loaded points and
/// the CoP's signed margin to it (positive inside, world x, y; None below
/// `min_force` N normal to the ground). `points`, `forces`: (n, 3) in
/// world, the force on the robot; `feet`: (n,) 0 right, 1 left, −1
/// neither; `sensors`: (2, 4, 4), each sensor's pose in the world.
#[pyfunction]
#[pyo3(signature = (points, forces, feet, sensors, ground_normal = (0.0, 0.0, 1.0), ground_point = (0.0, 0.0, 0.0), min_force = 1.0))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn ground_contacts<'py>(
    py: Python<'py>,
    points: PyArrayLike2<'py, f64, AllowTypeChange>,
    forces: PyArrayLike2<'py, f64, AllowTypeChange>,
    feet: PyArrayLike1<'py, i64, AllowTypeChange>,
    sensors: PyArrayLike3<'py, f64, AllowTypeChange>,
    ground_normal: (f64, f64, f64),
    ground_point: (f64, f64, f64),
    min_force: f64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, Option<(Bound<'py, PyArray1<f64>>, f64, Bound<'py, PyArray2<f64>>)>)> {
    let (p, f, side, o) = (points.as_array(), forces.as_array(), feet.as_array(), sensors.as_array());
    if p.ncols() != 3 || f.ncols() != 3 || p.nrows() != f.nrows() || side.len() != p.nrows() {
        return Err(PyValueError::new_err(format!("points {:?} and forces {:?} must both be (n, 3), feet {:?} (n,)", p.shape(), f.shape(), side.shape())));
    }
    if o.shape() != [2, 4, 4] {
        return Err(PyValueError::new_err(format!("sensors {:?} must be (2, 4, 4), each sensor's pose", o.shape())));
    }
    if p.iter().chain(f.iter()).chain(o.iter()).any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err("contact points, forces or sensor poses are not finite"));
    }
    if let Some(bad) = side.iter().find(|s| !(-1..=1).contains(*s)) {
        return Err(PyValueError::new_err(format!("feet holds {bad}: each contact's foot must be 0 (right), 1 (left) or -1 (neither)")));
    }
    let normal = Vector3::new(ground_normal.0, ground_normal.1, ground_normal.2);
    let point = Vector3::new(ground_point.0, ground_point.1, ground_point.2);
    if !(normal.iter().chain(point.iter()).all(|x| x.is_finite()) && normal.norm() > 1e-9) {
        return Err(PyValueError::new_err(format!("ground normal {ground_normal:?} must be finite and non-zero, ground point {ground_point:?} finite")));
    }
    let ground = GroundPlane { point, normal: normal.normalize() };
    let pts: Vec<Vector3<f64>> = p.rows().into_iter().map(|r| Vector3::new(r[0], r[1], r[2])).collect();
    let fs: Vec<Vector3<f64>> = f.rows().into_iter().map(|r| Vector3::new(r[0], r[1], r[2])).collect();
    let foot: Vec<Option<usize>> = side.iter().map(|s| usize::try_from(*s).ok()).collect();
    let origin = |i: usize| Vector3::new(o[[i, 0, 3]], o[[i, 1, 3]], o[[i, 2, 3]]);
    let rotation = |i: usize| Matrix3::from_fn(|r, c| o[[i, r, c]]);
    let loads = foot_loads(&pts, &fs, &foot, &[origin(0), origin(1)]);
    let force = PyArray2::from_owned_array(py, Array2::from_shape_fn((2, 3), |(i, j)| loads.force[i][j]));
    let w = loads.in_frames(&[rotation(0), rotation(1)]);
    let wrenches = PyArray2::from_owned_array(py, Array2::from_shape_fn((2, 6), |(i, j)| w[i][j]));
    let zmp = core_contact_zmp(&pts, &fs, &ground, min_force).map(|z| (PyArray1::from_slice(py, z.cop.as_slice()), z.margin, polygon_array(py, &z.hull)));
    Ok((force, wrenches, zmp))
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
    Ok(signed_distance(&Vector2::new(p[0], p[1]), &xy_rows(&h)))
}

/// The convex hull (m, 2), counter-clockwise, of `points` (n, 2): the
/// support polygon of every contact point loaded over a window of ticks.
#[pyfunction]
pub fn support_hull<'py>(py: Python<'py>, points: PyArrayLike2<'py, f64, AllowTypeChange>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p = points.as_array();
    if p.ncols() != 2 {
        return Err(PyValueError::new_err(format!("points {:?} must be (n, 2)", p.shape())));
    }
    if p.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err("points are not finite"));
    }
    Ok(polygon_array(py, &convex_hull(&xy_rows(&p))))
}

/// The rows of an (n, 2) array as points.
fn xy_rows(a: &ArrayView2<'_, f64>) -> Vec<Vector2<f64>> {
    a.rows().into_iter().map(|r| Vector2::new(r[0], r[1])).collect()
}

/// A polygon's vertices as an (m, 2) array.
fn polygon_array<'py>(py: Python<'py>, poly: &[Vector2<f64>]) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(py, Array2::from_shape_fn((poly.len(), 2), |(i, j)| poly[i][j]))
}
