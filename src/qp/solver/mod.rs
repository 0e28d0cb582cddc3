//! The QP solver layer (DESIGN "The tick", step 5).
//!
//! Solves `min ½xᵀPx + gᵀx  s.t.  C x ≥ c,  lb ≤ x ≤ ub` every tick. Clarabel is
//! the solver of record, set up once and updated in place; the certified warm
//! start (previous active set, accepted only with a KKT certificate) runs first
//! when enabled. Never allocates per solve outside Clarabel's own `solve()`,
//! never panics, never returns NaN: without a solution x is zero and the status
//! says why.

// Hot path: no unwrap/expect/panic. Indexing is not denied: every index is a
// loop counter bounded by n ≤ MAX_VARS on a fixed-size matrix, or by the row count
// checked against the problem's shape before use.
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

mod active_set;
mod active_set_backend;
mod clarabel;
mod clarabel_setup;
mod dual;
mod equality;
pub mod kkt;
mod problem;
// Test data only: built for the crate's own tests, and for the integration
// tests and benches through the `test-support` feature (never in the binary).
#[cfg(any(test, feature = "test-support"))]
pub mod random;
mod relaxed;
mod relaxed_clarabel;
mod types;
mod warm;

use ::clarabel::solver::SolverStatus;

pub use active_set::BoundState;
pub use kkt::{kkt_residuals, max_violation, KktPoint, KktResiduals};
pub use problem::{QpProblem, VarMatrix, VarVector, DISABLED_ROW_RHS, MAX_VARS};
pub use relaxed::RelaxedWeights;
pub use types::{
    QpOutcome, QpSetupError, QpStatus, SolvePath, SolverBackend, SolverSettings,
    ALMOST_SOLVED_MAX_STATIONARITY_REL, ALMOST_SOLVED_MAX_VIOLATION,
};

use active_set::SolutionState;
use active_set_backend::ActiveSetBackend;
use clarabel::ClarabelBackend;
use dual::{DualSettings, DualStatus};
use relaxed_clarabel::ClarabelRelaxed;
use warm::{WarmResult, WarmStart};

/// The QP solver: Clarabel plus the warm-start state, sized once in `new`.
///
/// Multiplier convention: `P x + g − Cᵀλ − μ_lb + μ_ub = 0` with λ, μ_lb, μ_ub ≥ 0.
/// The warm path starts from the last accepted active set (empty before the
/// first solve) and is certified every time; Clarabel's duals (z > s) give the
/// active set after a Clarabel solve. A failed solve keeps the last accepted
/// set and multipliers.
pub struct QpSolver {
    clarabel: ClarabelBackend,
    relaxed_clarabel: ClarabelRelaxed,
    active_set: ActiveSetBackend,
    candidate: SolutionState,
    fallbacks: FallbackCounts,
    settings: SolverSettings,
    n_vars: usize,
    n_rows: usize,
    p_sym: VarMatrix,
    candidate_rows: Vec<f64>,
    accepted: SolutionState,
    warm: WarmStart,
}

impl QpSolver {
    /// Sets up Clarabel for `n_vars` variables (1..=[`MAX_VARS`]) and `n_rows`
    /// inequality rows and sizes every buffer. Setup code: allocates; refuses
    /// invalid settings and sizes.
    pub fn new(
        n_vars: usize,
        n_rows: usize,
        settings: &SolverSettings,
    ) -> Result<Self, QpSetupError> {
        if !(1..=MAX_VARS).contains(&n_vars) {
            return Err(QpSetupError::Variables { n_vars });
        }
        QpSetupError::non_negative("warm_tol_stationarity", settings.warm_tol_stationarity)?;
        QpSetupError::non_negative("warm_tol_feasibility", settings.warm_tol_feasibility)?;
        QpSetupError::positive("relaxed_weight_l1", settings.relaxed_weight_l1)?;
        QpSetupError::positive(
            "relaxed_weight_quadratic",
            settings.relaxed_weight_quadratic,
        )?;
        QpSetupError::iterations("active_set_max_iter", settings.active_set_max_iter)?;
        QpSetupError::positive(
            "active_set_tol_feasibility",
            settings.active_set_tol_feasibility,
        )?;
        Ok(Self {
            clarabel: ClarabelBackend::new(n_vars, n_rows, settings)?,
            relaxed_clarabel: ClarabelRelaxed::new(n_vars, n_rows, settings)?,
            active_set: ActiveSetBackend::new(n_vars, n_rows),
            candidate: SolutionState::new(n_rows),
            fallbacks: FallbackCounts::default(),
            settings: settings.clone(),
            n_vars,
            n_rows,
            p_sym: VarMatrix::identity(),
            candidate_rows: vec![0.0; n_rows],
            accepted: SolutionState::new(n_rows),
            warm: WarmStart::new(n_rows),
        })
    }

