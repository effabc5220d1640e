//! The bush's compression, taken out before it happens.
//!
//! HRP-2's rubber bush is a spring between the ankle and the sole: a normal
//! force f compresses it by f/k_z. Which foot carries how much of the weight
//! in double support is then set by how far each bush is compressed, so a
//! position-controlled robot that ignores the bush shifts its weight only
//! as fast as the foot force feedback moves the feet. Measured on
//! `straight`, that left the ZMP 0.1 s and up to 16 cm behind the weight
//! transfer of each 0.1 s double support. The feedforward sets the feet's
//! height difference to the desired force difference over k_z, so the
//! feedback (`foot_force`) only trims the rest.
//!
//! The bush's tilt is left to the CoP feedback (`cop`): tilting the soles'
//! targets by the deflection their desired CoP would cause, either way,
//! made `straight` fall within two steps, the feedforward and the CoP loop
//! fighting over the same joints.
//!
//! With `shear`, the bush's shear is taken out of the feet's positions
//! too. The joints place the body over the ankles, not over the soles, and
//! a foot lands where the sheared stance ankle carries it. On LAAS's bush
//! (4034 N/m fore-aft) the landing's offset from its footstep follows the
//! stance bush's shear at touchdown within 1 mm over a walk's steps
//! (README). The feedforward moves each loaded ankle's target by the shear
//! that the plan's ground force (m times its CoM acceleration) gives
//! through the bush's spring and damper. Both loaded ankles move as one:
//! the legs hold them together, so in double support the bushes share the
//! force's change by their stiffness. A foot that leaves the ground takes
//! its bush back to rest through its damper, as the real one does: set to
//! rest at once, the lifting foot's target jumped forward by the whole
//! shear (6 mm on `straight`) while the plan's double support had ended
//! and the real one had not, and the foot, still loaded, slid by 4 mm. On
//! `paper` that slide put the stance foot against a bar (README). The
//! plan's force, not the stabilizer's desired
//! ZMP: that one moves with every tick's estimate, and fed to the feet it
//! shook `straight` 2 cm per tick.
//!
//! The figures are the controller's model of its bush (`crate::bush`).

use crate::bush::BushModel;
use crate::se2::Se2;
use nalgebra::Vector2;
use serde::Deserialize;

/// `[controller.stabilizer.feedforward]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FeedforwardSettings {
    /// Off on rigid ankles, which do not compress.
    pub enabled: bool,
    /// Also take the bush's shear out of the feet's positions.
    pub shear: bool,
}

impl Default for FeedforwardSettings {
    fn default() -> Self {
        FeedforwardSettings {
            enabled: true,
            shear: true,
        }
    }
}

impl FeedforwardSettings {
    /// z_R − z_L, m, for the desired normal forces [right, left], N, on
    /// bushes of vertical stiffness `stiffness_z` (N/m; none without a
    /// bush): the heavier foot goes down by what its bush will give.
    pub fn height_difference(&self, forces: [f64; 2], stiffness_z: Option<f64>) -> f64 {
        match (self.enabled, stiffness_z) {
            (true, Some(k)) => -(forces[0] - forces[1]) / k,
            _ => 0.0,
        }
    }
}

/// Each ankle's predicted shear over its sole, world axes: the state of
/// the bush model under the plan's ground force.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShearFeedforward {
    shears: [Vector2<f64>; 2],
}

