//! The robot's state as its own sensors tell it: the chest attitude from the
//! IMU, the CoM, its velocity and the divergent component of motion (DCM)
//! from the encoders and that attitude, anchored at the support foot or feet
//! in proportion to the normal force each carries.
//!
//! Why this form (Kajita et al., IROS 2010, §III-A): on HRP-2 the bush under
//! each sole tilts under load; the joints do not see it, the IMU does. Taking
//! the attitude from the IMU and the joint angles from the encoders, the CoM
//! relative to a sole frame is right up to the bush's vertical deflection,
//! and the bush's tilt shows up as the body's attitude. The sole is taken to
//! be where the plan put it (that is what the reference is relative to), so
//! the DCM error is the error relative to the feet the robot stands on.
//!
//! The bush's shear is the one deflection the IMU cannot see: it moves the
//! ankle over its sole without tilting anything. With `bush_shear` the
//! anchor is moved by it, as the controller's bush model reads it from the
//! ankle sensors (the horizontal force over the stiffness, `bush`). On
//! HRP-2's identified bush (Kx 4034 N/m) the robot rocks fore and aft on
//! it by ±5 mm a step, near the step rate, and the DCM loop that cannot
//! see that rocking lets it walk `straight` 7.3 cm short of the plan; seeing
//! it, 3.7 cm (seed 0, measured without the stabilizer's shear
//! feedforward). Not the default: without the feedforward `paper` falls
//! with it at the first bar on either bush (seed 0), and with the
//! feedforward `straight` ends 8.45 cm short with it (DCM gain 8,
//! measured).
//!
//! What it leaves out: the rest of the deflection is not estimated (the
//! LAAS flexibility estimator does, with an extended Kalman filter on the
//! same sensors). The sole is assumed flat, which puts the sole-frame
//! origin up to the bush's vertical deflection (2.3 mm on one foot at
//! LAAS's 239018 N/m, 1.4 cm at the isotropic model's 4e4) too low; that
//! shifts the CoM height, not its ground projection, so the DCM error in
//! x-y stays unaffected to first order.
//!
//! The attitude is the gyro's integral, pulled towards the accelerometer's
//! gravity with a time constant (a complementary filter). The gyro's bias is
//! taken out by averaging it while the robot stands before its first step,
//! once it has settled. That average sees only what is left after the
//! gyro was zeroed before the run (the sensor model's 5e-5 rad/s): the
//! stabilizer acts on the attitude from the first tick, so a large bias,
//! integrated, becomes a real rotation of the robot, the gyro reads it back
//! with the opposite sign, and the average misses it. Measured on `paper`
//! at a 0.002 rad/s turn-on bias, seed 4: a 0.06 rad lean by the turn and a
//! fall at 18.5 s. Holding the attitude still while averaging, or pulling
//! it to the accelerometer (τ = 0.2 s; it reads the sway as tilt) while
//! standing, made it fall on every seed of six.
//!
//! Yaw is not observable from gravity and a gyro's yaw drifts: the heading
//! comes from the controller's own configuration, as on the real robot
//! between motion-capture corrections.

use crate::footstep::Side;
use crate::gait::GRAVITY;
use crate::kinematics::Kinematics;
use crate::model::RobotModel;
use crate::plan::TickReference;
use crate::sensors::ImuReading;
use nalgebra::{Rotation3, UnitQuaternion, Vector2, Vector3};
use serde::Deserialize;

/// The gyro's bias is averaged from this time of the standing start (s): the
/// robot settles on its joints and bush first, and that motion is real.
const BIAS_SETTLE_TIME: f64 = 1.0;

