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
//! The equality QP itself is solved in `equality.rs`. Never allocates, never
//! panics.

use super::active_set::{BoundState, SolutionState};
use super::equality::EqualityQp;
use super::kkt::{self, KktResiduals};
use super::problem::{QpProblem, VarMatrix, VarVector, MAX_VARS};
use super::types::SolverSettings;

/// Result of one warm attempt.
#[derive(Clone, Copy, Debug)]
pub(crate) enum WarmResult {
    /// Certified: the candidate state and x are the optimum.
    Accepted {
        corrections: u32,
        residuals: KktResiduals,
    },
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
    equality: EqualityQp,
}

impl WarmStart {
    /// Workspace for `n_rows` rows. Setup code: allocates.
    pub(crate) fn new(n_rows: usize) -> Self {
        Self {
            candidate: SolutionState::new(n_rows),
            x: VarVector::zeros(),
            equality: EqualityQp::new(),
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
        for j in 0..problem.n_vars() {
            // A variable with lb = ub is fixed whatever the previous set said.
            if problem.lower[j] >= problem.upper[j] {
                self.candidate.bounds[j] = BoundState::Lower;
            }
        }
        let mut corrections = 0;
        loop {
            if !self
                .equality
                .solve_to(problem, p_sym, &mut self.candidate, &mut self.x)
            {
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
                return WarmResult::Accepted {
                    corrections,
                    residuals,
                };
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
            Constraint::Lower(j) | Constraint::Upper(j) if j < MAX_VARS => {
                self.candidate.bounds[j] = match (add, constraint) {
                    (false, _) => BoundState::Free,
                    (true, Constraint::Lower(_)) => BoundState::Lower,
                    (true, _) => BoundState::Upper,
                };
            }
            Constraint::Lower(_) | Constraint::Upper(_) => {}
        }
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
        let point = kkt::KktPoint {
            x: &self.x,
            row_multipliers: &self.candidate.row_multipliers,
            lower_multipliers: &zero,
            upper_multipliers: &zero,
        };
        kkt::stationarity_to(problem, p_sym, &point, &mut r);
        let mut worst = (0.0_f64, None);
        for (i, lambda) in self.candidate.row_multipliers.iter().enumerate() {
            if *lambda < worst.0 {
                worst = (*lambda, Some(Constraint::Row(i)));
            }
        }
        for j in 0..problem.n_vars() {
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
        let point = kkt::KktPoint {
            x: &self.x,
            row_multipliers: &self.candidate.row_multipliers,
            lower_multipliers: &self.candidate.lower,
            upper_multipliers: &self.candidate.upper,
        };
        kkt::kkt_residuals(problem, p_sym, &point)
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
        for j in 0..problem.n_vars() {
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
