//! The loop's per-tick observers that run on every control period,
//! `harness._core.TickLog` and `ZmpScore` (`harness/sim/observers.py` holds
//! the others): each reads the tick's `Tick` and `PlantSample` in Rust,
//! keeps its preallocated arrays and gives them up to the last tick.

use crate::controller::{PyPhase, PySide, PyTick};
use crate::support::polygon_array;
use crate::truth::PyPlantSample;
use humanoid_core::footstep::Side;
use humanoid_core::sim::landings::{Hysteresis, Landings};
use humanoid_core::sim::zmp_score::{PlantTick, ZmpScore};
use nalgebra::Vector2;
use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// `n` rows of `shape` values each, flat, to be handed out as an (n, *shape) array.
struct Column {
    shape: Vec<usize>,
    width: usize,
    values: Vec<f64>,
}

impl Column {
    fn new(n: usize, shape: &[usize], fill: f64) -> Self {
        let width = shape.iter().product();
        Column {
            shape: shape.to_vec(),
            width,
            values: vec![fill; n * width],
        }
    }

    fn row(&mut self, k: usize) -> &mut [f64] {
        &mut self.values[k * self.width..(k + 1) * self.width]
    }

    fn set(&mut self, k: usize, v: &[f64]) {
        self.row(k).copy_from_slice(v);
    }

    fn array<'py>(&self, py: Python<'py>, last: usize) -> Bound<'py, PyArrayDyn<f64>> {
        let mut shape = vec![last];
        shape.extend(&self.shape);
        let a = ArrayD::from_shape_vec(IxDyn(&shape), self.values[..last * self.width].to_vec())
            .expect("the column holds `last` rows");
        PyArrayDyn::from_owned_array(py, a)
    }
}

fn check_tick(k: usize, n: usize) -> PyResult<()> {
    if k >= n {
        return Err(PyValueError::new_err(format!(
            "tick {k} is past the {n} ticks observed"
        )));
    }
    Ok(())
}

fn check_last(last: usize, n: usize) -> PyResult<()> {
    if last > n {
        return Err(PyValueError::new_err(format!(
            "last = {last} is past the {n} ticks observed"
        )));
    }
    Ok(())
}

/// The controller's references and the plant's waist, tick by tick: the
/// `RunRecord` fields waist, ref_zmp, ref_com, support (−1 in double
/// support, 0 right, 1 left), ik_status, ik_active_limits, foot_dz,
/// zmp_desired, zmp_measured, dcm_ref, dcm_est, bush (None on rigid
/// ankles), soles (each sole's x, y, yaw on the ground), foot_shifts (the
/// shear feedforward's move of each ankle's target, x, y), naive_offset,
/// commands (targets and velocities, None unless kept) and
/// swings_completed (the swing phases the controller finished).
#[pyclass(name = "TickLog", module = "harness._core")]
pub struct PyTickLog {
    n: usize,
    n_joints: usize,
    columns: Vec<(&'static str, Column)>,
    support: Vec<i64>,
    active: Vec<i64>,
    status: Vec<&'static str>,
    bush: Option<Column>,
    commands: Option<Column>,
    /// The last tick's phase and footstep, and the swings finished.
    last: (PyPhase, usize),
    swings: usize,
}

const BASE: usize = 0;
const REF_ZMP: usize = 1;
const REF_COM: usize = 2;
const FOOT_DZ: usize = 3;
const ZMP_DESIRED: usize = 4;
const ZMP_MEASURED: usize = 5;
const DCM_REF: usize = 6;
const DCM_EST: usize = 7;
const NAIVE: usize = 8;
const SOLES: usize = 9;
const FOOT_SHIFTS: usize = 10;

#[pymethods]
impl PyTickLog {
    #[new]
    fn new(n: usize, n_joints: usize, keep_commands: bool, bush: bool) -> Self {
        let nan = f64::NAN;
        let columns = vec![
            ("waist", Column::new(n, &[3], nan)),
            ("ref_zmp", Column::new(n, &[2], nan)),
            ("ref_com", Column::new(n, &[3], nan)),
            ("foot_dz", Column::new(n, &[], 0.0)),
            ("zmp_desired", Column::new(n, &[2], nan)),
            ("zmp_measured", Column::new(n, &[2], nan)),
            ("dcm_ref", Column::new(n, &[2], nan)),
            ("dcm_est", Column::new(n, &[2], nan)),
            ("naive_offset", Column::new(n, &[3], 0.0)),
            ("soles", Column::new(n, &[2, 3], nan)),
            ("foot_shifts", Column::new(n, &[2, 2], 0.0)),
        ];
        PyTickLog {
            n,
            n_joints,
            columns,
            support: vec![-1; n],
            active: vec![0; n],
            status: Vec::with_capacity(n),
            bush: bush.then(|| Column::new(n, &[2, 6], nan)),
            commands: keep_commands.then(|| Column::new(n, &[2, n_joints], 0.0)),
            last: (PyPhase::Standing, 0),
            swings: 0,
        }
    }