    /// Number of variables n this solver was built for.
    pub fn n_vars(&self) -> usize {
        self.n_vars
    }

    /// Number of inequality rows m this solver was built for.
    pub fn n_rows(&self) -> usize {
        self.n_rows
    }

    /// Solves `problem` into `x` (rad/s). `x` is meaningful only when the
    /// outcome has an answer ([`QpOutcome::has_answer`]): the hard optimum
    /// (Solved, or AlmostSolved after the residual check), or, when the hard QP
    /// is infeasible, the relaxed QP's solution (status Infeasible, path
    /// Relaxed; see `relaxed.rs`). Otherwise x is zero. Invalid data
    /// (non-finite, lb > ub, wrong variable or row count) gives `InvalidInput` without
    /// calling a solver. Hot path: no allocation here (Clarabel's `solve()`
    /// makes its own), no panic.
    pub fn solve(&mut self, problem: &QpProblem, x: &mut VarVector) -> QpOutcome {
        x.as_mut_slice().fill(0.0);
        if !problem.is_valid(self.n_vars, self.n_rows) {
            return QpOutcome::failed(QpStatus::InvalidInput, 0, 0);
        }
        let hard = self.solve_hard(problem, x);
        if hard.status != QpStatus::Infeasible {
            return hard;
        }
        self.solve_relaxed(problem, x, hard)
    }

    /// The relaxed QP after an infeasibility certificate: its x (status stays
    /// Infeasible, path Relaxed), or no answer. The warm-start state keeps the
    /// last hard solution's active set.
    fn solve_relaxed(
        &mut self,
        problem: &QpProblem,
        x: &mut VarVector,
        hard: QpOutcome,
    ) -> QpOutcome {
        let relaxed = self.relaxed_to(problem, x);
        let iterations = hard.iterations + relaxed.iterations;
        let corrections = hard.corrections + relaxed.corrections;
        if relaxed.status != QpStatus::Solved {
            return QpOutcome::failed(QpStatus::Infeasible, iterations, corrections);
        }
        QpOutcome {
            status: QpStatus::Infeasible,
            iterations,
            corrections,
            ..relaxed
        }
    }

    /// Solves the relaxed QP of `problem` alone (see `relaxed.rs`), whether or
    /// not the hard one is feasible: status Solved and path Relaxed with x, or
    /// a failure with x = 0. `max_violation` is the hard QP's violation by x.
    /// For the differential tests; the tick reaches it through [`Self::solve`].
    pub fn solve_relaxed_only(&mut self, problem: &QpProblem, x: &mut VarVector) -> QpOutcome {
        x.as_mut_slice().fill(0.0);
        if !problem.is_valid(self.n_vars, self.n_rows) {
            return QpOutcome::failed(QpStatus::InvalidInput, 0, 0);
        }
        self.relaxed_to(problem, x)
    }

