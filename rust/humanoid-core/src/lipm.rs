//! The linear inverted pendulum's CoM for a piecewise-linear ZMP, in the
//! closed form of the paper's Eq. 5:
//!   c(t) = cosh(ω τ)·V_k + sinh(ω τ)·W_k + r_k(t),  τ = t − t_k,
//! with r_k = z_k the ZMP itself on each linear piece (r'' = 0 solves
//! c'' = ω²(c − z)). Eq. 6 adds a polynomial correction Δ(t) on top when
//! the footsteps are corrected; see [`ComTrajectory`].
//!
//! V_k, W_k come from two stable sweeps instead of a forward shooting that
//! would amplify rounding by e^{ωT}: the divergent component ξ = c + ċ/ω is
//! integrated backward from rest at the end, the convergent c forward from
//! the initial CoM.

use crate::cubic::CubicBlend;
use nalgebra::Vector2;

/// A ZMP polyline in time: value `points[k]` at `times[k]`, linear between.
#[derive(Clone, Debug)]
pub struct ZmpPolyline {
    pub times: Vec<f64>,
    pub points: Vec<Vector2<f64>>,
}

impl ZmpPolyline {
    pub fn segment(&self, t: f64) -> usize {
        let n = self.times.len();
        match self.times.partition_point(|&x| x <= t) {
            0 => 0,
            k if k >= n => n - 2,
            k => k - 1,
        }
    }

    pub fn slope(&self, k: usize) -> Vector2<f64> {
        let dt = self.times[k + 1] - self.times[k];
        if dt <= 0.0 {
            Vector2::zeros()
        } else {
            (self.points[k + 1] - self.points[k]) / dt
        }
    }

    pub fn eval(&self, t: f64) -> Vector2<f64> {
        let k = self.segment(t);
        let tc = t.clamp(self.times[0], *self.times.last().unwrap());
        self.points[k] + self.slope(k) * (tc - self.times[k])
    }
}

/// The Eq. 5 coefficients of one linear ZMP piece.
#[derive(Clone, Copy, Debug)]
pub struct LipmSegment {
    pub t0: f64,
    pub v: Vector2<f64>,
    pub w: Vector2<f64>,
    /// ξ − z − s/ω at the segment's end: the stable way to evaluate V + W.
    divergent_end: Vector2<f64>,
    duration: f64,
}

#[derive(Clone, Debug)]
pub struct LipmSolution {
    pub omega: f64,
    pub zmp: ZmpPolyline,
    pub segments: Vec<LipmSegment>,
}

impl LipmSolution {
    /// Solves the LIPM for `zmp`, starting at `c0` and ending at rest on the last ZMP point.
    pub fn solve(zmp: ZmpPolyline, omega: f64, c0: Vector2<f64>) -> Self {
        let n = zmp.times.len() - 1;
        // Backward: ξ_k = z_k + s_k/ω + e^{−ωΔ_k}(ξ_{k+1} − z_{k+1} − s_k/ω).
        let mut xi = vec![Vector2::zeros(); n + 1];
        xi[n] = zmp.points[n];
        for k in (0..n).rev() {
            let s = zmp.slope(k);
            let d = zmp.times[k + 1] - zmp.times[k];
            xi[k] = zmp.points[k] + s / omega + (-omega * d).exp() * (xi[k + 1] - zmp.points[k + 1] - s / omega);
        }
        let mut segments = Vec::with_capacity(n);
        let mut c = c0;
        for k in 0..n {
            let s = zmp.slope(k);
            let d = zmp.times[k + 1] - zmp.times[k];
            let v = c - zmp.points[k];
            let vw = xi[k] - zmp.points[k] - s / omega; // V + W
            let w = vw - v;
            let divergent_end = xi[k + 1] - zmp.points[k + 1] - s / omega;
            let seg = LipmSegment {
                t0: zmp.times[k],
                v,
                w,
                divergent_end,
                duration: d,
            };
            c = zmp.points[k + 1] + seg.offset(omega, d).0;
            segments.push(seg);
        }
        LipmSolution { omega, zmp, segments }
    }

    /// (c, ċ, c̈) of the LIPM solution alone.
    pub fn eval(&self, t: f64) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
        let k = self.zmp.segment(t);
        let seg = &self.segments[k];
        let tau = (t - seg.t0).clamp(0.0, seg.duration);
        let (off, doff) = seg.offset(self.omega, tau);
        let z = self.zmp.points[k] + self.zmp.slope(k) * tau;
        let c = z + off;
        let cd = self.zmp.slope(k) + doff;
        (c, cd, self.omega * self.omega * off)
    }
}