    /// Tick `k` (time `t`, unused here): the controller's output `out` and
    /// the plant's state `s` after the step.
    #[allow(unused_variables)]
    fn observe(&mut self, k: usize, t: f64, out: &Bound<'_, PyTick>, s: PyRef<'_, PyPlantSample>) -> PyResult<()> {
        check_tick(k, self.n)?;
        if self.status.len() != k {
            return Err(PyValueError::new_err(format!(
                "tick {k} observed after tick {}: a log is filled in order",
                self.status.len() as i64 - 1
            )));
        }
        let o = out.get();
        let c = &mut self.columns;
        c[BASE].1.set(k, &s.waist_pose());
        c[REF_ZMP].1.set(k, &[o.zmp.0, o.zmp.1]);
        c[REF_COM].1.set(k, &[o.com.0, o.com.1, o.com.2]);
        c[FOOT_DZ].1.set(k, &[o.foot_dz]);
        c[ZMP_DESIRED].1.set(k, &[o.zmp_desired.0, o.zmp_desired.1]);
        if let Some(z) = o.zmp_measured {
            c[ZMP_MEASURED].1.set(k, &[z.0, z.1]);
        }
        c[DCM_REF].1.set(k, &[o.dcm_ref.0, o.dcm_ref.1]);
        if let Some(d) = o.dcm_est {
            c[DCM_EST].1.set(k, &[d.0, d.1]);
        }
        c[NAIVE]
            .1
            .set(k, &[o.naive_offset.0, o.naive_offset.1, o.naive_offset.2]);
        let f = &s.feet.soles;
        c[SOLES]
            .1
            .set(k, &[f[0][0], f[0][1], f[0][2], f[1][0], f[1][1], f[1][2]]);
        let d = o.foot_shifts;
        c[FOOT_SHIFTS].1.set(k, &[d.0, d.1, d.2, d.3]);
        self.support[k] = match o.support {
            None => -1,
            Some(PySide::Right) => 0,
            Some(PySide::Left) => 1,
        };
        self.active[k] = o.active_limits as i64;
        self.status.push(o.status);
        let single = PyPhase::SingleSupport;
        if self.last.0 == single && (o.phase != single || o.step != self.last.1) {
            self.swings += 1;
        }
        self.last = (o.phase, o.step);
        if let (Some(col), Some(b)) = (self.bush.as_mut(), s.bush.as_ref()) {
            let row = col.row(k);
            row[..6].copy_from_slice(&b[0]);
            row[6..].copy_from_slice(&b[1]);
        }
        if let Some(col) = self.commands.as_mut() {
            let py = out.py();
            let (targets, velocities) = (o.targets.bind(py).readonly(), o.velocities.bind(py).readonly());
            let (tg, vl) = (targets.as_slice()?, velocities.as_slice()?);
            if tg.len() != self.n_joints || vl.len() != self.n_joints {
                return Err(PyValueError::new_err(format!(
                    "the tick drives {} joints, not the {} logged",
                    tg.len(),
                    self.n_joints
                )));
            }
            let row = col.row(k);
            row[..tg.len()].copy_from_slice(tg);
            row[tg.len()..].copy_from_slice(vl);
        }
        Ok(())
    }

