//! Pure-Rust core of the humanoid trajectory-following controller.
//!
//! Data flows one way: a footstep plan becomes a reference trajectory, the
//! correction reshapes it from motion-capture estimates, and inverse geometry
//! turns each tick's targets into joint targets. `sim` holds the harness's
//! measurements of the simulated robot, which the controller never uses.

pub mod bush;
pub mod controller;
pub mod correction;
pub mod cubic;
pub mod dynamics_filter;
pub mod error;
pub mod estimator;
pub mod exact_arrays;
pub mod expect;
pub mod footstep;
pub mod gait;
pub mod ik;
pub mod keyword;
pub mod kinematics;
pub mod lipm;
pub mod mocap;
pub mod model;
pub mod naive;
pub mod obstacle;
pub mod plan;
pub mod planner;
pub mod posture;
pub mod robot;
pub mod scenario;
pub mod se2;
pub mod se3;
pub mod sensors;
pub mod sim;
pub mod stabilizer;
pub mod support;
pub mod swing;
pub mod urdf;

pub use error::ModelError;
pub use kinematics::Kinematics;
pub use model::RobotModel;
pub use se2::Se2;
pub use se3::Se3;
