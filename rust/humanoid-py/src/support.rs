//! The support-polygon geometry of the measured ZMP, vectorised in Rust so
//! the per-tick Python stays small.

use humanoid_core::support::{convex_hull, signed_distance, CopWindow};
use nalgebra::Vector2;
use numpy::ndarray::{Array2, ArrayView2};
use numpy::{AllowTypeChange, PyArray2, PyArrayLike1, PyArrayLike2};

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The CoP window's score at one tick: the mean `cop` (x, y) over its
/// ticks, the `hull` (m, 2) of every contact they loaded, and the mean's
/// signed `margin` to it, m (positive inside).
#[pyclass(name = "CopScore", module = "harness._core", frozen, get_all)]
pub struct PyCopScore {
    pub cop: (f64, f64),
    pub hull: Py<PyArray2<f64>>,
    pub margin: f64,
}

/// Signed distance from `point` (2) to the convex polygon `hull` (m, 2),
/// either orientation: positive inside.
#[pyfunction]
pub fn polygon_margin(
    point: PyArrayLike1<'_, f64, AllowTypeChange>,
    hull: PyArrayLike2<'_, f64, AllowTypeChange>,
) -> PyResult<f64> {
    let (p, h) = (point.as_array(), hull.as_array());
    if p.len() != 2 || h.ncols() != 2 {
        return Err(PyValueError::new_err(format!(
            "point {:?} must be (2,) and hull {:?} (m, 2)",
            p.shape(),
            h.shape()
        )));
    }
    if p.iter().chain(h.iter()).any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err("point or hull is not finite"));
    }
    Ok(signed_distance(&Vector2::new(p[0], p[1]), &xy_rows(&h)))
}

/// The convex hull (m, 2), counter-clockwise, of `points` (n, 2): the
/// support polygon of every contact point loaded over a window of ticks.
#[pyfunction]
pub fn support_hull<'py>(
    py: Python<'py>,
    points: PyArrayLike2<'py, f64, AllowTypeChange>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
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
pub(crate) fn xy_rows(a: &ArrayView2<'_, f64>) -> Vec<Vector2<f64>> {
    a.rows().into_iter().map(|r| Vector2::new(r[0], r[1])).collect()
}

/// A polygon's vertices as an (m, 2) array.
pub(crate) fn polygon_array<'py>(py: Python<'py>, poly: &[Vector2<f64>]) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(py, Array2::from_shape_fn((poly.len(), 2), |(i, j)| poly[i][j]))
}

/// `harness._core.CopWindow`: the measured CoP averaged over the last
/// `ticks` ticks and scored against the hull of the contacts those ticks
/// loaded (`humanoid_core::support::CopWindow`).
#[pyclass(name = "CopWindow", module = "harness._core")]
pub struct PyCopWindow {
    inner: CopWindow,
}

#[pymethods]
impl PyCopWindow {
    #[new]
    fn new(ticks: usize) -> PyResult<Self> {
        if ticks == 0 {
            return Err(PyValueError::new_err("ticks must be at least 1"));
        }
        Ok(PyCopWindow {
            inner: CopWindow::new(ticks),
        })
    }

    /// This tick's CoP (2) and hull (m, 2), both None in the air: the mean
    /// CoP (x, y), the window's hull and the mean's signed margin to it;
    /// None in the air, which clears the window.
    #[pyo3(signature = (cop, hull))]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        cop: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
        hull: Option<PyArrayLike2<'py, f64, AllowTypeChange>>,
    ) -> PyResult<Option<PyCopScore>> {
        let sample = match (cop, hull) {
            (Some(c), Some(h)) => {
                let (c, h) = (c.as_array(), h.as_array());
                if c.len() != 2 || h.ncols() != 2 || c.iter().chain(h.iter()).any(|x| !x.is_finite()) {
                    return Err(PyValueError::new_err(format!(
                        "cop {:?} must be (2,) and hull {:?} (m, 2), finite",
                        c.shape(),
                        h.shape()
                    )));
                }
                Some((Vector2::new(c[0], c[1]), xy_rows(&h)))
            }
            (None, None) => None,
            _ => {
                return Err(PyValueError::new_err(
                    "cop and hull must both be given, or both None (in the air)",
                ))
            }
        };
        Ok(self.inner.update(sample).map(|(m, h, margin)| PyCopScore {
            cop: (m.x, m.y),
            hull: polygon_array(py, &h).unbind(),
            margin,
        }))
    }
}
