//! Foot centre-of-pressure control: each loaded foot's measured CoP made
//! to track its desired one by tilting the foot's target (Kajita et al.,
//! IROS 2010, §III-D, "ankle torque control"; the foot CoP admittance of
//! lipm_walking_controller).
//!
//! Why it works on HRP-2: the rubber bush between the ankle and the sole is
//! a series spring. The sole stays flat on the floor, so tilting the foot's
//! target tilts the ankle against the bush, and the bush's moment (the CoP
//! times the normal force) follows the tilt at 600 N·m/rad. The law is a
//! damping control, with a leak that returns the foot to the plan:
//!
//!   dθ_pitch/dt =  A·f_z·(x_d − x),   dθ_roll/dt = −A·f_z·(y_d − y),   − θ/T
//!
//! in the foot's own axes (a positive pitch puts the toe down, which moves
//! the CoP forward). With the bush the loop's time constant is about
//! 1/(A·k_bush): 0.17 s at A = 0.01 rad/(N·m·s), lipm_walking's value.
//!
//! A has one value per axis of the sole, A_x for the CoP along it (the
//! pitch) and A_y across it (the roll), as mc_rtc's `copAdmittance` has:
//! where the foot stands on its sole's corners, the pitch and roll
//! stiffnesses that close the loop differ by the sole's aspect ratio
//! squared.

use super::leaky::Leaky;
use crate::se2::Se2;
use nalgebra::{Rotation2, Vector2};
use serde::Deserialize;

/// `[controller.stabilizer.cop]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CopSettings {
    /// Tuned for the bush. On rigid ankles (`--plant rigid`) the sole's
    /// point contacts (1e6 N/m each) make the loop about twenty times
    /// faster, and it rocks the robot off its feet: turn it off there.
    pub enabled: bool,
    /// (A_x, A_y), rad/(N·m·s): along the sole (its pitch) and across it
    /// (its roll).
    #[serde(deserialize_with = "crate::exact_arrays::array")]
    pub admittance: [f64; 2],
    /// T, s: how fast the tilt returns to the plan on a loaded foot.
    pub leak_time: f64,
    /// How fast it returns on an unloaded (swinging) foot, s.
    pub swing_leak_time: f64,
    /// |dθ/dt| never exceeds this, rad/s.
    pub max_rate: f64,
    /// |θ| never exceeds this, rad.
    pub max_angle: f64,
    /// A foot carrying less than this (N) is not controlled.
    pub min_force: f64,
}

impl Default for CopSettings {
    fn default() -> Self {
        CopSettings {
            enabled: true,
            admittance: [0.01, 0.01],
            leak_time: 2.0,
            swing_leak_time: 0.1,
            max_rate: 0.5,
            max_angle: 0.1,
            min_force: 30.0,
        }
    }
}