    /// The relaxed solve on validated data: the dual active-set solver on the
    /// `active_set` backend (Clarabel's relaxed instance as its counted last
    /// resort), Clarabel's relaxed instance on the `clarabel` backend.
    fn relaxed_to(&mut self, problem: &QpProblem, x: &mut VarVector) -> QpOutcome {
        problem.symmetric_hessian_to(&mut self.p_sym);
        let weights = RelaxedWeights::of(problem, &self.settings);
        let mut steps = 0;
        if self.settings.backend == SolverBackend::ActiveSet {
            let dual_settings = self.dual_settings();
            let start = self.settings.warm_start_enabled.then_some(&self.accepted);
            let (result, stationarity) = self.active_set.solve_relaxed(
                problem,
                &self.p_sym,
                &weights,
                start,
                &dual_settings,
                x,
            );
            steps = result.iterations;
            // The relaxed gradient carries ρ, so the residual is relative to it.
            let limit =
                self.settings.warm_tol_stationarity * (1.0 + weights.l1 + problem.gradient.amax());
            if result.status == DualStatus::Optimal && stationarity <= limit {
                return QpOutcome {
                    status: QpStatus::Solved,
                    path: SolvePath::Relaxed,
                    iterations: 0,
                    corrections: steps,
                    stationarity_residual: 0.0,
                    max_violation: kkt::max_violation(problem, x),
                };
            }
            self.fallbacks.relaxed += 1;
        }
        match self.relaxed_clarabel.solve(problem, &weights, x) {
            Ok(iterations) => QpOutcome {
                status: QpStatus::Solved,
                path: SolvePath::Relaxed,
                iterations,
                corrections: steps,
                stationarity_residual: 0.0,
                max_violation: kkt::max_violation(problem, x),
            },
            Err(iterations) => {
                x.as_mut_slice().fill(0.0);
                QpOutcome::failed(QpStatus::NumericalError, iterations, steps)
            }
        }
    }

    /// Solves the hard QP on the configured backend. The `active_set` backend
    /// mirrors P into its own buffer; the paths that read `p_sym` (the warm
    /// start of the `clarabel` backend, Clarabel's certificate) mirror it first.
    fn solve_hard(&mut self, problem: &QpProblem, x: &mut VarVector) -> QpOutcome {
        match self.settings.backend {
            SolverBackend::ActiveSet => self.solve_active_set(problem, x),
            SolverBackend::Clarabel => {
                problem.symmetric_hessian_to(&mut self.p_sym);
                self.solve_warm_then_clarabel(problem, x)
            }
        }
    }

    fn dual_settings(&self) -> DualSettings {
        DualSettings {
            tol: self.settings.active_set_tol_feasibility,
            max_iter: self.settings.active_set_max_iter,
        }
    }

    /// The `active_set` backend: the dual active-set solver from the last
    /// accepted active set, its answer certified by the KKT residuals; an
    /// infeasibility certificate is returned as Infeasible; anything else (an
    /// iteration cap, a failed factorisation, a failed certificate) falls back
    /// to Clarabel, counted.
    fn solve_active_set(&mut self, problem: &QpProblem, x: &mut VarVector) -> QpOutcome {
        let dual_settings = self.dual_settings();
        let warm = self.settings.warm_start_enabled;
        let start = warm.then_some(&self.accepted);
        let result =
            self.active_set
                .solve_hard(problem, start, &dual_settings, x, &mut self.candidate);
        let steps = result.iterations;
        match result.status {
            DualStatus::Optimal => {
                // The certificate: feasibility from the solver's last scan of every
                // constraint, stationarity recomputed from x and the multipliers
                // (≥ 0 by construction; clamped when stored).
                let stationarity = self.active_set.hard_stationarity(problem);
                let stationarity_limit =
                    self.settings.warm_tol_stationarity * (1.0 + problem.gradient.amax());
                if result.max_violation <= self.settings.warm_tol_feasibility
                    && stationarity <= stationarity_limit
                    && x.iter().all(|v| v.is_finite())
                {
                    std::mem::swap(&mut self.accepted, &mut self.candidate);
                    return QpOutcome {
                        status: QpStatus::Solved,
                        path: if result.warm_unchanged && warm {
                            SolvePath::Warm
                        } else {
                            SolvePath::WarmCorrected
                        },
                        iterations: 0,
                        corrections: steps,
                        stationarity_residual: stationarity,
                        max_violation: result.max_violation,
                    };
                }
            }
            DualStatus::Infeasible => {
                x.as_mut_slice().fill(0.0);
                return QpOutcome::failed(QpStatus::Infeasible, 0, steps);
            }
            DualStatus::IterationLimit | DualStatus::Numerical => {}
        }
        x.as_mut_slice().fill(0.0);
        self.fallbacks.hard += 1;
        problem.symmetric_hessian_to(&mut self.p_sym);
        self.solve_clarabel(problem, x, steps)
    }

