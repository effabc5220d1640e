//! Tasks: each gives a residual e (target − current, in world) and the
//! Jacobian J with J·v ≈ ė, in the velocity layout of [`crate::model`].
//! The two are separate calls because the solver needs the Jacobian only
//! when the residual says another iteration is due.

use crate::kinematics::Kinematics;
use crate::model::RobotModel;
use crate::se3::{log_so3, Se3};
use nalgebra::{Matrix6xX, Rotation3, Vector3, Vector6};

/// A task of the inverse geometry, in the spirit of Pink/mink: at a
/// configuration it gives a weighted residual and its Jacobian.
pub trait Task {
    fn residual(&self, model: &RobotModel, kin: &Kinematics) -> Residual;
    /// The Jacobian of the residual's rows, written into the first rows of
    /// `out` (6 × nv); the rows past the residual's are zeroed.
    fn jacobian_into(&self, model: &RobotModel, kin: &Kinematics, out: &mut Matrix6xX<f64>);
    fn weight(&self) -> f64;
}

/// The residual of one weighted least-squares term, min w‖J·dq − e‖².
/// Rows past `rows` are zero; `rotation` and `position` say which rows are
/// which, so the errors can be named.
#[derive(Clone, Copy, Debug)]
pub struct Residual {
    pub error: Vector6<f64>,
    pub rows: usize,
    pub rotation: Option<(usize, usize)>,
    pub position: Option<(usize, usize)>,
}

impl Residual {
    fn norm_of(&self, rows: Option<(usize, usize)>) -> f64 {
        rows.map_or(0.0, |(start, len)| self.error.rows(start, len).norm())
    }
    /// ‖position residual‖, m (0 for a task without one).
    pub fn position_error(&self) -> f64 {
        self.norm_of(self.position)
    }
    /// ‖rotation residual‖, rad (0 for a task without one).
    pub fn rotation_error(&self) -> f64 {
        self.norm_of(self.rotation)
    }
}

fn three(v: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(v.x, v.y, v.z, 0.0, 0.0, 0.0)
}

/// Full pose of a body frame: rotation error log(R_target·Rᵀ), position error.
pub struct FrameTask {
    pub body: usize,
    pub target: Se3,
    pub weight: f64,
}

impl Task for FrameTask {
    fn residual(&self, _model: &RobotModel, kin: &Kinematics) -> Residual {
        let pose = kin.pose(self.body);
        let rot = log_so3(&(self.target.rotation * pose.rotation.inverse()));
        let pos = self.target.translation - pose.translation;
        let error = Vector6::new(rot.x, rot.y, rot.z, pos.x, pos.y, pos.z);
        Residual {
            error,
            rows: 6,
            rotation: Some((0, 3)),
            position: Some((3, 3)),
        }
    }
    fn jacobian_into(&self, model: &RobotModel, kin: &Kinematics, out: &mut Matrix6xX<f64>) {
        kin.frame_jacobian_into(model, self.body, &Vector3::zeros(), out);
    }
    fn weight(&self) -> f64 {
        self.weight
    }
}

/// Orientation only (the waist: upright with the plan's yaw).
pub struct OrientationTask {
    pub body: usize,
    pub target: Rotation3<f64>,
    pub weight: f64,
}

impl Task for OrientationTask {
    fn residual(&self, _model: &RobotModel, kin: &Kinematics) -> Residual {
        let rot = log_so3(&(self.target * kin.pose(self.body).rotation.inverse()));
        Residual {
            error: three(&rot),
            rows: 3,
            rotation: Some((0, 3)),
            position: None,
        }
    }
    fn jacobian_into(&self, model: &RobotModel, kin: &Kinematics, out: &mut Matrix6xX<f64>) {
        // The frame Jacobian's angular rows are this task's; its linear rows go.
        kin.frame_jacobian_into(model, self.body, &Vector3::zeros(), out);
        out.rows_mut(3, 3).fill(0.0);
    }
    fn weight(&self) -> f64 {
        self.weight
    }
}

/// Whole-body centre of mass position.
pub struct ComTask {
    pub target: Vector3<f64>,
    pub weight: f64,
}

impl Task for ComTask {
    fn residual(&self, model: &RobotModel, kin: &Kinematics) -> Residual {
        Residual {
            error: three(&(self.target - kin.com(model))),
            rows: 3,
            rotation: None,
            position: Some((0, 3)),
        }
    }
    fn jacobian_into(&self, model: &RobotModel, kin: &Kinematics, out: &mut Matrix6xX<f64>) {
        kin.com_jacobian_into(model, out);
    }
    fn weight(&self) -> f64 {
        self.weight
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
        let mut joints: Vec<f64> = m
            .joints
            .iter()
            .map(|j| 0.5 * (j.lower.max(-1.0) + j.upper.min(1.0)))
            .collect();
        joints[3] = 0.8;
        let q = m
            .make_q(
                &Se3::new(rotation_from_rpy(0.1, -0.05, 0.3), Vector3::new(0.1, 0.2, 0.6)),
                &joints,
            )
            .unwrap();
        let k0 = Kinematics::compute(&m, &q).unwrap();
        let sole = m.body("RLEG_SOLE").unwrap();
        let at_target = FrameTask {
            body: sole,
            target: *k0.pose(sole),
            weight: 1.0,
        };
        let com = ComTask {
            target: k0.com(&m) + Vector3::new(0.1, 0.0, 0.0),
            weight: 1.0,
        };
        let waist = OrientationTask {
            body: 0,
            target: k0.pose(0).rotation,
            weight: 1.0,
        };
        let h = 1e-7;
        for col in 0..m.nv() {
            let mut dv = vec![0.0; m.nv()];
            dv[col] = 1.0;
            let k1 = Kinematics::compute(&m, &integrate(&m, &q, &dv, h)).unwrap();
            let tasks: [&dyn Task; 3] = [&at_target, &com, &waist];
            for task in tasks {
                let mut jac = Matrix6xX::from_element(m.nv(), f64::NAN);
                task.jacobian_into(&m, &k0, &mut jac);
                let fd = (task.residual(&m, &k1).error - task.residual(&m, &k0).error) / h;
                let diff = (fd + jac.column(col)).norm();
                assert!(diff < 1e-5, "column {col}: {diff}");
            }
        }
    }
}