impl LipmSegment {
    /// V cosh(ωτ) + W sinh(ωτ) and its time derivative, evaluated as
    /// ½(V+W)e^{ωτ} + ½(V−W)e^{−ωτ} with (V+W)e^{ωτ} = divergent_end·e^{ω(τ−Δ)}.
    fn offset(&self, omega: f64, tau: f64) -> (Vector2<f64>, Vector2<f64>) {
        let grow = self.divergent_end * (omega * (tau - self.duration)).exp() * 0.5;
        let decay = (self.v - self.w) * (-omega * tau).exp() * 0.5;
        (grow + decay, omega * (grow - decay))
    }
}

/// How a correction reshapes the CoM over [t1, t2] (`[controller.correction]
/// com_blend`; see [`ComTrajectory`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ComBlend {
    /// The previous CoM blended into the LIPM of the corrected footsteps.
    Lipm,
    /// The paper's Eq. 6–7: the previous CoM plus the cubic Δ(t) that ends at
    /// the constant offset δ the corrected footsteps need at t2.
    Paper,
}

crate::keyword::keyword!(ComBlend { Lipm => "lipm", Paper => "paper" });

/// A correction's CoM transition: from the trajectory in force before it to
/// the LIPM of the corrected footsteps, over [t1, t2].
#[derive(Clone, Debug)]
pub struct ComTransition {
    pub t1: f64,
    pub t2: f64,
    pub previous: ComTrajectory,
    pub blend: ComBlend,
    /// The paper blend's δ = c_LIPM(t2) − c_prev(t2).
    pub offset: Vector2<f64>,
}

/// Eq. 6: c(t) = c_LIPM(t) + Δ(t).
///
/// `lipm` solves the current (corrected) footsteps. During a correction's
/// transition, Δ(t) = (1 − b(s))·(c_prev(t) − c_LIPM(t)) with b the Eq. 7
/// cubic 3s² − 2s³ on [t1, t2]: Δ and Δ' match the previous trajectory at t1
/// (no jump), and Δ = Δ' = 0 at t2. For a pure translation δ of the future
/// footsteps, once the past's influence on the LIPM has decayed (e^{−ωt}),
/// c_prev − c_LIPM = −δ and c = c_prev + b(s)·δ: exactly the paper's
/// Δ(t1) = Δ'(t1) = Δ'(t2) = 0, Δ(t2) = δ added to the old solution. Solving
/// the corrected footsteps instead of adding a constant keeps the CoM on the
/// new path after a yaw correction, which a translation alone would not.
///
/// The `paper` blend is Eq. 6–7 as written: c = c_prev + b(s)·δ on [t1, t2]
/// with δ = c_LIPM(t2) − c_prev(t2), then c_LIPM. Eq. 7's Δ'(t2) = 0 assumes
/// the correction is a translation: after a yaw correction the CoM velocity
/// turns at t2 by the corrected yaw, a jump of |θ|·|ċ| (about 2 cm/s for
/// 0.1 rad at walking speed).
#[derive(Clone, Debug)]
pub struct ComTrajectory {
    pub lipm: LipmSolution,
    pub transition: Option<Box<ComTransition>>,
    /// The LIPM's constant height, held from `settle_time` on.
    pub height: f64,
    /// Height at t = 0 (the posture's), reached `height` by a quintic while
    /// the robot still stands: the ZMP moves by z̈·x/g, under 0.1 mm here.
    pub start_height: f64,
    pub settle_time: f64,
}

impl ComTrajectory {
    /// (z, ż, z̈) of the CoM.
    pub fn height_at(&self, t: f64) -> (f64, f64, f64) {
        if self.settle_time <= 0.0 || t >= self.settle_time {
            return (self.height, 0.0, 0.0);
        }
        let (b, db, ddb) = crate::swing::quintic(t / self.settle_time);
        let dz = self.height - self.start_height;
        (
            self.start_height + dz * b,
            dz * db / self.settle_time,
            dz * ddb / (self.settle_time * self.settle_time),
        )
    }

