//! Forward kinematics and frame Jacobians.
//!
//! Jacobian convention: `J · v = [ω_W; v_W]`, the angular velocity of the
//! frame and the linear velocity of the frame's origin, both in the world
//! frame, with `v` laid out as in [`crate::model`]. This equals Drake's
//! `CalcJacobianSpatialVelocity(kV, frame, 0, world, world)` column by column.

use crate::error::ModelError;
use crate::model::{RobotModel, BASE_NV};
use crate::se3::{skew, Se3};
use nalgebra::{Matrix3xX, Matrix6xX, Rotation3, Unit, Vector3};

/// World poses of every body for one configuration.
#[derive(Clone, Debug)]
pub struct Kinematics {
    pub poses: Vec<Se3>,
}

impl Kinematics {
    pub fn compute(model: &RobotModel, q: &[f64]) -> Result<Self, ModelError> {
        let q = model.checked_q("configuration q", q)?;
        Ok(Self::compute_unchecked(model, &q))
    }

    /// `q` must have the right length and a unit quaternion.
    pub fn compute_unchecked(model: &RobotModel, q: &[f64]) -> Self {
        let mut k = Kinematics {
            poses: Vec::with_capacity(model.bodies.len()),
        };
        k.update_unchecked(model, q);
        k
    }

    /// Recomputes the poses in place, for a loop that would otherwise
    /// allocate them each iteration.
    pub fn update_unchecked(&mut self, model: &RobotModel, q: &[f64]) {
        let poses = &mut self.poses;
        poses.clear();
        for b in &model.bodies {
            let pose = match b.parent {
                None => RobotModel::base_pose(q),
                Some(p) => {
                    let jf = poses[p].compose(&b.joint_origin);
                    match b.joint {
                        Some(j) => {
                            let rot = Rotation3::from_axis_angle(&Unit::new_unchecked(b.axis), q[7 + j]);
                            Se3::new(jf.rotation * rot, jf.translation)
                        }
                        None => jf,
                    }
                }
            };
            poses.push(pose);
        }
    }

    pub fn pose(&self, body: usize) -> &Se3 {
        &self.poses[body]
    }

    /// World axis and world origin of the joint that moves `body`.
    fn joint_axis_origin(&self, model: &RobotModel, body: usize) -> (Vector3<f64>, Vector3<f64>) {
        let p = &self.poses[body];
        (p.rotation * model.bodies[body].axis, p.translation)
    }

    /// 6 x nv Jacobian of the point `offset` (in body coordinates) rigidly attached to `body`.
    pub fn frame_jacobian(&self, model: &RobotModel, body: usize, offset: &Vector3<f64>) -> Matrix6xX<f64> {
        let mut jac = Matrix6xX::zeros(model.nv());
        self.frame_jacobian_into(model, body, offset, &mut jac);
        jac
    }

    pub fn frame_jacobian_into(
        &self,
        model: &RobotModel,
        body: usize,
        offset: &Vector3<f64>,
        jac: &mut Matrix6xX<f64>,
    ) {
        jac.fill(0.0);
        let point = self.poses[body].transform_point(offset);
        let base = self.poses[0].translation;
        for i in 0..3 {
            jac[(i, i)] = 1.0;
            jac[(3 + i, 3 + i)] = 1.0;
        }
        // v_point = v_base + ω × (p − p_base) = v_base − [p − p_base]× ω
        let s = -skew(&(point - base));
        jac.fixed_view_mut::<3, 3>(3, 0).copy_from(&s);
        let mut b = body;
        while let Some(parent) = model.bodies[b].parent {
            if let Some(j) = model.bodies[b].joint {
                let (a, o) = self.joint_axis_origin(model, b);
                let col = BASE_NV + j;
                jac.fixed_view_mut::<3, 1>(0, col).copy_from(&a);
                jac.fixed_view_mut::<3, 1>(3, col).copy_from(&a.cross(&(point - o)));
            }
            b = parent;
        }
    }

    /// Every body's angular velocity and its origin's linear velocity,
    /// both in world, for the velocity `v` (layout as in [`crate::model`]):
    /// one pass from the base, where a Jacobian per body would be one each.
    pub fn velocities(&self, model: &RobotModel, v: &[f64]) -> Vec<(Vector3<f64>, Vector3<f64>)> {
        let mut out: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::with_capacity(model.bodies.len());
        for (i, b) in model.bodies.iter().enumerate() {
            let twist = match b.parent {
                None => (Vector3::new(v[0], v[1], v[2]), Vector3::new(v[3], v[4], v[5])),
                Some(p) => {
                    let (w, vp) = out[p];
                    // A hinge at the body's own origin moves that origin not at all.
                    let lin = vp + w.cross(&(self.poses[i].translation - self.poses[p].translation));
                    match b.joint {
                        Some(j) => (w + self.poses[i].rotation * b.axis * v[BASE_NV + j], lin),
                        None => (w, lin),
                    }
                }
            };
            out.push(twist);
        }
        out
    }

