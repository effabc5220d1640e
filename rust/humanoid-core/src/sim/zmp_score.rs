//! The plant's measured ZMP and DCM as the harness scores them: the centre
//! of pressure averaged over a few ticks against the support of those ticks
//! (`support::CopWindow`), and both points moved into the plan's frame the
//! way the estimator anchors its own CoM (`estimator::anchor_offset`, with
//! its `load_weights`), so that they can be set beside the stabilizer's
//! references whatever the robot's drift.

use nalgebra::Vector2;

use crate::estimator::{anchor_offset, load_weights};
use crate::footstep::Side;
use crate::support::CopWindow;

/// One tick of the plant as the score reads it, world frame.
#[derive(Clone, Debug)]
pub struct PlantTick {
    /// The centre of pressure on the ground and the support it lies in;
    /// None in the air.
    pub contact: Option<(Vector2<f64>, Vec<Vector2<f64>>)>,
    /// Each foot's normal force, N, [right, left].
    pub normal_forces: [f64; 2],
    /// Each sole's (x, y) on the ground, and where the plan puts it.
    pub soles: [Vector2<f64>; 2],
    pub planned_soles: [Vector2<f64>; 2],
    /// The plan's support foot at this tick (None in double support).
    pub support: Option<Side>,
    pub com: Vector2<f64>,
    pub com_velocity: Vector2<f64>,
}

/// The window's CoP, its hull and margin (m, positive inside), and the CoP
/// moved into the plan's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct ScoredZmp {
    pub cop: Vector2<f64>,
    pub hull: Vec<Vector2<f64>>,
    pub margin: f64,
    pub anchored: Vector2<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scored {
    /// The plant's DCM, in the plan's frame.
    pub dcm: Vector2<f64>,
    /// None in the air.
    pub zmp: Option<ScoredZmp>,
}

#[derive(Clone, Debug)]
pub struct ZmpScore {
    window: CopWindow,
    omega: f64,
    min_contact_force: f64,
}

impl ZmpScore {
    /// A CoP averaged over `ticks`; `omega` the LIPM's natural frequency
    /// (1/s) and `min_contact_force` the estimator's (N).
    pub fn new(ticks: usize, omega: f64, min_contact_force: f64) -> Self {
        ZmpScore {
            window: CopWindow::new(ticks),
            omega,
            min_contact_force,
        }
    }

    pub fn observe(&mut self, s: PlantTick) -> Scored {
        let weights = load_weights(Some(s.normal_forces), s.support, self.min_contact_force);
        let shift = anchor_offset(weights, s.planned_soles, s.soles);
        let dcm = s.com + s.com_velocity / self.omega + shift;
        let zmp = self.window.update(s.contact).map(|(cop, hull, margin)| ScoredZmp {
            cop,
            hull,
            margin,
            anchored: cop + shift,
        });
        Scored { dcm, zmp }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn standing(offset: Vector2<f64>, forces: [f64; 2]) -> PlantTick {
        let planned = [Vector2::new(0.0, -0.1), Vector2::new(0.0, 0.1)];
        let square = [
            Vector2::new(-0.1, -0.2),
            Vector2::new(0.1, -0.2),
            Vector2::new(0.1, 0.2),
            Vector2::new(-0.1, 0.2),
        ];
        PlantTick {
            contact: Some((offset, square.iter().map(|p| p + offset).collect())),
            normal_forces: forces,
            soles: planned.map(|p| p + offset),
            planned_soles: planned,
            support: None,
            com: offset,
            com_velocity: Vector2::new(0.1, 0.0),
        }
    }

    /// A robot standing 2 cm off its plan, still or slowly moving, scores
    /// its ZMP and DCM where they would be had it not drifted, and its
    /// margin is the same.
    #[test]
    fn a_drifted_robot_is_scored_in_the_plans_frame() {
        let omega = 3.5;
        let mut at_plan = ZmpScore::new(3, omega, 30.0);
        let mut drifted = ZmpScore::new(3, omega, 30.0);
        for forces in [[300.0, 300.0], [100.0, 500.0], [5.0, 5.0]] {
            let a = at_plan.observe(standing(Vector2::zeros(), forces));
            let b = drifted.observe(standing(Vector2::new(0.02, -0.01), forces));
            assert!((a.dcm - Vector2::new(0.1 / omega, 0.0)).norm() < 1e-15);
            assert!((a.dcm - b.dcm).norm() < 1e-15, "{forces:?}");
            let (za, zb) = (a.zmp.unwrap(), b.zmp.unwrap());
            assert!((za.anchored - zb.anchored).norm() < 1e-15);
            assert!((za.margin - zb.margin).abs() < 1e-15 && (za.margin - 0.1).abs() < 1e-15);
        }
        let mut air = standing(Vector2::zeros(), [0.0, 0.0]);
        air.contact = None;
        assert_eq!(at_plan.observe(air).zmp, None);
    }

    /// Below the estimator's minimum force the plan's support foot anchors
    /// the point, as it does the estimate; above it the loads do.
    #[test]
    fn the_anchoring_is_the_estimators() {
        let mut s = standing(Vector2::zeros(), [10.0, 10.0]);
        s.soles[0] += Vector2::new(0.04, 0.0);
        s.support = Some(Side::Left);
        let mut score = ZmpScore::new(1, 3.5, 30.0);
        let plan_foot = score.observe(s.clone()).dcm;
        assert!((plan_foot - Vector2::new(0.1 / 3.5, 0.0)).norm() < 1e-15, "{plan_foot}");
        s.normal_forces = [300.0, 100.0];
        let loads = score.observe(s).dcm;
        assert!((loads - Vector2::new(0.1 / 3.5 - 0.03, 0.0)).norm() < 1e-15, "{loads}");
    }
}
