//! Inverse geometry as a sequence of small QPs, in the spirit of Pink/mink:
//! tasks give an error and a Jacobian ([`task`]), limits give bounds
//! ([`limits`]), and the solver step ([`solver`]) assembles them and calls
//! Clarabel ([`qp`]) when a bound could bind.

pub mod limits;
pub mod qp;
pub mod solver;
pub mod task;

pub use solver::{IkError, IkResult, IkSettings, IkStatus, IkTargets, InverseGeometry, TaskErrors};
