//! The robot's true whole-body state from the plant's positions and
//! velocities: the waist's pose, the IMU frame's pose and velocity, the
//! centre of mass and its velocity.
//!
//! The plant loads the same URDF as the model, so the model's kinematics at
//! the plant's q give its poses; the masses and centres of mass are the
//! plant's own (a drift set changes them in the plant only), read from it
//! once. On the bush, each foot's six spring joints carry links of their own
//! below the ankle, which the model does not have: their poses and
//! velocities come from the bush's joint positions and rates.

use std::sync::Arc;

use nalgebra::Vector3;

use crate::kinematics::Kinematics;
use crate::model::RobotModel;
use crate::se3::Se3;
use crate::sim::foot_contact::{bush_link_poses, bush_twists};

/// One foot's bush below its ankle link, as the plant builds it.
#[derive(Clone, Debug)]
pub struct BushLinks {
    /// The ankle link, a body of the model.
    pub ankle: usize,
    /// The bush's mount frame in the ankle link's frame.
    pub mount: Se3,
    /// The six joints' indices in the plant's positions and velocities
    /// (x, y, z, yaw, roll, pitch).
    pub q: [usize; 6],
    pub v: [usize; 6],
    /// Each joint's child link, mount to pad: its mass and centre of mass
    /// in its frame.
    pub links: [(f64, Vector3<f64>); 6],
}

/// What `BodyState::read` finds, all in world.
#[derive(Clone, Debug, PartialEq)]
pub struct TrueState {
    pub waist: Se3,
    pub imu: Se3,
    /// The IMU frame's angular velocity and its origin's linear velocity.
    pub imu_velocity: (Vector3<f64>, Vector3<f64>),
    pub com: Vector3<f64>,
    pub com_velocity: Vector3<f64>,
}

impl TrueState {
    pub fn is_finite(&self) -> bool {
        let (w, v) = &self.imu_velocity;
        self.waist.is_finite()
            && self.imu.is_finite()
            && [w, v, &self.com, &self.com_velocity]
                .iter()
                .all(|x| x.iter().all(|c| c.is_finite()))
    }
}

#[derive(Clone, Debug)]
pub struct BodyState {
    model: Arc<RobotModel>,
    /// Each model body's mass and centre of mass in the plant.
    inertia: Vec<(f64, Vector3<f64>)>,
    /// Per entry of the model's q and v, its index in the plant's.
    q_map: Vec<usize>,
    v_map: Vec<usize>,
    imu: usize,
    bushes: Vec<BushLinks>,
    total_mass: f64,
}

impl BodyState {
    /// `inertia`: each model body's mass and centre of mass (body frame) in
    /// the plant, in the model's body order; `imu` the body whose frame the
    /// IMU is.
    pub fn new(
        model: Arc<RobotModel>,
        inertia: Vec<(f64, Vector3<f64>)>,
        q_map: Vec<usize>,
        v_map: Vec<usize>,
        imu: usize,
        bushes: Vec<BushLinks>,
    ) -> Self {
        assert_eq!(inertia.len(), model.bodies.len(), "a mass and centre of mass per body");
        let links = bushes.iter().flat_map(|b| b.links.iter().map(|(m, _)| m));
        let total_mass = inertia.iter().map(|(m, _)| m).chain(links).sum();
        BodyState {
            model,
            inertia,
            q_map,
            v_map,
            imu,
            bushes,
            total_mass,
        }
    }

    /// The least lengths of the `q` and `v` that `read` indexes.
    pub fn needs(&self) -> (usize, usize) {
        let most = |model: &[usize], bush: &dyn Fn(&BushLinks) -> [usize; 6]| {
            model
                .iter()
                .copied()
                .chain(self.bushes.iter().flat_map(bush))
                .max()
                .map_or(0, |m| m + 1)
        };
        (most(&self.q_map, &|b| b.q), most(&self.v_map, &|b| b.v))
    }

