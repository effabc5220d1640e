//! The planar geometry the harness draws and scores with, the core's own:
//! angle wrapping, SE(2) moves of poses and of the floating base, and the
//! sole's corners at a pose.

use crate::convert::Vec1;
use humanoid_core::footstep::{Side, SoleShape};
use humanoid_core::se2::{wrap_angle, Se2};
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

fn finite(what: &str, xs: &[f64]) -> PyResult<()> {
    if xs.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!("{what} is not finite")))
    }
}

/// Each angle wrapped to (−π, π].
#[pyfunction]
pub fn wrap_angles<'py>(py: Python<'py>, angles: Vec1<'py>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_iter(py, angles.as_array().iter().map(|&a| wrap_angle(a)))
}

/// The floating base's ground pose in q (nq: xyz, quaternion wxyz, ...).
fn base_pose(q: &[f64]) -> PyResult<Se2> {
    if q.len() < 7 {
        return Err(PyValueError::new_err(format!(
            "q has {} entries, not a floating base's 7",
            q.len()
        )));
    }
    finite("q", &q[..7])?;
    let (w, x, y, z) = (q[3], q[4], q[5], q[6]);
    Ok(Se2::new(
        q[0],
        q[1],
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z)),
    ))
}

/// `poses` (n, k ≥ 3, x y yaw in its last three columns) moved as the
/// base's ground pose in `q_own` is moved onto `waist` (x, y, yaw): where
/// a controller's plan falls in the world if its own waist is really at
/// `waist`. The other columns are kept.
#[pyfunction]
pub fn se2_moved<'py>(
    py: Python<'py>,
    poses: PyArrayLike2<'py, f64, AllowTypeChange>,
    waist: (f64, f64, f64),
    q_own: Vec1<'py>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p = poses.as_array();
    let k = p.ncols();
    if k < 3 {
        return Err(PyValueError::new_err(format!(
            "poses have {k} columns: x, y, yaw are the last three"
        )));
    }
    finite("waist", &[waist.0, waist.1, waist.2])?;
    let own = base_pose(&q_own.as_array().to_vec())?;
    let by = Se2::new(waist.0, waist.1, waist.2).compose(&own.inverse());
    let mut out = p.to_owned();
    for mut row in out.rows_mut() {
        let moved = by.compose(&Se2::new(row[k - 3], row[k - 2], row[k - 1]));
        row[k - 3] = moved.x;
        row[k - 2] = moved.y;
        row[k - 1] = moved.theta;
    }
    Ok(PyArray2::from_owned_array(py, out))
}

/// `q` (nq) with its base moved by the SE(2) `offset` (x, y, yaw) about the
/// world origin: the position rotated and shifted, the orientation turned
/// by the yaw about the world's vertical.
#[pyfunction]
pub fn displace_base<'py>(
    py: Python<'py>,
    q: Vec1<'py>,
    offset: (f64, f64, f64),
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let mut out = q.as_array().to_vec();
    base_pose(&out)?;
    let (x, y, yaw) = offset;
    finite("offset", &[x, y, yaw])?;
    let (s, c) = yaw.sin_cos();
    let (px, py_) = (out[0], out[1]);
    out[0] = c * px - s * py_ + x;
    out[1] = s * px + c * py_ + y;
    let (hw, hz) = ((yaw / 2.0).cos(), (yaw / 2.0).sin());
    let (w, qx, qy, qz) = (out[3], out[4], out[5], out[6]);
    // (hw + hz k) ⊗ (w + qx i + qy j + qz k)
    out[3] = hw * w - hz * qz;
    out[4] = hw * qx - hz * qy;
    out[5] = hw * qy + hz * qx;
    out[6] = hw * qz + hz * w;
    Ok(PyArray1::from_vec(py, out))
}

/// The corners (4, 2), counter-clockwise, of a sole `shape` = (front, rear,
/// inner, outer) m on a `side` foot (0 right, 1 left) at `pose` (x, y, yaw).
#[pyfunction]
pub fn sole_corners<'py>(
    py: Python<'py>,
    shape: (f64, f64, f64, f64),
    side: usize,
    pose: (f64, f64, f64),
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let side = match side {
        0 => Side::Right,
        1 => Side::Left,
        other => {
            return Err(PyValueError::new_err(format!(
                "side {other} must be 0 (right) or 1 (left)"
            )))
        }
    };
    let (front, rear, inner, outer) = shape;
    finite("shape", &[front, rear, inner, outer])?;
    finite("pose", &[pose.0, pose.1, pose.2])?;
    let sole = SoleShape {
        front,
        rear,
        inner,
        outer,
        radius: 0.0,
        foot: None,
    };
    let c = sole.corners(side, &Se2::new(pose.0, pose.1, pose.2));
    Ok(PyArray2::from_owned_array(
        py,
        Array2::from_shape_fn((4, 2), |(i, j)| c[i][j]),
    ))
}
