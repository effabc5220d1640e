//! Thin PyO3 layer over humanoid-core: the private module `harness._core`.
//! Every entry point validates its input and returns a Python exception
//! naming the problem; nothing here panics.

mod controller;
mod convert;
mod ik;
mod model;
mod plan;
mod support;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let sole = humanoid_core::footstep::SoleShape::HRP2;
    // (front, rear, inner, outer) of the sole around its frame, m: the plots
    // and the footstep checks draw the same rectangle.
    m.add("SOLE_SHAPE", (sole.front, sole.rear, sole.inner, sole.outer))?;
    m.add_class::<model::PyModel>()?;
    m.add_class::<plan::PyScenario>()?;
    m.add_class::<plan::PyPlan>()?;
    m.add_class::<ik::PyInverseGeometry>()?;
    m.add_class::<controller::PyController>()?;
    m.add_function(wrap_pyfunction!(support::contact_zmp, m)?)?;
    m.add_function(wrap_pyfunction!(support::polygon_margin, m)?)?;
    Ok(())
}
