//! Thin PyO3 layer over humanoid-core: the private module `harness._core`.
//! Every entry point validates its input and returns a Python exception
//! naming the problem; nothing here panics.

mod body_state;
mod controller;
mod convert;
mod foot_contact;
mod geometry;
mod ik;
mod mocap;
mod model;
mod observers;
mod plan;
mod plant;
mod robot;
mod sensor_models;
mod support;
mod truth;

use humanoid_core::keyword::Keyword;
use pyo3::prelude::*;

/// The words a one-word setting takes, in the core's order.
fn words<T: Keyword>() -> Vec<&'static str> {
    T::ALL.iter().map(|k| k.word()).collect()
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("CONTROL_PERIOD", humanoid_core::gait::CONTROL_PERIOD)?;
    m.add("GRAVITY", humanoid_core::gait::GRAVITY)?;
    m.add("BUSH_AXES", humanoid_core::sim::plant::BUSH_AXES.to_vec())?;
    m.add("MODES", humanoid_core::controller::Mode::NAMES.to_vec())?;
    m.add(
        "EXPECT_KEYS",
        humanoid_core::expect::keys()
            .into_iter()
            .map(|(k, _)| k)
            .collect::<Vec<_>>(),
    )?;
    m.add("VALIDATORS", words::<humanoid_core::correction::Validator>())?;
    m.add_function(wrap_pyfunction!(controller::mode_reads, m)?)?;
    m.add_function(wrap_pyfunction!(plan::scenario_robot, m)?)?;
    m.add_class::<model::PyModel>()?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<plan::PyScenario>()?;
    m.add_class::<plan::PyBound>()?;
    m.add_class::<mocap::PyMocapSettings>()?;
    m.add_class::<plant::PyPlantSettings>()?;
    m.add_class::<plant::PyAnkleCompliance>()?;
    m.add_class::<plant::PyMassError>()?;
    m.add_class::<plant::PyPush>()?;
    m.add_class::<plant::PyRandomDrift>()?;
    m.add_class::<mocap::PyMocapDelivery>()?;
    m.add_class::<mocap::PyMocapFrame>()?;
    m.add_class::<plan::PyPlan>()?;
    m.add_class::<ik::PyInverseGeometry>()?;
    m.add_class::<controller::PyController>()?;
    m.add_class::<controller::PyTick>()?;
    m.add_class::<controller::PyTaskErrors>()?;
    m.add_class::<controller::PyDecision>()?;
    m.add_class::<body_state::PyBodyState>()?;
    m.add_class::<foot_contact::PyFootContacts>()?;
    m.add_class::<sensor_models::PySensorModels>()?;
    m.add_class::<sensor_models::PySensorReadings>()?;
    m.add_class::<support::PyCopWindow>()?;
    m.add_class::<support::PyCopScore>()?;
    m.add_class::<foot_contact::PyFootReading>()?;
    m.add_class::<body_state::PyBodyReading>()?;
    m.add_class::<truth::PyTruthReader>()?;
    m.add_class::<truth::PyPlantSample>()?;
    m.add_class::<observers::PyTickLog>()?;
    m.add_class::<observers::PyZmpScore>()?;
    m.add_class::<observers::PyLandings>()?;
    m.add_class::<ik::PyIkSolution>()?;
    m.add_class::<controller::PyPhase>()?;
    m.add_class::<controller::PySide>()?;
    m.add_class::<controller::PyVerdict>()?;
    m.add_function(wrap_pyfunction!(geometry::wrap_angles, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::se2_moved, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::displace_base, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::sole_corners, m)?)?;
    m.add_function(wrap_pyfunction!(support::polygon_margin, m)?)?;
    m.add_function(wrap_pyfunction!(support::support_hull, m)?)?;
    Ok(())
}
