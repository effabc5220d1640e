//! `harness._core.MocapSettings`: a scenario's `[mocap]`, typed, for the
//! harness's simulated motion capture.

use crate::convert::{py_to_toml, table_to_py};
use humanoid_core::mocap::MocapSettings;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// `[mocap]`'s settings (the core's `MocapSettings`): rate (Hz),
/// synchronized, latency and latency_jitter (s), sigma_xy, sigma_yaw,
/// correlated_sigma_xy, correlated_sigma_yaw (m, rad, 1σ),
/// correlation_time (s), bias_xy, bias_yaw (m, rad, 1σ), dropout,
/// outlier_rate (probabilities), outlier_magnitude (m and rad), blackout
/// ((start, end) s, or None), enabled.
#[pyclass(name = "MocapSettings", module = "harness._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyMocapSettings {
    pub inner: MocapSettings,
}

/// `base` with `changes` (key → value) applied and checked, as the file's
/// `[mocap]` table would be.
fn changed(base: &MocapSettings, changes: Option<&Bound<'_, PyDict>>) -> PyResult<MocapSettings> {
    let mut t = toml::Table::try_from(base).map_err(|e| PyValueError::new_err(e.to_string()))?;
    if let Some(d) = changes {
        for (k, v) in d.iter() {
            let k: String = k.extract()?;
            let v = py_to_toml(&format!("mocap.{k}"), &v)?;
            t.insert(k, v);
        }
    }
    let m: MocapSettings = t
        .try_into()
        .map_err(|e: toml::de::Error| PyValueError::new_err(format!("mocap: {}", e.message().trim())))?;
    m.validate().map_err(PyValueError::new_err)?;
    Ok(m)
}

#[pymethods]
impl PyMocapSettings {
    /// The defaults, with any of the keys above given.
    #[new]
    #[pyo3(signature = (**changes))]
    fn new(changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Ok(PyMocapSettings {
            inner: changed(&MocapSettings::default(), changes)?,
        })
    }

    /// These settings with some keys changed.
    #[pyo3(signature = (**changes))]
    fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Ok(PyMocapSettings {
            inner: changed(&self.inner, changes)?,
        })
    }

    #[getter]
    fn rate(&self) -> f64 {
        self.inner.rate
    }
    #[getter]
    fn synchronized(&self) -> bool {
        self.inner.synchronized
    }
    #[getter]
    fn latency(&self) -> f64 {
        self.inner.latency
    }
    #[getter]
    fn latency_jitter(&self) -> f64 {
        self.inner.latency_jitter
    }
    #[getter]
    fn sigma_xy(&self) -> f64 {
        self.inner.sigma_xy
    }
    #[getter]
    fn sigma_yaw(&self) -> f64 {
        self.inner.sigma_yaw
    }
    #[getter]
    fn correlated_sigma_xy(&self) -> f64 {
        self.inner.correlated_sigma_xy
    }
    #[getter]
    fn correlated_sigma_yaw(&self) -> f64 {
        self.inner.correlated_sigma_yaw
    }
    #[getter]
    fn correlation_time(&self) -> f64 {
        self.inner.correlation_time
    }
    #[getter]
    fn bias_xy(&self) -> f64 {
        self.inner.bias_xy
    }
    #[getter]
    fn bias_yaw(&self) -> f64 {
        self.inner.bias_yaw
    }
    #[getter]
    fn dropout(&self) -> f64 {
        self.inner.dropout
    }
    #[getter]
    fn outlier_rate(&self) -> f64 {
        self.inner.outlier_rate
    }
    #[getter]
    fn outlier_magnitude(&self) -> f64 {
        self.inner.outlier_magnitude
    }
    #[getter]
    fn blackout(&self) -> Option<(f64, f64)> {
        self.inner.blackout.map(|[a, b]| (a, b))
    }
    #[getter]
    fn enabled(&self) -> bool {
        self.inner.enabled
    }

    /// Every key and its value, as the `[mocap]` table would hold them
    /// (blackout as [start, end], absent when there is none).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = toml::Table::try_from(self.inner).map_err(|e| PyValueError::new_err(e.to_string()))?;
        table_to_py(py, &t)
    }

    /// Pickled as its keys, so that a run's setup reaches pool workers.
    fn __getnewargs_ex__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        Ok((PyTuple::empty(py), self.as_dict(py)?))
    }

    fn __repr__(&self) -> String {
        format!("MocapSettings({:?})", self.inner)
    }
}