    /// The `clarabel` backend: the certified warm start, else Clarabel.
    fn solve_warm_then_clarabel(&mut self, problem: &QpProblem, x: &mut VarVector) -> QpOutcome {
        let mut corrections = 0;
        if self.settings.warm_start_enabled {
            match self
                .warm
                .try_solve(problem, &self.p_sym, &self.accepted, &self.settings)
            {
                WarmResult::Accepted {
                    corrections,
                    residuals,
                } => {
                    *x = self.warm.x;
                    std::mem::swap(&mut self.accepted, &mut self.warm.candidate);
                    return QpOutcome {
                        status: QpStatus::Solved,
                        path: if corrections == 0 {
                            SolvePath::Warm
                        } else {
                            SolvePath::WarmCorrected
                        },
                        iterations: 0,
                        corrections,
                        stationarity_residual: residuals.stationarity,
                        max_violation: residuals.max_violation,
                    };
                }
                WarmResult::Refused { corrections: tried } => corrections = tried,
            }
        }
        self.solve_clarabel(problem, x, corrections)
    }

    /// The Clarabel path: load in place, solve, check, take its active set.
    fn solve_clarabel(
        &mut self,
        problem: &QpProblem,
        x: &mut VarVector,
        corrections: u32,
    ) -> QpOutcome {
        if !self.clarabel.load(problem) {
            return QpOutcome::failed(QpStatus::NumericalError, 0, corrections);
        }
        let (clarabel_status, iterations) = self.clarabel.solve();
        let failed = |status| QpOutcome::failed(status, iterations, corrections);
        let status = match clarabel_status {
            SolverStatus::Solved => QpStatus::Solved,
            SolverStatus::AlmostSolved => QpStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return failed(QpStatus::Infeasible)
            }
            SolverStatus::MaxIterations
            | SolverStatus::MaxTime
            | SolverStatus::CallbackTerminated => return failed(QpStatus::IterationLimit),
            // P is positive definite, so dual infeasibility is a numerical artefact.
            SolverStatus::DualInfeasible
            | SolverStatus::AlmostDualInfeasible
            | SolverStatus::NumericalError
            | SolverStatus::InsufficientProgress
            | SolverStatus::Unsolved => return failed(QpStatus::NumericalError),
        };

        let (m, n) = (self.n_rows, self.n_vars);
        let (z, s, x_c) = (self.clarabel.z(), self.clarabel.s(), self.clarabel.x());
        if z.len() != m + 2 * n || s.len() != z.len() || x_c.len() != n {
            return failed(QpStatus::NumericalError);
        }
        let (z_rows, z_bounds) = z.split_at(m);
        let (z_upper, z_lower) = z_bounds.split_at(n);
        let mut candidate = VarVector::zeros();
        let mut lower = VarVector::zeros();
        let mut upper = VarVector::zeros();
        for j in 0..n {
            candidate[j] = x_c.get(j).copied().unwrap_or(f64::NAN);
            lower[j] = z_lower.get(j).copied().unwrap_or(f64::NAN);
            upper[j] = z_upper.get(j).copied().unwrap_or(f64::NAN);
        }
        // Check before clamping: f64::max would turn a NaN into 0.
        let finite = candidate
            .iter()
            .chain(lower.iter())
            .chain(upper.iter())
            .all(|v| v.is_finite())
            && z_rows.iter().all(|v| v.is_finite());
        for (dst, src) in self.candidate_rows.iter_mut().zip(z_rows.iter()) {
            *dst = src.max(0.0);
        }
        if !finite {
            return failed(QpStatus::NumericalError);
        }
        lower.apply(|v| *v = v.max(0.0));
        upper.apply(|v| *v = v.max(0.0));
        let point = KktPoint {
            x: &candidate,
            row_multipliers: &self.candidate_rows,
            lower_multipliers: &lower,
            upper_multipliers: &upper,
        };
        let residuals = kkt_residuals(problem, &self.p_sym, &point);
        if status == QpStatus::AlmostSolved {
            let stationarity_limit =
                ALMOST_SOLVED_MAX_STATIONARITY_REL * (1.0 + problem.gradient.amax());
            if residuals.max_violation > ALMOST_SOLVED_MAX_VIOLATION
                || residuals.stationarity > stationarity_limit
            {
                return failed(QpStatus::NumericalError);
            }
        }

