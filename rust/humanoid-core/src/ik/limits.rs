//! Joint limits as bounds on one iteration's step: position limits (with a
//! margin) intersected with what the velocity limit allows since the last tick.

use crate::model::RobotModel;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitKind {
    PositionLower,
    PositionUpper,
    VelocityLower,
    VelocityUpper,
}

impl LimitKind {
    pub fn name(self) -> &'static str {
        match self {
            LimitKind::PositionLower => "position-lower",
            LimitKind::PositionUpper => "position-upper",
            LimitKind::VelocityLower => "velocity-lower",
            LimitKind::VelocityUpper => "velocity-upper",
        }
    }
}

/// The admissible range of each joint for this tick, and which limit sets each end.
#[derive(Clone, Debug)]
pub struct TickBounds {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    pub lower_kind: Vec<LimitKind>,
    pub upper_kind: Vec<LimitKind>,
}

impl TickBounds {
    /// `q_prev` are the joint angles sent last tick.
    pub fn new(model: &RobotModel, q_prev: &[f64], dt: f64, margin: f64) -> Self {
        let n = model.njoints();
        let mut b = TickBounds { lower: vec![0.0; n], upper: vec![0.0; n], lower_kind: vec![LimitKind::PositionLower; n], upper_kind: vec![LimitKind::PositionUpper; n] };
        for (i, j) in model.joints.iter().enumerate() {
            let (plo, phi) = (j.lower + margin, j.upper - margin);
            let step = j.velocity_limit * dt;
            let (vlo, vhi) = (q_prev[i] - step, q_prev[i] + step);
            let (mut lo, lo_kind) = if vlo > plo { (vlo, LimitKind::VelocityLower) } else { (plo, LimitKind::PositionLower) };
            let (mut hi, hi_kind) = if vhi < phi { (vhi, LimitKind::VelocityUpper) } else { (phi, LimitKind::PositionUpper) };
            if lo > hi {
                // Outside its range by more than one tick of travel (a bad
                // start): head back into range at full speed.
                let x = q_prev[i] + (q_prev[i].clamp(plo, phi) - q_prev[i]).clamp(-step, step);
                lo = x;
                hi = x;
            }
            b.lower[i] = lo;
            b.upper[i] = hi;
            b.lower_kind[i] = lo_kind;
            b.upper_kind[i] = hi_kind;
        }
        b
    }

    pub fn clamp(&self, i: usize, x: f64) -> f64 {
        x.clamp(self.lower[i], self.upper[i])
    }
}
