//! The harness's measurements of the simulated robot, in Rust because they
//! run after every plant step: what the ground does to the feet
//! (`foot_contact`), the robot's true waist, IMU and centre of mass
//! (`body_state`) and what the robot's sensors make of the truth
//! (`sensor_models`). The controller never uses them; it sees their
//! outputs only.

pub mod body_state;
pub mod foot_contact;
pub mod sensor_models;
