//! The relaxed QP on Clarabel: a second instance sized for the slacks, set up
//! once and updated in place (the oracle of the active-set relaxed solve, and
//! the relaxed solve of the `clarabel` backend).
//!
//! Variables [x (12); s (m)], one slack per row (a disabled row `0·x ≥ −1` gets
//! s = 0 at the optimum, so every row can keep its slot and the pattern never
//! changes):
//! `min ½xᵀPx + gᵀx + ρ Σ s + ½ε Σ s²  s.t.  C x + s ≥ c,  s ≥ 0,  lb ≤ x ≤ ub`.
//! Clarabel's layout (one nonnegative cone of 2m + 24 entries):
//! - P: x's dense upper triangle (78 entries), then ε on each slack's diagonal;
//! - A = [−C −I; 0 −I; I 0; −I 0], b = [−c; 0; ub; −lb];
//! - duals z = [λ (rows); μ_s; μ_ub; μ_lb].
//!
//! Nothing here allocates per solve except Clarabel's own `solve()` (its timers).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use super::clarabel::clarabel_settings;
use super::problem::{QpProblem, VarVector, N_VARS};
use super::relaxed::RelaxedWeights;
use super::types::{QpSetupError, SolverSettings};

/// Clarabel's tolerances on the relaxed QP: the objective is dominated by the
/// penalty ρ Σ s, so at the hard QP's 1e-8 the relative gap leaves x ~1e-3 off
/// (measured on the two-row test problem); at 1e-10 it is within 1e-6.
const RELAXED_TOL: f64 = 1e-10;

/// Stored entries of P's dense upper triangle over x.
const P_NNZ_X: usize = N_VARS * (N_VARS + 1) / 2;

/// Clarabel set up for the relaxed QP of `n_rows` rows.
pub(crate) struct ClarabelRelaxed {
    solver: DefaultSolver<f64>,
    n_rows: usize,
    p_values: Vec<f64>,
    q_values: Vec<f64>,
    a_values: Vec<f64>,
    b_values: Vec<f64>,
}

impl ClarabelRelaxed {
    /// Builds the instance with placeholder data. Setup code: allocates.
    pub(crate) fn new(n_rows: usize, settings: &SolverSettings) -> Result<Self, QpSetupError> {
        let m = n_rows;
        let n_vars = N_VARS + m;
        let n_cons = 2 * m + 2 * N_VARS;
        let clarabel_err = |reason: String| QpSetupError::Clarabel { n_rows, reason };

        let mut p_colptr = Vec::with_capacity(n_vars + 1);
        let mut p_rowval = Vec::with_capacity(P_NNZ_X + m);
        let mut p_values = Vec::with_capacity(P_NNZ_X + m);
        p_colptr.push(0);
        for j in 0..N_VARS {
            for i in 0..=j {
                p_rowval.push(i);
                p_values.push(if i == j { 1.0 } else { 0.0 });
            }
            p_colptr.push(p_rowval.len());
        }
        for i in 0..m {
            p_rowval.push(N_VARS + i);
            p_values.push(1.0);
            p_colptr.push(p_rowval.len());
        }

        // x column j: rows 0..m (−C), 2m + j (I), 2m + 12 + j (−I);
        // s column i: row i (−1), row m + i (−1).
        let a_nnz = N_VARS * (m + 2) + 2 * m;
        let mut a_colptr = Vec::with_capacity(n_vars + 1);
        let mut a_rowval = Vec::with_capacity(a_nnz);
        let mut a_values = Vec::with_capacity(a_nnz);
        a_colptr.push(0);
        for j in 0..N_VARS {
            for i in 0..m {
                a_rowval.push(i);
                a_values.push(0.0);
            }
            a_rowval.push(2 * m + j);
            a_values.push(1.0);
            a_rowval.push(2 * m + N_VARS + j);
            a_values.push(-1.0);
            a_colptr.push(a_rowval.len());
        }
        for i in 0..m {
            a_rowval.push(i);
            a_values.push(-1.0);
            a_rowval.push(m + i);
            a_values.push(-1.0);
            a_colptr.push(a_rowval.len());
        }

        let q_values = vec![0.0; n_vars];
        let b_values = vec![1.0; n_cons];
        let p = CscMatrix::new(n_vars, n_vars, p_colptr, p_rowval, p_values.clone());
        let a = CscMatrix::new(n_cons, n_vars, a_colptr, a_rowval, a_values.clone());
        let cones = [SupportedConeT::NonnegativeConeT(n_cons)];
        let mut solver = DefaultSolver::new(
            &p,
            &q_values,
            &a,
            &b_values,
            &cones,
            clarabel_settings(&SolverSettings {
                tol_feas: settings.tol_feas.min(RELAXED_TOL),
                tol_gap_abs: settings.tol_gap_abs.min(RELAXED_TOL),
                tol_gap_rel: settings.tol_gap_rel.min(RELAXED_TOL),
                max_iter: settings.max_iter.max(100),
                ..settings.clone()
            })?,
        )
        .map_err(|e| clarabel_err(e.to_string()))?;
        if !solver.is_data_update_allowed() {
            return Err(QpSetupError::UpdatesRefused);
        }
        // As in clarabel.rs: one solve now creates Clarabel's timer tables.
        solver.solve();
        Ok(Self {
            solver,
            n_rows,
            p_values,
            q_values,
            a_values,
            b_values,
        })
    }