impl ShearFeedforward {
    /// One period under the ground force `force` (world, N) on the feet
    /// `loaded` [right, left], with soles `soles`: the loaded ankles share
    /// one velocity v, set by the force balance on them,
    /// Σ K_i·s_i + (Σ D_i)·v = −force, and an unloaded one relaxes,
    /// K·s + D·v = 0; both taken implicitly so a bush without damping
    /// gives its static shear. Zero without a bush model.
    pub fn update(
        &mut self,
        settings: &FeedforwardSettings,
        bush: &BushModel,
        force: Vector2<f64>,
        loaded: [bool; 2],
        soles: [Se2; 2],
        dt: f64,
    ) -> [Vector2<f64>; 2] {
        if !(settings.enabled && settings.shear) {
            return [Vector2::zeros(); 2];
        }
        let matrices = soles.map(|p| bush.shear_matrices(p.theta));
        let (Some(right), Some(left)) = (matrices[0], matrices[1]) else {
            return [Vector2::zeros(); 2];
        };
        let (mut k, mut d, mut held) = (nalgebra::Matrix2::zeros(), nalgebra::Matrix2::zeros(), force);
        for (i, (ki, di)) in [right, left].into_iter().enumerate() {
            if loaded[i] {
                k += ki;
                d += di;
                held += ki * self.shears[i];
            } else {
                // Unloaded, the spring pulls the ankle back through its
                // damper: D·v = −K·s, implicit as above.
                self.shears[i] = (di + ki * dt)
                    .try_inverse()
                    .map_or(Vector2::zeros(), |inverse| inverse * di * self.shears[i]);
            }
        }
        if let Some(inverse) = (d + k * dt).try_inverse() {
            let v = -(inverse * held);
            for (s, _) in self.shears.iter_mut().zip(loaded).filter(|(_, l)| *l) {
                *s += v * dt;
            }
        }
        self.shears
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_heavier_foot_goes_down_by_its_bush_compression() {
        let ff = FeedforwardSettings::default();
        let k = Some(4e4);
        assert!((ff.height_difference([400.0, 160.0], k) + 240.0 / 4e4).abs() < 1e-15);
        assert!((ff.height_difference([0.0, 560.0], k) - 0.014).abs() < 1e-15);
        assert_eq!(
            FeedforwardSettings { enabled: false, ..ff }.height_difference([400.0, 160.0], k),
            0.0
        );
        assert_eq!(ff.height_difference([400.0, 160.0], None), 0.0);
    }

    fn laas() -> BushModel {
        BushModel {
            stiffness_x: Some(4034.0),
            stiffness_y: Some(23770.0),
            stiffness_z: Some(239018.0),
            damping_x: Some(600.0),
            damping_y: Some(600.0),
        }
    }

    const ON: FeedforwardSettings = FeedforwardSettings {
        enabled: true,
        shear: true,
    };

    /// Under a steady push on one foot the ankle settles at the force over
    /// the stiffness, axis by axis in its sole's frame (a sole turned by
    /// 90 degrees swaps them), after the spring's and damper's time
    /// constant D/K: 63 % of the way there at t = D/K.
    #[test]
    fn a_steady_push_shears_the_loaded_ankle_by_its_stiffness() {
        let turned = Se2::new(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let soles = [turned, Se2::new(0.0, 0.2, 0.0)];
        let force = Vector2::new(40.34, 23.77);
        let dt = 1e-4;
        let mut ff = ShearFeedforward::default();
        let tau = 600.0 / 23770.0;
        let mut at_tau = Vector2::zeros();
        for k in 1..=20_000 {
            let s = ff.update(&ON, &laas(), force, [true, false], soles, dt);
            assert_eq!(s[1], Vector2::zeros());
            if k == (tau / dt).round() as usize {
                at_tau = s[0];
            }
        }
        // The sole's x is world y: world x shears by the sole's y stiffness.
        let settled = Vector2::new(-40.34 / 23770.0, -23.77 / 4034.0);
        assert!((ff.shears[0] - settled).norm() < 1e-7, "{}", ff.shears[0]);
        let reached = at_tau.x / settled.x;
        assert!((reached - (1.0 - (-1.0f64).exp())).abs() < 0.01, "{reached}");
    }

    /// In double support both ankles move together by the force's change
    /// over their summed stiffness; the foot that lifts returns to rest
    /// and the other then carries the whole force.
    #[test]
    fn both_loaded_ankles_move_as_one_and_a_lifted_one_rests() {
        let soles = [Se2::new(0.0, -0.1, 0.0), Se2::new(0.2, 0.1, 0.0)];
        let static_bush = BushModel {
            damping_x: Some(0.0),
            damping_y: Some(0.0),
            ..laas()
        };
        let mut ff = ShearFeedforward::default();
        let f = Vector2::new(20.0, 0.0);
        let s = ff.update(&ON, &static_bush, f, [true, false], soles, 0.005);
        assert!((s[0].x + 20.0 / 4034.0).abs() < 1e-4 * 20.0 / 4034.0, "{s:?}");
        // The landed foot starts at rest; a new force moves both by half.
        let s = ff.update(
            &ON,
            &static_bush,
            f + Vector2::new(-40.0, 0.0),
            [true, true],
            soles,
            0.005,
        );
        let half = 40.0 / (2.0 * 4034.0);
        assert!((s[1].x - half).abs() < 1e-3 * half, "{s:?}");
        assert!(
            ((s[0].x - s[1].x) + 20.0 / 4034.0).abs() < 1e-4 * 20.0 / 4034.0,
            "{s:?}"
        );
        let s = ff.update(&ON, &static_bush, Vector2::new(-20.0, 0.0), [false, true], soles, 0.005);
        assert_eq!(s[0], Vector2::zeros());
        assert!((s[1].x - 20.0 / 4034.0).abs() < 1e-3 * 20.0 / 4034.0, "{s:?}");
    }

    /// A foot that lifts lets its bush go back to rest at the spring's
    /// and damper's pace: e^(−1) of the shear is left at t = D/K.
    #[test]
    fn a_lifted_ankle_returns_to_rest_through_its_damper() {
        let soles = [Se2::new(0.0, -0.1, 0.0), Se2::new(0.2, 0.1, 0.0)];
        let dt = 1e-4;
        let mut ff = ShearFeedforward::default();
        for _ in 0..20_000 {
            ff.update(&ON, &laas(), Vector2::new(40.34, 0.0), [true, false], soles, dt);
        }
        let sheared = ff.shears[0].x;
        let tau = 600.0 / 4034.0;
        let mut s = [Vector2::zeros(); 2];
        for _ in 0..(tau / dt).round() as usize {
            s = ff.update(&ON, &laas(), Vector2::new(40.34, 0.0), [false, true], soles, dt);
        }
        let left = s[0].x / sheared;
        assert!((left - (-1.0f64).exp()).abs() < 0.01, "{left}");
    }

    #[test]
    fn no_shear_when_off_or_without_a_bush_model() {
        let soles = [Se2::new(0.0, -0.1, 0.0), Se2::new(0.0, 0.1, 0.0)];
        let f = Vector2::new(30.0, 10.0);
        let mut ff = ShearFeedforward::default();
        let off = FeedforwardSettings {
            shear: false,
            ..FeedforwardSettings::default()
        };
        assert_eq!(
            ff.update(&off, &laas(), f, [true, true], soles, 0.005),
            [Vector2::zeros(); 2]
        );
        let no_damping = BushModel {
            damping_x: None,
            ..laas()
        };
        assert_eq!(
            ff.update(&ON, &no_damping, f, [true, true], soles, 0.005),
            [Vector2::zeros(); 2]
        );
    }
}
