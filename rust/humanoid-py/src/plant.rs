//! `harness._core.PlantSettings` and its parts: a scenario's `[plant]`,
//! typed and checked by the core (`humanoid_core::sim::plant`), for the
//! harness to build the Drake plant from. Each part is also a value the
//! harness makes itself (a seed's drawn plant), built from keyword
//! arguments as its TOML table would hold them, and pickled as them.

use crate::convert::{as_table, changed};
use humanoid_core::sim::plant::{AnkleCompliance, MassError, PlantSettings, Push, RandomDrift, SoleContact, BUSH_AXES};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::collections::BTreeMap;

type Kwargs<'py> = (Bound<'py, PyTuple>, Bound<'py, PyDict>);
type Xyz = (f64, f64, f64);

/// A settings part checked as the whole `[plant]` would check it, with the
/// part in its place.
fn checked(put: impl FnOnce(&mut PlantSettings)) -> PyResult<()> {
    let mut p = PlantSettings::default();
    put(&mut p);
    p.validate().map_err(PyValueError::new_err)
}

/// The bush under each sole, per foot, every figure: stiffness (N/m along
/// x, y, z; N·m/rad about roll, pitch, yaw) and damping (N·s/m; N·m·s/rad)
/// per axis of `BUSH_AXES`. A robot's presets are `Robot.bush_presets`.
#[pyclass(name = "AnkleCompliance", module = "harness._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyAnkleCompliance {
    pub inner: AnkleCompliance,
}

fn axis_key(kind: &str, axis: &str) -> PyResult<String> {
    if BUSH_AXES.contains(&axis) {
        Ok(format!("{kind}_{axis}"))
    } else {
        Err(PyValueError::new_err(format!(
            "{axis:?} is not an axis of the bush: one of {}",
            BUSH_AXES.join(", ")
        )))
    }
}

impl PyAnkleCompliance {
    fn figure(&self, key: &str) -> f64 {
        self.inner
            .figures()
            .iter()
            .find(|(k, _)| *k == key)
            .map_or(f64::NAN, |(_, v)| *v)
    }
}

#[pymethods]
impl PyAnkleCompliance {
    /// Every figure by its key (`stiffness_x=..., damping_x=..., ...`).
    #[new]
    #[pyo3(signature = (**figures))]
    fn new(figures: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut table = toml::Table::new();
        if let Some(d) = figures {
            for (k, v) in d.iter() {
                let k: String = k.extract()?;
                let v = crate::convert::py_to_toml(&format!("plant.ankle_compliance.{k}"), &v)?;
                table.insert(k, v);
            }
        }
        let inner: AnkleCompliance = table
            .try_into()
            .map_err(|e: toml::de::Error| PyValueError::new_err(format!("AnkleCompliance: {}", e.message().trim())))?;
        inner
            .validate("plant.ankle_compliance")
            .map_err(PyValueError::new_err)?;
        Ok(PyAnkleCompliance { inner })
    }
    /// N/m along x, y, z; N·m/rad about roll, pitch, yaw.
    fn stiffness(&self, axis: &str) -> PyResult<f64> {
        Ok(self.figure(&axis_key("stiffness", axis)?))
    }
    /// N·s/m along x, y, z; N·m·s/rad about roll, pitch, yaw.
    fn damping(&self, axis: &str) -> PyResult<f64> {
        Ok(self.figure(&axis_key("damping", axis)?))
    }
    /// Every figure by its key, as `[plant.ankle_compliance]` writes it.
    fn figures(&self) -> BTreeMap<String, f64> {
        self.inner.figures().iter().map(|(k, v)| (k.to_string(), *v)).collect()
    }
    fn __getnewargs_ex__<'py>(&self, py: Python<'py>) -> PyResult<Kwargs<'py>> {
        Ok((PyTuple::empty(py), as_table(py, &self.inner)?))
    }
    fn __repr__(&self) -> String {
        format!("AnkleCompliance({:?})", self.inner)
    }
}

/// A link's mass scale and its centre of mass's shift (m, link frame). A
/// drawn error may go past the file's ranges, so only a positive scale and
/// a finite shift are required here.
#[pyclass(name = "MassError", module = "harness._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyMassError {
    pub inner: MassError,
}