impl CopSettings {
    pub fn validate(&self) -> Result<(), String> {
        let w = "controller.stabilizer.cop";
        crate::error::check(w, "admittance[0]", self.admittance[0], 0.0, 1.0)?;
        crate::error::check(w, "admittance[1]", self.admittance[1], 0.0, 1.0)?;
        crate::error::check_time_constant(w, "leak_time", self.leak_time, 1000.0)?;
        crate::error::check_time_constant(w, "swing_leak_time", self.swing_leak_time, 1000.0)?;
        crate::error::check_positive(w, "max_rate", self.max_rate, 10.0)?;
        crate::error::check_positive(w, "max_angle", self.max_angle, 0.5)?;
        crate::error::check(w, "min_force", self.min_force, 0.0, 1000.0)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CopControl {
    pub settings: CopSettings,
    /// (roll, pitch) of each foot's target about its sole frame, [right, left].
    tilts: [Leaky; 2],
}

impl CopControl {
    pub fn new(settings: CopSettings) -> Self {
        CopControl {
            settings,
            tilts: [Leaky::default(); 2],
        }
    }

    pub fn tilts(&self) -> [Vector2<f64>; 2] {
        self.tilts.map(|t| t.value())
    }

    /// One period. Per foot: its pose, its desired CoP (none when it swings),
    /// its measured CoP and normal force (none without a sensor), all world.
    pub fn update(
        &mut self,
        feet: [Se2; 2],
        desired: [Option<Vector2<f64>>; 2],
        measured: [Option<(Vector2<f64>, f64)>; 2],
        dt: f64,
    ) -> [Vector2<f64>; 2] {
        let s = self.settings;
        for i in 0..2 {
            let th = &mut self.tilts[i];
            let active = match (s.enabled, desired[i], measured[i]) {
                (true, Some(d), Some((m, fz))) if fz >= s.min_force => Some((d - m, fz)),
                _ => None,
            };
            let rate = match active {
                Some((err, fz)) => {
                    let e = Rotation2::new(-feet[i].theta) * err;
                    let [a_x, a_y] = s.admittance;
                    let u = Vector2::new(-a_y * fz * e.y, a_x * fz * e.x);
                    th.rate(u, s.leak_time).map(|x| x.clamp(-s.max_rate, s.max_rate))
                }
                None => th.rate(Vector2::zeros(), s.swing_leak_time),
            };
            th.advance(rate, dt, s.max_angle);
        }
        self.tilts()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A foot on a bush of stiffness k whose CoP is x = θ_bush·k/f_z, the
    /// body held still: the measured CoP must converge to the desired one.
    #[test]
    fn a_foot_on_a_spring_reaches_its_desired_cop() {
        let (k, fz) = (600.0, 560.0);
        let mut c = CopControl::new(CopSettings {
            enabled: true,
            leak_time: 1e6,
            ..CopSettings::default()
        });
        let yaw = 0.7;
        let feet = [Se2::new(0.0, 0.0, yaw), Se2::new(0.0, 0.2, 0.0)];
        let foot = feet[0];
        let goal_local = Vector2::new(0.03, -0.01);
        let goal = foot.transform_point(goal_local);
        let mut cop = foot.transform_point(Vector2::zeros());
        for _ in 0..2000 {
            let th = c.update(feet, [Some(goal), None], [Some((cop, fz)), None], 0.005)[0];
            // Toe down (pitch +) moves the CoP forward; roll + moves it to −y.
            let local = Vector2::new(th.y * k / fz, -th.x * k / fz);
            cop = foot.transform_point(local);
        }
        assert!((cop - goal).norm() < 1e-5, "{cop} vs {goal}");
        assert_eq!(c.tilts()[1], Vector2::zeros(), "the swing foot is left alone");
    }

    #[test]
    fn an_unloaded_foot_returns_to_the_plan() {
        let mut c = CopControl::new(CopSettings {
            enabled: true,
            ..CopSettings::default()
        });
        let feet = [Se2::new(0.0, 0.0, 0.0); 2];
        for _ in 0..100 {
            c.update(
                feet,
                [Some(Vector2::new(0.05, 0.0)); 2],
                [Some((Vector2::zeros(), 500.0)); 2],
                0.005,
            );
        }
        let loaded = c.tilts()[0].y;
        assert!(loaded > 0.05);
        for _ in 0..200 {
            c.update(feet, [None; 2], [Some((Vector2::zeros(), 5.0)); 2], 0.005);
        }
        assert!(c.tilts()[0].norm() < loaded * 1e-3);
    }

    /// The error is turned into the sole's frame: on a foot yawed by π/2,
    /// a CoP short of its target along world x is short along the sole's
    /// −y, which a roll corrects (roll + moves the CoP to −y), not a pitch,
    /// at the admittance across the sole.
    #[test]
    fn the_error_is_taken_in_the_soles_frame() {
        let s = CopSettings {
            enabled: true,
            admittance: [0.01, 0.004],
            ..CopSettings::default()
        };
        let feet = [Se2::new(0.0, 0.0, std::f64::consts::FRAC_PI_2), Se2::new(0.0, 0.2, 0.0)];
        let th = CopControl::new(s).update(
            feet,
            [Some(Vector2::new(0.001, 0.0)), None],
            [Some((Vector2::zeros(), 500.0)), None],
            0.005,
        )[0];
        let roll = s.admittance[1] * 500.0 * 0.001 * 0.005;
        assert!((th - Vector2::new(roll, 0.0)).norm() < 1e-12, "{th} vs ({roll}, 0)");
    }

    /// A loaded foot whose CoP is on target leaks its tilt back over
    /// `leak_time`; one carrying less than `min_force` is not controlled,
    /// whatever its error, and leaks back over `swing_leak_time`.
    #[test]
    fn tilts_leak_back_on_target_and_below_the_force_threshold() {
        // Not 1 s, so a leak time multiplied instead of divided shows.
        let s = CopSettings {
            enabled: true,
            leak_time: 2.0,
            ..CopSettings::default()
        };
        let feet = [Se2::new(0.0, 0.0, 0.0); 2];
        let tilted = |c: &mut CopControl| {
            for _ in 0..20 {
                c.update(
                    feet,
                    [Some(Vector2::new(0.05, 0.0)); 2],
                    [Some((Vector2::zeros(), 500.0)); 2],
                    0.005,
                );
            }
            c.tilts()[0].y
        };
        let mut c = CopControl::new(s);
        let start = tilted(&mut c);
        assert!(start > 0.01);
        for _ in 0..400 {
            c.update(
                feet,
                [Some(Vector2::zeros()); 2],
                [Some((Vector2::zeros(), 500.0)); 2],
                0.005,
            );
        }
        assert!(
            (c.tilts()[0].y - start * (-1.0f64).exp()).abs() < 2e-3 * start,
            "{} vs {}",
            c.tilts()[0].y,
            start * (-1.0f64).exp()
        );
        let mut c = CopControl::new(s);
        let start = tilted(&mut c);
        let light = s.min_force - 1.0;
        for _ in 0..20 {
            c.update(
                feet,
                [Some(Vector2::new(0.05, 0.0)); 2],
                [Some((Vector2::zeros(), light)); 2],
                0.005,
            );
        }
        let expected = start * (1.0 - 0.005 / s.swing_leak_time).powi(20);
        assert!(
            (c.tilts()[0].y - expected).abs() < 1e-12,
            "{} vs {expected}",
            c.tilts()[0].y
        );
    }
}