/// `[controller.estimator]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorSettings {
    /// Time constant of the accelerometer's pull on the gyro-integrated
    /// tilt, s (a complementary filter). Longer rejects more of the walking
    /// accelerations the reference does not predict; shorter rejects more
    /// gyro bias (a bias b leaves a tilt error of about b·τ). Measured on
    /// `straight`, noise-free sensors: the DCM estimate's error RMS is
    /// 9 mm at 2 s, 2.4 mm at 20 s, 1.1 mm at 100 s; with the IMU's noise
    /// and bias 2.8 mm at 20 s.
    pub tilt_time_constant: f64,
    /// Cut-off of the CoM velocity's first-order low-pass, Hz. At 40 Hz
    /// the DCM loop rang at about 25 Hz at the first step of `lateral`
    /// (seed 0: a ±10 cm DCM estimate, a 0.1 rad yaw slip, ZMP p01 −9 cm);
    /// 20 Hz walked seeds 0–2 of every shipped scenario with p01 ≥ 4 cm.
    pub velocity_cutoff: f64,
    /// A foot carrying less than this normal force (N) is not a support.
    pub min_contact_force: f64,
    /// The accelerometer is trusted only while its reading's magnitude is
    /// within this of what the reference predicts, m/s²: a foot's impact
    /// shakes the chest for a few ticks, and those ticks would tilt the
    /// estimate by milliradians each.
    pub accel_gate: f64,
    /// Whether the anchor moves with the bush's shear (see the module).
    pub bush_shear: bool,
}

impl Default for EstimatorSettings {
    fn default() -> Self {
        EstimatorSettings {
            tilt_time_constant: 20.0,
            velocity_cutoff: 20.0,
            min_contact_force: 30.0,
            accel_gate: 1.0,
            bush_shear: false,
        }
    }
}

impl EstimatorSettings {
    pub fn validate(&self) -> Result<(), String> {
        let pos = |k: &str, v: f64, hi: f64| crate::error::check_positive("controller.estimator", k, v, hi);
        crate::error::check_time_constant(
            "controller.estimator",
            "tilt_time_constant",
            self.tilt_time_constant,
            100.0,
        )?;
        pos("velocity_cutoff", self.velocity_cutoff, 100.0)?;
        pos("min_contact_force", self.min_contact_force, 1000.0)?;
        pos("accel_gate", self.accel_gate, 100.0)
    }
}

/// The share of the weight each foot carries, [right, left]: from the
/// normal forces `fz` (N, negatives counting as none) when together they
/// reach `min_contact_force`, otherwise from the plan's `support` (both
/// feet equally in double support).
pub fn load_weights(fz: Option<[f64; 2]>, support: Option<Side>, min_contact_force: f64) -> [f64; 2] {
    if let Some([a, b]) = fz {
        let (a, b) = (a.max(0.0), b.max(0.0));
        if a + b >= min_contact_force {
            return [a / (a + b), b / (a + b)];
        }
    }
    match support {
        Some(Side::Right) => [1.0, 0.0],
        Some(Side::Left) => [0.0, 1.0],
        None => [0.5, 0.5],
    }
}

/// What moves a point measured on the ground into the plan's frame as the
/// estimator anchors its CoM: each foot's offset from where the plan puts
/// it (`planned` − `actual`, [right, left]), blended by `weights`. A point
/// of the real robot plus this is comparable with the plan's references
/// whatever the robot's drift.
pub fn anchor_offset(weights: [f64; 2], planned: [Vector2<f64>; 2], actual: [Vector2<f64>; 2]) -> Vector2<f64> {
    weights[0] * (planned[0] - actual[0]) + weights[1] * (planned[1] - actual[1])
}

/// One tick's estimate, world frame (the plan's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    pub com: Vector3<f64>,
    pub com_velocity: Vector3<f64>,
    pub dcm: Vector2<f64>,
    /// Roll and pitch of the base, rad.
    pub base_tilt: Vector2<f64>,
    /// Share of the weight each foot carries, [right, left], summing to 1.
    pub weights: [f64; 2],
}

pub struct StateEstimator {
    pub settings: EstimatorSettings,
    imu: usize,
    soles: [usize; 2],
    attitude: Option<UnitQuaternion<f64>>,
    /// The gyro's bias, averaged while the plan stands still before it walks
    /// (as a robot calibrates its gyro before it moves), and the count.
    gyro_bias: Vector3<f64>,
    bias_samples: usize,
    walking: bool,
    /// CoM relative to each sole frame at the last tick, world axes.
    last_relative: Option<[Vector3<f64>; 2]>,
    velocity: Vector3<f64>,
    q: Vec<f64>,
}

