//! The certified warm start (issue 5).
//!
//! From the last accepted active set, solve the equality-constrained QP in which
//! active bounds fix their variables and active rows hold with equality, and
//! accept it only with a KKT certificate: every constraint satisfied within
//! `warm_tol_feasibility`, every multiplier ≥ −`warm_tol_stationarity`, and the
//! stationarity residual ≤ `warm_tol_stationarity`. A certified answer is the
//! optimum (the QP is strictly convex). Otherwise up to `warm_max_corrections`
//! active-set corrections are tried (add the most violated constraint, or else
//! drop the most negative multiplier), each certified the same way; if none
//! passes, the caller runs Clarabel.
//!
//! The equality QP is solved by the range-space method on fixed-size storage:
//! P̃ = L Lᵀ (P with the fixed variables' rows/columns replaced by the identity),
//! V = L⁻¹ C̃_Aᵀ orthogonalised column by column (classical Gram–Schmidt, twice:
//! V = Q R), so `x = L⁻ᵀ(Q(R⁻ᵀ c̃_A + Qᵀw) − w)` with w = L⁻¹ g̃ and
//! `R λ = R⁻ᵀ c̃_A + Qᵀw`. A row whose column is (nearly) dependent on the
//! earlier ones is left out of the working set instead of dividing by a tiny
//! pivot, so degenerate active sets cannot produce NaN; the certificate then
//! checks that row like any inactive one. Never allocates, never panics.

use nalgebra::Cholesky;

use super::active_set::{BoundState, SolutionState};
use super::kkt::{self, KktResiduals};
use super::problem::{QpProblem, VarMatrix, VarVector, N_VARS};
use super::types::SolverSettings;

/// A row whose orthogonalised column keeps less than this fraction of its norm
/// is treated as dependent on the rows already in the working set.
const DEPENDENCE_TOL: f64 = 1e-9;

/// Result of one warm attempt.
#[derive(Clone, Copy, Debug)]
pub(crate) enum WarmResult {
    /// Certified: the candidate state and x are the optimum.
    Accepted { corrections: u32, residuals: KktResiduals },
    /// No certified answer within the correction budget.
    Refused { corrections: u32 },
}

/// The constraint a correction adds or drops.
#[derive(Clone, Copy, Debug)]
enum Constraint {
    Row(usize),
    Lower(usize),
    Upper(usize),
}

/// Workspace of the warm path, sized once.
pub(crate) struct WarmStart {
    /// Working set and candidate multipliers.
    pub(crate) candidate: SolutionState,
    /// Candidate x.
    pub(crate) x: VarVector,
    p_reduced: VarMatrix,
    q_basis: VarMatrix,
    r_factor: VarMatrix,
    slot_rows: [usize; N_VARS],
    slot_rhs: VarVector,
    n_slots: usize,
}

impl WarmStart {
    /// Workspace for `n_rows` rows. Setup code: allocates.
    pub(crate) fn new(n_rows: usize) -> Self {
        Self {
            candidate: SolutionState::new(n_rows),
            x: VarVector::zeros(),
            p_reduced: VarMatrix::zeros(),
            q_basis: VarMatrix::zeros(),
            r_factor: VarMatrix::zeros(),
            slot_rows: [0; N_VARS],
            slot_rhs: VarVector::zeros(),
            n_slots: 0,
        }
    }

