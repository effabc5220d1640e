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
        let mut b = TickBounds {
            lower: vec![0.0; n],
            upper: vec![0.0; n],
            lower_kind: vec![LimitKind::PositionLower; n],
            upper_kind: vec![LimitKind::PositionUpper; n],
        };
        for (i, j) in model.joints.iter().enumerate() {
            let (plo, phi) = (j.lower + margin, j.upper - margin);
            let step = j.velocity_limit * dt;
            let (vlo, vhi) = (q_prev[i] - step, q_prev[i] + step);
            let (mut lo, lo_kind) = if vlo > plo {
                (vlo, LimitKind::VelocityLower)
            } else {
                (plo, LimitKind::PositionLower)
            };
            let (mut hi, hi_kind) = if vhi < phi {
                (vhi, LimitKind::VelocityUpper)
            } else {
                (phi, LimitKind::PositionUpper)
            };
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::tests::hrp2;

    /// Each joint's range this tick is its position range, less the margin,
    /// cut to one tick of travel at its velocity limit, and each end says
    /// which limit set it.
    #[test]
    fn a_tick_bounds_each_joint_by_whichever_limit_is_nearer() {
        let model = hrp2();
        let (dt, margin) = (0.005, 0.01);
        let j = &model.joints[0];
        let step = j.velocity_limit * dt;
        let mid = (j.lower + j.upper) / 2.0;
        let mut q: Vec<f64> = model.joints.iter().map(|j| (j.lower + j.upper) / 2.0).collect();
        for (x, lo, lo_kind, hi, hi_kind) in [
            (
                mid,
                mid - step,
                LimitKind::VelocityLower,
                mid + step,
                LimitKind::VelocityUpper,
            ),
            (
                j.upper - margin - step / 2.0,
                j.upper - margin - 1.5 * step,
                LimitKind::VelocityLower,
                j.upper - margin,
                LimitKind::PositionUpper,
            ),
            (
                j.lower + margin + step / 4.0,
                j.lower + margin,
                LimitKind::PositionLower,
                j.lower + margin + 1.25 * step,
                LimitKind::VelocityUpper,
            ),
        ] {
            q[0] = x;
            let b = TickBounds::new(&model, &q, dt, margin);
            assert!(
                (b.lower[0] - lo).abs() < 1e-12 && (b.upper[0] - hi).abs() < 1e-12,
                "at {x}: [{}, {}], want [{lo}, {hi}]",
                b.lower[0],
                b.upper[0]
            );
            assert_eq!((b.lower_kind[0], b.upper_kind[0]), (lo_kind, hi_kind), "at {x}");
            assert_eq!(b.clamp(0, x + 1.0), b.upper[0]);
            assert_eq!(b.clamp(0, x - 1.0), b.lower[0]);
            assert_eq!(b.clamp(0, (lo + hi) / 2.0), (lo + hi) / 2.0);
        }
        // Started beyond its upper limit by more than a tick's travel: this
        // tick takes it one tick's travel back, and no further.
        q[0] = j.upper + 10.0 * step;
        let b = TickBounds::new(&model, &q, dt, margin);
        assert!(
            (b.lower[0] - (q[0] - step)).abs() < 1e-12 && b.lower[0] == b.upper[0],
            "[{}, {}]",
            b.lower[0],
            b.upper[0]
        );
        q[0] = j.lower - 10.0 * step;
        let b = TickBounds::new(&model, &q, dt, margin);
        assert!((b.upper[0] - (q[0] + step)).abs() < 1e-12 && b.lower[0] == b.upper[0]);
    }
}
