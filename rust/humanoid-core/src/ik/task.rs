//! Tasks: each gives a residual e (target − current, in world) and the
//! Jacobian J with J·v ≈ ė, in the velocity layout of [`crate::model`].

use crate::kinematics::Kinematics;
use crate::model::RobotModel;
use crate::se3::{log_so3, Se3};
use nalgebra::{DMatrix, DVector, Rotation3, Vector3};

/// A task of the inverse geometry, in the spirit of Pink/mink: at a
/// configuration it gives a weighted residual and its Jacobian.
pub trait Task {
    fn term(&self, model: &RobotModel, kin: &Kinematics) -> TaskTerm;
}

/// One weighted least-squares term: minimise w‖J·dq − e‖². `rotation` and
/// `position` say which rows of e are which, so the errors can be named.
pub struct TaskTerm {
    pub error: DVector<f64>,
    pub jacobian: DMatrix<f64>,
    pub weight: f64,
    pub rotation: Option<std::ops::Range<usize>>,
    pub position: Option<std::ops::Range<usize>>,
}

impl TaskTerm {
    fn norm_of(&self, rows: &Option<std::ops::Range<usize>>) -> f64 {
        rows.as_ref().map_or(0.0, |r| self.error.rows(r.start, r.len()).norm())
    }
    /// ‖position residual‖, m (0 for a task without one).
    pub fn position_error(&self) -> f64 {
        self.norm_of(&self.position)
    }
    /// ‖rotation residual‖, rad (0 for a task without one).
    pub fn rotation_error(&self) -> f64 {
        self.norm_of(&self.rotation)
    }
}

/// Full pose of a body frame: rotation error log(R_target·Rᵀ), position error.
pub struct FrameTask {
    pub body: usize,
    pub target: Se3,
    pub weight: f64,
}

impl Task for FrameTask {
    fn term(&self, model: &RobotModel, kin: &Kinematics) -> TaskTerm {
        let pose = kin.pose(self.body);
        let rot = log_so3(&(self.target.rotation * pose.rotation.inverse()));
        let pos = self.target.translation - pose.translation;
        let j = kin.frame_jacobian(model, self.body, &Vector3::zeros());
        let mut error = DVector::zeros(6);
        error.fixed_rows_mut::<3>(0).copy_from(&rot);
        error.fixed_rows_mut::<3>(3).copy_from(&pos);
        TaskTerm { error, jacobian: DMatrix::from_iterator(6, j.ncols(), j.iter().copied()), weight: self.weight, rotation: Some(0..3), position: Some(3..6) }
    }
}

/// Orientation only (the waist: upright with the plan's yaw).
pub struct OrientationTask {
    pub body: usize,
    pub target: Rotation3<f64>,
    pub weight: f64,
}

impl Task for OrientationTask {
    fn term(&self, model: &RobotModel, kin: &Kinematics) -> TaskTerm {
        let rot = log_so3(&(self.target * kin.pose(self.body).rotation.inverse()));
        let j = kin.frame_jacobian(model, self.body, &Vector3::zeros());
        TaskTerm {
            error: DVector::from_column_slice(rot.as_slice()),
            jacobian: DMatrix::from_fn(3, j.ncols(), |r, c| j[(r, c)]),
            weight: self.weight,
            rotation: Some(0..3),
            position: None,
        }
    }
}

/// Whole-body centre of mass position.
pub struct ComTask {
    pub target: Vector3<f64>,
    pub weight: f64,
}

impl Task for ComTask {
    fn term(&self, model: &RobotModel, kin: &Kinematics) -> TaskTerm {
        let e = self.target - kin.com(model);
        let j = kin.com_jacobian(model);
        TaskTerm {
            error: DVector::from_column_slice(e.as_slice()),
            jacobian: DMatrix::from_iterator(3, j.ncols(), j.iter().copied()),
            weight: self.weight,
            rotation: None,
            position: Some(0..3),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::integrate;
    use crate::model::tests::hrp2;
    use crate::se3::rotation_from_rpy;

    /// d(error)/dv = −J at any configuration for position errors, and near
    /// the target for rotation errors (where the log's differential is I).
    #[test]
    fn task_jacobians_match_finite_differences() {
        let m = hrp2();
        let mut joints: Vec<f64> = m.joints.iter().map(|j| 0.5 * (j.lower.max(-1.0) + j.upper.min(1.0))).collect();
        joints[3] = 0.8;
        let q = m.make_q(&Se3::new(rotation_from_rpy(0.1, -0.05, 0.3), Vector3::new(0.1, 0.2, 0.6)), &joints).unwrap();
        let k0 = Kinematics::compute(&m, &q).unwrap();
        let sole = m.body("RLEG_SOLE").unwrap();
        let at_target = FrameTask { body: sole, target: *k0.pose(sole), weight: 1.0 };
        let com = ComTask { target: k0.com(&m) + Vector3::new(0.1, 0.0, 0.0), weight: 1.0 };
        let waist = OrientationTask { body: 0, target: k0.pose(0).rotation, weight: 1.0 };
        let h = 1e-7;
        for col in 0..m.nv() {
            let mut dv = vec![0.0; m.nv()];
            dv[col] = 1.0;
            let k1 = Kinematics::compute(&m, &integrate(&m, &q, &dv, h)).unwrap();
            for (t0, t1) in [
                (at_target.term(&m, &k0), at_target.term(&m, &k1)),
                (com.term(&m, &k0), com.term(&m, &k1)),
                (waist.term(&m, &k0), waist.term(&m, &k1)),
            ] {
                let fd = (&t1.error - &t0.error) / h;
                let diff = (fd + t0.jacobian.column(col)).norm();
                assert!(diff < 1e-5, "column {col}: {diff}");
            }
        }
    }
}