impl StateEstimator {
    pub fn new(model: &RobotModel, settings: EstimatorSettings) -> Result<Self, crate::ModelError> {
        let robot = model.robot()?;
        let imu = robot.imu;
        let soles = [robot.legs[0].sole, robot.legs[1].sole];
        let q = model.make_q(&crate::Se3::identity(), &vec![0.0; model.njoints()])?;
        Ok(StateEstimator {
            settings,
            imu,
            soles,
            attitude: None,
            gyro_bias: Vector3::zeros(),
            bias_samples: 0,
            walking: false,
            last_relative: None,
            velocity: Vector3::zeros(),
            q,
        })
    }

    fn weights(&self, r: &TickReference, fz: Option<[f64; 2]>) -> [f64; 2] {
        load_weights(fz, r.support, self.settings.min_contact_force)
    }

    /// One control period. `joints` are the encoder angles in model order;
    /// `own` is the controller's configuration, which gives the heading;
    /// `normal_forces` are the feet's measured ones, if any; `shears` how
    /// far each ankle is moved over its sole by its bush, world axes (used
    /// with `bush_shear`).
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        model: &RobotModel,
        r: &TickReference,
        own: &[f64],
        imu: &ImuReading,
        joints: &[f64],
        normal_forces: Option<[f64; 2]>,
        shears: [Vector2<f64>; 2],
        omega: f64,
        dt: f64,
    ) -> Estimate {
        self.q[7..].copy_from_slice(joints);
        let k0 = Kinematics::compute_unchecked(model, &self.q);
        let imu_in_base = k0.pose(self.imu).rotation;
        let own_imu = RobotModel::base_pose(own).rotation * imu_in_base;
        let mut att = self
            .attitude
            .unwrap_or_else(|| UnitQuaternion::from_rotation_matrix(&own_imu));
        let starts_walking = !self.walking && r.phase != crate::plan::PhaseKind::Standing;
        if !self.walking && r.t >= BIAS_SETTLE_TIME {
            self.bias_samples += 1;
            self.gyro_bias += (imu.gyro - self.gyro_bias) / self.bias_samples as f64;
        }
        if starts_walking {
            // Until now the raw gyro was integrated; the filter has turned
            // its bias b into a tilt error b·τ·(1 − e^(−t/τ)): take it out.
            let tau = self.settings.tilt_time_constant;
            let before = att;
            att *= UnitQuaternion::from_scaled_axis(-self.gyro_bias * tau * (1.0 - (-r.t / tau).exp()));
            // The CoM's lever arms turn with the estimate; turned alone, the
            // next difference would read that as a CoM velocity. A 1 mrad
            // correction came out of the 20 Hz velocity filter as a 1.6 cm
            // step of the DCM, and a 5 mm step of the feet's force
            // difference that lifted a foot off the ground for 10 ms.
            let turn = att * before.inverse();
            self.last_relative = self.last_relative.map(|last| last.map(|v| turn * v));
            self.walking = true;
        }
        let bias = if self.walking { self.gyro_bias } else { Vector3::zeros() };
        att *= UnitQuaternion::from_scaled_axis((imu.gyro - bias) * dt);
        // The accelerometer reads R·(a − g); the chest accelerates about as
        // the reference CoM does, so what is left points along −g.
        let measured = att * imu.accel;
        let expected = r.com_acceleration + Vector3::new(0.0, 0.0, GRAVITY);
        if (measured.norm() - expected.norm()).abs() < self.settings.accel_gate {
            let axis = measured.normalize().cross(&expected.normalize());
            att = UnitQuaternion::from_scaled_axis(axis * (dt / self.settings.tilt_time_constant)) * att;
        }
        let (roll, pitch, _) = att.euler_angles();
        let (_, _, yaw) = own_imu.euler_angles();
        let att = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
        self.attitude = Some(att);
        let base: Rotation3<f64> = att.to_rotation_matrix() * imu_in_base.inverse();
        let com0 = k0.com(model);
        // The CoM over each sole: over its ankle's sole frame, and that frame
        // over the sole by the bush's shear, which is a CoM velocity too.
        let shear = |i: usize| match self.settings.bush_shear {
            true => Vector3::new(shears[i].x, shears[i].y, 0.0),
            false => Vector3::zeros(),
        };
        let relative = [0, 1].map(|i| base * (com0 - k0.pose(self.soles[i]).translation) + shear(i));
        let weights = self.weights(r, normal_forces);
        let anchors = [0, 1].map(|i| r.feet[i].pose.translation);
        let com = (0..2)
            .map(|i| weights[i] * (anchors[i] + relative[i]))
            .sum::<Vector3<f64>>();
        if let Some(last) = self.last_relative {
            // Each anchor's own rate, blended: moving the weight from one
            // foot to the other is not a CoM velocity.
            let raw = (0..2)
                .map(|i| weights[i] * (relative[i] - last[i]) / dt)
                .sum::<Vector3<f64>>();
            let alpha = dt / (dt + 1.0 / (2.0 * std::f64::consts::PI * self.settings.velocity_cutoff));
            self.velocity += (raw - self.velocity) * alpha;
        }
        self.last_relative = Some(relative);
        let dcm = com.xy() + self.velocity.xy() / omega;
        let (b_roll, b_pitch, _) = base.euler_angles();
        Estimate {
            com,
            com_velocity: self.velocity,
            dcm,
            base_tilt: Vector2::new(b_roll, b_pitch),
            weights,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::footstep::{Footstep, Side};
    use crate::gait::GaitParams;
    use crate::plan::WalkingPlan;
    use crate::se2::Se2;
    use crate::se3::Se3;

    /// HRP-2 in half-sitting at the start of a two-step walk: the model, the
    /// plan and the controller's own configuration.
    fn standing() -> (RobotModel, WalkingPlan, Vec<f64>) {
        let model = crate::model::tests::hrp2();
        let stance = crate::posture::test_stance();
        let posture = crate::posture::test_half_sitting(&model);
        let f = |side, x: f64, y: f64| Footstep {
            side,
            pose: Se2::new(x, y, 0.0),
            swing_height: None,
        };
        let h = stance.half_spacing;
        let steps = vec![
            f(Side::Right, 0.0, -h),
            f(Side::Left, 0.0, h),
            f(Side::Right, 0.2, -h),
            f(Side::Left, 0.2, h),
        ];
        let plan = WalkingPlan::new(
            steps,
            GaitParams {
                com_height: stance.com_height,
                ..GaitParams::default()
            },
            stance.com_in_stance,
            stance.com_height,
            Vector2::zeros(),
            crate::footstep::test_sole(),
            crate::footstep::test_reach(),
        )
        .unwrap();
        let own = stance.place(&posture, &plan.start_stance());
        (model, plan, own)
    }

    /// The robot leans on its right foot's bush by 0.03 rad of roll and
    /// 0.02 of pitch about that sole, joints as commanded: the estimate
    /// must find the lean from the IMU alone and put the CoM where it is.
    #[test]
    fn finds_the_lean_the_joints_do_not_see() {
        let (model, plan, own) = standing();
        let mut r = plan.sample(0.0);
        r.com_acceleration = Vector3::zeros();
        // The true robot: `own` rotated about the right sole's origin.
        let k = Kinematics::compute(&model, &own).unwrap();
        let sole = k.pose(model.body("RLEG_SOLE").unwrap()).translation;
        let lean = Rotation3::from_euler_angles(0.03, 0.02, 0.0);
        let about = |p: Vector3<f64>| sole + lean * (p - sole);
        let base = RobotModel::base_pose(&own);
        let true_base = Se3::new(lean * base.rotation, about(base.translation));
        let q_true = model.make_q(&true_base, &own[7..]).unwrap();
        let kt = Kinematics::compute(&model, &q_true).unwrap();
        let imu_rot = kt.pose(model.robot().unwrap().imu).rotation;
        let reading = ImuReading {
            gyro: Vector3::zeros(),
            accel: imu_rot.inverse() * Vector3::new(0.0, 0.0, GRAVITY),
        };
        let fast = EstimatorSettings {
            tilt_time_constant: 0.05,
            ..EstimatorSettings::default()
        };
        let mut est = StateEstimator::new(&model, fast).unwrap();
        let mut e = None;
        for _ in 0..400 {
            e = Some(est.update(
                &model,
                &r,
                &own,
                &reading,
                &own[7..],
                Some([560.0, 0.0]),
                [Vector2::zeros(); 2],
                plan.gait.omega(),
                0.005,
            ));
        }
        let e = e.unwrap();
        let com_true = kt.com(&model);
        assert!((e.com - com_true).norm() < 1e-4, "{} vs {}", e.com, com_true);
        assert!(
            (e.base_tilt - Vector2::new(0.03, 0.02)).norm() < 2e-3,
            "{}",
            e.base_tilt
        );
        assert!(e.com_velocity.norm() < 1e-3 && e.weights == [1.0, 0.0]);
        // Upright, the same joints put the CoM 0.8·0.03 m elsewhere: the lean is seen.
        assert!((k.com(&model) - com_true).norm() > 0.02);
    }

    /// Both ankles 4 mm forward and 1 mm left of their soles on their
    /// bushes' shear, joints as commanded: with `bush_shear` the CoM
    /// estimate moves with them, and without it stays where the joints put
    /// it over the planned soles.
    #[test]
    fn the_bush_shear_moves_the_anchor() {
        let (model, plan, own) = standing();
        let mut r = plan.sample(0.0);
        r.com_acceleration = Vector3::zeros();
        let k = Kinematics::compute(&model, &own).unwrap();
        let imu_rot = k.pose(model.robot().unwrap().imu).rotation;
        let reading = ImuReading {
            gyro: Vector3::zeros(),
            accel: imu_rot.inverse() * Vector3::new(0.0, 0.0, GRAVITY),
        };
        let shear = Vector2::new(0.004, 0.001);
        let com = |bush_shear: bool| {
            let settings = EstimatorSettings {
                bush_shear,
                ..EstimatorSettings::default()
            };
            let mut est = StateEstimator::new(&model, settings).unwrap();
            let step = |est: &mut StateEstimator| {
                est.update(
                    &model,
                    &r,
                    &own,
                    &reading,
                    &own[7..],
                    Some([280.0, 280.0]),
                    [shear; 2],
                    plan.gait.omega(),
                    0.005,
                )
            };
            step(&mut est);
            step(&mut est)
        };
        let upright = k.com(&model);
        let (on, off) = (com(true), com(false));
        assert!(
            (on.com - upright - Vector3::new(0.004, 0.001, 0.0)).norm() < 1e-9,
            "{}",
            on.com - upright
        );
        assert!((off.com - upright).norm() < 1e-9, "{}", off.com - upright);
        // A shear held still is no velocity.
        assert!(on.com_velocity.norm() < 1e-9);
    }

    /// A still, upright robot whose gyro reads a residual bias: the bias
    /// averaged while standing comes out of the attitude at the first ZMP
    /// shift, and the DCM estimate moves by that correction, not by a
    /// velocity spike from it.
    #[test]
    fn the_bias_taken_out_at_the_first_shift_is_no_dcm_step() {
        let (model, plan, own) = standing();
        let k = Kinematics::compute(&model, &own).unwrap();
        let imu_rot = k.pose(model.robot().unwrap().imu).rotation;
        let reading = ImuReading {
            gyro: Vector3::new(5e-4, 5e-4, 0.0),
            accel: imu_rot.inverse() * Vector3::new(0.0, 0.0, GRAVITY),
        };
        let mut est = StateEstimator::new(&model, EstimatorSettings::default()).unwrap();
        let start = plan.gait.standing_start;
        let (mut last, mut worst, mut before) = (None::<Vector2<f64>>, 0.0_f64, Vector2::zeros());
        for i in 0..((start + 0.2) / 0.005) as usize {
            let mut r = plan.sample(i as f64 * 0.005);
            r.com_acceleration = Vector3::zeros();
            let e = est.update(
                &model,
                &r,
                &own,
                &reading,
                &own[7..],
                Some([280.0, 280.0]),
                [Vector2::zeros(); 2],
                plan.gait.omega(),
                0.005,
            );
            if let Some(l) = last {
                if (r.t - start).abs() < 0.05 {
                    worst = worst.max((e.dcm - l).norm());
                }
            }
            if r.t < start - 0.0025 {
                before = e.dcm;
            }
            last = Some(e.dcm);
        }
        let com_true = k.com(&model).xy();
        // The correction is made: the estimate moves to the true CoM ...
        assert!(
            (before - com_true).norm() > 5e-4 && (last.unwrap() - com_true).norm() < 2e-4,
            "{before} → {} vs {com_true}",
            last.unwrap()
        );
        // ... by about its own size in one tick (the velocity spike was 1.6 cm).
        assert!(worst < 1.5e-3, "DCM step {worst}");
    }

    /// The measured forces decide the feet's weights, a negative one
    /// counting as none; below `min_contact_force` in all, the plan's
    /// support does.
    #[test]
    fn the_feet_weigh_by_their_measured_forces_and_by_the_plan_in_the_air() {
        let (model, plan, _) = standing();
        let est = StateEstimator::new(&model, EstimatorSettings::default()).unwrap();
        let standing = plan.sample(0.0);
        assert_eq!(est.weights(&standing, Some([100.0, 300.0])), [0.25, 0.75]);
        assert_eq!(est.weights(&standing, Some([300.0, -20.0])), [1.0, 0.0]);
        assert_eq!(est.weights(&standing, Some([10.0, 15.0])), [0.5, 0.5]);
        assert_eq!(est.weights(&standing, None), [0.5, 0.5]);
        let on_left = (0..plan.n_ticks())
            .map(|k| plan.sample(k as f64 * 0.005))
            .find(|r| r.support == Some(Side::Left))
            .unwrap();
        assert_eq!(est.weights(&on_left, Some([10.0, 15.0])), [0.0, 1.0]);
    }

    /// A robot standing 3 cm to the left of where the plan put its feet is
    /// moved back by 3 cm, whichever foot carries it; feet off their places
    /// by different amounts blend by their loads.
    #[test]
    fn the_anchoring_moves_the_real_feet_onto_the_planned_ones() {
        let planned = [Vector2::new(0.0, -0.1), Vector2::new(0.0, 0.1)];
        let shifted = planned.map(|p| p + Vector2::new(0.0, 0.03));
        for w in [[1.0, 0.0], [0.0, 1.0], [0.3, 0.7]] {
            let d = anchor_offset(w, planned, shifted);
            assert!((d - Vector2::new(0.0, -0.03)).norm() < 1e-15, "{w:?}: {d}");
        }
        let apart = [planned[0] + Vector2::new(0.02, 0.0), planned[1]];
        let d = anchor_offset(load_weights(Some([150.0, 450.0]), None, 30.0), planned, apart);
        assert!((d - Vector2::new(-0.005, 0.0)).norm() < 1e-15, "{d}");
    }

    /// The IMU sits on the chest: a chest pitched on its joint over an
    /// upright waist is no lean. From the first tick the waist is upright
    /// and the CoM where the joints put it.
    #[test]
    fn a_pitched_chest_is_not_a_leaning_waist() {
        let (model, plan, mut own) = standing();
        own[7 + model.joint("CHEST_JOINT1").unwrap()] = 0.3;
        let k = Kinematics::compute(&model, &own).unwrap();
        let imu_rot = k.pose(model.robot().unwrap().imu).rotation;
        let reading = ImuReading {
            gyro: Vector3::zeros(),
            accel: imu_rot.inverse() * Vector3::new(0.0, 0.0, GRAVITY),
        };
        let mut r = plan.sample(0.0);
        r.com_acceleration = Vector3::zeros();
        let e = StateEstimator::new(&model, EstimatorSettings::default())
            .unwrap()
            .update(
                &model,
                &r,
                &own,
                &reading,
                &own[7..],
                Some([280.0, 280.0]),
                [Vector2::zeros(); 2],
                plan.gait.omega(),
                0.005,
            );
        assert!(e.base_tilt.norm() < 1e-9, "{}", e.base_tilt);
        assert!((e.com - k.com(&model)).norm() < 1e-6, "{} vs {}", e.com, k.com(&model));
    }

    /// The body pivoting forward on its soles at 0.02 rad/s of pitch from
    /// standing still, the gyro reading it and the accelerometer gated out
    /// (it reads nothing): the CoM velocity rises as a first-order
    /// low-pass of the cut-off's time constant (at 2 Hz, 80 ms: 63 % of the
    /// way after 16 ticks, 62 % in 5 ms steps), settles on the rate of the
    /// CoM estimate itself, about 0.02 rad/s × 0.8 m forward, and the DCM
    /// leads the CoM by it over ω.
    #[test]
    fn the_com_velocity_is_the_low_passed_rate_of_the_com_estimate() {
        let (model, plan, own) = standing();
        let omega = plan.gait.omega();
        let mut est = StateEstimator::new(
            &model,
            EstimatorSettings {
                velocity_cutoff: 2.0,
                ..EstimatorSettings::default()
            },
        )
        .unwrap();
        let reading = ImuReading {
            gyro: Vector3::new(0.0, 0.02, 0.0),
            accel: Vector3::zeros(),
        };
        let mut r = plan.sample(0.0);
        r.com_acceleration = Vector3::zeros();
        let run: Vec<Estimate> = (0..300)
            .map(|_| {
                est.update(
                    &model,
                    &r,
                    &own,
                    &reading,
                    &own[7..],
                    Some([280.0, 280.0]),
                    [Vector2::zeros(); 2],
                    omega,
                    0.005,
                )
            })
            .collect();
        let rate = (run[299].com - run[298].com) / 0.005;
        assert!(rate.x > 0.012 && rate.x < 0.02, "{rate}");
        // Horizontally, what the DCM takes; the vertical rate grows with the
        // pivot's angle, and a low-pass lags a ramp by its time constant.
        assert!(
            (run[299].com_velocity.xy() - rate.xy()).norm() < 1e-3 * rate.norm(),
            "{} vs {rate}",
            run[299].com_velocity
        );
        let risen = run[16].com_velocity.x / rate.x;
        assert!((risen - (1.0 - (-1.0f64).exp())).abs() < 0.03, "{risen}");
        let lead = run[299].dcm - run[299].com.xy();
        assert!(
            (lead - run[299].com_velocity.xy() / omega).norm() < 1e-12 && lead.x > 0.0,
            "{lead}"
        );
    }

    #[test]
    fn every_setting_is_checked_by_name() {
        assert_eq!(EstimatorSettings::default().validate(), Ok(()));
        let d = EstimatorSettings::default();
        let bad = [
            (
                "tilt_time_constant",
                EstimatorSettings {
                    tilt_time_constant: 0.0,
                    ..d
                },
            ),
            (
                "velocity_cutoff",
                EstimatorSettings {
                    velocity_cutoff: -1.0,
                    ..d
                },
            ),
            (
                "min_contact_force",
                EstimatorSettings {
                    min_contact_force: f64::NAN,
                    ..d
                },
            ),
            (
                "accel_gate",
                EstimatorSettings {
                    accel_gate: f64::INFINITY,
                    ..d
                },
            ),
        ];
        for (key, s) in bad {
            let e = s.validate().expect_err(key);
            assert!(e.contains(key), "{key}: {e}");
        }
    }

    /// The gyro's bias is averaged from BIAS_SETTLE_TIME on, not over the
    /// settling before it: a gyro reading 0.01 rad/s of pitch for the first
    /// second and 5e-4 ± 1e-4 after (alternating, so the average must be
    /// one) leaves, once the walk has started, an attitude that holds still
    /// to its noise's ±5e-7 rad a tick (the accelerometer, reading
    /// nothing, gated out).
    #[test]
    fn the_bias_is_averaged_after_the_settling_and_only_while_standing() {
        let (model, plan, own) = standing();
        let mut est = StateEstimator::new(&model, EstimatorSettings::default()).unwrap();
        let start = plan.gait.standing_start;
        let mut tilts = vec![];
        for i in 0..((start + 1.0) / 0.005) as usize {
            let mut r = plan.sample(i as f64 * 0.005);
            r.com_acceleration = Vector3::zeros();
            let noise = if i % 2 == 0 { 1e-4 } else { -1e-4 };
            let gyro = Vector3::new(0.0, if r.t < BIAS_SETTLE_TIME { 0.01 } else { 5e-4 + noise }, 0.0);
            let e = est.update(
                &model,
                &r,
                &own,
                &ImuReading {
                    gyro,
                    accel: Vector3::zeros(),
                },
                &own[7..],
                Some([280.0, 280.0]),
                [Vector2::zeros(); 2],
                plan.gait.omega(),
                0.005,
            );
            if r.t >= start + 0.1 {
                tilts.push(e.base_tilt.y);
            }
        }
        // The first second's 0.01 rad/s turned it about 0.01 rad, which the
        // accelerometer, gated out, cannot take back.
        assert!((tilts[0] - 0.0095).abs() < 1e-3, "{}", tilts[0]);
        let turned = tilts[tilts.len() - 1] - tilts[0];
        assert!(
            turned.abs() < 2e-6,
            "{turned} rad over {} s of walking",
            tilts.len() as f64 * 0.005
        );
    }
}
