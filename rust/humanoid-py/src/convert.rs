//! numpy <-> Rust conversions, TOML <-> Python values, and error mapping
//! shared by every binding.

use humanoid_core::ModelError;
use numpy::ndarray::{Array2, Array3};
use numpy::{AllowTypeChange, PyArray2, PyArray3, PyArrayLike1};
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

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

/// A TOML value as the Python value `tomllib` would give.
pub fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => PyFloat::new(py, *f).into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(a) => {
            PyList::new(py, a.iter().map(|x| toml_to_py(py, x)).collect::<PyResult<Vec<_>>>()?)?.into_any()
        }
        toml::Value::Table(t) => table_to_py(py, t)?.into_any(),
    })
}

pub fn table_to_py<'py>(py: Python<'py>, t: &toml::Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in t {
        d.set_item(k, toml_to_py(py, v)?)?;
    }
    Ok(d)
}

/// A Python value (bool, int, float, str, list, tuple, dict) as TOML; `key`
/// names it in the error.
pub fn py_to_toml(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract().map_err(|_| {
            PyValueError::new_err(format!("{key}: integer {v} is out of range"))
        })?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
        return Ok(toml::Value::Array(
            items.iter().map(|x| py_to_toml(key, x)).collect::<PyResult<_>>()?,
        ));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let k: String = k.extract()?;
            t.insert(k.clone(), py_to_toml(&format!("{key}.{k}"), &x)?);
        }
        return Ok(toml::Value::Table(t));
    }
    Err(PyValueError::new_err(format!(
        "{key} = {v}: a scenario value must be a bool, number, string, list or table"
    )))
}

/// `base` with `changes` (key → value) applied, as the file's `[table]`
/// would hold them: the keys and types are checked by serde, the ranges by
/// the caller.
pub fn changed<T: serde::Serialize + serde::de::DeserializeOwned>(
    table: &str,
    base: &T,
    changes: Option<&Bound<'_, PyDict>>,
) -> PyResult<T> {
    let mut t = toml::Table::try_from(base).map_err(|e| PyValueError::new_err(e.to_string()))?;
    if let Some(d) = changes {
        for (k, v) in d.iter() {
            let k: String = k.extract()?;
            let v = py_to_toml(&format!("{table}.{k}"), &v)?;
            t.insert(k, v);
        }
    }
    t.try_into()
        .map_err(|e: toml::de::Error| PyValueError::new_err(format!("{table}: {}", e.message().trim())))
}

/// Every key of `value` and its value, as its TOML table would hold them.
pub fn as_table<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyDict>> {
    let t = toml::Table::try_from(value).map_err(|e| PyValueError::new_err(e.to_string()))?;
    table_to_py(py, &t)
}