    /// Loads the relaxed QP of `problem` (validated, same row count) and solves
    /// it. On success writes x (clamped into [lb, ub], which Clarabel meets only
    /// to its tolerance) and returns Clarabel's iteration count.
    pub(crate) fn solve(
        &mut self,
        problem: &QpProblem,
        weights: &RelaxedWeights,
        x: &mut VarVector,
    ) -> Result<u32, u32> {
        let m = self.n_rows;
        let mut k = 0;
        for j in 0..N_VARS {
            for i in 0..=j {
                if let Some(v) = self.p_values.get_mut(k) {
                    *v = problem.hessian[(i, j)];
                }
                k += 1;
            }
        }
        for v in self.p_values.iter_mut().skip(P_NNZ_X) {
            *v = weights.quadratic;
        }
        let (q_x, q_s) = self.q_values.split_at_mut(N_VARS);
        for (dst, src) in q_x.iter_mut().zip(problem.gradient.iter()) {
            *dst = *src;
        }
        q_s.fill(weights.l1);
        let (x_part, _) = self.a_values.split_at_mut(N_VARS * (m + 2));
        for (j, column) in x_part.chunks_exact_mut(m + 2).enumerate() {
            let (c_part, _) = column.split_at_mut(m);
            for (dst, src) in c_part.iter_mut().zip(problem.rows.column(j).iter()) {
                *dst = -*src;
            }
        }
        let (row_part, rest) = self.b_values.split_at_mut(m);
        for (dst, src) in row_part.iter_mut().zip(problem.rows_rhs.iter()) {
            *dst = -*src;
        }
        let (slack_part, bound_part) = rest.split_at_mut(m);
        slack_part.fill(0.0);
        let (upper_part, lower_part) = bound_part.split_at_mut(N_VARS);
        for (dst, src) in upper_part.iter_mut().zip(problem.upper.iter()) {
            *dst = *src;
        }
        for (dst, src) in lower_part.iter_mut().zip(problem.lower.iter()) {
            *dst = -*src;
        }
        let loaded = self.solver.update_P(&self.p_values).is_ok()
            && self.solver.update_q(&self.q_values).is_ok()
            && self.solver.update_A(&self.a_values).is_ok()
            && self.solver.update_b(&self.b_values).is_ok();
        if !loaded {
            return Err(0);
        }
        self.solver.solve();
        let solution = &self.solver.solution;
        let iterations = solution.iterations;
        if !matches!(
            solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            return Err(iterations);
        }
        for j in 0..N_VARS {
            let v = solution.x.get(j).copied().unwrap_or(f64::NAN);
            let (lb, ub) = (problem.lower[j], problem.upper[j]);
            let tol = super::ALMOST_SOLVED_MAX_VIOLATION;
            // Written so that a NaN fails.
            if !(v >= lb - tol && v <= ub + tol) {
                return Err(iterations);
            }
            x[j] = v.clamp(problem.lower[j], problem.upper[j]);
        }
        Ok(iterations)
    }
}