    /// (c, ċ, c̈) in the plane.
    pub fn eval(&self, t: f64) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
        let (c, cd, cdd) = self.lipm.eval(t);
        let (d, dd, ddd) = self.delta(t);
        (c + d, cd + dd, cdd + ddd)
    }

    /// Eq. 6's Δ(t) and its two derivatives (zero outside a transition).
    pub fn delta(&self, t: f64) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
        let z = Vector2::zeros();
        let Some(tr) = &self.transition else { return (z, z, z) };
        if t >= tr.t2 {
            return (z, z, z);
        }
        let (cp, cdp, cddp) = tr.previous.eval(t);
        let (cn, cdn, cddn) = self.lipm.eval(t);
        let (e, ed, edd) = (cp - cn, cdp - cdn, cddp - cddn);
        if t <= tr.t1 {
            return (e, ed, edd);
        }
        let blend = CubicBlend::new(tr.t1, tr.t2, Vector2::new(1.0, 0.0));
        let (b, db, ddb) = blend.eval(t);
        let (b, db, ddb) = (b.x, db.x, ddb.x);
        match tr.blend {
            ComBlend::Lipm => (
                e * (1.0 - b),
                ed * (1.0 - b) - e * db,
                edd * (1.0 - b) - ed * (2.0 * db) - e * ddb,
            ),
            ComBlend::Paper => (e + tr.offset * b, ed + tr.offset * db, edd + tr.offset * ddb),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn satisfies_the_pendulum_equation_and_continuity() {
        let zmp = ZmpPolyline {
            times: vec![0.0, 2.0, 2.8, 3.5, 3.6, 4.3, 5.1, 7.1],
            points: vec![
                Vector2::new(0.0, 0.0),
                Vector2::new(0.0, 0.0),
                Vector2::new(0.0, -0.095),
                Vector2::new(0.0, -0.095),
                Vector2::new(0.2, 0.095),
                Vector2::new(0.2, 0.095),
                Vector2::new(0.2, 0.0),
                Vector2::new(0.2, 0.0),
            ],
        };
        let omega = (9.81f64 / 0.814).sqrt();
        let sol = LipmSolution::solve(zmp.clone(), omega, Vector2::zeros());
        let h = 1e-4;
        let mut t = 0.05;
        while t < 7.0 {
            let (c, cd, cdd) = sol.eval(t);
            assert!((cdd - omega * omega * (c - zmp.eval(t))).norm() < 1e-9);
            let (c1, _, _) = sol.eval(t + h);
            let (c0, _, _) = sol.eval(t - h);
            assert!(((c1 - c0) / (2.0 * h) - cd).norm() < 1e-6, "velocity at {t}");
            t += 0.013;
        }
        let (c_end, cd_end, _) = sol.eval(7.1);
        assert!((c_end - Vector2::new(0.2, 0.0)).norm() < 1e-3 && cd_end.norm() < 1e-2);
    }

    fn step_zmp(shift: Vector2<f64>) -> ZmpPolyline {
        let p = |x: f64, y: f64| Vector2::new(x, y) + shift;
        ZmpPolyline {
            times: vec![0.0, 1.0, 1.7, 1.8, 2.5, 4.5],
            points: vec![
                p(0.0, 0.0),
                p(0.0, -0.095),
                p(0.0, -0.095),
                p(0.2, 0.095),
                p(0.2, 0.095),
                p(0.2, 0.0),
            ],
        }
    }

    fn trajectory(zmp: ZmpPolyline, omega: f64) -> ComTrajectory {
        ComTrajectory {
            lipm: LipmSolution::solve(zmp, omega, Vector2::zeros()),
            transition: None,
            height: 0.76,
            start_height: 0.814,
            settle_time: 0.0,
        }
    }

    /// Central differences of (value, rate) against the stated rate and
    /// acceleration, away from the instants where the acceleration jumps.
    fn assert_derivatives(f: &dyn Fn(f64) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>), t: f64, what: &str) {
        let h = 1e-5;
        let ((a, da, _), (_, d, dd), (b, db, _)) = (f(t - h), f(t), f(t + h));
        assert!(
            ((b - a) / (2.0 * h) - d).norm() < 1e-6,
            "{what} at {t}: rate {d:?} against {:?}",
            (b - a) / (2.0 * h)
        );
        assert!(
            ((db - da) / (2.0 * h) - dd).norm() < 1e-4,
            "{what} at {t}: acceleration {dd:?} against {:?}",
            (db - da) / (2.0 * h)
        );
    }

    /// The CoM lowers from the posture's height to the LIPM's while the robot
    /// stands: a quintic, at rest at both ends, held after.
    #[test]
    fn the_com_height_settles_by_a_quintic_at_rest_at_both_ends() {
        let mut c = trajectory(step_zmp(Vector2::zeros()), 3.6);
        assert_eq!(
            c.height_at(0.3),
            (0.76, 0.0, 0.0),
            "no settle time: the LIPM's height from the start"
        );
        // 1.5 s, not 2 s: at 2, T·T and T + T are the same.
        c.settle_time = 1.5;
        assert_eq!(c.height_at(0.0), (0.814, 0.0, 0.0));
        let (z, dz, _) = c.height_at(0.75);
        assert!(
            (z - (0.814 + 0.76) / 2.0).abs() < 1e-12 && dz < 0.0,
            "half way: {z}, {dz}"
        );
        // At s = 1/2 the quintic's rate is 15/8 of the mean.
        assert!((dz - 1.875 * (0.76 - 0.814) / 1.5).abs() < 1e-12, "{dz}");
        let (z, dz, ddz) = c.height_at(1.5 - 1e-9);
        assert!((z - 0.76).abs() < 1e-9 && dz.abs() < 1e-8 && ddz.abs() < 1e-6);
        assert_eq!(c.height_at(3.0), (0.76, 0.0, 0.0));
        for t in [0.2, 0.6, 1.1, 1.4] {
            let h = 1e-5;
            let ((a, da, _), (_, d, dd), (b, db, _)) = (c.height_at(t - h), c.height_at(t), c.height_at(t + h));
            assert!(
                ((b - a) / (2.0 * h) - d).abs() < 1e-8 && ((db - da) / (2.0 * h) - dd).abs() < 1e-6,
                "at {t}"
            );
        }
    }

    /// A correction at t1 = 1.75 s moves the future ZMP (by δ, the last point
    /// by 3δ). Both blends leave the previous CoM at t1 with its value and
    /// rate, join the corrected LIPM at t2 = 2.55 s, and are twice
    /// differentiable in between; the `paper` blend is the previous CoM plus
    /// b(s)·δ, δ = c_LIPM(t2) − c_prev(t2).
    #[test]
    fn a_transition_leaves_the_previous_com_and_joins_the_corrected_one() {
        let omega = 3.6;
        let delta = Vector2::new(0.03, -0.02);
        let previous = trajectory(step_zmp(Vector2::zeros()), omega);
        // Not a pure translation (the last ZMP moves three times as far, as
        // a yaw correction moves far footsteps more than near ones), so the
        // two blends differ.
        let mut corrected = step_zmp(delta);
        *corrected.points.last_mut().unwrap() += 2.0 * delta;
        let lipm_new = LipmSolution::solve(corrected, omega, Vector2::zeros());
        let (t1, t2) = (1.75, 2.55);
        for blend in [ComBlend::Lipm, ComBlend::Paper] {
            let offset = lipm_new.eval(t2).0 - previous.eval(t2).0;
            let c = ComTrajectory {
                lipm: lipm_new.clone(),
                transition: Some(Box::new(ComTransition {
                    t1,
                    t2,
                    previous: previous.clone(),
                    blend,
                    offset,
                })),
                ..previous.clone()
            };
            for t in [0.5, t1] {
                let (a, b) = (c.eval(t), previous.eval(t));
                assert!(
                    (a.0 - b.0).norm() < 1e-12 && (a.1 - b.1).norm() < 1e-12 && (a.2 - b.2).norm() < 1e-12,
                    "{blend:?} at {t}: {a:?} against the previous {b:?}"
                );
            }
            let (a, b) = (c.eval(t2 - 1e-9), lipm_new.eval(t2));
            assert!(
                (a.0 - b.0).norm() < 1e-9,
                "{blend:?}: {a:?} against the corrected LIPM {b:?} at t2"
            );
            for t in [2.8, 3.5] {
                assert_eq!(
                    c.eval(t),
                    lipm_new.eval(t),
                    "{blend:?} at {t}: the corrected LIPM alone"
                );
                assert_eq!(c.delta(t), (Vector2::zeros(), Vector2::zeros(), Vector2::zeros()));
            }
            let f = |t: f64| c.eval(t);
            for t in [1.9, 2.1, 2.3, 2.5] {
                assert_derivatives(&f, t, &format!("{blend:?}"));
            }
            // Half way through, the two blends differ by what the corrected
            // LIPM does that a constant shift of the previous CoM does not.
            let mid = c.eval(2.15).0;
            let paper_mid = previous.eval(2.15).0 + offset * 0.5;
            match blend {
                ComBlend::Paper => assert!((mid - paper_mid).norm() < 1e-12, "{mid:?} against {paper_mid:?}"),
                ComBlend::Lipm => assert!((mid - paper_mid).norm() > 1e-5, "the lipm blend is not the paper's"),
            }
        }
    }
}
