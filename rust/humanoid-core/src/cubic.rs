//! The cubic blend of the paper's Eq. 7: zero value and slope at t1, a given
//! value and zero slope at t2, held constant after t2.

use nalgebra::Vector2;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubicBlend {
    pub t1: f64,
    pub t2: f64,
    pub delta: Vector2<f64>,
}

impl CubicBlend {
    pub fn new(t1: f64, t2: f64, delta: Vector2<f64>) -> Self {
        CubicBlend { t1, t2, delta }
    }

    /// (value, first derivative, second derivative) at `t`.
    pub fn eval(&self, t: f64) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
        if t <= self.t1 {
            return (Vector2::zeros(), Vector2::zeros(), Vector2::zeros());
        }
        if t >= self.t2 {
            return (self.delta, Vector2::zeros(), Vector2::zeros());
        }
        let d = self.t2 - self.t1;
        let s = (t - self.t1) / d;
        // Δ(s) = δ (3s² − 2s³): the unique cubic meeting Eq. 7's four constraints.
        let b = 3.0 * s * s - 2.0 * s * s * s;
        let db = (6.0 * s - 6.0 * s * s) / d;
        let ddb = (6.0 - 12.0 * s) / (d * d);
        (self.delta * b, self.delta * db, self.delta * ddb)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meets_eq7_constraints() {
        let c = CubicBlend::new(1.0, 1.8, Vector2::new(0.05, -0.03));
        let (v1, d1, _) = c.eval(1.0 + 1e-12);
        let (v2, d2, _) = c.eval(1.8 - 1e-12);
        assert!(v1.norm() < 1e-10 && d1.norm() < 1e-9);
        assert!((v2 - c.delta).norm() < 1e-10 && d2.norm() < 1e-9);
        // The derivative matches a finite difference.
        let h = 1e-6;
        let (a, da, dda) = c.eval(1.3);
        let (b, db, _) = c.eval(1.3 + h);
        assert!(((b - a) / h - da).norm() < 1e-5);
        assert!(((db - da) / h - dda).norm() < 1e-4);
    }
}
