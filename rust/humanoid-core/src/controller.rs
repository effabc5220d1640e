//! The per-tick controller: the walking plan sampled at the tick, turned into
//! joint targets by inverse geometry from the controller's own configuration.
//!
//! Like the real HRP-2's, the controller never sees the true robot state: it
//! integrates its own configuration `q` from its own inverse geometry, and the
//! joint servos (the plant's PD actuators) close the loop on the encoders.
//! Its outside measurements are explicit sensors: the ankle force/torque
//! sensors, the chest IMU and the joint encoders (for the state estimator
//! and the stabilizer) and, in closed loop, the motion-capture waist
//! estimate.

use crate::bush::BushModel;
use crate::correction::{CorrectionLoop, CorrectionSettings, Decision};
use crate::dynamics_filter::{whole_body_zmp, ComCorrection, DynamicsFilterSettings, PlannedZmps};
use crate::estimator::{Estimate, EstimatorSettings, StateEstimator};
use crate::ik::{IkError, IkResult, IkSettings, IkStatus, IkTargets, InverseGeometry};
use crate::kinematics::Kinematics;
use crate::mocap::MocapSettings;
use crate::model::RobotModel;
use crate::naive::{NaiveOffset, NaiveSettings};
use crate::obstacle::Obstacle;
use crate::plan::{TickReference, WalkingPlan};
use crate::posture::StanceGeometry;
use crate::se2::Se2;
use crate::sensors::{FootContacts, FootWrench, ImuReading};
use crate::stabilizer::{Stabilizer, StabilizerOutput, StabilizerSettings};
use nalgebra::{Rotation3, Vector2, Vector3};
use serde::Deserialize;
use thiserror::Error;

/// `[controller]` of a scenario: each mode reads its own table.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSettings {
    pub bush: BushModel,
    pub naive: NaiveSettings,
    pub correction: CorrectionSettings,
    pub estimator: EstimatorSettings,
    pub stabilizer: StabilizerSettings,
    pub dynamics_filter: DynamicsFilterSettings,
}

impl ControllerSettings {
    pub fn validate(&self) -> Result<(), String> {
        self.bush.validate()?;
        self.naive.validate()?;
        self.correction.validate()?;
        self.estimator.validate()?;
        self.stabilizer.validate()?;
        self.dynamics_filter.validate()
    }

    /// The mode of this name with these settings, told `mocap` of its
    /// motion capture; refuses settings that motion capture cannot serve.
    pub fn mode(&self, name: &str, mocap: &MocapSettings, step_duration: f64) -> Result<Mode, String> {
        match name {
            "open-loop" => Ok(Mode::OpenLoop),
            "naive" => {
                mocap.check_naive(&self.naive)?;
                Ok(Mode::Naive(self.naive))
            }
            "corrected" => {
                mocap.check_supply(&self.correction, step_duration)?;
                Ok(Mode::Corrected(self.correction, *mocap))
            }
            other => Err(format!("mode '{other}' must be one of {}", Mode::NAMES.join(", "))),
        }
    }
}

/// What the robot's sensors report at one tick; `None` for a sensor the
/// robot runs without.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measurements<'a> {
    /// The ankle force/torque sensors, [right, left].
    pub foot_wrenches: Option<[FootWrench; 2]>,
    pub imu: Option<ImuReading>,
    /// Joint angles, in the actuator order the controller was built with.
    pub encoders: Option<&'a [f64]>,
    /// The latest motion-capture estimate of the waist: (time it was
    /// measured, pose in the world); `None` when there is none.
    pub waist_estimate: Option<(f64, Se2)>,
}

/// How the controller uses motion capture. One is made per run, so the
/// corrected mode's settings are held inline rather than boxed.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    /// Ignores it: the plan is executed as planned.
    OpenLoop,
    /// The mobile-robot scheme of the paper's Fig. 2 ([`crate::naive`]).
    Naive(NaiveSettings),
    /// The paper's scheme (§IV): bounded SE(2) corrections of the footsteps,
    /// sized by what it is told of its motion capture.
    Corrected(CorrectionSettings, MocapSettings),
}

