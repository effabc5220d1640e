//! numpy <-> Rust conversions and error mapping shared by every binding.

use humanoid_core::ModelError;
use numpy::ndarray::{Array2, Array3};
use numpy::{AllowTypeChange, PyArray2, PyArray3, PyArrayLike1};
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;

pub type Vec1<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;

pub fn to_vec(a: &Vec1<'_>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

pub fn model_err(e: ModelError) -> PyErr {
    match e {
        ModelError::Io { .. } => PyFileNotFoundError::new_err(e.to_string()),
        other => PyValueError::new_err(other.to_string()),
    }
}

pub fn matrix_to_py<'py, R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    py: Python<'py>,
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> Bound<'py, PyArray2<f64>> {
    let arr = Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]);
    PyArray2::from_owned_array(py, arr)
}

pub fn matrices_to_py<'py>(py: Python<'py>, ms: &[nalgebra::Matrix4<f64>]) -> Bound<'py, PyArray3<f64>> {
    let arr = Array3::from_shape_fn((ms.len(), 4, 4), |(k, i, j)| ms[k][(i, j)]);
    PyArray3::from_owned_array(py, arr)
}
