//! The plant's measured ZMP and DCM as the harness scores them: the centre
//! of pressure averaged over a few ticks against the support of those ticks
//! (`support::CopWindow`), and both points moved into the plan's frame the
//! way the estimator anchors its own CoM (`estimator::anchor_offset`, with
//! its `load_weights`), so that they can be set beside the stabilizer's
//! references whatever the robot's drift. The stabilizer's desired ZMP is
//! averaged over the same ticks as the CoP, so that the average's lag is no
//! tracking error: a CoP on its desired ZMP scores none.

use std::collections::VecDeque;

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
    /// The stabilizer's desired ZMP at this tick, which the CoP is scored
    /// against.
    pub desired_zmp: Vector2<f64>,
}

/// The window's CoP, its hull and margin (m, positive inside), and the CoP
/// moved into the plan's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct ScoredZmp {
    pub cop: Vector2<f64>,
    pub hull: Vec<Vector2<f64>>,
    pub margin: f64,
    pub anchored: Vector2<f64>,
    /// The desired ZMP averaged over the ticks the CoP was.
    pub desired: Vector2<f64>,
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
    /// The last ticks' desired ZMPs, as many as the window can hold.
    desired: VecDeque<Vector2<f64>>,
    ticks: usize,
    omega: f64,
    min_contact_force: f64,
}

impl ZmpScore {
    /// A CoP averaged over `ticks`; `omega` the LIPM's natural frequency
    /// (1/s) and `min_contact_force` the estimator's (N).
    pub fn new(ticks: usize, omega: f64, min_contact_force: f64) -> Self {
        ZmpScore {
            window: CopWindow::new(ticks),
            desired: VecDeque::new(),
            ticks: ticks.max(1),
            omega,
            min_contact_force,
        }
    }

    pub fn observe(&mut self, s: PlantTick) -> Scored {
        let weights = load_weights(Some(s.normal_forces), s.support, self.min_contact_force);
        let shift = anchor_offset(weights, s.planned_soles, s.soles);
        let dcm = s.com + s.com_velocity / self.omega + shift;
        if self.desired.len() == self.ticks {
            self.desired.pop_front();
        }
        self.desired.push_back(s.desired_zmp);
        let zmp = self.window.update(s.contact).map(|(cop, hull, margin)| {
            let held = self.window.held();
            let sum = self.desired.iter().rev().take(held).sum::<Vector2<f64>>();
            ScoredZmp {
                cop,
                hull,
                margin,
                anchored: cop + shift,
                desired: sum / held as f64,
            }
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
            desired_zmp: offset,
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

    /// The desired ZMP crossing a double support at 1 m/s, and a CoP
    /// `lag` ticks behind it (the first `air` ticks, and ticks 20 to 29,
    /// in the air): each tick's anchored CoP less its averaged desired ZMP.
    fn tracking_errors(lag: usize, air: usize) -> Vec<Option<f64>> {
        let (dt, speed) = (0.005, 1.0);
        let mut score = ZmpScore::new(5, 3.5, 30.0);
        (0..60usize)
            .map(|k| {
                let desired = Vector2::new(speed * dt * k as f64, 0.0);
                let mut s = standing(
                    Vector2::new(speed * dt * k.saturating_sub(lag) as f64, 0.0),
                    [300.0, 300.0],
                );
                s.soles = s.planned_soles;
                s.desired_zmp = desired;
                if k < air || (20..30).contains(&k) {
                    s.contact = None;
                }
                score.observe(s).zmp.map(|z| (z.anchored - z.desired).x)
            })
            .collect()
    }

    /// A CoP on its desired ZMP scores no error, through the window's
    /// restart after the feet leave the ground; one a tick late scores the
    /// distance the ZMP moves in a tick.
    #[test]
    fn the_desired_zmp_is_averaged_over_the_cops_ticks() {
        let on = tracking_errors(0, 0);
        assert!(on[20..30].iter().all(Option::is_none));
        assert!(on.iter().flatten().all(|e| e.abs() < 1e-15), "{on:?}");
        let late = tracking_errors(1, 1);
        // Past the start and each restart, the window holds only ticks on the ground.
        for e in late[8..20].iter().chain(&late[35..]) {
            assert!((e.unwrap() + 0.005).abs() < 1e-12, "{late:?}");
        }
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
