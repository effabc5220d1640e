//! HRP-2's walking stabilizer, after Kajita et al., "Biped walking
//! stabilization based on linear inverted pendulum tracking", IROS 2010, and
//! Caron et al.'s lipm_walking_controller (ICRA 2019), one part per module:
//!
//! - `dcm`: DCM tracking (PI) gives a desired ZMP from the estimated DCM;
//! - `distribution`: that ZMP made feasible and split between the feet;
//! - `foot_force`: the feet's heights so the normal forces share as split;
//! - `cop`: each loaded foot tilted so its CoP tracks its desired one;
//! - `feedforward`: the bush's compression under the desired forces,
//!   taken out of the feet's heights before the feedback sees it, and
//!   (with `shear`) its shear under the plan's, out of their positions;
//! - `com`: the CoM target shifted against the ZMP error (off by default);
//! - `swing_turn`: the swing foot's target turned with the stance foot's
//!   tilt, which turns the body about the flat sole;
//! - `leaky`: the leaky integrator the DCM integral, the foot tilts and the
//!   CoM offset are.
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
pub mod leaky;
pub mod swing_turn;

use crate::bush::BushModel;
use crate::estimator::Estimate;
use crate::footstep::SoleShape;
use crate::plan::TickReference;
use crate::se2::Se2;
use crate::sensors::FootContacts;
use com::{ComAdmittance, ComSettings};
use cop::{CopControl, CopSettings};
use dcm::{DcmSettings, DcmTracking};
use feedforward::{FeedforwardSettings, ShearFeedforward};
use foot_force::{FootForceControl, FootForceSettings};
use nalgebra::Vector2;
use serde::Deserialize;
use swing_turn::{SwingTurn, SwingTurnControl, SwingTurnSettings};

/// `[controller.stabilizer]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StabilizerSettings {
    pub dcm: DcmSettings,
    pub cop: CopSettings,
    pub foot_force: FootForceSettings,
    pub com: ComSettings,
    pub feedforward: FeedforwardSettings,
    pub swing_turn: SwingTurnSettings,
    /// The desired ZMP is kept this far inside the support polygon, m.
    pub zmp_margin: f64,
}

impl Default for StabilizerSettings {
    fn default() -> Self {
        StabilizerSettings {
            dcm: DcmSettings::default(),
            cop: CopSettings::default(),
            foot_force: FootForceSettings::default(),
            com: ComSettings::default(),
            feedforward: FeedforwardSettings::default(),
            swing_turn: SwingTurnSettings::default(),
            zmp_margin: 0.01,
        }
    }
}

impl StabilizerSettings {
    pub fn validate(&self) -> Result<(), String> {
        self.dcm.validate()?;
        self.cop.validate()?;
        self.foot_force.validate()?;
        self.com.validate()?;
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
    /// Added to each sole target (x, y), [right, left], m: the bush's
    /// predicted shear.
    pub foot_shifts: [Vector2<f64>; 2],
    /// The other foot's target turned with a stance foot's tilt.
    pub swing_turn: Option<SwingTurn>,
}

pub struct Stabilizer {
    pub settings: StabilizerSettings,
    /// The robot's weight, N: what the feet carry between them.
    weight: f64,
    dcm: DcmTracking,
    cop: CopControl,
    foot_force: FootForceControl,
    com: ComAdmittance,
    /// The controller's model of its bush.
    bush: BushModel,
    shear: ShearFeedforward,
    swing_turn: SwingTurnControl,
}

impl Stabilizer {
    /// `mass`: the robot's, kg; `bush`: the controller's model of its bush.
    pub fn new(settings: StabilizerSettings, mass: f64, bush: &BushModel) -> Self {
        Stabilizer {
            settings,
            weight: mass * crate::gait::GRAVITY,
            dcm: DcmTracking::new(settings.dcm),
            cop: CopControl::new(settings.cop),
            foot_force: FootForceControl::new(settings.foot_force),
            com: ComAdmittance::new(settings.com),
            bush: *bush,
            shear: ShearFeedforward::default(),
            swing_turn: SwingTurnControl::new(settings.swing_turn),
        }
    }

