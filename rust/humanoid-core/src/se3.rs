//! Rigid motions of space, SE(3), with the so(3)/se(3) maps the tasks need.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// `p_parent = rotation · p_child + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3 {
    pub rotation: Rotation3<f64>,
    pub translation: Vector3<f64>,
}

pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rotation from URDF roll-pitch-yaw: R = Rz(yaw)·Ry(pitch)·Rx(roll).
pub fn rotation_from_rpy(roll: f64, pitch: f64, yaw: f64) -> Rotation3<f64> {
    Rotation3::from_euler_angles(roll, pitch, yaw)
}

/// so(3) logarithm as a rotation vector, accurate near 0 and π.
pub fn log_so3(r: &Rotation3<f64>) -> Vector3<f64> {
    // Through the quaternion with atan2: nalgebra's scaled_axis goes through
    // acos of the trace, which loses half the digits for small angles.
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(r);
    let (w, v) = if q.w < 0.0 { (-q.w, -q.imag()) } else { (q.w, q.imag()) };
    let s = v.norm();
    if s < 1e-12 {
        return 2.0 * v / w;
    }
    v * (2.0 * s.atan2(w) / s)
}

impl Se3 {
    pub fn identity() -> Self {
        Se3 {
            rotation: Rotation3::identity(),
            translation: Vector3::zeros(),
        }
    }

    pub fn new(rotation: Rotation3<f64>, translation: Vector3<f64>) -> Self {
        Se3 { rotation, translation }
    }

    pub fn from_translation(t: Vector3<f64>) -> Self {
        Se3 {
            rotation: Rotation3::identity(),
            translation: t,
        }
    }

    pub fn compose(&self, other: &Se3) -> Se3 {
        Se3 {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    pub fn inverse(&self) -> Se3 {
        let rt = self.rotation.inverse();
        Se3 {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// 4x4 homogeneous matrix, row-major rows as a nalgebra matrix.
    pub fn to_homogeneous(&self) -> nalgebra::Matrix4<f64> {
        let mut m = nalgebra::Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(self.rotation.matrix());
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }

    pub fn is_finite(&self) -> bool {
        self.translation.iter().all(|x| x.is_finite()) && self.rotation.matrix().iter().all(|x| x.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn inverse_and_rpy_convention() {
        let p = Se3::new(rotation_from_rpy(0.1, 0.2, 0.3), Vector3::new(1.0, 2.0, 3.0));
        let id = p.compose(&p.inverse());
        assert_relative_eq!(id.translation, Vector3::zeros(), epsilon = 1e-12);
        // URDF rpy is extrinsic x-y-z: Rz·Ry·Rx.
        let expect = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), 0.2)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.1);
        assert_relative_eq!(p.rotation.matrix(), expect.matrix(), epsilon = 1e-12);
    }
}