    /// Tries the warm path from `start`. On `Accepted`, `self.candidate` and
    /// `self.x` hold the certified answer. `p_sym` is the symmetric Hessian of a
    /// validated `problem`.
    pub(crate) fn try_solve(
        &mut self,
        problem: &QpProblem,
        p_sym: &VarMatrix,
        start: &SolutionState,
        settings: &SolverSettings,
    ) -> WarmResult {
        self.candidate.copy_from(start);
        for j in 0..N_VARS {
            // A variable with lb = ub is fixed whatever the previous set said.
            if problem.lower[j] >= problem.upper[j] {
                self.candidate.bounds[j] = BoundState::Lower;
            }
        }
        let mut corrections = 0;
        loop {
            if !self.solve_equality(problem, p_sym) {
                return WarmResult::Refused { corrections };
            }
            let (min_multiplier, most_negative) = self.assign_bound_multipliers(problem, p_sym);
            let residuals = self.certify(problem, p_sym);
            let (violated, violation) = self.most_violated(problem);
            let feasible = violation <= settings.warm_tol_feasibility
                && residuals.max_violation <= settings.warm_tol_feasibility;
            let dual_feasible = min_multiplier >= -settings.warm_tol_stationarity;
            if feasible
                && dual_feasible
                && residuals.stationarity <= settings.warm_tol_stationarity
                && self.x.iter().all(|v| v.is_finite())
            {
                return WarmResult::Accepted { corrections, residuals };
            }
            if corrections >= settings.warm_max_corrections {
                return WarmResult::Refused { corrections };
            }
            // Primal step first (a constraint the data drift made binding), else
            // a dual step (release the constraint pulling the wrong way).
            let change = match (violated, most_negative) {
                (Some(c), _) if !feasible => (c, true),
                (_, Some(c)) if !dual_feasible => (c, false),
                _ => return WarmResult::Refused { corrections },
            };
            corrections += 1;
            self.apply(change.0, change.1);
        }
    }

    /// Adds (`add`) or drops a constraint from the working set.
    fn apply(&mut self, constraint: Constraint, add: bool) {
        match constraint {
            Constraint::Row(i) => {
                if let Some(active) = self.candidate.rows.get_mut(i) {
                    *active = add;
                }
            }
            Constraint::Lower(j) | Constraint::Upper(j) if j < N_VARS => {
                self.candidate.bounds[j] = match (add, constraint) {
                    (false, _) => BoundState::Free,
                    (true, Constraint::Lower(_)) => BoundState::Lower,
                    (true, _) => BoundState::Upper,
                };
            }
            Constraint::Lower(_) | Constraint::Upper(_) => {}
        }
    }