    /// The whole robot's mass in the plant, bush links included.
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }

    /// The state at the plant's positions `q` and velocities `v`. `known`:
    /// a model, its positions and their kinematics already computed (a
    /// `FootContacts` update's), used if they are this model's and this q's.
    pub fn read(&self, q: &[f64], v: &[f64], known: Option<(&Arc<RobotModel>, &[f64], &Kinematics)>) -> TrueState {
        let model = &self.model;
        let q_model: Vec<f64> = self.q_map.iter().map(|&i| q[i]).collect();
        let v_model: Vec<f64> = self.v_map.iter().map(|&i| v[i]).collect();
        let own;
        let kin = match known {
            Some((m, qk, kin)) if Arc::ptr_eq(m, model) && qk == q_model.as_slice() => kin,
            _ => {
                own = Kinematics::compute_unchecked(model, &q_model);
                &own
            }
        };
        let vel = kin.velocities(model, &v_model);
        let (mut moment, mut momentum) = (Vector3::zeros(), Vector3::zeros());
        for (((m, c), pose), (w, lin)) in self.inertia.iter().zip(&kin.poses).zip(&vel) {
            let c = pose.transform_point(c);
            moment += *m * c;
            momentum += *m * (lin + w.cross(&(c - pose.translation)));
        }
        for bush in &self.bushes {
            let (ankle, (w, lin)) = (kin.pose(bush.ankle), vel[bush.ankle]);
            let mount = ankle.compose(&bush.mount);
            let (qb, rates) = (bush.q.map(|i| q[i]), bush.v.map(|i| v[i]));
            for (k, (link, (m, c))) in bush_link_poses(&mount, &qb).iter().zip(&bush.links).enumerate() {
                let c = link.transform_point(c);
                // The ankle's motion at c, plus the joints above the link's.
                let twists = bush_twists(&mount, &qb, &c);
                let rate: Vector3<f64> = (0..=k).map(|j| twists.fixed_view::<3, 1>(3, j) * rates[j]).sum();
                moment += *m * c;
                momentum += *m * (lin + w.cross(&(c - ankle.translation)) + rate);
            }
        }
        let imu = *kin.pose(self.imu);
        TrueState {
            waist: *kin.pose(0),
            imu,
            imu_velocity: vel[self.imu],
            com: moment / self.total_mass,
            com_velocity: momentum / self.total_mass,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::integrate;
    use crate::model::tests::hrp2;
    use nalgebra::Rotation3;

    /// A walking-like configuration with its velocity, and six bush
    /// positions and rates per foot after the model's q and v.
    fn state(model: &RobotModel) -> (Vec<f64>, Vec<f64>) {
        let mut q = vec![0.0; model.nq()];
        q[..7].copy_from_slice(&[0.1, -0.2, 0.65, 0.995, 0.0, 0.0, 0.0998]);
        for (name, a) in [
            ("RLEG_JOINT2", -0.4),
            ("RLEG_JOINT3", 0.8),
            ("LLEG_JOINT2", -0.3),
            ("LLEG_JOINT3", 0.7),
            ("CHEST_JOINT0", 0.2),
        ] {
            q[7 + model.joint(name).unwrap()] = a;
        }
        let n = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
        q[3..7].iter_mut().for_each(|x| *x /= n);
        let v: Vec<f64> = (0..model.nv()).map(|i| 0.3 * ((i as f64) * 0.7).sin()).collect();
        q.extend([
            0.002, -0.001, 0.003, 0.05, -0.03, 0.04, -0.001, 0.002, 0.001, -0.02, 0.01, 0.03,
        ]);
        let mut v = v;
        v.extend([0.01, -0.02, 0.03, 0.2, -0.1, 0.3, -0.03, 0.01, 0.02, -0.2, 0.4, 0.1]);
        (q, v)
    }

    fn body_state(model: &Arc<RobotModel>) -> BodyState {
        let inertia: Vec<_> = model
            .bodies
            .iter()
            .enumerate()
            .map(|(i, b)| {
                (
                    b.mass * (1.0 + 0.01 * i as f64),
                    b.com + Vector3::new(0.001, 0.0, -0.002),
                )
            })
            .collect();
        let (nq, nv) = (model.nq(), model.nv());
        let mount = Se3::new(
            Rotation3::from_euler_angles(0.0, 0.0, 0.1),
            Vector3::new(0.0, 0.0, -0.1),
        );
        let bushes = ["RLEG_LINK5", "LLEG_LINK5"]
            .iter()
            .enumerate()
            .map(|(s, a)| BushLinks {
                ankle: model.body(a).unwrap(),
                mount,
                q: std::array::from_fn(|j| nq + 6 * s + j),
                v: std::array::from_fn(|j| nv + 6 * s + j),
                links: std::array::from_fn(|j| (0.05 + 0.1 * j as f64, Vector3::new(0.01 * j as f64, -0.005, 0.002))),
            })
            .collect();
        BodyState::new(
            model.clone(),
            inertia,
            (0..nq).collect(),
            (0..nv).collect(),
            model.body("CHEST_LINK1").unwrap(),
            bushes,
        )
    }

    #[test]
    fn the_com_and_imu_velocities_are_their_positions_derivatives() {
        // Step the whole state (model and bush) along v by ±h: the velocities
        // read must be the central differences of the positions read.
        let model = Arc::new(hrp2());
        let bs = body_state(&model);
        let (q, v) = state(&model);
        let (nq, nv) = (model.nq(), model.nv());
        let at = |h: f64| {
            let mut qh = integrate(&model, &q[..nq], &v[..nv], h);
            qh.extend(q[nq..].iter().zip(&v[nv..]).map(|(x, r)| x + r * h));
            bs.read(&qh, &v, None)
        };
        let h = 1e-6;
        let (lo, hi, now) = (at(-h), at(h), bs.read(&q, &v, None));
        let dc = (hi.com - lo.com) / (2.0 * h);
        assert!(
            (dc - now.com_velocity).norm() < 1e-8,
            "CoM velocity {} against {dc}",
            now.com_velocity
        );
        let dp = (hi.imu.translation - lo.imu.translation) / (2.0 * h);
        let dw = crate::se3::log_so3(&(hi.imu.rotation * lo.imu.rotation.inverse())) / (2.0 * h);
        assert!(
            (dp - now.imu_velocity.1).norm() < 1e-8 && (dw - now.imu_velocity.0).norm() < 1e-8,
            "IMU {:?} against {dw}, {dp}",
            now.imu_velocity
        );
        // The bush's rates move the CoM: the test sees them.
        let mut still = v.clone();
        still[nv..].iter_mut().for_each(|r| *r = 0.0);
        assert!((bs.read(&q, &still, None).com_velocity - now.com_velocity).norm() > 1e-4);
    }

    #[test]
    fn the_mass_and_the_com_are_the_models_own_with_its_own_inertia() {
        // With the model's masses and no bush, the plant's robot is the
        // model: its mass (56.868 kg, the URDF's) and its kinematic CoM.
        let model = Arc::new(hrp2());
        let (q, v) = state(&model);
        let (nq, nv) = (model.nq(), model.nv());
        let own: Vec<_> = model.bodies.iter().map(|b| (b.mass, b.com)).collect();
        let bare = BodyState::new(
            model.clone(),
            own,
            (0..nq).collect(),
            (0..nv).collect(),
            model.body("CHEST_LINK1").unwrap(),
            vec![],
        );
        assert!((bare.total_mass() - 56.868).abs() < 1e-3, "{}", bare.total_mass());
        let com = Kinematics::compute_unchecked(&model, &q[..nq]).com(&model);
        assert!((bare.read(&q, &v, None).com - com).norm() < 1e-12);
        // The fixture's bush links weigh 0.05 + 0.15 + ... + 0.55 = 1.8 kg a foot.
        let fixture: f64 = model
            .bodies
            .iter()
            .enumerate()
            .map(|(i, b)| b.mass * (1.0 + 0.01 * i as f64))
            .sum();
        assert!((body_state(&model).total_mass() - (fixture + 3.6)).abs() < 1e-9);
    }

    #[test]
    fn a_read_needs_the_bushes_joints_after_the_models() {
        let model = Arc::new(hrp2());
        let (nq, nv) = (model.nq(), model.nv());
        assert_eq!(body_state(&model).needs(), (nq + 12, nv + 12));
        let own: Vec<_> = model.bodies.iter().map(|b| (b.mass, b.com)).collect();
        // A plant whose model joints sit after three others of its own.
        let shifted = BodyState::new(model.clone(), own, (3..nq + 3).collect(), (0..nv).collect(), 0, vec![]);
        assert_eq!(shifted.needs(), (nq + 3, nv));
    }

    #[test]
    fn a_state_with_any_nan_is_not_finite() {
        let model = Arc::new(hrp2());
        let (q, v) = state(&model);
        let good = body_state(&model).read(&q, &v, None);
        assert!(good.is_finite());
        let spoilt: [fn(&mut TrueState); 6] = [
            |s| s.waist.translation.x = f64::NAN,
            |s| s.imu.translation.z = f64::NAN,
            |s| s.imu_velocity.0.y = f64::NAN,
            |s| s.imu_velocity.1.x = f64::NAN,
            |s| s.com.z = f64::NAN,
            |s| s.com_velocity.y = f64::NAN,
        ];
        for (i, spoil) in spoilt.iter().enumerate() {
            let mut s = good.clone();
            spoil(&mut s);
            assert!(!s.is_finite(), "field {i} NaN");
        }
        // A joint angle of NaN, as a plant that blew up gives.
        let mut q_nan = q.clone();
        q_nan[8] = f64::NAN;
        assert!(!body_state(&model).read(&q_nan, &v, None).is_finite());
    }

    #[test]
    fn known_kinematics_are_used_only_at_the_same_model_and_q() {
        let model = Arc::new(hrp2());
        let bs = body_state(&model);
        let (q, v) = state(&model);
        let nq = model.nq();
        let own = bs.read(&q, &v, None);
        let kin = Kinematics::compute_unchecked(&model, &q[..nq]);
        assert_eq!(bs.read(&q, &v, Some((&model, &q[..nq], &kin))), own);
        // Kinematics of another configuration, or of another model with the
        // same bodies, are not this read's.
        let mut other = q[..nq].to_vec();
        other[7] += 0.3;
        let stale = Kinematics::compute_unchecked(&model, &other);
        assert_eq!(bs.read(&q, &v, Some((&model, &other, &stale))), own);
        assert_ne!(
            bs.read(&q, &v, Some((&model, &q[..nq], &stale))),
            own,
            "the test's stale kinematics differ"
        );
        let twin = Arc::new(hrp2());
        assert_eq!(bs.read(&q, &v, Some((&twin, &q[..nq], &stale))), own);
    }
}