    /// The record's fields, ticks 0 to `last` − 1.
    fn fields<'py>(&self, py: Python<'py>, last: usize) -> PyResult<Bound<'py, PyDict>> {
        check_last(last, self.n)?;
        let d = PyDict::new(py);
        for (name, col) in &self.columns {
            d.set_item(*name, col.array(py, last))?;
        }
        d.set_item("support", numpy::PyArray1::from_slice(py, &self.support[..last]))?;
        d.set_item(
            "ik_active_limits",
            numpy::PyArray1::from_slice(py, &self.active[..last]),
        )?;
        d.set_item(
            "ik_status",
            PyList::new(py, &self.status[..last.min(self.status.len())])?,
        )?;
        d.set_item("bush", self.bush.as_ref().map(|c| c.array(py, last)))?;
        d.set_item("commands", self.commands.as_ref().map(|c| c.array(py, last)))?;
        d.set_item("swings_completed", self.swings)?;
        Ok(d)
    }
}

/// The measured CoP averaged over `ticks` and scored against the support of
/// those ticks, it and the plant's DCM moved into the plan's frame as the
/// estimator anchors its own (`humanoid_core::sim::zmp_score`): the
/// `RunRecord` fields cop, margin, hulls, dcm_true and zmp_anchored (NaN,
/// or None for a hull, in the air). `omega` (1/s) and `min_contact_force`
/// (N) are the controller's.
#[pyclass(name = "ZmpScore", module = "harness._core")]
pub struct PyZmpScore {
    n: usize,
    score: ZmpScore,
    cop: Column,
    margin: Column,
    dcm_true: Column,
    zmp_anchored: Column,
    zmp_desired_window: Column,
    hulls: Vec<Option<Vec<Vector2<f64>>>>,
}

#[pymethods]
impl PyZmpScore {
    #[new]
    fn new(n: usize, ticks: usize, omega: f64, min_contact_force: f64) -> PyResult<Self> {
        if ticks == 0
            || !(omega.is_finite() && omega > 0.0)
            || !(min_contact_force.is_finite() && min_contact_force >= 0.0)
        {
            return Err(PyValueError::new_err(format!(
                "ticks = {ticks} must be at least 1, omega = {omega} positive and min_contact_force = {min_contact_force} non-negative"
            )));
        }
        let nan = f64::NAN;
        Ok(PyZmpScore {
            n,
            score: ZmpScore::new(ticks, omega, min_contact_force),
            cop: Column::new(n, &[2], nan),
            margin: Column::new(n, &[], nan),
            dcm_true: Column::new(n, &[2], nan),
            zmp_anchored: Column::new(n, &[2], nan),
            zmp_desired_window: Column::new(n, &[2], nan),
            hulls: vec![None; n],
        })
    }

    /// Tick `k` (time `t`, unused here): the controller's output `out` (its
    /// planned soles and support) and the plant's state `s` after the step.
    #[allow(unused_variables)]
    fn observe(&mut self, k: usize, t: f64, out: &Bound<'_, PyTick>, s: PyRef<'_, PyPlantSample>) -> PyResult<()> {
        check_tick(k, self.n)?;
        let o = out.get();
        let f = &s.feet;
        let contact = match (s.cop_point(), s.support()) {
            (Some(c), Some(h)) => Some((c, h.clone())),
            _ => None,
        };
        let scored = self.score.observe(PlantTick {
            contact,
            normal_forces: [f.force[0].z, f.force[1].z],
            soles: f.soles.map(|p| Vector2::new(p[0], p[1])),
            planned_soles: [
                Vector2::new(o.feet_xy.0, o.feet_xy.1),
                Vector2::new(o.feet_xy.2, o.feet_xy.3),
            ],
            support: o.support.map(|side| match side {
                PySide::Right => Side::Right,
                PySide::Left => Side::Left,
            }),
            com: s.body.com.xy(),
            com_velocity: s.body.com_velocity.xy(),
            desired_zmp: Vector2::new(o.zmp_desired.0, o.zmp_desired.1),
        });
        self.dcm_true.set(k, scored.dcm.as_slice());
        if let Some(z) = scored.zmp {
            self.cop.set(k, z.cop.as_slice());
            self.margin.set(k, &[z.margin]);
            self.zmp_anchored.set(k, z.anchored.as_slice());
            self.zmp_desired_window.set(k, z.desired.as_slice());
            self.hulls[k] = Some(z.hull);
        }
        Ok(())
    }