#[pymethods]
impl PyMassError {
    #[new]
    #[pyo3(signature = (scale = 1.0, com_shift = (0.0, 0.0, 0.0)))]
    fn new(scale: f64, com_shift: (f64, f64, f64)) -> PyResult<Self> {
        let com_shift = [com_shift.0, com_shift.1, com_shift.2];
        if !(scale.is_finite() && scale > 0.0 && com_shift.iter().all(|c| c.is_finite())) {
            return Err(PyValueError::new_err(format!(
                "MassError: scale = {scale} must be positive and com_shift = {com_shift:?} finite"
            )));
        }
        Ok(PyMassError {
            inner: MassError { scale, com_shift },
        })
    }
    #[getter]
    fn scale(&self) -> f64 {
        self.inner.scale
    }
    #[getter]
    fn com_shift(&self) -> (f64, f64, f64) {
        let c = self.inner.com_shift;
        (c[0], c[1], c[2])
    }
    fn __getnewargs__(&self) -> (f64, (f64, f64, f64)) {
        (self.inner.scale, self.com_shift())
    }
    fn __repr__(&self) -> String {
        format!("MassError({:?})", self.inner)
    }
}

/// An external force (N) and torque (N·m, about the link's origin) on
/// `link`, world frame, from `time` for `duration` s.
#[pyclass(name = "Push", module = "harness._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyPush {
    pub inner: Push,
}

#[pymethods]
impl PyPush {
    #[new]
    #[pyo3(signature = (time, duration, force, link, torque = (0.0, 0.0, 0.0)))]
    fn new(time: f64, duration: f64, force: (f64, f64, f64), link: String, torque: (f64, f64, f64)) -> PyResult<Self> {
        let inner = Push {
            time,
            duration,
            force: [force.0, force.1, force.2],
            torque: [torque.0, torque.1, torque.2],
            link: Some(link),
        };
        checked(|p| p.pushes.push(inner.clone()))?;
        Ok(PyPush { inner })
    }
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time
    }
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration
    }
    #[getter]
    fn force(&self) -> (f64, f64, f64) {
        let f = self.inner.force;
        (f[0], f[1], f[2])
    }
    #[getter]
    fn torque(&self) -> (f64, f64, f64) {
        let t = self.inner.torque;
        (t[0], t[1], t[2])
    }
    #[getter]
    fn link(&self) -> String {
        self.inner.link.clone().unwrap_or_default()
    }
    /// Every key and its value, as `[[plant.pushes]]` would hold them.
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        as_table(py, &self.inner)
    }
    fn __getnewargs__(&self) -> (f64, f64, Xyz, String, Xyz) {
        (self.time(), self.duration(), self.force(), self.link(), self.torque())
    }
    fn __repr__(&self) -> String {
        format!("Push({:?})", self.inner)
    }
}

/// `[plant.random]`: the spreads of the drift sources drawn per seed
/// (`harness/sim/drift.py` draws them).
#[pyclass(name = "RandomDrift", module = "harness._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyRandomDrift {
    pub inner: RandomDrift,
}

#[pymethods]
impl PyRandomDrift {
    #[new]
    #[pyo3(signature = (**changes))]
    fn new(changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let inner: RandomDrift = changed("plant.random", &RandomDrift::default(), changes)?;
        checked(|p| p.random = Some(inner.clone()))?;
        Ok(PyRandomDrift { inner })
    }
    /// rad, N(0, σ) on each leg joint's zero.
    #[getter]
    fn joint_offset_sigma(&self) -> f64 {
        self.inner.joint_offset_sigma
    }
    /// N(1, σ) on each link's mass.
    #[getter]
    fn mass_scale_sigma(&self) -> f64 {
        self.inner.mass_scale_sigma
    }
    /// m, N(0, σ) per axis on each link's centre of mass.
    #[getter]
    fn com_shift_sigma(&self) -> f64 {
        self.inner.com_shift_sigma
    }
    /// The links drawn, or None for the harness's default.
    #[getter]
    fn mass_links(&self) -> Option<Vec<String>> {
        self.inner.mass_links.clone()
    }
    /// Uniform on [low, high] in place of the fixed friction, or None.
    #[getter]
    fn friction(&self) -> Option<(f64, f64)> {
        self.inner.friction.map(|[lo, hi]| (lo, hi))
    }
    /// Degrees, N(0, σ) per axis on the slope.
    #[getter]
    fn slope_sigma_deg(&self) -> f64 {
        self.inner.slope_sigma_deg
    }
    fn __getnewargs_ex__<'py>(&self, py: Python<'py>) -> PyResult<Kwargs<'py>> {
        Ok((PyTuple::empty(py), as_table(py, &self.inner)?))
    }
    fn __repr__(&self) -> String {
        format!("RandomDrift({:?})", self.inner)
    }
}

