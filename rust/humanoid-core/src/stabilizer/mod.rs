//! HRP-2's walking stabilizer, after Kajita et al., "Biped walking
//! stabilization based on linear inverted pendulum tracking", IROS 2010, and
//! Caron et al.'s lipm_walking_controller (ICRA 2019), one part per module:
//!
//! - `dcm`: DCM tracking (PI) gives a desired ZMP from the estimated DCM;
//! - `distribution`: that ZMP made feasible and split between the feet;
//! - `foot_force`: the feet's heights so the normal forces share as split;
//! - `cop`: each loaded foot tilted so its CoP tracks its desired one;
//! - `feedforward`: the bush's compression under the desired forces,
//!   taken out of the feet's heights before the feedback sees it;
//! - `com`: the CoM target shifted against the ZMP error (off by default).
//!
//! It works on the plan's references and hands the inverse geometry small
//! offsets; the paper's correction (footsteps, CoM Δ(t)) rides on the
//! references unchanged. Each part has `enabled`, so a test can show what
//! it does.

pub mod com;
pub mod cop;
pub mod dcm;
pub mod distribution;
pub mod feedforward;
pub mod foot_force;

use crate::estimator::Estimate;
use crate::footstep::SoleShape;
use crate::plan::TickReference;
use crate::se2::Se2;
use crate::sensors::FootContacts;
use com::{ComAdmittance, ComSettings};
use cop::{CopControl, CopSettings};
use dcm::{DcmSettings, DcmTracking};
use feedforward::FeedforwardSettings;
use foot_force::{FootForceControl, FootForceSettings};
use nalgebra::Vector2;
use serde::Deserialize;

/// `[controller.stabilizer]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StabilizerSettings {
    pub dcm: DcmSettings,
    pub cop: CopSettings,
    pub foot_force: FootForceSettings,
    pub com: ComSettings,
    pub feedforward: FeedforwardSettings,
    /// The desired ZMP is kept this far inside the support polygon, m.
    pub zmp_margin: f64,
}

impl Default for StabilizerSettings {
    fn default() -> Self {
        StabilizerSettings { dcm: DcmSettings::default(), cop: CopSettings::default(), foot_force: FootForceSettings::default(), com: ComSettings::default(), feedforward: FeedforwardSettings::default(), zmp_margin: 0.01 }
    }
}

impl StabilizerSettings {
    pub fn validate(&self) -> Result<(), String> {
        self.dcm.validate()?;
        self.cop.validate()?;
        self.foot_force.validate()?;
        self.com.validate()?;
        self.feedforward.validate()?;
        crate::error::check("controller.stabilizer", "zmp_margin", self.zmp_margin, 0.0, 0.05)
    }
}

/// What the stabilizer adds to one tick's references.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilizerOutput {
    /// The reference DCM, world.
    pub dcm_reference: Vector2<f64>,
    /// The desired ZMP, inside the support polygon, world.
    pub zmp_desired: Vector2<f64>,
    /// Sole height offset z_R − z_L, m.
    pub foot_dz: f64,
    /// (roll, pitch) added to each sole target, [right, left], rad.
    pub foot_tilts: [Vector2<f64>; 2],
    /// Added to the CoM target (x, y), m.
    pub com_offset: Vector2<f64>,
}

pub struct Stabilizer {
    pub settings: StabilizerSettings,
    /// The robot's weight, N: what the feet carry between them.
    weight: f64,
    dcm: DcmTracking,
    cop: CopControl,
    foot_force: FootForceControl,
    com: ComAdmittance,
}

impl Stabilizer {
    /// `mass`: the robot's, kg.
    pub fn new(settings: StabilizerSettings, mass: f64) -> Self {
        Stabilizer { settings, weight: mass * crate::gait::GRAVITY, dcm: DcmTracking::new(settings.dcm), cop: CopControl::new(settings.cop), foot_force: FootForceControl::new(settings.foot_force), com: ComAdmittance::new(settings.com) }
    }

    /// One period: the reference, the estimate (none without an IMU and
    /// encoders) and the feet's measured contacts (none without F/T sensors).
    pub fn update(&mut self, r: &TickReference, estimate: Option<&Estimate>, feet: Option<&FootContacts>, sole: &SoleShape, omega: f64, dt: f64) -> StabilizerOutput {
        let dcm_reference = r.com.xy() + r.com_velocity.xy() / omega;
        let wanted = self.dcm.update(r.zmp, dcm_reference, estimate.map(|e| e.dcm), omega, dt);
        let split = distribution::distribute(wanted, r, sole, self.settings.zmp_margin);
        let foot_dz = self.foot_force.update(split.right_share, feet.map(|f| f.normal_forces), dt);
        let poses = [Se2::from_se3(&r.feet[0].pose), Se2::from_se3(&r.feet[1].pose)];
        let measured = [0, 1].map(|i| feet.and_then(|f| f.cops[i].map(|c| (c, f.normal_forces[i]))));
        let foot_tilts = self.cop.update(poses, split.cops, measured, dt);
        let forces = [split.right_share * self.weight, (1.0 - split.right_share) * self.weight];
        let dz_ff = self.settings.feedforward.height_difference(forces);
        let com_offset = self.com.update(split.zmp, feet.and_then(|f| f.zmp), dt);
        StabilizerOutput { dcm_reference, zmp_desired: split.zmp, foot_dz: foot_dz + dz_ff, foot_tilts, com_offset }
    }
}