    /// Solves the equality QP of the working set into `self.x` and the active
    /// rows' λ. Rows found dependent leave the working set. False if P̃ is not
    /// positive definite.
    fn solve_equality(&mut self, problem: &QpProblem, p_sym: &VarMatrix) -> bool {
        // x_B for fixed variables; P̃ and g̃ (stored in self.x as w's source).
        let mut x_fixed = VarVector::zeros();
        let mut is_fixed = [false; N_VARS];
        for j in 0..N_VARS {
            match self.candidate.bounds[j] {
                BoundState::Free => {}
                BoundState::Lower => (x_fixed[j], is_fixed[j]) = (problem.lower[j], true),
                BoundState::Upper => (x_fixed[j], is_fixed[j]) = (problem.upper[j], true),
            }
        }
        let mut g_reduced = problem.gradient + p_sym * x_fixed;
        self.p_reduced = *p_sym;
        for j in 0..N_VARS {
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
            let Some(&active) = self.candidate.rows.get(i) else { break };
            if let Some(lambda) = self.candidate.row_multipliers.get_mut(i) {
                *lambda = 0.0;
            }
            if !active {
                continue;
            }
            let mut v = VarVector::zeros();
            let mut rhs = problem.rows_rhs[i];
            for j in 0..N_VARS {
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
            } else if let Some(row) = self.candidate.rows.get_mut(i) {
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
            if let Some(lambda) = self.candidate.row_multipliers.get_mut(self.slot_rows[a]) {
                *lambda = u[a];
            }
        }
        if !l.tr_solve_lower_triangular_mut(&mut y) {
            return false;
        }
        // Fixed variables sit exactly on their bound.
        for j in 0..N_VARS {
            self.x[j] = if is_fixed[j] { x_fixed[j] } else { y[j] };
        }
        true
    }

    /// Appends the column `v` (= L⁻¹ C̃_iᵀ) to Q R. False (and no change) if it
    /// is dependent on the columns already there, or there is no room left.
    fn push_column(&mut self, mut v: VarVector) -> bool {
        let k = self.n_slots;
        let norm0 = v.norm();
        if k >= N_VARS || !(norm0.is_finite() && norm0 > 0.0) {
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
        if !(norm > DEPENDENCE_TOL * norm0) {
            return false;
        }
        for a in 0..k {
            self.r_factor[(a, k)] = h[a];
        }
        for a in k..N_VARS {
            self.r_factor[(a, k)] = 0.0;
        }
        self.r_factor[(k, k)] = norm;
        self.q_basis.set_column(k, &(v / norm));
        true
    }

    /// Sets μ_lb/μ_ub of the fixed variables from the stationarity residual and
    /// returns the most negative multiplier (rows and bounds, before clamping;
    /// 0 if none is negative) with its constraint.
    fn assign_bound_multipliers(
        &mut self,
        problem: &QpProblem,
        p_sym: &VarMatrix,
    ) -> (f64, Option<Constraint>) {
        let mut r = VarVector::zeros();
        let zero = VarVector::zeros();
        kkt::stationarity_to(problem, p_sym, &self.x, &self.candidate.row_multipliers, &zero, &zero, &mut r);
        let mut worst = (0.0_f64, None);
        for (i, lambda) in self.candidate.row_multipliers.iter().enumerate() {
            if *lambda < worst.0 {
                worst = (*lambda, Some(Constraint::Row(i)));
            }
        }
        for j in 0..N_VARS {
            let fixed_both = problem.lower[j] >= problem.upper[j];
            let (lower, upper) = match self.candidate.bounds[j] {
                BoundState::Free => (0.0, 0.0),
                _ if fixed_both => (r[j].max(0.0), (-r[j]).max(0.0)),
                BoundState::Lower => (r[j], 0.0),
                BoundState::Upper => (0.0, -r[j]),
            };
            if lower < worst.0 {
                worst = (lower, Some(Constraint::Lower(j)));
            }
            if upper < worst.0 {
                worst = (upper, Some(Constraint::Upper(j)));
            }
            self.candidate.lower[j] = lower;
            self.candidate.upper[j] = upper;
        }
        worst
    }

    /// Clamps the multipliers to ≥ 0 and returns the residuals of the answer as
    /// it would be returned.
    fn certify(&mut self, problem: &QpProblem, p_sym: &VarMatrix) -> KktResiduals {
        for l in self.candidate.row_multipliers.iter_mut() {
            *l = l.max(0.0);
        }
        self.candidate.lower.apply(|v| *v = v.max(0.0));
        self.candidate.upper.apply(|v| *v = v.max(0.0));
        kkt::kkt_residuals(
            problem,
            p_sym,
            &self.x,
            &self.candidate.row_multipliers,
            &self.candidate.lower,
            &self.candidate.upper,
        )
    }

    /// The most violated constraint outside the working set and its violation.
    fn most_violated(&self, problem: &QpProblem) -> (Option<Constraint>, f64) {
        let mut worst = (None, 0.0);
        for i in 0..kkt::n_checked_rows(problem) {
            if self.candidate.rows.get(i).copied().unwrap_or(true) {
                continue;
            }
            let violation = problem.rows_rhs[i] - kkt::row_dot(problem, i, &self.x);
            if violation > worst.1 {
                worst = (Some(Constraint::Row(i)), violation);
            }
        }
        for j in 0..N_VARS {
            if self.candidate.bounds[j] != BoundState::Free {
                continue;
            }
            let below = problem.lower[j] - self.x[j];
            let above = self.x[j] - problem.upper[j];
            if below > worst.1 {
                worst = (Some(Constraint::Lower(j)), below);
            }
            if above > worst.1 {
                worst = (Some(Constraint::Upper(j)), above);
            }
        }
        worst
    }
}