impl Mode {
    pub const NAMES: [&'static str; 3] = ["open-loop", "naive", "corrected"];

    pub fn name(&self) -> &'static str {
        match self {
            Mode::OpenLoop => "open-loop",
            Mode::Naive { .. } => "naive",
            Mode::Corrected(..) => "corrected",
        }
    }

    /// Whether the mode named `mode` reads the scenario setting `key`
    /// (dotted, as an override names it), so that a study runs a mode once
    /// per value of the settings it reads only. Open loop ignores the motion
    /// capture, and each closed-loop mode reads its own table alone; the
    /// plant, the estimator, the stabilizer and the walk are everyone's.
    pub fn reads(mode: &str, key: &str) -> Result<bool, String> {
        if !Self::NAMES.contains(&mode) {
            return Err(format!("mode '{mode}' must be one of {}", Self::NAMES.join(", ")));
        }
        let under = |table: &str| key.strip_prefix(table).is_some_and(|rest| rest.starts_with('.'));
        Ok(if under("mocap") {
            mode != "open-loop"
        } else if under("controller.naive") {
            mode == "naive"
        } else if under("controller.correction") {
            mode == "corrected"
        } else {
            true
        })
    }
}

/// What to change when a plan is out of reach: a CoM held above its target
/// asks for more height, anything else for less of the walk.
fn unreachable_hint(com_too_low: bool, com_height: f64) -> String {
    if com_too_low {
        format!("gait.com_height = {com_height} m is lower than the legs can bring the CoM: raise it")
    } else {
        format!("lower gait.com_height (now {com_height} m), shorten the steps or lower the swing")
    }
}

