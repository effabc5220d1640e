//! `harness._core.SensorModels`: the robot's sensors from the plant's
//! truth, one call per control period (`harness/sim/sensors.py` holds the
//! figures and draws the noise).

use humanoid_core::sim::sensor_models::{Calibration, ImuMotion, Noise, SensorModels};
use nalgebra::{Matrix3, Rotation3, Vector3};
use numpy::{AllowTypeChange, PyArray1, PyArrayLike1, PyArrayLike2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::truth::PyPlantSample;

type Array1<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;

fn fixed<const N: usize>(what: &str, a: &Array1<'_>) -> PyResult<[f64; N]> {
    let v = a.as_array();
    if v.len() != N || v.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{what} has {} entries: expected {N} finite numbers",
            v.len()
        )));
    }
    Ok(std::array::from_fn(|i| v[i]))
}

fn finite(what: &str, a: Option<Array1<'_>>) -> PyResult<Option<Vec<f64>>> {
    let Some(a) = a else { return Ok(None) };
    let v = a.as_array().to_vec();
    if v.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{what} is not finite")));
    }
    Ok(Some(v))
}

#[pyclass(name = "SensorModels", module = "harness._core")]
pub struct PySensorModels {
    inner: SensorModels,
}

#[pymethods]
impl PySensorModels {
    /// `period` s; the force/torque sensors' bias and white noise (12: right
    /// force, moment, left force, moment), the IMU's (6: gyro, then
    /// accelerometer); the joints' calibration `offsets` and `gains` (actuator
    /// order, None for none); the encoders' resolution, rad.
    #[new]
    #[pyo3(signature = (period, ft_bias, ft_white, imu_bias, imu_white, offsets = None, gains = None, encoder_step = 1e-5))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        period: f64,
        ft_bias: Array1<'_>,
        ft_white: Array1<'_>,
        imu_bias: Array1<'_>,
        imu_white: Array1<'_>,
        offsets: Option<Array1<'_>>,
        gains: Option<Array1<'_>>,
        encoder_step: f64,
    ) -> PyResult<Self> {
        if !(period.is_finite() && period > 0.0 && encoder_step.is_finite() && encoder_step > 0.0) {
            return Err(PyValueError::new_err(format!(
                "period {period} and encoder_step {encoder_step} must be positive"
            )));
        }
        let ft = Noise {
            bias: fixed("ft_bias", &ft_bias)?,
            white: fixed("ft_white", &ft_white)?,
        };
        let imu = Noise {
            bias: fixed("imu_bias", &imu_bias)?,
            white: fixed("imu_white", &imu_white)?,
        };
        let calibration = Calibration {
            offsets: finite("offsets", offsets)?,
            gains: finite("gains", gains)?,
        };
        if let Some(g) = &calibration.gains {
            if let Some(bad) = g.iter().find(|g| **g == 0.0) {
                return Err(PyValueError::new_err(format!(
                    "gains holds {bad}: a joint's transmission scale cannot be zero"
                )));
            }
        }
        Ok(PySensorModels {
            inner: SensorModels::new(period, ft, imu, calibration, encoder_step),
        })
    }

    /// From the true ankle wrenches (12, or (2, 6): force, moment per foot,
    /// sensor frames), the IMU frame's rotation (3, 3), angular and linear
    /// velocity (world), the joints' true angles (actuator order) and
    /// standard normal samples n_ft (12) and n_imu (6). Called once per
    /// control period.
    #[allow(clippy::too_many_arguments)]
    fn read<'py>(
        &mut self,
        py: Python<'py>,
        wrenches: PyArrayLike2<'py, f64, AllowTypeChange>,
        rotation: PyArrayLike2<'py, f64, AllowTypeChange>,
        omega: Array1<'py>,
        velocity: Array1<'py>,
        joints: Array1<'py>,
        n_ft: Array1<'py>,
        n_imu: Array1<'py>,
    ) -> PyResult<PySensorReadings> {
        let w = wrenches.as_array();
        if w.len() != 12 || w.iter().any(|x| !x.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "wrenches {:?} must be (2, 6) and finite",
                w.shape()
            )));
        }
        let r = rotation.as_array();
        if r.shape() != [3, 3] || r.iter().any(|x| !x.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "rotation {:?} must be (3, 3) and finite",
                r.shape()
            )));
        }
        let flat: Vec<f64> = w.iter().copied().collect();
        let wr: [f64; 12] = flat.try_into().expect("12 entries");
        let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_fn(|a, b| r[[a, b]]));
        let motion = ImuMotion {
            rotation,
            omega: Vector3::from(fixed::<3>("omega", &omega)?),
            velocity: Vector3::from(fixed::<3>("velocity", &velocity)?),
        };
        self.measure(py, &wr, &motion, &joints.as_array().to_vec(), &n_ft, &n_imu)
    }

    /// `read` from the plant's true state as the probe sampled it.
    fn read_truth(
        &mut self,
        py: Python<'_>,
        truth: PyRef<'_, PyPlantSample>,
        n_ft: Array1<'_>,
        n_imu: Array1<'_>,
    ) -> PyResult<PySensorReadings> {
        let w = &truth.feet.wrench;
        let wr: [f64; 12] = std::array::from_fn(|i| w[i / 6][i % 6]);
        let motion = ImuMotion {
            rotation: truth.body.imu.rotation,
            omega: truth.body.imu_velocity.0,
            velocity: truth.body.imu_velocity.1,
        };
        self.measure(py, &wr, &motion, &truth.joints, &n_ft, &n_imu)
    }
}

impl PySensorModels {
    fn measure(
        &mut self,
        py: Python<'_>,
        wrenches: &[f64; 12],
        motion: &ImuMotion,
        joints: &[f64],
        n_ft: &Array1<'_>,
        n_imu: &Array1<'_>,
    ) -> PyResult<PySensorReadings> {
        let c = &self.inner.calibration;
        if c.offsets
            .as_ref()
            .or(c.gains.as_ref())
            .is_some_and(|o| o.len() != joints.len())
            || joints.iter().any(|x| !x.is_finite())
        {
            return Err(PyValueError::new_err(format!(
                "joints has {} entries: one finite angle per calibrated joint",
                joints.len()
            )));
        }
        let out = self
            .inner
            .read(wrenches, motion, joints, &fixed("n_ft", n_ft)?, &fixed("n_imu", n_imu)?);
        Ok(PySensorReadings {
            force_torque: PyArray1::from_slice(py, &out.force_torque).unbind(),
            imu: PyArray1::from_slice(py, &out.imu).unbind(),
            encoders: PyArray1::from_vec(py, out.encoders).unbind(),
        })
    }
}

/// One control period's sensor readings: `force_torque` (12: right force,
/// moment, left force, moment, N and N·m, each sensor's frame), `imu` (6:
/// gyro rad/s, specific force m/s², IMU frame) and `encoders` (the angles
/// the servos believe their joints at, actuator order).
#[pyclass(name = "SensorReadings", module = "harness._core", frozen, get_all)]
pub struct PySensorReadings {
    pub force_torque: Py<PyArray1<f64>>,
    pub imu: Py<PyArray1<f64>>,
    pub encoders: Py<PyArray1<f64>>,
}