    /// One period: the reference, the estimate (none without an IMU and
    /// encoders) and the feet's measured contacts (none without F/T sensors).
    pub fn update(
        &mut self,
        r: &TickReference,
        estimate: Option<&Estimate>,
        feet: Option<&FootContacts>,
        sole: &SoleShape,
        omega: f64,
        dt: f64,
    ) -> StabilizerOutput {
        let dcm_reference = r.com.xy() + r.com_velocity.xy() / omega;
        let wanted = self
            .dcm
            .update(r.zmp, dcm_reference, estimate.map(|e| e.dcm), omega, dt);
        let split = distribution::distribute(wanted, r, sole, self.settings.zmp_margin);
        let foot_dz = self
            .foot_force
            .update(split.right_share, feet.map(|f| f.normal_forces), dt);
        let poses = [Se2::from_se3(&r.feet[0].pose), Se2::from_se3(&r.feet[1].pose)];
        let measured = [0, 1].map(|i| feet.and_then(|f| f.cops[i].map(|c| (c, f.normal_forces[i]))));
        let foot_tilts = self.cop.update(poses, split.cops, measured, dt);
        let swing_turn = self.swing_turn.update(r, foot_tilts);
        let forces = [split.right_share * self.weight, (1.0 - split.right_share) * self.weight];
        let dz_ff = self
            .settings
            .feedforward
            .height_difference(forces, self.bush.stiffness_z);
        let com_offset = self.com.update(split.zmp, feet.and_then(|f| f.zmp), dt);
        // The plan's CoM acceleration, not ω²·(c − p): over a correction's
        // CoM transition c carries Eq. 7's Δ, which no force moves.
        let ground_force = r.com_acceleration.xy() * (self.weight / crate::gait::GRAVITY);
        let loaded = split.cops.map(|c| c.is_some());
        let foot_shifts = self
            .shear
            .update(&self.settings.feedforward, &self.bush, ground_force, loaded, poses, dt);
        StabilizerOutput {
            dcm_reference,
            zmp_desired: split.zmp,
            foot_dz: foot_dz + dz_ff,
            foot_tilts,
            com_offset,
            foot_shifts,
            swing_turn,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::footstep::Side;
    use crate::plan::{PhaseKind, WalkingPlan};

    /// HRP-2's mass in the model, kg.
    const MASS: f64 = 56.868;

    /// The first tick of the plan's walk (past its start) that `pick` takes.
    fn first(plan: &WalkingPlan, pick: impl Fn(&TickReference) -> bool) -> TickReference {
        (1..plan.n_ticks())
            .map(|k| plan.sample(k as f64 * 0.005))
            .find(|r| r.phase != PhaseKind::Standing && pick(r))
            .expect("the walk has such a tick")
    }

    fn estimate_at(dcm: Vector2<f64>, r: &TickReference) -> Estimate {
        Estimate {
            com: r.com,
            com_velocity: r.com_velocity,
            dcm,
            base_tilt: Vector2::zeros(),
            weights: [0.5, 0.5],
        }
    }

    /// A robot on its reference DCM ξ = c + ċ/ω gets the reference ZMP
    /// back, in a single support where the CoM moves fast (so a DCM
    /// reference without its velocity term, or with it scaled the wrong
    /// way, would move the ZMP); one 1 cm ahead of it is pushed back by a
    /// ZMP ahead.
    #[test]
    fn the_reference_dcm_leaves_the_reference_zmp() {
        let plan = crate::correction::tests::plan();
        let omega = plan.gait.omega();
        let r = first(&plan, |r| {
            r.phase == PhaseKind::SingleSupport && r.com_velocity.xy().norm() > 0.1
        });
        let settings = StabilizerSettings::default();
        let on_it = r.com.xy() + r.com_velocity.xy() / omega;
        let reference = distribution::distribute(r.zmp, &r, &plan.sole, settings.zmp_margin).zmp;
        let out = Stabilizer::new(settings, MASS, &BushModel::default()).update(
            &r,
            Some(&estimate_at(on_it, &r)),
            None,
            &plan.sole,
            omega,
            0.005,
        );
        assert!(
            (out.zmp_desired - reference).norm() < 1e-12,
            "{} vs {}",
            out.zmp_desired,
            reference
        );
        assert!((out.dcm_reference - on_it).norm() < 1e-12);
        let ahead = Stabilizer::new(settings, MASS, &BushModel::default()).update(
            &r,
            Some(&estimate_at(on_it + Vector2::new(0.01, 0.0), &r)),
            None,
            &plan.sole,
            omega,
            0.005,
        );
        assert!(
            ahead.zmp_desired.x > reference.x,
            "{} vs {}",
            ahead.zmp_desired,
            reference
        );
    }

    /// In single support the stance bush carries the whole weight m·g and
    /// gives m·g/k_z: the stance foot goes down by that much (z_R − z_L is
    /// negative on the right foot), with no force measurement to trim it.
    #[test]
    fn single_support_lowers_the_stance_foot_by_the_weight_over_its_bush() {
        let plan = crate::correction::tests::plan();
        let settings = StabilizerSettings::default();
        let bush = BushModel {
            stiffness_z: Some(4e4),
            ..BushModel::default()
        };
        let compression = MASS * crate::gait::GRAVITY / 4e4;
        for (support, sign) in [(Side::Right, -1.0), (Side::Left, 1.0)] {
            let r = first(&plan, |r| {
                r.phase == PhaseKind::SingleSupport && r.support == Some(support)
            });
            let out =
                Stabilizer::new(settings, MASS, &bush).update(&r, None, None, &plan.sole, plan.gait.omega(), 0.005);
            assert!(
                (out.foot_dz - sign * compression).abs() < 1e-12,
                "{support:?}: {} vs {}",
                out.foot_dz,
                sign * compression
            );
        }
        let mut rigid = settings;
        rigid.feedforward.enabled = false;
        let r = first(&plan, |r| r.phase == PhaseKind::SingleSupport);
        assert_eq!(
            Stabilizer::new(rigid, MASS, &bush)
                .update(&r, None, None, &plan.sole, plan.gait.omega(), 0.005)
                .foot_dz,
            0.0
        );
    }

    /// Each part's settings are checked through the whole table's, with
    /// the part's name in the message.
    #[test]
    fn every_part_is_validated() {
        let ok = StabilizerSettings::default();
        assert_eq!(ok.validate(), Ok(()));
        let mut bad = [ok; 5];
        bad[0].dcm.gain_p = -1.0;
        bad[1].cop.admittance[1] = f64::NAN;
        bad[2].foot_force.limit = 1.0;
        bad[3].com.leak_time = 0.0;
        bad[4].zmp_margin = 0.2;
        for (s, part) in bad.iter().zip(["dcm", "cop", "foot_force", "com", "zmp_margin"]) {
            let e = s.validate().expect_err(part);
            assert!(e.contains(part), "{part}: {e}");
        }
    }
}