#[derive(Debug, Error, Clone, PartialEq)]
pub enum ControllerError {
    #[error(transparent)]
    Ik(#[from] IkError),
    #[error("the plan's control period {plan} s differs from the inverse geometry's {ik} s")]
    PeriodMismatch { plan: f64, ik: f64 },
    #[error("actuated joint '{0}' is not a joint of the model")]
    UnknownJoint(String),
    #[error("actuated joint '{0}' is listed twice")]
    DuplicateJoint(String),
    #[error("the actuated joints leave out {0:?}: every joint of the model must be driven")]
    MissingJoints(Vec<String>),
    #[error("the plan cannot be tracked: the inverse geometry misses {unreachable} of {ticks} ticks, the first at t = {first_t:.3} s (footstep {step}; CoM error {com_error:.4} m, worst sole error {foot_error:.4} m). {}", unreachable_hint(*.com_too_low, *.com_height))]
    Unreachable {
        unreachable: usize,
        ticks: usize,
        first_t: f64,
        step: usize,
        com_error: f64,
        foot_error: f64,
        /// Whether most missed ticks missed mostly by holding the CoM above
        /// its target: the legs cannot bring it that low.
        com_too_low: bool,
        /// The plan's CoM height, m (gait.com_height).
        com_height: f64,
    },
    #[error("measured {what} is not finite")]
    NonFiniteMeasurement { what: &'static str },
    #[error("{got} encoder readings for {expected} actuated joints")]
    EncoderCount { got: usize, expected: usize },
    #[error(transparent)]
    Model(#[from] crate::ModelError),
}

/// One tick's output.
#[derive(Clone, Debug)]
pub struct TickOutput {
    /// The plan's reference at this tick, before the naive offset.
    pub reference: TickReference,
    /// The planned waist SE(2) pose at this tick, of the plan in force
    /// (corrections included, the naive offset not).
    pub planned_waist: Se2,
    pub ik: IkResult,
    /// Joint targets and velocities in the caller's actuator order.
    pub targets: Vec<f64>,
    pub velocities: Vec<f64>,
    /// The foot force control's sole height offset z_R − z_L, m.
    pub foot_height_offset: f64,
    /// The stabilizer's references and offsets.
    pub stabilizer: StabilizerOutput,
    /// The state estimate (none without IMU and encoders).
    pub estimate: Option<Estimate>,
    /// The ZMP the ankle sensors measure (none without them, or in the air).
    pub measured_zmp: Option<Vector2<f64>>,
    /// The correction decision logged at this tick, if any.
    pub decision: Option<Decision>,
    /// The naive mode's current CoM/yaw offset (x, y, yaw).
    pub naive_offset: [f64; 3],
}

pub struct Controller {
    plan: WalkingPlan,
    ik: InverseGeometry,
    q: Vec<f64>,
    tick: usize,
    /// actuator k drives model joint `order[k]`.
    order: Vec<usize>,
    stabilizer: Stabilizer,
    estimator: StateEstimator,
    bush: BushModel,
    /// Each ankle sensor's origin in its sole's frame.
    sensors_in_sole: [Vector3<f64>; 2],
    min_contact_force: f64,
    /// Encoder readings in model order.
    joints: Vec<f64>,
    mode: Mode,
    correction: Option<CorrectionLoop>,
    naive: NaiveOffset,
}

impl Controller {
    /// Starts in `posture` placed on the plan's initial stance. `actuated`
    /// names the joints in the order the plant takes its targets.
    /// `obstacles` are the scenario's, which the correction keeps clear of;
    /// `settings` give the estimator's and the stabilizer's.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: RobotModel,
        plan: WalkingPlan,
        obstacles: &[Obstacle],
        posture: &[f64],
        stance: &StanceGeometry,
        actuated: &[String],
        ik: IkSettings,
        settings: &ControllerSettings,
        mode: Mode,
    ) -> Result<Self, ControllerError> {
        if (plan.gait.dt - ik.dt).abs() > 1e-12 {
            return Err(ControllerError::PeriodMismatch {
                plan: plan.gait.dt,
                ik: ik.dt,
            });
        }
        let mut order = Vec::with_capacity(actuated.len());
        for n in actuated {
            let j = model.joint(n).map_err(|_| ControllerError::UnknownJoint(n.clone()))?;
            if order.contains(&j) {
                return Err(ControllerError::DuplicateJoint(n.clone()));
            }
            order.push(j);
        }
        let missing: Vec<String> = model
            .joints
            .iter()
            .enumerate()
            .filter(|(j, _)| !order.contains(j))
            .map(|(_, jt)| jt.name.clone())
            .collect();
        if !missing.is_empty() {
            return Err(ControllerError::MissingJoints(missing));
        }
        let estimator = StateEstimator::new(&model, settings.estimator)?;
        let k = Kinematics::compute(&model, posture)?;
        let legs = &model.robot()?.legs;
        let sensors_in_sole = legs.each_ref().map(|l| {
            k.pose(l.sole)
                .inverse()
                .transform_point(&k.pose(l.force_sensor).translation)
        });
        let joints = vec![0.0; model.njoints()];
        let mass = model.total_mass;
        let ik = InverseGeometry::new(model, posture, ik)?;
        let q = stance.place(posture, &plan.start_stance());
        let mut controller = Controller {
            plan,
            ik,
            q,
            tick: 0,
            order,
            stabilizer: Stabilizer::new(settings.stabilizer, mass, &settings.bush),
            estimator,
            bush: settings.bush,
            sensors_in_sole,
            min_contact_force: settings.estimator.min_contact_force,
            joints,
            mode,
            correction: None,
            naive: NaiveOffset::default(),
        };
        // A plan that carries the filter's CoM already (another controller's,
        // from `Controller::plan`) is taken as it is.
        if !settings.dynamics_filter.enabled {
            controller.plan.com_correction = None;
        } else if controller.plan.com_correction.is_none() {
            controller.filter_dynamics(settings.dynamics_filter.passes)?;
        }
        // The plan the correction returns to is the filtered one.
        if let Mode::Corrected(s, mocap) = mode {
            controller.correction = Some(CorrectionLoop::new(&controller.plan, obstacles.to_vec(), s, mocap));
        }
        Ok(controller)
    }

    /// The inverse geometry over every tick of the plan as planned, from
    /// the start configuration: each tick's reference and solution to `each`.
    fn replay(
        &self,
        mut each: impl FnMut(&TickReference, &IkResult) -> Result<(), ControllerError>,
    ) -> Result<(), ControllerError> {
        let mut ik = InverseGeometry::new(self.ik.model().clone(), self.ik.posture(), self.ik.settings)?;
        let mut q = self.q.clone();
        for k in 0..self.plan.n_ticks() {
            let r = self.plan.sample(k as f64 * self.plan.gait.dt);
            let out = ik.solve(&q, &IkTargets::of(&r))?;
            each(&r, &out)?;
            q = out.q;
        }
        Ok(())
    }

    /// The whole body's ZMP over the plan as planned and the plan's own;
    /// None if the inverse geometry misses a tick.
    pub fn planned_zmps(&self) -> Result<Option<PlannedZmps>, ControllerError> {
        let n = self.plan.n_ticks();
        let (mut qs, mut planned, mut missed) = (Vec::with_capacity(n), Vec::with_capacity(n), false);
        self.replay(|r, out| {
            missed |= out.status == IkStatus::Unreachable;
            qs.push(out.q.clone());
            planned.push(r.zmp);
            Ok(())
        })?;
        Ok((!missed).then(|| PlannedZmps {
            whole_body: whole_body_zmp(self.ik.model(), &qs, self.plan.gait.dt),
            planned,
        }))
    }

    /// Kajita's dynamics filter over the plan ([`crate::dynamics_filter`]).
    /// A plan the legs cannot follow is left as it is, for
    /// [`Controller::check_reachable`] to refuse.
    fn filter_dynamics(&mut self, passes: usize) -> Result<(), ControllerError> {
        for _ in 0..passes {
            let Some(zmps) = self.planned_zmps()? else {
                return Ok(());
            };
            let errors = zmps.errors();
            let gait = &self.plan.gait;
            let filtered =
                ComCorrection::with_errors(self.plan.com_correction.as_deref(), &errors, gait.dt, gait.omega());
            self.plan.com_correction = Some(std::sync::Arc::new(filtered));
        }
        Ok(())
    }

    /// Runs the inverse geometry over every tick of the plan as planned,
    /// from the start configuration, and fails if any tick is unreachable:
    /// a walk the robot cannot do is refused before it is simulated.
    pub fn check_reachable(&self) -> Result<(), ControllerError> {
        let (mut unreachable, mut first, mut com_held_up) = (0, None, 0);
        self.replay(|r, out| {
            if out.status == IkStatus::Unreachable {
                unreachable += 1;
                first.get_or_insert((r.t, r.step, out.errors));
                // The miss is mostly the CoM held above its target: the legs
                // cannot bend that far.
                let reached = Kinematics::compute(self.ik.model(), &out.q)?.com(self.ik.model());
                let held_up = reached.z - r.com.z;
                if held_up > 1e-3 && held_up > 2.0 * out.errors.worst_foot_position() {
                    com_held_up += 1;
                }
            }
            Ok(())
        })?;
        let n = self.plan.n_ticks();
        match first {
            None => Ok(()),
            Some((first_t, step, e)) => Err(ControllerError::Unreachable {
                unreachable,
                ticks: n,
                first_t,
                step,
                com_error: e.com,
                foot_error: e.worst_foot_position(),
                com_too_low: 2 * com_held_up > unreachable,
                com_height: self.plan.gait.com_height,
            }),
        }
    }

    /// The estimator's settings, which the harness's scoring anchors by.
    pub fn estimator_settings(&self) -> &EstimatorSettings {
        &self.estimator.settings
    }

    pub fn plan(&self) -> &WalkingPlan {
        &self.plan
    }

    pub fn mode(&self) -> &Mode {
        &self.mode
    }

    /// Every correction decision so far (corrected mode; empty otherwise).
    pub fn decisions(&self) -> &[Decision] {
        self.correction.as_ref().map_or(&[], |c| &c.log)
    }

    pub fn model(&self) -> &RobotModel {
        self.ik.model()
    }

    /// The controller's own configuration (what it believes the robot is doing).
    pub fn configuration(&self) -> &[f64] {
        &self.q
    }

    pub fn tick_index(&self) -> usize {
        self.tick
    }

    pub fn time(&self) -> f64 {
        self.tick as f64 * self.plan.gait.dt
    }

    /// Past the plan's end the controller holds the final stance.
    pub fn finished(&self) -> bool {
        self.tick >= self.plan.n_ticks()
    }

    /// Joint angles of `q` in actuator order.
    pub fn in_actuator_order(&self, joints: &[f64]) -> Vec<f64> {
        self.order.iter().map(|&j| joints[j]).collect()
    }

    /// How far each loaded ankle is moved over its sole by its bush, as the
    /// bush model reads the ankle sensors, world axes of the plan's soles;
    /// none without sensors, a bush model or load.
    fn shears(&self, wrenches: Option<&[FootWrench; 2]>, r: &TickReference) -> [Vector2<f64>; 2] {
        [0, 1].map(|i| {
            wrenches
                .filter(|w| w[i].force.z >= self.min_contact_force)
                .and_then(|w| self.bush.shear(&w[i].force))
                .map_or(Vector2::zeros(), |s| {
                    let sole = Se2::from_se3(&r.feet[i].pose);
                    nalgebra::Rotation2::new(sole.theta) * s
                })
        })
    }

    /// Advances one control period: the reference at the current tick, the
    /// state estimate and the stabilizer from the robot's sensors, then
    /// inverse geometry from the controller's configuration.
    pub fn tick(&mut self, measured: &Measurements) -> Result<TickOutput, ControllerError> {
        if let Some(w) = &measured.foot_wrenches {
            if !w.iter().all(FootWrench::is_finite) {
                return Err(ControllerError::NonFiniteMeasurement { what: "foot wrench" });
            }
        }
        if let Some(imu) = &measured.imu {
            if !imu.is_finite() {
                return Err(ControllerError::NonFiniteMeasurement { what: "IMU reading" });
            }
        }
        if let Some(e) = measured.encoders {
            if e.len() != self.order.len() {
                return Err(ControllerError::EncoderCount {
                    got: e.len(),
                    expected: self.order.len(),
                });
            }
            if !e.iter().all(|x| x.is_finite()) {
                return Err(ControllerError::NonFiniteMeasurement { what: "encoder angle" });
            }
        }
        if let Some((tm, x)) = measured.waist_estimate {
            if !(tm.is_finite() && x.is_finite()) {
                return Err(ControllerError::NonFiniteMeasurement { what: "waist estimate" });
            }
        }
        let t = self.time().min(self.plan.duration);
        let mut decision = None;
        if let Some(corr) = self.correction.as_mut() {
            let (new_plan, d) = corr.tick(t, &self.plan, measured.waist_estimate);
            if let Some(p) = new_plan {
                self.plan = p;
            }
            decision = d;
        }
        let reference = self.plan.sample(t);
        // The naive scheme moves the reference the stabilizer tracks, not only
        // the inverse geometry's CoM target: the DCM loop would otherwise pull
        // the CoM back onto the plan and the offset would wind up unopposed.
        let mut commanded = reference;
        if let Mode::Naive(s) = self.mode {
            self.naive.update(&s, &self.plan, measured.waist_estimate);
            let [dx, dy, dyaw] = self.naive.offset;
            commanded.com.x += dx;
            commanded.com.y += dy;
            commanded.zmp += nalgebra::Vector2::new(dx, dy);
            commanded.waist_yaw += dyaw;
        }
        let mut targets = IkTargets::of(&commanded);
        let (dt, omega) = (self.plan.gait.dt, self.plan.gait.omega());
        let feet = [
            Se2::from_se3(&reference.feet[0].pose),
            Se2::from_se3(&reference.feet[1].pose),
        ];
        let contacts = measured
            .foot_wrenches
            .map(|w| FootContacts::measure(&w, feet, &self.sensors_in_sole, self.min_contact_force / 2.0));
        let estimate = match (measured.imu, measured.encoders) {
            (Some(imu), Some(enc)) => {
                for (k, &j) in self.order.iter().enumerate() {
                    self.joints[j] = enc[k];
                }
                let fz = contacts.map(|c| c.normal_forces);
                let shears = self.shears(measured.foot_wrenches.as_ref(), &commanded);
                Some(self.estimator.update(
                    self.ik.model(),
                    &commanded,
                    &self.q,
                    &imu,
                    &self.joints,
                    fz,
                    shears,
                    omega,
                    dt,
                ))
            }
            _ => None,
        };
        let stab = self.stabilizer.update(
            &commanded,
            estimate.as_ref(),
            contacts.as_ref(),
            &self.plan.sole,
            omega,
            dt,
        );
        let dz = stab.foot_dz;
        targets.feet[0].translation.z += dz / 2.0;
        targets.feet[1].translation.z -= dz / 2.0;
        for (foot, tilt) in targets.feet.iter_mut().zip(stab.foot_tilts) {
            foot.rotation *= Rotation3::from_euler_angles(tilt.x, tilt.y, 0.0);
        }
        if let Some(turn) = stab.swing_turn {
            turn.apply(&mut targets.feet);
        }
        for (foot, shift) in targets.feet.iter_mut().zip(stab.foot_shifts) {
            foot.translation.x += shift.x;
            foot.translation.y += shift.y;
        }
        targets.com.x += stab.com_offset.x;
        targets.com.y += stab.com_offset.y;
        let ik = self.ik.solve(&self.q, &targets)?;
        self.q.clone_from(&ik.q);
        if let Some(corr) = self.correction.as_mut() {
            corr.record_own_waist(t, Se2::from_se3(&RobotModel::base_pose(&self.q)));
        }
        self.tick += 1;
        let targets = self.in_actuator_order(&ik.joint_targets);
        let velocities = self.in_actuator_order(&ik.joint_velocities);
        Ok(TickOutput {
            planned_waist: self.plan.waist_of(&reference),
            reference,
            ik,
            targets,
            velocities,
            foot_height_offset: dz,
            stabilizer: stab,
            estimate,
            measured_zmp: contacts.and_then(|c| c.zmp),
            decision,
            naive_offset: self.naive.offset,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::model::tests::hrp2;
    use crate::posture::{test_half_sitting, test_stance};
    use crate::scenario::Scenario;

    fn controller(gait: &str) -> Controller {
        controller_with(gait, "")
    }

    /// `tables`: TOML tables after the path's.
    fn controller_with(gait: &str, tables: &str) -> Controller {
        let model = hrp2();
        let posture = test_half_sitting(&model);
        let stance = test_stance();
        let text = format!(
            "name = 't'\n[gait]\n{gait}\n[path]\nwaypoints = [[0.0, 0.0], [0.4, 0.0]]\nstep_length = 0.2\n{tables}"
        );
        let sc = Scenario::from_str(&text, "t.toml", &stance).unwrap();
        let plan = sc.plan(&stance).unwrap();
        let actuated: Vec<String> = model.joints.iter().map(|j| j.name.clone()).collect();
        let ik = IkSettings {
            dt: plan.gait.dt,
            ..IkSettings::default()
        };
        Controller::new(
            model,
            plan,
            &sc.obstacles,
            &posture,
            &stance,
            &actuated,
            ik,
            &sc.controller,
            Mode::OpenLoop,
        )
        .unwrap()
    }

    /// The filter moves the CoM so that the whole body's ZMP, not only the
    /// point mass's, follows the plan's.
    #[test]
    fn the_dynamics_filter_puts_the_whole_bodys_zmp_on_the_plans() {
        let rms = |c: &Controller| {
            let errors = c.planned_zmps().unwrap().unwrap().errors();
            (errors.iter().map(|e| e.norm_squared()).sum::<f64>() / errors.len() as f64).sqrt()
        };
        let raw = rms(&controller_with("", "[controller.dynamics_filter]\nenabled = false"));
        let one = rms(&controller_with("", "[controller.dynamics_filter]\npasses = 1"));
        let two = rms(&controller(""));
        // Measured: 12.0 mm, then 2.2 and 1.4 mm.
        assert!(raw > 5e-3, "the point mass's plan is off by {raw} m");
        assert!(one < raw / 4.0 && two < 0.8 * one, "{raw} -> {one} -> {two} m");
    }

    /// A walk the legs cannot follow is refused before it is simulated, with
    /// where it first fails and by how much; a walk they can is not.
    #[test]
    fn the_whole_plan_is_checked_for_reach_before_a_run() {
        controller("").check_reachable().unwrap();
        match controller("swing_height = 0.5").check_reachable() {
            Err(ControllerError::Unreachable {
                unreachable,
                ticks,
                first_t,
                step,
                foot_error,
                ..
            }) => {
                assert!(unreachable > 0 && unreachable < ticks, "{unreachable} of {ticks}");
                assert!(step >= 1 && first_t > 0.0, "footstep {step} at {first_t} s");
                // The error of the first missed tick, as the swing starts to
                // rise out of reach: past the tracking tolerance of 1e-5 m.
                assert!(foot_error > 1e-5 && foot_error < 0.5, "{foot_error}");
            }
            other => panic!("{other:?}"),
        }
        let e = controller("swing_height = 0.5")
            .check_reachable()
            .unwrap_err()
            .to_string();
        assert!(e.contains("lower gait.com_height (now "), "{e}");
    }

    /// With the shear feedforward the legs place each loaded ankle where its
    /// bush's predicted shear takes it: the joint targets move, and the
    /// inverse geometry still meets the moved targets.
    #[test]
    fn the_shear_feedforward_moves_the_loaded_feet() {
        let bush = "[controller.bush]\nstiffness_x = 4034.0\nstiffness_y = 23770.0\nstiffness_z = 239018.0\n\
                    damping_x = 600.0\ndamping_y = 600.0\n";
        let mut plain = controller_with(
            "",
            &format!("{bush}[controller.stabilizer.feedforward]\nshear = false\n"),
        );
        let mut shifted = controller_with("", bush);
        let none = Measurements {
            foot_wrenches: None,
            imu: None,
            encoders: None,
            waist_estimate: None,
        };
        let mut moved = 0;
        while !plain.finished() {
            let (a, b) = (plain.tick(&none).unwrap(), shifted.tick(&none).unwrap());
            assert_eq!(a.stabilizer.foot_shifts, [Vector2::zeros(); 2]);
            let shift = b.stabilizer.foot_shifts.iter().map(|s| s.norm()).fold(0.0, f64::max);
            if shift > 1e-3 {
                moved += 1;
                let apart = a
                    .targets
                    .iter()
                    .zip(&b.targets)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max);
                assert!(apart > 1e-4, "{shift} m of shift left the joints {apart} rad apart");
                assert!(b.ik.errors.worst_foot_position() < 1e-4, "{:?}", b.ik.errors);
            }
        }
        assert!(moved > 100, "{moved} ticks with a shift over 1 mm");
    }

    /// A CoM asked lower than the legs bend is told to rise, not to sink.
    #[test]
    fn a_com_too_low_for_the_legs_is_told_to_rise() {
        for height in [0.3, 1e-3] {
            let e = controller(&format!("com_height = {height}"))
                .check_reachable()
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(&format!(
                    "gait.com_height = {height} m is lower than the legs can bring the CoM: raise it"
                )),
                "{e}"
            );
        }
    }

    #[test]
    fn each_mode_reads_its_own_tables_and_everyone_reads_the_rest() {
        let reads = |mode, key| Mode::reads(mode, key).unwrap();
        for mode in Mode::NAMES {
            for key in [
                "plant.friction",
                "controller.stabilizer.dcm.gain",
                "controller.estimator.x",
                "gait.step_duration",
            ] {
                assert!(reads(mode, key), "{mode} {key}");
            }
        }
        assert!(!reads("open-loop", "mocap.sigma_xy"));
        assert!(reads("naive", "mocap.sigma_xy") && reads("corrected", "mocap.rate"));
        assert!(reads("naive", "controller.naive.rate_gain"));
        assert!(!reads("corrected", "controller.naive.rate_gain") && !reads("open-loop", "controller.naive.law"));
        assert!(reads("corrected", "controller.correction.max_age"));
        assert!(
            !reads("naive", "controller.correction.max_age") && !reads("open-loop", "controller.correction.filter")
        );
        // A table whose name only starts like another's is not that table.
        assert!(reads("open-loop", "mocapx.rate") && reads("naive", "controller.correctionx.a"));
        assert!(Mode::reads("walk", "plant.friction")
            .unwrap_err()
            .contains("open-loop, naive, corrected"));
    }
}