        // Accepted: store the answer and take Clarabel's active set (z > s).
        *x = candidate;
        let accepted = &mut self.accepted;
        accepted.lower = lower;
        accepted.upper = upper;
        for (dst, src) in accepted
            .row_multipliers
            .iter_mut()
            .zip(self.candidate_rows.iter())
        {
            *dst = *src;
        }
        let (s_rows, s_bounds) = s.split_at(m);
        let (s_upper, s_lower) = s_bounds.split_at(n);
        for ((active, zi), si) in accepted.rows.iter_mut().zip(z_rows).zip(s_rows) {
            *active = zi > si;
        }
        for (j, state) in accepted.bounds.iter_mut().enumerate() {
            let (zl, sl) = (
                z_lower.get(j).copied().unwrap_or(0.0),
                s_lower.get(j).copied().unwrap_or(1.0),
            );
            let (zu, su) = (
                z_upper.get(j).copied().unwrap_or(0.0),
                s_upper.get(j).copied().unwrap_or(1.0),
            );
            *state = match (zl > sl, zu > su) {
                (true, true) if zu > zl => BoundState::Upper,
                (true, _) => BoundState::Lower,
                (false, true) => BoundState::Upper,
                (false, false) => BoundState::Free,
            };
        }
        QpOutcome {
            status,
            path: SolvePath::Clarabel,
            iterations,
            corrections,
            stationarity_residual: residuals.stationarity,
            max_violation: residuals.max_violation,
        }
    }

    /// The last solve's multipliers with the answer `x`, as one KKT point.
    #[must_use]
    pub fn answer<'a>(&'a self, x: &'a VarVector) -> KktPoint<'a> {
        KktPoint {
            x,
            row_multipliers: self.row_multipliers(),
            lower_multipliers: self.lower_multipliers(),
            upper_multipliers: self.upper_multipliers(),
        }
    }

    /// Row multipliers λ ≥ 0 of the last accepted solution (m).
    pub fn row_multipliers(&self) -> &[f64] {
        &self.accepted.row_multipliers
    }

    /// Lower-bound multipliers μ_lb ≥ 0 of the last accepted solution.
    pub fn lower_multipliers(&self) -> &VarVector {
        &self.accepted.lower
    }

    /// Upper-bound multipliers μ_ub ≥ 0 of the last accepted solution.
    pub fn upper_multipliers(&self) -> &VarVector {
        &self.accepted.upper
    }

    /// Rows active in the last accepted solution (the next warm start), m entries.
    pub fn active_rows(&self) -> &[bool] {
        &self.accepted.rows
    }

    /// Turns the warm path on or off (off: Clarabel every tick, for benchmarks and
    /// the differential test).
    pub fn set_warm_start_enabled(&mut self, on: bool) {
        self.settings.warm_start_enabled = on;
    }

    /// The settings in use.
    pub fn settings(&self) -> &SolverSettings {
        &self.settings
    }

    /// Selects the backend of the hard QP (benchmarks and differential tests
    /// run both on one problem stream).
    pub fn set_backend(&mut self, backend: SolverBackend) {
        self.settings.backend = backend;
    }

    /// How often the `active_set` backend fell back to Clarabel (expected never).
    pub fn fallbacks(&self) -> FallbackCounts {
        self.fallbacks
    }
}

/// Solves of the `active_set` backend that ended on Clarabel, since setup.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct FallbackCounts {
    /// Hard QPs (iteration cap, failed factorisation or certificate).
    pub hard: u64,
    /// Relaxed QPs.
    pub relaxed: u64,
}

#[cfg(test)]
mod tests;