/// A scenario's `[plant]` (overrides applied), checked, its names the
/// model's.
#[pyclass(name = "PlantSettings", module = "harness._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyPlantSettings {
    pub inner: PlantSettings,
}

#[pymethods]
impl PyPlantSettings {
    /// The defaults (the nominal robot on its bush, on flat ground) with any
    /// of `[plant]`'s keys given, as its table would hold them; the names
    /// are checked against a model only when a scenario is loaded.
    #[new]
    #[pyo3(signature = (**changes))]
    fn new(changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let inner: PlantSettings = changed("plant", &PlantSettings::default(), changes)?;
        inner.validate().map_err(PyValueError::new_err)?;
        Ok(PyPlantSettings { inner })
    }
    /// Sole-ground Coulomb friction (combined).
    #[getter]
    fn friction(&self) -> f64 {
        self.inner.friction()
    }
    /// Ground tilt, degrees: rising along +x, rising along +y.
    #[getter]
    fn slope_deg(&self) -> (f64, f64) {
        (self.inner.slope_deg[0], self.inner.slope_deg[1])
    }
    /// The bush under each sole; None on rigid ankles, or before a
    /// scenario's robot gave the figures the table leaves to its preset.
    #[getter]
    fn ankle_compliance(&self) -> Option<PyAnkleCompliance> {
        self.inner.bush().map(|inner| PyAnkleCompliance { inner })
    }
    /// The robot's preset the bush's figures start from; None on rigid
    /// ankles or where the scenario gives every figure itself.
    #[getter]
    fn bush_preset(&self) -> Option<String> {
        self.inner.bush_preset().map(str::to_string)
    }
    /// How the soles touch the ground: "corners" or "grid".
    #[getter]
    fn sole_contact(&self) -> String {
        sole_contact_name(self.inner.sole_contact).to_string()
    }
    /// Encoder zero errors per joint, rad.
    #[getter]
    fn joint_offsets(&self) -> BTreeMap<String, f64> {
        self.inner.joint_offsets.clone()
    }
    /// Transmission gain errors per joint.
    #[getter]
    fn joint_scale_errors(&self) -> BTreeMap<String, f64> {
        self.inner.joint_scale_errors.clone()
    }
    #[getter]
    fn mass_errors(&self) -> BTreeMap<String, PyMassError> {
        self.inner
            .mass_errors
            .iter()
            .map(|(b, &inner)| (b.clone(), PyMassError { inner }))
            .collect()
    }
    #[getter]
    fn pushes(&self) -> Vec<PyPush> {
        self.inner.pushes.iter().map(|p| PyPush { inner: p.clone() }).collect()
    }
    /// Still to be drawn per seed; None when there is none.
    #[getter]
    fn random(&self) -> Option<PyRandomDrift> {
        self.inner.random.clone().map(|inner| PyRandomDrift { inner })
    }
    /// Raises ValueError for a push the plant cannot apply as written on a
    /// `plant_dt` s step in a walk that ends at `walk_end` s.
    fn check_pushes(&self, plant_dt: f64, walk_end: f64) -> PyResult<()> {
        self.inner
            .check_pushes(plant_dt, walk_end)
            .map_err(PyValueError::new_err)
    }
    fn __repr__(&self) -> String {
        format!("PlantSettings({:?})", self.inner)
    }
}

pub fn sole_contact_name(c: SoleContact) -> &'static str {
    match c {
        SoleContact::Corners => "corners",
        SoleContact::Grid => "grid",
    }
}

pub fn sole_contact(name: &str) -> PyResult<SoleContact> {
    match name {
        "corners" => Ok(SoleContact::Corners),
        "grid" => Ok(SoleContact::Grid),
        _ => Err(PyValueError::new_err(format!(
            "sole_contact = {name:?}: must be \"corners\" or \"grid\""
        ))),
    }
}
