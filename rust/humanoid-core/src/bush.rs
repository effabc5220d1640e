//! The controller's model of the rubber bush between each ankle and its
//! sole: a spring at the sole frame, of which the controller uses the
//! stiffness along each axis. The stabilizer's `feedforward` takes its
//! compression out of the feet's heights (and, with `shear`, its shear
//! out of their positions), and the estimator (with `bush_shear`) moves
//! its anchor by its shear.
//!
//! It is a setting of its own apart from the plant's bush: a real
//! controller's model is never exactly its robot. A figure left unset is
//! the scenario's plant's (`Scenario::resolve_plant`), so a plant on another
//! preset is walked by a controller that knows it, and a mismatch is a
//! choice the scenario writes.

use crate::sim::plant::AnkleCompliance;
use nalgebra::{Matrix2, Rotation2, Vector2, Vector3};
use serde::Deserialize;

/// `[controller.bush]`: stiffness along the sole frame's axes per foot,
/// N/m, and the shear's damping, N·s/m; none on a robot without a bush.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BushModel {
    pub stiffness_x: Option<f64>,
    pub stiffness_y: Option<f64>,
    pub stiffness_z: Option<f64>,
    pub damping_x: Option<f64>,
    pub damping_y: Option<f64>,
}

impl BushModel {
    fn figures_mut(&mut self) -> [(&'static str, &mut Option<f64>); 5] {
        [
            ("stiffness_x", &mut self.stiffness_x),
            ("stiffness_y", &mut self.stiffness_y),
            ("stiffness_z", &mut self.stiffness_z),
            ("damping_x", &mut self.damping_x),
            ("damping_y", &mut self.damping_y),
        ]
    }

    pub fn validate(&self) -> Result<(), String> {
        let mut figures = *self;
        for (key, k) in figures.figures_mut() {
            match *k {
                Some(d) if key.starts_with("damping") => crate::error::check("controller.bush", key, d, 0.0, 1e6)?,
                Some(k) => crate::error::check_positive("controller.bush", key, k, 1e9)?,
                None => {}
            }
        }
        Ok(())
    }

    /// Every figure the scenario leaves unset, from the plant's bush.
    pub fn fill_from(&mut self, plant: &AnkleCompliance) {
        let given = [
            plant.stiffness_x,
            plant.stiffness_y,
            plant.stiffness_z,
            plant.damping_x,
            plant.damping_y,
        ];
        for ((_, k), g) in self.figures_mut().into_iter().zip(given) {
            k.get_or_insert(g);
        }
    }

    /// The shear's stiffness and damping matrices in world axes for a sole
    /// turned by `yaw`; none unless all four figures are known.
    pub fn shear_matrices(&self, yaw: f64) -> Option<(Matrix2<f64>, Matrix2<f64>)> {
        let r = Rotation2::new(yaw).into_inner();
        let world = |x: f64, y: f64| r * Matrix2::from_diagonal(&Vector2::new(x, y)) * r.transpose();
        Some((
            world(self.stiffness_x?, self.stiffness_y?),
            world(self.damping_x?, self.damping_y?),
        ))
    }

    /// How far the ankle's sole frame is moved over the sole, in the sole's
    /// x-y axes, when the ground pushes the ankle with `force` (sole axes):
    /// the spring gives way against the load, by the load over its
    /// stiffness. None unless both figures are known.
    pub fn shear(&self, force: &Vector3<f64>) -> Option<Vector2<f64>> {
        Some(Vector2::new(-force.x / self.stiffness_x?, -force.y / self.stiffness_y?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ground pushing the robot forward and to the left leaves the
    /// ankle behind and to the right of its sole, each axis by its own
    /// stiffness (LAAS's 4034 and 23770 N/m).
    #[test]
    fn the_ankle_gives_way_against_its_load_axis_by_axis() {
        let laas = BushModel {
            stiffness_x: Some(4034.0),
            stiffness_y: Some(23770.0),
            stiffness_z: Some(239018.0),
            ..BushModel::default()
        };
        let s = laas.shear(&Vector3::new(40.34, 23.77, 500.0)).unwrap();
        assert!((s - Vector2::new(-0.01, -0.001)).norm() < 1e-15, "{s}");
        let unknown = BushModel {
            stiffness_y: None,
            ..laas
        };
        assert!(unknown.shear(&Vector3::zeros()).is_none());
    }

    /// The scenario's figures stay; the plant fills only what it left out;
    /// each figure is checked by its key.
    #[test]
    fn the_plant_fills_only_the_figures_left_unset() {
        let plant = AnkleCompliance {
            stiffness_x: 1.0,
            damping_x: 0.5,
            stiffness_y: 2.0,
            damping_y: 0.0,
            stiffness_z: 3.0,
            damping_z: 0.0,
            stiffness_roll: 4.0,
            damping_roll: 0.0,
            stiffness_pitch: 5.0,
            damping_pitch: 0.0,
            stiffness_yaw: 6.0,
            damping_yaw: 0.0,
        };
        let mut m = BushModel {
            stiffness_z: Some(30.0),
            ..BushModel::default()
        };
        m.fill_from(&plant);
        assert_eq!(
            (m.stiffness_x, m.stiffness_y, m.stiffness_z, m.damping_x, m.damping_y),
            (Some(1.0), Some(2.0), Some(30.0), Some(0.5), Some(0.0))
        );
        assert_eq!(m.validate(), Ok(()));
        m.stiffness_y = Some(0.0);
        assert!(m.validate().unwrap_err().contains("controller.bush.stiffness_y"));
        m.stiffness_y = Some(2.0);
        m.damping_x = Some(-1.0);
        assert!(m.validate().unwrap_err().contains("controller.bush.damping_x"));
    }
}
