//! The dynamics filter of Kajita et al., "Biped walking pattern generation
//! by using preview control of zero-moment point" (ICRA 2003, Sec. IV-B):
//! the plan's CoM is a point mass's on a pendulum, but the robot's bodies
//! also turn about the CoM. As the CoM sways, the trunk above it and the
//! legs below it move by different amounts, and the rate of that angular
//! momentum moves the ZMP off the pendulum's (on JVRC-1's `lateral`, by up
//! to 1.7 cm at the turn of each sway, measured in the plant). The filter
//! runs the inverse geometry over the whole plan, takes the ZMP that whole
//! motion makes (Newton-Euler on the whole body), and moves the CoM by the
//! pendulum's answer to the difference,
//!   Δc − Δc̈/ω² = −(p_whole_body − p_plan),
//! so that the whole body's ZMP stays on the plan's. The difference moves
//! the CoM, which moves the bodies again: each further pass takes the
//! residual of the last.

use crate::gait::GRAVITY;
use crate::kinematics::{difference, integrate, Kinematics};
use crate::lipm::{LipmSolution, ZmpPolyline};
use crate::model::RobotModel;
use nalgebra::{Vector2, Vector3};
use serde::Deserialize;

/// `[controller.dynamics_filter]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DynamicsFilterSettings {
    pub enabled: bool,
    /// Inverse-geometry runs over the plan, each correcting the last's residual.
    pub passes: usize,
}

impl Default for DynamicsFilterSettings {
    fn default() -> Self {
        DynamicsFilterSettings {
            enabled: true,
            passes: 2,
        }
    }
}

impl DynamicsFilterSettings {
    pub const MAX_PASSES: usize = 5;

    pub fn validate(&self) -> Result<(), String> {
        if !(1..=Self::MAX_PASSES).contains(&self.passes) {
            return Err(format!(
                "controller.dynamics_filter.passes = {}: must be 1 to {}",
                self.passes,
                Self::MAX_PASSES
            ));
        }
        Ok(())
    }
}

/// The ZMP on the ground (z = 0) of the whole body moving through `qs`,
/// configurations `dt` apart: from the CoM's acceleration and the rate of
/// the angular momentum about it, both by central differences. The first
/// and last configurations take their neighbours' values.
pub fn whole_body_zmp(model: &RobotModel, qs: &[Vec<f64>], dt: f64) -> Vec<Vector2<f64>> {
    let n = qs.len();
    if n < 3 {
        return vec![Vector2::zeros(); n];
    }
    let mut kin = Kinematics::compute_unchecked(model, &qs[0]);
    let mut com = Vec::with_capacity(n);
    for q in qs {
        kin.update_unchecked(model, q);
        com.push(kin.com(model));
    }
    // L at the midpoints k − ½, k = 1..n.
    let mut momentum = Vec::with_capacity(n - 1);
    for w in qs.windows(2) {
        let v = difference(model, &w[0], &w[1], dt);
        kin.update_unchecked(model, &integrate(model, &w[0], &v, dt / 2.0));
        let c = kin.com(model);
        momentum.push(kin.angular_momentum(model, &v, &c));
    }
    let m = model.total_mass;
    let mut zmp = vec![Vector2::zeros(); n];
    for k in 1..n - 1 {
        let cdd = (com[k + 1] - 2.0 * com[k] + com[k - 1]) / (dt * dt);
        let dl = (momentum[k] - momentum[k - 1]) / dt;
        let force = m * (cdd + Vector3::new(0.0, 0.0, GRAVITY));
        let c = com[k];
        // (p − c) × F = L̇ with p on the ground.
        zmp[k] = Vector2::new(
            c.x - (dl.y + c.z * force.x) / force.z,
            c.y + (dl.x - c.z * force.y) / force.z,
        );
    }
    zmp[0] = zmp[1];
    zmp[n - 1] = zmp[n - 2];
    zmp
}

/// The ZMP of the whole body's planned motion and the plan's own, tick by tick.
#[derive(Clone, Debug)]
pub struct PlannedZmps {
    pub whole_body: Vec<Vector2<f64>>,
    pub planned: Vec<Vector2<f64>>,
}

impl PlannedZmps {
    /// Whole body minus plan, per tick.
    pub fn errors(&self) -> Vec<Vector2<f64>> {
        self.whole_body.iter().zip(&self.planned).map(|(p, z)| p - z).collect()
    }
}

/// The filter's move of the CoM, Δc(t): the pendulum's CoM for the ZMP
/// −Σ(p_whole_body − p_plan) over the passes so far, from rest at the start
/// to rest at the end.
#[derive(Clone, Debug)]
pub struct ComCorrection {
    lipm: LipmSolution,
}

impl ComCorrection {
    /// Adds the ZMP errors of one pass, one per tick `dt` apart from t = 0,
    /// to those `previous` (if any) already answers.
    pub fn with_errors(previous: Option<&ComCorrection>, errors: &[Vector2<f64>], dt: f64, omega: f64) -> Self {
        let points: Vec<Vector2<f64>> = match previous {
            Some(p) => p.lipm.zmp.points.iter().zip(errors).map(|(a, e)| a - e).collect(),
            None => errors.iter().map(|e| -e).collect(),
        };
        let times = (0..points.len()).map(|k| k as f64 * dt).collect();
        ComCorrection {
            lipm: LipmSolution::solve(ZmpPolyline { times, points }, omega, Vector2::zeros()),
        }
    }

    /// (Δc, Δċ, Δc̈) at `t`.
    pub fn eval(&self, t: f64) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
        self.lipm.eval(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::tests::hrp2;

    #[test]
    fn a_standing_robot_has_its_zmp_under_its_com() {
        let m = hrp2();
        let q = m.make_q(&crate::Se3::identity(), &vec![0.0; m.njoints()]).unwrap();
        let c = Kinematics::compute(&m, &q).unwrap().com(&m);
        let zmp = whole_body_zmp(&m, &vec![q; 5], 0.005);
        for p in zmp {
            assert!((p - c.xy()).norm() < 1e-12, "{p:?} vs {c:?}");
        }
    }
}
