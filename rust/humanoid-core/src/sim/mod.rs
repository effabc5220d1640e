//! The simulated robot: how it differs from the controller's (`plant`,
//! a scenario's `[plant]`), and the harness's measurements of it, in Rust
//! because they run after every plant step: what the ground does to the feet
//! (`foot_contact`), the robot's true waist, IMU and centre of mass
//! (`body_state`), what the robot's sensors and the motion capture make of
//! the truth (`sensor_models`, `motion_capture`), its touchdowns
//! (`landings`) and how its measured ZMP and DCM are scored (`zmp_score`). The controller never uses them; it sees the sensors'
//! outputs only.

pub mod body_state;
pub mod foot_contact;
pub mod landings;
pub mod motion_capture;
pub mod plant;
pub mod sensor_models;
pub mod zmp_score;