    /// The whole body's angular momentum about `point` (world), for the
    /// velocity `v`: each body's spin plus its mass's moment about the point.
    pub fn angular_momentum(&self, model: &RobotModel, v: &[f64], point: &Vector3<f64>) -> Vector3<f64> {
        let mut l = Vector3::zeros();
        for ((b, p), (w, vo)) in model.bodies.iter().zip(&self.poses).zip(self.velocities(model, v)) {
            let r = p.transform_point(&b.com);
            let vc = vo + w.cross(&(r - p.translation));
            l += p.rotation * (b.inertia * (p.rotation.inverse() * w)) + b.mass * (r - point).cross(&vc);
        }
        l
    }

    /// Whole-body centre of mass in world.
    pub fn com(&self, model: &RobotModel) -> Vector3<f64> {
        let mut s = Vector3::zeros();
        for (b, p) in model.bodies.iter().zip(&self.poses) {
            s += b.mass * p.transform_point(&b.com);
        }
        s / model.total_mass
    }

    /// 3 x nv Jacobian of the whole-body CoM, same velocity layout.
    pub fn com_jacobian(&self, model: &RobotModel) -> Matrix3xX<f64> {
        let mut jac = Matrix6xX::zeros(model.nv());
        self.com_jacobian_into(model, &mut jac);
        Matrix3xX::from_fn(model.nv(), |r, c| jac[(r, c)])
    }

    /// The CoM Jacobian in the first three rows of `jac`, the others zeroed.
    pub fn com_jacobian_into(&self, model: &RobotModel, jac: &mut Matrix6xX<f64>) {
        jac.fill(0.0);
        // Subtree mass and first moment, accumulated leaves-first; the
        // floating base's columns are the whole body's.
        let total = model.total_mass;
        let (mut mass, mut moment) = (
            Vec::with_capacity(model.bodies.len()),
            Vec::with_capacity(model.bodies.len()),
        );
        for (b, p) in model.bodies.iter().zip(&self.poses) {
            mass.push(b.mass);
            moment.push(b.mass * p.transform_point(&b.com));
        }
        for i in (1..model.bodies.len()).rev() {
            if let Some(p) = model.bodies[i].parent {
                mass[p] += mass[i];
                let m = moment[i];
                moment[p] += m;
            }
        }
        let c = moment[0] / total;
        let s = -skew(&(c - self.poses[0].translation));
        jac.fixed_view_mut::<3, 3>(0, 0).copy_from(&s);
        jac.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&nalgebra::Matrix3::identity());
        for (i, b) in model.bodies.iter().enumerate() {
            if let Some(j) = b.joint {
                let (a, o) = self.joint_axis_origin(model, i);
                let col = a.cross(&(moment[i] - mass[i] * o)) / total;
                jac.fixed_view_mut::<3, 1>(0, BASE_NV + j).copy_from(&col);
            }
        }
    }
}

/// Integrates a generalised velocity over `dt` on the configuration manifold
/// (the base rotates by exp(ω dt) in world, joints add).
pub fn integrate(model: &RobotModel, q: &[f64], v: &[f64], dt: f64) -> Vec<f64> {
    let mut out = q.to_vec();
    let base = RobotModel::base_pose(q);
    let w = Vector3::new(v[0], v[1], v[2]) * dt;
    let rot = Rotation3::from_scaled_axis(w) * base.rotation;
    let uq = nalgebra::UnitQuaternion::from_rotation_matrix(&rot);
    for i in 0..3 {
        out[i] += v[3 + i] * dt;
    }
    out[3..7].copy_from_slice(&[uq.w, uq.i, uq.j, uq.k]);
    for j in 0..model.njoints() {
        out[7 + j] += v[6 + j] * dt;
    }
    out
}

