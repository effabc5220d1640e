//! Rigid motions of the plane, SE(2): the paper's robot position x = (x, y, r_z).

use crate::se3::Se3;
use nalgebra::{Rotation3, Vector2, Vector3};
use std::f64::consts::PI;

/// A planar pose `(x, y, θ)`: rotate by θ, then translate by (x, y).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se2 {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let mut w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w -= 2.0 * PI;
    }
    w
}

impl Se2 {
    pub const IDENTITY: Se2 = Se2 {
        x: 0.0,
        y: 0.0,
        theta: 0.0,
    };

    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Se2 {
            x,
            y,
            theta: wrap_angle(theta),
        }
    }

    pub fn translation(&self) -> Vector2<f64> {
        Vector2::new(self.x, self.y)
    }

    /// Applies the pose to a point: R(θ)·p + t.
    pub fn transform_point(&self, p: Vector2<f64>) -> Vector2<f64> {
        let (s, c) = self.theta.sin_cos();
        Vector2::new(c * p.x - s * p.y + self.x, s * p.x + c * p.y + self.y)
    }

    /// Rotates a vector without translating it.
    pub fn rotate(&self, v: Vector2<f64>) -> Vector2<f64> {
        let (s, c) = self.theta.sin_cos();
        Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y)
    }

    /// `self · other`: `other` expressed in `self`'s frame, brought to the parent frame.
    pub fn compose(&self, other: &Se2) -> Se2 {
        let t = self.transform_point(other.translation());
        Se2::new(t.x, t.y, self.theta + other.theta)
    }

    pub fn inverse(&self) -> Se2 {
        let (s, c) = self.theta.sin_cos();
        Se2::new(-(c * self.x + s * self.y), s * self.x - c * self.y, -self.theta)
    }

    /// `self⁻¹ · other`: `other` seen from `self`.
    pub fn relative(&self, other: &Se2) -> Se2 {
        self.inverse().compose(other)
    }

    /// Lifts onto the ground plane at height `z`.
    pub fn to_se3(&self, z: f64) -> Se3 {
        Se3::new(
            Rotation3::from_axis_angle(&Vector3::z_axis(), self.theta),
            Vector3::new(self.x, self.y, z),
        )
    }

    /// Projects a 3-D pose onto the ground: its (x, y) and the yaw of its x axis.
    /// This is the paper's split q = (x, [z, r_x, r_y, q_int]).
    pub fn from_se3(p: &Se3) -> Se2 {
        let r = p.rotation.matrix();
        Se2::new(p.translation.x, p.translation.y, r[(1, 0)].atan2(r[(0, 0)]))
    }

    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn close(a: &Se2, b: &Se2) {
        assert_relative_eq!(a.x, b.x, epsilon = 1e-12);
        assert_relative_eq!(a.y, b.y, epsilon = 1e-12);
        assert_relative_eq!(wrap_angle(a.theta - b.theta), 0.0, epsilon = 1e-12);
    }

    #[test]
    fn inverse_composes_to_identity() {
        let a = Se2::new(0.3, -1.2, 2.1);
        close(&a.compose(&a.inverse()), &Se2::IDENTITY);
        close(&a.inverse().compose(&a), &Se2::IDENTITY);
    }

    #[test]
    fn composition_is_associative_and_matches_se3() {
        let a = Se2::new(0.3, -1.2, 2.1);
        let b = Se2::new(-0.5, 0.2, -0.7);
        let c = Se2::new(1.0, 0.1, 3.0);
        close(&a.compose(&b).compose(&c), &a.compose(&b.compose(&c)));
        let via3 = Se2::from_se3(&a.to_se3(0.0).compose(&b.to_se3(0.0)));
        close(&via3, &a.compose(&b));
    }

    #[test]
    fn wrap_keeps_angles_in_range() {
        assert_relative_eq!(wrap_angle(3.0 * PI), PI, epsilon = 1e-12);
        assert_relative_eq!(wrap_angle(-PI / 2.0 - 2.0 * PI), -PI / 2.0, epsilon = 1e-12);
    }

    /// A quarter turn to the left takes x to y and y to −x; a pose moves a
    /// point by its rotation then its translation, a vector by its rotation
    /// alone; `relative` sees one pose from another.
    #[test]
    fn points_vectors_and_relative_poses() {
        let a = Se2::new(1.0, 2.0, PI / 2.0);
        let (p, v) = (Vector2::new(0.3, -0.1), Vector2::new(1.0, 0.0));
        assert!((a.rotate(v) - Vector2::new(0.0, 1.0)).norm() < 1e-12);
        assert!((a.rotate(Vector2::new(0.0, 1.0)) - Vector2::new(-1.0, 0.0)).norm() < 1e-12);
        assert!((a.transform_point(p) - Vector2::new(1.1, 2.3)).norm() < 1e-12);
        let b = Se2::new(-0.4, 0.7, -0.3);
        for w in [p, v, Vector2::new(-2.0, 5.0)] {
            assert!((b.transform_point(w) - b.translation() - b.rotate(w)).norm() < 1e-12);
        }
        // b seen from a, then placed back by a, is b.
        close(&a.compose(&a.relative(&b)), &b);
        close(&a.relative(&a), &Se2::IDENTITY);
        // The walk's turn: 1 m ahead of a robot facing +y is 1 m further along y.
        close(&a.compose(&Se2::new(1.0, 0.0, 0.0)), &Se2::new(1.0, 3.0, PI / 2.0));
    }

    /// The ground projection keeps the yaw of the x axis however the pose
    /// is pitched or rolled; a lift onto the ground keeps the height given.
    #[test]
    fn the_ground_projection_keeps_the_yaw_of_a_tilted_pose() {
        let tilted = Se3::new(
            crate::se3::rotation_from_rpy(0.2, -0.3, 0.7),
            Vector3::new(0.5, -0.2, 0.9),
        );
        close(&Se2::from_se3(&tilted), &Se2::new(0.5, -0.2, 0.7));
        let lifted = Se2::new(0.1, 0.2, -2.5).to_se3(0.3);
        assert_eq!(lifted.translation, Vector3::new(0.1, 0.2, 0.3));
        close(&Se2::from_se3(&lifted), &Se2::new(0.1, 0.2, -2.5));
        assert!(
            Se2::new(0.0, 0.0, 0.0).is_finite()
                && !Se2 {
                    x: 0.0,
                    y: f64::NAN,
                    theta: 0.0
                }
                .is_finite()
                && !Se2 {
                    x: 0.0,
                    y: 0.0,
                    theta: f64::INFINITY
                }
                .is_finite()
        );
        assert!(!Se2 {
            x: f64::NEG_INFINITY,
            y: 0.0,
            theta: 0.0
        }
        .is_finite());
        // −π and π are one heading; (−π, π] keeps π.
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(PI), PI);
        assert_relative_eq!(wrap_angle(-PI + 1e-3), -PI + 1e-3, epsilon = 1e-12);
    }
}