    /// The record's fields, ticks 0 to `last` − 1.
    fn fields<'py>(&self, py: Python<'py>, last: usize) -> PyResult<Bound<'py, PyDict>> {
        check_last(last, self.n)?;
        let d = PyDict::new(py);
        d.set_item("cop", self.cop.array(py, last))?;
        d.set_item("margin", self.margin.array(py, last))?;
        d.set_item("dcm_true", self.dcm_true.array(py, last))?;
        d.set_item("zmp_anchored", self.zmp_anchored.array(py, last))?;
        d.set_item("zmp_desired_window", self.zmp_desired_window.array(py, last))?;
        let hulls: Vec<Option<Bound<'py, _>>> = self.hulls[..last]
            .iter()
            .map(|h| h.as_ref().map(|h| polygon_array(py, h)))
            .collect();
        d.set_item("hulls", PyList::new(py, hulls)?)?;
        Ok(d)
    }
}

/// Touchdowns in the plant (`humanoid_core::sim::landings`) paired with
/// the plan's `footsteps` (n, 4: side, x, y, yaw) as it started: the
/// `RunRecord` fields landings ((step, side, planned (3,), actual (3,))),
/// relandings and landing_times (s, on `dt` s ticks).
#[pyclass(name = "Landings", module = "harness._core")]
pub struct PyLandings {
    inner: Landings,
    dt: f64,
    /// The soles at the last tick observed, for the footprints still due.
    soles: [[f64; 3]; 2],
}

#[pymethods]
impl PyLandings {
    #[new]
    fn new(footsteps: numpy::PyReadonlyArray2<'_, f64>, dt: f64) -> PyResult<Self> {
        let f = footsteps.as_array();
        if f.ncols() != 4 || f.iter().any(|x| !x.is_finite()) || f.column(0).iter().any(|&s| s != 0.0 && s != 1.0) {
            return Err(PyValueError::new_err(format!(
                "footsteps {:?} must be (n, 4): side 0 or 1, x, y, yaw, finite",
                f.shape()
            )));
        }
        let steps = f
            .rows()
            .into_iter()
            .map(|r| (r[0] as usize, [r[1], r[2], r[3]]))
            .collect();
        Ok(PyLandings {
            inner: Landings::new(steps, Hysteresis::default()),
            dt,
            soles: [[0.0; 3]; 2],
        })
    }

    /// Tick `k` (time `t`, unused here): the controller's output `out` (its
    /// phase and footstep) and the plant's state `s` after the step.
    #[allow(unused_variables)]
    fn observe(&mut self, k: usize, t: f64, out: &Bound<'_, PyTick>, s: PyRef<'_, PyPlantSample>) {
        let o = out.get();
        let f = &s.feet;
        self.soles = f.soles;
        self.inner.observe(
            k,
            o.phase == PyPhase::SingleSupport,
            o.step,
            [f.force[0].z, f.force[1].z],
            &f.soles,
        );
    }

    /// The footprints still due, read where the soles are now (at the walk's end).
    fn read(&mut self) {
        self.inner.read(None, &self.soles);
    }

    #[allow(unused_variables)]
    fn fields<'py>(&self, py: Python<'py>, last: usize) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let landings = self
            .inner
            .landings
            .iter()
            .map(|l| {
                (
                    l.step,
                    l.side,
                    numpy::PyArray1::from_slice(py, &l.planned),
                    numpy::PyArray1::from_slice(py, &l.actual),
                )
            })
            .collect::<Vec<_>>();
        d.set_item("landings", PyList::new(py, landings)?)?;
        d.set_item("relandings", self.inner.relandings)?;
        let times: Vec<f64> = self
            .inner
            .landings
            .iter()
            .map(|l| (l.tick + 1) as f64 * self.dt)
            .collect();
        d.set_item("landing_times", times)?;
        Ok(d)
    }
}
