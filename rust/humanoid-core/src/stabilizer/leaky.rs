//! The stabilizer's leaky integrators: x' = u − x/T, stepped by forward
//! Euler at the control period and clamped after each step. Euler is
//! stable for T ≥ dt, which each part's settings check
//! (`error::check_time_constant`); the leak returns x to zero once its input
//! stops, over T.

use nalgebra::Vector2;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Leaky {
    value: Vector2<f64>,
}

impl Leaky {
    pub fn value(&self) -> Vector2<f64> {
        self.value
    }

    /// The rate under input `u` with time constant `t`: u − x/t.
    pub fn rate(&self, u: Vector2<f64>, t: f64) -> Vector2<f64> {
        u - self.value / t
    }

    /// One step of `dt` at `rate`, each component clamped to ±`limit`.
    pub fn advance(&mut self, rate: Vector2<f64>, dt: f64, limit: f64) -> Vector2<f64> {
        self.value = (self.value + rate * dt).map(|x| x.clamp(-limit, limit));
        self.value
    }

    /// One step of `dt` with no input, written as the decay x·(1 − dt/t).
    pub fn decay(&mut self, dt: f64, t: f64) -> Vector2<f64> {
        self.value -= self.value * (dt / t);
        self.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Under a steady input u it settles at u·T; with none it decays as
    /// (1 − dt/T)^n, whichever way the step is written; and it holds ±limit.
    #[test]
    fn it_settles_at_input_times_time_constant_decays_without_and_holds_its_limit() {
        let (dt, t, u) = (0.005, 0.5, Vector2::new(0.2, -0.1));
        let mut x = Leaky::default();
        for _ in 0..4000 {
            let r = x.rate(u, t);
            x.advance(r, dt, f64::INFINITY);
        }
        assert!((x.value() - u * t).norm() < 1e-12, "{}", x.value());
        let start = x.value();
        let (mut a, mut b) = (x, x);
        for _ in 0..50 {
            let r = a.rate(Vector2::zeros(), t);
            a.advance(r, dt, f64::INFINITY);
            b.decay(dt, t);
        }
        let expected = start * (1.0 - dt / t).powi(50);
        assert!((a.value() - expected).norm() < 1e-15 && (b.value() - expected).norm() < 1e-15);
        let mut c = Leaky::default();
        for _ in 0..1000 {
            let r = c.rate(Vector2::new(10.0, -10.0), t);
            c.advance(r, dt, 0.03);
        }
        assert_eq!(c.value(), Vector2::new(0.03, -0.03));
    }
}