/// The velocity that [`integrate`] takes from `q0` to `q1` in `dt`.
pub fn difference(model: &RobotModel, q0: &[f64], q1: &[f64], dt: f64) -> Vec<f64> {
    let (b0, b1) = (RobotModel::base_pose(q0), RobotModel::base_pose(q1));
    let w = crate::se3::log_so3(&(b1.rotation * b0.rotation.inverse())) / dt;
    let lin = (b1.translation - b0.translation) / dt;
    let mut v = Vec::with_capacity(model.nv());
    v.extend(w.iter().chain(lin.iter()));
    v.extend((0..model.njoints()).map(|j| (q1[7 + j] - q0[7 + j]) / dt));
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::tests::hrp2;
    use crate::se3::log_so3;
    use rand::{Rng, SeedableRng};

    fn random_q(model: &RobotModel, rng: &mut impl Rng) -> Vec<f64> {
        let rot = Rotation3::from_euler_angles(
            rng.gen_range(-0.5..0.5),
            rng.gen_range(-0.5..0.5),
            rng.gen_range(-3.0..3.0),
        );
        let base = Se3::new(
            rot,
            Vector3::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(0.3..1.0),
            ),
        );
        let joints: Vec<f64> = model.joints.iter().map(|j| rng.gen_range(j.lower..j.upper)).collect();
        model.make_q(&base, &joints).unwrap()
    }

    #[test]
    fn the_body_velocities_are_the_jacobians_times_v() {
        let m = hrp2();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for _ in 0..10 {
            let q = random_q(&m, &mut rng);
            let v: Vec<f64> = (0..m.nv()).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let k = Kinematics::compute(&m, &q).unwrap();
            let vel = k.velocities(&m, &v);
            let v = nalgebra::DVector::from_vec(v);
            for (b, (w, lin)) in vel.iter().enumerate() {
                let t = k.frame_jacobian(&m, b, &Vector3::zeros()) * &v;
                assert!(
                    (t.fixed_rows::<3>(0) - w).norm() < 1e-12,
                    "{}: ω {w} against {}",
                    m.bodies[b].name,
                    t.fixed_rows::<3>(0)
                );
                assert!(
                    (t.fixed_rows::<3>(3) - lin).norm() < 1e-12,
                    "{}: v {lin} against {}",
                    m.bodies[b].name,
                    t.fixed_rows::<3>(3)
                );
            }
        }
    }

    #[test]
    fn jacobians_match_finite_differences() {
        let m = hrp2();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let h = 1e-6;
        let frames = ["RLEG_SOLE", "LLEG_SOLE", "WAIST", "RARM_LINK6", "HEAD_LINK1"];
        for _ in 0..10 {
            let q = random_q(&m, &mut rng);
            let k0 = Kinematics::compute(&m, &q).unwrap();
            let c0 = k0.com(&m);
            let jc = k0.com_jacobian(&m);
            let jf: Vec<_> = frames
                .iter()
                .map(|f| k0.frame_jacobian(&m, m.body(f).unwrap(), &Vector3::zeros()))
                .collect();
            for col in 0..m.nv() {
                let mut dv = vec![0.0; m.nv()];
                dv[col] = 1.0;
                let q1 = integrate(&m, &q, &dv, h);
                let k1 = Kinematics::compute(&m, &q1).unwrap();
                let dc = (k1.com(&m) - c0) / h;
                assert!((dc - jc.column(col)).norm() < 1e-5, "com col {col}");
                for (fi, f) in frames.iter().enumerate() {
                    let b = m.body(f).unwrap();
                    let (p0, p1) = (k0.pose(b), k1.pose(b));
                    let dp = (p1.translation - p0.translation) / h;
                    let dw = log_so3(&(p1.rotation * p0.rotation.inverse())) / h;
                    let j = jf[fi].column(col);
                    assert!(
                        (dw - j.fixed_rows::<3>(0)).norm() < 1e-5,
                        "{f} angular col {col}: {dw} vs {}",
                        j.fixed_rows::<3>(0)
                    );
                    assert!((dp - j.fixed_rows::<3>(3)).norm() < 1e-5, "{f} linear col {col}");
                }
            }
        }
    }

    /// The angular momentum against one built from finite differences of
    /// each body's CoM and orientation; and `difference` undoes `integrate`.
    #[test]
    fn the_angular_momentum_is_each_bodys_spin_and_moment() {
        let m = hrp2();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let h = 1e-7;
        for _ in 0..5 {
            let q = random_q(&m, &mut rng);
            let v: Vec<f64> = (0..m.nv()).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let q1 = integrate(&m, &q, &v, h);
            let back = difference(&m, &q, &q1, h);
            assert!(back.iter().zip(&v).all(|(a, b)| (a - b).abs() < 1e-6), "{back:?}");
            let (k0, k1) = (
                Kinematics::compute(&m, &q).unwrap(),
                Kinematics::compute(&m, &q1).unwrap(),
            );
            let point = Vector3::new(0.3, -0.2, 0.5);
            let mut expected = Vector3::zeros();
            for (i, b) in m.bodies.iter().enumerate() {
                let (p0, p1) = (k0.pose(i), k1.pose(i));
                let (r0, r1) = (p0.transform_point(&b.com), p1.transform_point(&b.com));
                let w = log_so3(&(p1.rotation * p0.rotation.inverse())) / h;
                expected +=
                    p0.rotation * b.inertia * p0.rotation.inverse() * w + b.mass * (r0 - point).cross(&((r1 - r0) / h));
            }
            let l = k0.angular_momentum(&m, &v, &point);
            assert!(
                (l - expected).norm() < 1e-5 * (1.0 + expected.norm()),
                "{l} vs {expected}"
            );
            // A translation alone carries none about the CoM.
            let mut slide = vec![0.0; m.nv()];
            slide[3..6].copy_from_slice(&[0.4, -0.3, 0.2]);
            assert!(k0.angular_momentum(&m, &slide, &k0.com(&m)).norm() < 1e-12);
        }
    }
}
