//! The relaxed QP on Clarabel: a second instance sized for the slacks, set up
//! once and updated in place (the oracle of the active-set relaxed solve, and
//! the relaxed solve of the `clarabel` backend).
//!
//! Variables [x (n); s (m)], one slack per row (a disabled row `0·x ≥ −1` gets
//! s = 0 at the optimum, so every row can keep its slot and the pattern never
//! changes):
//! `min ½xᵀPx + gᵀx + ρ Σ s + ½ε Σ s²  s.t.  C x + s ≥ c,  s ≥ 0,  lb ≤ x ≤ ub`.
//! Clarabel's layout (one nonnegative cone of 2m + 24 entries):
//! - P: x's dense upper triangle (78 entries), then ε on each slack's diagonal;
//! - A = [−C −I; 0 −I; I 0; −I 0], b = [−c; 0; ub; −lb];
//! - duals z = [λ (rows); μ_s; μ_ub; μ_lb].
//!
//! Nothing here allocates per solve except Clarabel's own `solve()` (its timers).

use clarabel::solver::{IPSolver, SolverStatus};

use super::clarabel::clarabel_settings;
use super::clarabel_setup::{p_nnz_x, set_up_clarabel, ClarabelInstance, CscColumns};
use super::problem::{QpProblem, VarVector};
use super::relaxed::RelaxedWeights;
use super::types::{QpSetupError, SolverSettings};

/// Clarabel's tolerances on the relaxed QP: the objective is dominated by the
/// penalty ρ Σ s, so at the hard QP's 1e-8 the relative gap leaves x ~1e-3 off
/// (measured on the two-row test problem); at 1e-10 it is within 1e-6.
const RELAXED_TOL: f64 = 1e-10;

/// Clarabel set up for the relaxed QP of `n_rows` rows.
pub(crate) struct ClarabelRelaxed {
    c: ClarabelInstance,
    n_rows: usize,
}

impl ClarabelRelaxed {
    /// Builds the instance with placeholder data. Setup code: allocates.
    pub(crate) fn new(
        n_x: usize,
        n_rows: usize,
        settings: &SolverSettings,
    ) -> Result<Self, QpSetupError> {
        let m = n_rows;
        let n_vars = n_x + m;
        let n_cons = 2 * m + 2 * n_x;
        let mut p = CscColumns::with_capacity(n_vars, p_nnz_x(n_x) + m);
        p.push_dense_upper_identity(n_x);
        for i in 0..m {
            p.push(n_x + i, 1.0);
            p.end_column();
        }
        // x column j: rows 0..m (−C), 2m + j (I), 2m + n + j (−I);
        // s column i: row i (−1), row m + i (−1).
        let mut a = CscColumns::with_capacity(n_vars, n_x * (m + 2) + 2 * m);
        a.push_x_columns(n_x, m, 2 * m);
        for i in 0..m {
            a.push(i, -1.0);
            a.push(m + i, -1.0);
            a.end_column();
        }
        let settings = clarabel_settings(&SolverSettings {
            tol_feas: settings.tol_feas.min(RELAXED_TOL),
            tol_gap_abs: settings.tol_gap_abs.min(RELAXED_TOL),
            tol_gap_rel: settings.tol_gap_rel.min(RELAXED_TOL),
            max_iter: settings.max_iter.max(100),
            ..settings.clone()
        })?;
        let c = set_up_clarabel(n_rows, (n_x, n_vars), n_cons, p, a, settings)?;
        Ok(Self { c, n_rows })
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
        // b = [−c; 0 (slacks); ub; −lb]; the slack columns of A stay as `new` stored them.
        self.c.load_x_part(problem, m, 2 * m);
        let n_x = self.c.n_x;
        for v in self.c.p_values.iter_mut().skip(p_nnz_x(n_x)) {
            *v = weights.quadratic;
        }
        let (_, q_s) = self.c.q_values.split_at_mut(n_x);
        q_s.fill(weights.l1);
        let (_, rest) = self.c.b_values.split_at_mut(m);
        let (slack_part, _) = rest.split_at_mut(m);
        slack_part.fill(0.0);
        let loaded = self.c.update();
        if !loaded {
            return Err(0);
        }
        self.c.solver.solve();
        let solution = &self.c.solver.solution;
        let iterations = solution.iterations;
        if !matches!(
            solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            return Err(iterations);
        }
        for j in 0..n_x {
            let v = solution.x.get(j).copied().unwrap_or(f64::NAN);
            let (lb, ub) = (problem.lower[j], problem.upper[j]);
            let tol = super::types::ALMOST_SOLVED_MAX_VIOLATION;
            // Written so that a NaN fails.
            if !(v >= lb - tol && v <= ub + tol) {
                return Err(iterations);
            }
            x[j] = v.clamp(problem.lower[j], problem.upper[j]);
        }
        Ok(iterations)
    }
}
