//! Swing-foot trajectories: quintic in the plane and in yaw, a sextic bump
//! in height; all start and end with zero velocity and acceleration.

use crate::se2::{wrap_angle, Se2};
use crate::se3::Se3;
use nalgebra::{Rotation3, Vector3};

/// A sole frame's pose and velocity (linear of the origin, angular; world frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootState {
    pub pose: Se3,
    pub linear_velocity: Vector3<f64>,
    pub angular_velocity: Vector3<f64>,
}

impl FootState {
    pub fn resting(p: &Se2) -> Self {
        FootState {
            pose: p.to_se3(0.0),
            linear_velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        }
    }
}

/// Quintic smoothstep 10s³ − 15s⁴ + 6s⁵ and its first two derivatives in s.
pub fn quintic(s: f64) -> (f64, f64, f64) {
    let s = s.clamp(0.0, 1.0);
    let s2 = s * s;
    (
        s2 * s * (10.0 - 15.0 * s + 6.0 * s2),
        30.0 * s2 * (1.0 - s) * (1.0 - s),
        60.0 * s * (1.0 - s) * (1.0 - 2.0 * s),
    )
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwingTrajectory {
    pub t0: f64,
    pub t1: f64,
    pub from: Se2,
    pub to: Se2,
    pub height: f64,
    /// Fraction of the swing at each end spent lifting or lowering with no
    /// horizontal motion, so the sole clears an obstacle's edge.
    pub lift_fraction: f64,
}

impl SwingTrajectory {
    pub fn eval(&self, t: f64) -> FootState {
        let dur = self.t1 - self.t0;
        let s = ((t - self.t0) / dur).clamp(0.0, 1.0);
        // Height: 64 s³(1−s)³ peaks at 1 for s = ½, flat to second order at both ends.
        let u = 1.0 - s;
        let z = self.height * 64.0 * s * s * s * u * u * u;
        let dz = self.height * 64.0 * 3.0 * s * s * u * u * (u - s) / dur;
        // Horizontal: a quintic over the middle of the swing.
        let a = self.lift_fraction;
        let span = 1.0 - 2.0 * a;
        let (b, db, _) = quintic((s - a) / span);
        let db = db / (span * dur);
        let dp = self.to.translation() - self.from.translation();
        let dyaw = wrap_angle(self.to.theta - self.from.theta);
        let xy = self.from.translation() + dp * b;
        let yaw = self.from.theta + dyaw * b;
        FootState {
            pose: Se3::new(
                Rotation3::from_axis_angle(&Vector3::z_axis(), yaw),
                Vector3::new(xy.x, xy.y, z),
            ),
            linear_velocity: Vector3::new(dp.x * db, dp.y * db, dz),
            angular_velocity: Vector3::new(0.0, 0.0, dyaw * db),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lands_on_target_and_reaches_apex() {
        let sw = SwingTrajectory {
            t0: 1.0,
            t1: 1.7,
            from: Se2::new(0.0, -0.095, 0.0),
            to: Se2::new(0.3, -0.1, 0.2),
            height: 0.07,
            lift_fraction: 0.1,
        };
        let end = sw.eval(1.7);
        assert!((end.pose.translation - Vector3::new(0.3, -0.1, 0.0)).norm() < 1e-12);
        assert!(end.linear_velocity.norm() < 1e-12 && end.angular_velocity.norm() < 1e-12);
        assert!((sw.eval(1.35).pose.translation.z - 0.07).abs() < 1e-12);
        let start = sw.eval(1.0);
        assert!(start.linear_velocity.norm() < 1e-12);
    }

    fn swing() -> SwingTrajectory {
        SwingTrajectory {
            t0: 1.0,
            t1: 1.8,
            from: Se2::new(0.0, -0.095, 0.1),
            to: Se2::new(0.25, -0.12, -0.2),
            height: 0.12,
            lift_fraction: 0.15,
        }
    }

    #[test]
    fn the_velocities_are_the_poses_rates() {
        // The inverse geometry feeds them forward: a wrong rate is a lag.
        let sw = swing();
        let h = 1e-6;
        for k in 1..80 {
            let t = 1.0 + 0.01 * k as f64;
            let (a, b, now) = (sw.eval(t - h), sw.eval(t + h), sw.eval(t));
            let v = (b.pose.translation - a.pose.translation) / (2.0 * h);
            let yaw = |f: &FootState| f.pose.rotation.euler_angles().2;
            let w = (yaw(&b) - yaw(&a)) / (2.0 * h);
            assert!(
                (v - now.linear_velocity).norm() < 1e-6,
                "t = {t}: {v:?} against {:?}",
                now.linear_velocity
            );
            assert!(
                (w - now.angular_velocity.z).abs() < 1e-6 && now.angular_velocity.xy().norm() == 0.0,
                "t = {t}"
            );
        }
    }

    #[test]
    fn the_sole_rises_and_lowers_in_place_over_the_lift_fraction() {
        // What lets a step over an obstacle clear its edges: no horizontal
        // motion until the sole is up, none once it comes down.
        let sw = swing();
        for k in 0..=15 {
            let (up, down) = (sw.eval(1.0 + 0.008 * k as f64), sw.eval(1.8 - 0.008 * k as f64));
            assert!(
                (up.pose.translation.xy() - Vector3::new(0.0, -0.095, 0.0).xy()).norm() < 1e-15,
                "k = {k}"
            );
            assert!(
                (down.pose.translation.xy() - Vector3::new(0.25, -0.12, 0.0).xy()).norm() < 1e-15,
                "k = {k}"
            );
            assert!(up.linear_velocity.xy().norm() < 1e-12 && down.linear_velocity.xy().norm() < 1e-12);
        }
        assert!(sw.eval(1.0 + 0.008 * 15.0).pose.translation.z > 0.05 * sw.height);
        assert!(sw.eval(1.2).pose.translation.x > 0.0);
    }

    #[test]
    fn a_turn_across_pi_takes_the_short_way() {
        let sw = SwingTrajectory {
            from: Se2::new(0.0, 0.0, 3.0),
            to: Se2::new(0.0, 0.0, -3.0),
            ..swing()
        };
        let yaw = |t: f64| wrap_angle(sw.eval(t).pose.rotation.euler_angles().2 - 3.0);
        let turned: Vec<f64> = (0..=80).map(|k| yaw(1.0 + 0.01 * k as f64)).collect();
        // 2π − 6 ≈ 0.283 rad through π, never the 6 rad the other way.
        assert!(turned.iter().all(|d| (-1e-12..=0.2832).contains(d)), "{turned:?}");
        assert!((turned[80] - (2.0 * std::f64::consts::PI - 6.0)).abs() < 1e-9);
    }
}
