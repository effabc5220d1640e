//! `harness._core.MocapSettings`: a scenario's `[mocap]`, typed, for the
//! harness's simulated motion capture.

use crate::truth::PyPlantSample;
use humanoid_core::mocap::MocapSettings;
use humanoid_core::sim::motion_capture::{Delivery, FrameError};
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
    let m = crate::convert::changed("mocap", base, changes)?;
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
        crate::convert::as_table(py, &self.inner)
    }

    /// Pickled as its keys, so that a run's setup reaches pool workers.
    fn __getnewargs_ex__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        Ok((PyTuple::empty(py), self.as_dict(py)?))
    }

    fn __repr__(&self) -> String {
        format!("MocapSettings({:?})", self.inner)
    }
}

/// A frame the motion capture delivered: stamped `t` (s, the tick's time
/// less the nominal latency), the waist's `x`, `y` (m) and `yaw` (rad) as
/// measured.
#[pyclass(name = "MocapFrame", module = "harness._core", frozen, get_all, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyMocapFrame {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
}

#[pymethods]
impl PyMocapFrame {
    fn __repr__(&self) -> String {
        format!("MocapFrame(t={}, x={}, y={}, yaw={})", self.t, self.x, self.y, self.yaw)
    }
}

/// The true waist the delivery reads: a probe's sample, or (x, y, yaw).
#[derive(FromPyObject)]
pub enum Waist<'py> {
    Sample(PyRef<'py, PyPlantSample>),
    Pose([f64; 3]),
}

/// The frames' delivery to the controller (`humanoid_core::sim::
/// motion_capture`): from `t_first` s every `period` s, stamped `latency`
/// s before their tick, through the marker offset `bias` (x, y m, yaw rad,
/// waist frame), the waist of the last `capacity` ticks kept. Each frame's
/// errors are queued ahead by the harness.
#[pyclass(name = "MocapDelivery", module = "harness._core")]
pub struct PyMocapDelivery {
    inner: Delivery,
}

#[pymethods]
impl PyMocapDelivery {
    #[new]
    fn new(t_first: f64, period: f64, latency: f64, bias: [f64; 3], capacity: usize) -> PyResult<Self> {
        let ok = t_first.is_finite() && t_first >= 0.0 && period.is_finite() && period > 0.0;
        if !(ok && latency.is_finite() && latency >= 0.0 && bias.iter().all(|b| b.is_finite())) {
            return Err(PyValueError::new_err(format!(
                "t_first = {t_first} and latency = {latency} must be finite and non-negative, period = {period} positive and bias = {bias:?} finite"
            )));
        }
        Ok(PyMocapDelivery {
            inner: Delivery::new(t_first, period, latency, bias, capacity),
        })
    }

    /// Queues the errors of the next frames, one row each: `lost` (n,),
    /// `drift` and `white` (n, 3: x, y m, yaw rad), `outlier` (n, 3) where
    /// `has_outlier` (n,), and `arrival` (n,), s.
    fn queue(
        &mut self,
        lost: Vec<bool>,
        drift: Vec<[f64; 3]>,
        white: Vec<[f64; 3]>,
        outlier: Vec<[f64; 3]>,
        has_outlier: Vec<bool>,
        arrival: Vec<f64>,
    ) -> PyResult<()> {
        let n = lost.len();
        if [
            drift.len(),
            white.len(),
            outlier.len(),
            has_outlier.len(),
            arrival.len(),
        ]
        .iter()
        .any(|&m| m != n)
        {
            return Err(PyValueError::new_err(format!(
                "lost, drift, white, outlier, has_outlier and arrival must hold one row per frame: {n}, {}, {}, {}, {}, {}",
                drift.len(),
                white.len(),
                outlier.len(),
                has_outlier.len(),
                arrival.len()
            )));
        }
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let mut errors = Vec::with_capacity(n);
        for k in 0..n {
            if lost[k] {
                errors.push(None);
                continue;
            }
            if !(finite(&drift[k]) && finite(&white[k]) && finite(&outlier[k]) && arrival[k].is_finite()) {
                return Err(PyValueError::new_err(format!("frame row {k} is not finite")));
            }
            errors.push(Some(FrameError {
                drift: drift[k],
                white: white[k],
                outlier: has_outlier[k].then_some(outlier[k]),
                arrival: arrival[k],
            }));
        }
        self.inner.queue(errors);
        Ok(())
    }

    /// Frames whose errors are queued and not yet taken.
    #[getter]
    fn queued(&self) -> usize {
        self.inner.queued()
    }

    /// The tick at `t` s with the true waist: the newest frame landed since
    /// the last tick, or None.
    fn observe(&mut self, t: f64, waist: Waist<'_>) -> PyResult<Option<PyMocapFrame>> {
        let pose = match waist {
            Waist::Sample(s) => s.waist_pose(),
            Waist::Pose(p) => p,
        };
        if !(t.is_finite() && pose.iter().all(|x| x.is_finite())) {
            return Err(PyValueError::new_err(format!(
                "t = {t} and the waist {pose:?} must be finite"
            )));
        }
        let f = self.inner.observe(t, pose).map_err(PyValueError::new_err)?;
        Ok(f.map(|f| PyMocapFrame {
            t: f.t,
            x: f.pose[0],
            y: f.pose[1],
            yaw: f.pose[2],
        }))
    }
}
