//! A bounded least-squares QP on Clarabel, built once and updated in place:
//!   min ½ xᵀHx + gᵀx  s.t.  lo ≤ x_i ≤ hi for the bounded variables.
//! H is stored as its dense upper triangle, so its sparsity pattern never
//! changes and `update_P` applies (presolve must be off for that).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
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
        BoxQp { n, bounded, solver: None, settings }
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

    pub fn solve(&mut self, h: &DMatrix<f64>, g: &DVector<f64>, lo: &[f64], hi: &[f64]) -> Result<DVector<f64>, QpFailure> {
        // Task weights span 1e1..1e4: scale the cost to order one so the
        // interior-point tolerances mean the same thing on every tick.
        let scale = 1.0 / h.diagonal().amax().max(1e-12);
        let (h, g) = (h * scale, g * scale);
        let p_vals = self.upper_triangle(&h);
        let b = Self::rhs(lo, hi);
        match self.solver.as_mut() {
            Some(s) => {
                s.update_P(&p_vals).map_err(|e| QpFailure::Setup(e.to_string()))?;
                s.update_q(&g.as_slice().to_vec()).map_err(|e| QpFailure::Setup(e.to_string()))?;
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
                let s = DefaultSolver::new(&p, g.as_slice(), &a, &b, &cones, self.settings.clone()).map_err(|e| QpFailure::Setup(e.to_string()))?;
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
