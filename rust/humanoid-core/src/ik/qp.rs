//! A bounded least-squares QP on Clarabel, built once and updated in place:
//!   min ½ xᵀHx + gᵀx  s.t.  lo ≤ x_i ≤ hi for the bounded variables.
//! H is stored as its dense upper triangle, so its sparsity pattern never
//! changes and `update_P` applies (presolve must be off for that).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};

pub struct BoxQp {
    n: usize,
    bounded: Vec<usize>,
    solver: Option<DefaultSolver<f64>>,
    settings: DefaultSettings<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum QpFailure {
    Setup(String),
    Status(String),
}

impl BoxQp {
    /// `bounded` lists the variables that carry bounds, in the order of `lo`/`hi`.
    pub fn new(n: usize, bounded: Vec<usize>) -> Self {
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .iterative_refinement_enable(false)
            .tol_gap_abs(1e-10)
            .tol_gap_rel(1e-8)
            .tol_feas(1e-9)
            .max_iter(60)
            .build()
            .expect("static Clarabel settings are valid");
        BoxQp {
            n,
            bounded,
            solver: None,
            settings,
        }
    }

    fn upper_triangle(&self, h: &DMatrix<f64>) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.n * (self.n + 1) / 2);
        for c in 0..self.n {
            for r in 0..=c {
                v.push(h[(r, c)]);
            }
        }
        v
    }

    fn rhs(lo: &[f64], hi: &[f64]) -> Vec<f64> {
        hi.iter().copied().chain(lo.iter().map(|x| -x)).collect()
    }

    pub fn solve(
        &mut self,
        h: &DMatrix<f64>,
        g: &DVector<f64>,
        lo: &[f64],
        hi: &[f64],
    ) -> Result<DVector<f64>, QpFailure> {
        // Task weights span 1e1..1e4: scale the cost to order one so the
        // interior-point tolerances mean the same thing on every tick.
        let scale = 1.0 / h.diagonal().amax().max(1e-12);
        let (h, g) = (h * scale, g * scale);
        let p_vals = self.upper_triangle(&h);
        let b = Self::rhs(lo, hi);
        match self.solver.as_mut() {
            Some(s) => {
                s.update_P(&p_vals).map_err(|e| QpFailure::Setup(e.to_string()))?;
                s.update_q(&g.as_slice().to_vec())
                    .map_err(|e| QpFailure::Setup(e.to_string()))?;
                s.update_b(&b).map_err(|e| QpFailure::Setup(e.to_string()))?;
            }
            None => {
                let n = self.n;
                let mut colptr = vec![0];
                let mut rowval = Vec::new();
                for c in 0..n {
                    rowval.extend(0..=c);
                    colptr.push(rowval.len());
                }
                let p = CscMatrix::new(n, n, colptr, rowval, p_vals);
                // Rows: x_i ≤ hi (first block), −x_i ≤ −lo (second block).
                let m = self.bounded.len();
                let mut trip = vec![Vec::new(); n];
                for (k, &var) in self.bounded.iter().enumerate() {
                    trip[var].push((k, 1.0));
                    trip[var].push((m + k, -1.0));
                }
                let (mut ac, mut ar, mut av) = (vec![0], Vec::new(), Vec::new());
                for col in trip {
                    for (r, v) in col {
                        ar.push(r);
                        av.push(v);
                    }
                    ac.push(ar.len());
                }
                let a = CscMatrix::new(2 * m, n, ac, ar, av);
                let cones = [SupportedConeT::NonnegativeConeT(2 * m)];
                let s = DefaultSolver::new(&p, g.as_slice(), &a, &b, &cones, self.settings.clone())
                    .map_err(|e| QpFailure::Setup(e.to_string()))?;
                self.solver = Some(s);
            }
        }
        let s = self.solver.as_mut().expect("built above");
        s.solve();
        match s.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                let x = DVector::from_column_slice(&s.solution.x);
                if x.iter().all(|v| v.is_finite()) {
                    Ok(x)
                } else {
                    Err(QpFailure::Status("non-finite solution".into()))
                }
            }
            other => Err(QpFailure::Status(format!("{other:?}"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The optimality conditions of a box-constrained convex QP, which
    /// single out its minimiser: feasible, the gradient Hx + g zero on every
    /// free coordinate, and on a coordinate at a bound pointing out of the box.
    fn assert_kkt(
        h: &DMatrix<f64>,
        g: &DVector<f64>,
        bounded: &[usize],
        lo: &[f64],
        hi: &[f64],
        x: &DVector<f64>,
    ) -> Vec<&'static str> {
        let grad = h * x + g;
        let tol = 1e-6;
        let mut at = vec!["free"; x.len()];
        for (k, &i) in bounded.iter().enumerate() {
            assert!(
                x[i] >= lo[k] - tol && x[i] <= hi[k] + tol,
                "x[{i}] = {} outside [{}, {}]",
                x[i],
                lo[k],
                hi[k]
            );
            if (x[i] - hi[k]).abs() < tol {
                at[i] = "upper";
            } else if (x[i] - lo[k]).abs() < tol {
                at[i] = "lower";
            }
        }
        for i in 0..x.len() {
            match at[i] {
                "upper" => assert!(grad[i] <= tol, "x[{i}] at its upper bound with gradient {}", grad[i]),
                "lower" => assert!(grad[i] >= -tol, "x[{i}] at its lower bound with gradient {}", grad[i]),
                _ => assert!(grad[i].abs() < tol, "x[{i}] free with gradient {}", grad[i]),
            }
        }
        at
    }

    #[test]
    fn the_box_qp_meets_the_optimality_conditions_and_is_updated_in_place() {
        let bounded = vec![1, 2];
        let mut qp = BoxQp::new(3, bounded.clone());
        let h = DMatrix::from_row_slice(3, 3, &[2.0, 0.5, 0.0, 0.5, 1.0, 0.2, 0.0, 0.2, 1.0]);
        let g = DVector::from_column_slice(&[-1.0, -3.0, 2.0]);
        // Unconstrained: x = −H⁻¹g, about (−0.27, 3.36, −2.67).
        let free = h.clone().cholesky().unwrap().solve(&(-&g));
        let x = qp.solve(&h, &g, &[-10.0, -10.0], &[10.0, 10.0]).unwrap();
        assert!((&x - &free).norm() < 1e-6, "{x} vs {free}");
        assert_eq!(
            assert_kkt(&h, &g, &bounded, &[-10.0, -10.0], &[10.0, 10.0], &x),
            ["free"; 3]
        );
        // Both bounds bind, one from above and one from below, on the solver
        // built above: only its values change.
        let (lo, hi) = ([-1.0, -1.0], [1.0, 1.0]);
        let x = qp.solve(&h, &g, &lo, &hi).unwrap();
        assert_eq!(assert_kkt(&h, &g, &bounded, &lo, &hi, &x), ["free", "upper", "lower"]);
        // Another cost: its own minimiser, not the first one's.
        let h2 = DMatrix::from_row_slice(3, 3, &[1.0, -0.3, 0.1, -0.3, 3.0, 0.4, 0.1, 0.4, 2.0]);
        let g2 = DVector::from_column_slice(&[0.5, 4.0, -0.5]);
        let (lo2, hi2) = ([-0.5, 0.0], [0.5, 1.0]);
        let x = qp.solve(&h2, &g2, &lo2, &hi2).unwrap();
        assert_eq!(
            assert_kkt(&h2, &g2, &bounded, &lo2, &hi2, &x),
            ["free", "lower", "free"]
        );
        // The cost is rescaled inside: weights of 1e4 change nothing.
        let y = qp.solve(&(&h2 * 1e4), &(&g2 * 1e4), &lo2, &hi2).unwrap();
        assert!((&x - &y).norm() < 1e-7, "{x} vs {y}");
    }

    #[test]
    fn an_empty_box_is_a_solver_failure_not_a_panic() {
        let mut qp = BoxQp::new(2, vec![0]);
        let h = DMatrix::identity(2, 2);
        let g = DVector::from_column_slice(&[1.0, 1.0]);
        assert!(matches!(qp.solve(&h, &g, &[1.0], &[-1.0]), Err(QpFailure::Status(_))));
        // The same solver solves a feasible box afterwards.
        let x = qp.solve(&h, &g, &[-0.5], &[0.5]).unwrap();
        assert!((x[0] + 0.5).abs() < 1e-6 && (x[1] + 1.0).abs() < 1e-6, "{x}");
    }
}
