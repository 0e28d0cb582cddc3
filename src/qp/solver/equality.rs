//! The equality-constrained QP of a working set, on fixed-size storage.
//!
//! Active bounds fix their variables, active rows hold with equality:
//! `min ½xᵀPx + gᵀx  s.t.  C_A x = c_A,  x_B = bound_B`. Range-space method:
//! P̃ = L Lᵀ (P with the fixed variables' rows/columns replaced by the identity,
//! g̃ and c̃ carrying the fixed values), V = L⁻¹ C̃_Aᵀ orthogonalised column by
//! column (modified Gram–Schmidt, two passes: V = Q R), then
//! `x = L⁻ᵀ(Q(R⁻ᵀ c̃_A + Qᵀw) − w)` with w = L⁻¹ g̃ and `R λ = R⁻ᵀ c̃_A + Qᵀw`.
//! A row whose column is (nearly) dependent on the earlier ones is left out of
//! the working set instead of dividing by a tiny pivot, so degenerate active
//! sets cannot produce NaN; the caller's certificate then checks that row like
//! any inactive one. At most n rows fit. The variables past the problem's n
//! are fixed at zero (the padding of the fixed-capacity storage). Never
//! allocates, never panics.

use nalgebra::Cholesky;

use super::active_set::{BoundState, SolutionState};
use super::kkt;
use super::problem::{QpProblem, VarMatrix, VarVector, MAX_VARS};

/// A row whose orthogonalised column keeps less than this fraction of its norm
/// is treated as dependent on the rows already in the working set.
const DEPENDENCE_TOL: f64 = 1e-9;

/// Factorisation workspace, sized at compile time.
pub(crate) struct EqualityQp {
    p_reduced: VarMatrix,
    q_basis: VarMatrix,
    r_factor: VarMatrix,
    slot_rows: [usize; MAX_VARS],
    slot_rhs: VarVector,
    n_slots: usize,
}

impl EqualityQp {
    /// An empty workspace.
    pub(crate) fn new() -> Self {
        Self {
            p_reduced: VarMatrix::zeros(),
            q_basis: VarMatrix::zeros(),
            r_factor: VarMatrix::zeros(),
            slot_rows: [0; MAX_VARS],
            slot_rhs: VarVector::zeros(),
            n_slots: 0,
        }
    }

    /// Solves the equality QP of the working set `state` into `x` and the
    /// active rows' λ (`state.row_multipliers`, 0 for the others). Rows found
    /// dependent leave the working set (`state.rows`). False if P̃ is not
    /// positive definite.
    pub(crate) fn solve_to(
        &mut self,
        problem: &QpProblem,
        p_sym: &VarMatrix,
        state: &mut SolutionState,
        x: &mut VarVector,
    ) -> bool {
        // x_B for fixed variables; P̃ and g̃ (stored in self.x as w's source).
        let mut x_fixed = VarVector::zeros();
        let mut is_fixed = [true; MAX_VARS];
        for j in 0..problem.n_vars() {
            is_fixed[j] = false;
            match state.bounds[j] {
                BoundState::Free => {}
                BoundState::Lower => (x_fixed[j], is_fixed[j]) = (problem.lower[j], true),
                BoundState::Upper => (x_fixed[j], is_fixed[j]) = (problem.upper[j], true),
            }
        }
        let mut g_reduced = problem.gradient + p_sym * x_fixed;
        self.p_reduced = *p_sym;
        for j in 0..MAX_VARS {
            if is_fixed[j] {
                self.p_reduced.row_mut(j).fill(0.0);
                self.p_reduced.column_mut(j).fill(0.0);
                self.p_reduced[(j, j)] = 1.0;
                g_reduced[j] = -x_fixed[j];
            }
        }
        let Some(chol) = Cholesky::new(self.p_reduced) else {
            return false;
        };
        let l = chol.l_dirty();
        let mut w = g_reduced;
        if !l.solve_lower_triangular_mut(&mut w) {
            return false;
        }

        // Orthogonalise the active rows' columns V = L⁻¹ C̃ᵀ into Q R.
        self.n_slots = 0;
        for i in 0..kkt::n_checked_rows(problem) {
            let Some(&active) = state.rows.get(i) else {
                break;
            };
            if let Some(lambda) = state.row_multipliers.get_mut(i) {
                *lambda = 0.0;
            }
            if !active {
                continue;
            }
            let mut v = VarVector::zeros();
            let mut rhs = problem.rows_rhs[i];
            for j in 0..MAX_VARS {
                let cij = problem.rows[(i, j)];
                if is_fixed[j] {
                    rhs -= cij * x_fixed[j];
                } else {
                    v[j] = cij;
                }
            }
            let keep = l.solve_lower_triangular_mut(&mut v) && self.push_column(v);
            if keep {
                self.slot_rows[self.n_slots] = i;
                self.slot_rhs[self.n_slots] = rhs;
                self.n_slots += 1;
            } else if let Some(row) = state.rows.get_mut(i) {
                *row = false;
            }
        }

        // t = R⁻ᵀ c̃_A (forward), u = t + Qᵀ w, R λ = u (backward).
        let k = self.n_slots;
        let mut u = VarVector::zeros();
        for a in 0..k {
            let mut t = self.slot_rhs[a];
            for b in 0..a {
                t -= self.r_factor[(b, a)] * u[b];
            }
            u[a] = t / self.r_factor[(a, a)];
        }
        for a in 0..k {
            u[a] += self.q_basis.column(a).dot(&w);
        }
        // y = Q u − w, then x = L⁻ᵀ y.
        let mut y = -w;
        for a in 0..k {
            y += self.q_basis.column(a) * u[a];
        }
        for a in (0..k).rev() {
            let mut s = u[a];
            for b in (a + 1)..k {
                s -= self.r_factor[(a, b)] * u[b];
            }
            u[a] = s / self.r_factor[(a, a)];
            if let Some(lambda) = state.row_multipliers.get_mut(self.slot_rows[a]) {
                *lambda = u[a];
            }
        }
        if !l.tr_solve_lower_triangular_mut(&mut y) {
            return false;
        }
        // Fixed variables sit exactly on their bound.
        for j in 0..MAX_VARS {
            x[j] = if is_fixed[j] { x_fixed[j] } else { y[j] };
        }
        true
    }

    /// Appends the column `v` (= L⁻¹ C̃_iᵀ) to Q R. False (and no change) if it
    /// is dependent on the columns already there, or there is no room left.
    fn push_column(&mut self, mut v: VarVector) -> bool {
        let k = self.n_slots;
        let norm0 = v.norm();
        if k >= MAX_VARS || !norm0.is_finite() || norm0 <= 0.0 {
            return false;
        }
        let mut h = VarVector::zeros();
        for _pass in 0..2 {
            for a in 0..k {
                let qa = self.q_basis.column(a);
                let coeff = qa.dot(&v);
                v -= qa * coeff;
                h[a] += coeff;
            }
        }
        let norm = v.norm();
        // Written so that a NaN norm counts as dependent.
        if norm.is_nan() || norm <= DEPENDENCE_TOL * norm0 {
            return false;
        }
        for a in 0..k {
            self.r_factor[(a, k)] = h[a];
        }
        for a in k..MAX_VARS {
            self.r_factor[(a, k)] = 0.0;
        }
        self.r_factor[(k, k)] = norm;
        self.q_basis.set_column(k, &(v / norm));
        true
    }
}
