//! Settings, statuses and the per-solve outcome of the QP solver layer.
//!
//! A solve never fails with an `Err`: it reports a `Copy` status and the path it
//! took (telemetry publishes both). Only setup can fail, with [`QpSetupError`].

use thiserror::Error;

/// Which solver answers the hard QP.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SolverBackend {
    /// The dual active-set solver (Goldfarb–Idnani), warm-started from the previous
    /// tick's active set; Clarabel only as the last resort on a numerical failure.
    #[default]
    ActiveSet,
    /// Clarabel, behind the certified warm start of issue 5 (the path before issue 12).
    Clarabel,
}

/// Solver settings, from the `[solver]` table of the controller config.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSettings {
    /// Backend of the hard QP (`solver.backend`).
    pub backend: SolverBackend,
    /// Clarabel iteration limit per solve (bounds the solve time; no time limit is
    /// used because Clarabel's counts its setup too).
    pub max_iter: u32,
    /// Clarabel primal/dual feasibility tolerance (relative).
    pub tol_feas: f64,
    /// Clarabel absolute duality-gap tolerance.
    pub tol_gap_abs: f64,
    /// Clarabel relative duality-gap tolerance.
    pub tol_gap_rel: f64,
    /// Warm path: largest accepted stationarity residual ‖Px+g−Cᵀλ−μ_lb+μ_ub‖∞
    /// (objective-gradient units), also the tolerance on negative multipliers.
    pub warm_tol_stationarity: f64,
    /// Warm path: largest accepted violation of a row or bound (row units, rad/s for
    /// bounds).
    pub warm_tol_feasibility: f64,
    /// Warm path: most active-set corrections tried before calling Clarabel.
    pub warm_max_corrections: u32,
    /// Try the certified warm start before Clarabel.
    pub warm_start_enabled: bool,
    /// Active-set backend: most steps (adds, drops, dual steps) per solve before
    /// giving up and falling back to Clarabel (counted).
    pub active_set_max_iter: u32,
    /// Active-set backend: largest accepted violation of a row or bound (row
    /// units, rad/s for bounds); a constraint violated by more is added.
    pub active_set_tol_feasibility: f64,
    /// ℓ1 weight ρ of a slack in the relaxed QP (objective units per m/s of
    /// violation), multiplied by the problem's scale `1 + ‖g‖∞ + max|P|`. The
    /// relaxed optimum equals the hard one whenever the hard QP is feasible and
    /// every row multiplier is below ρ (exact penalty).
    pub relaxed_weight_l1: f64,
    /// Quadratic weight ε of a slack in the relaxed QP (objective units per
    /// (m/s)²): keeps its Hessian positive definite; zero at s = 0, so it does
    /// not spoil the exactness of the ℓ1 term.
    pub relaxed_weight_quadratic: f64,
}

impl Default for SolverSettings {
    /// The values of `config/robots/coman.toml` `[solver]`, warm start on.
    fn default() -> Self {
        Self {
            backend: SolverBackend::ActiveSet,
            max_iter: 50,
            tol_feas: 1e-8,
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
            warm_tol_stationarity: 1e-9,
            warm_tol_feasibility: 1e-9,
            warm_max_corrections: 4,
            warm_start_enabled: true,
            active_set_max_iter: 200,
            active_set_tol_feasibility: 1e-10,
            relaxed_weight_l1: 1e4,
            relaxed_weight_quadratic: 1.0,
        }
    }
}

/// Result status of one solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QpStatus {
    /// Optimal within the configured tolerances (warm certificate or Clarabel).
    Solved,
    /// Clarabel reached reduced accuracy and our own residual check accepted it.
    AlmostSolved,
    /// The constraints cannot all hold (a solver's certificate). With path
    /// [`SolvePath::Relaxed`] the solution of the relaxed QP is returned.
    Infeasible,
    /// Clarabel failed numerically, or its answer failed the residual check.
    NumericalError,
    /// Clarabel hit `max_iter`.
    IterationLimit,
    /// Non-finite data, lb > ub or a shape mismatch: Clarabel was not called.
    InvalidInput,
}

impl QpStatus {
    /// True when the solution vector is the hard QP's optimum (Solved or
    /// AlmostSolved). A relaxed answer is Infeasible: see [`QpOutcome::has_answer`].
    pub fn has_solution(self) -> bool {
        matches!(self, Self::Solved | Self::AlmostSolved)
    }
}

/// Which path produced the answer of a solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolvePath {
    /// The previous active set, certified without change (no active-set step).
    Warm,
    /// From the previous active set (or none, when the warm start is off) after
    /// one or more active-set steps: certified corrections (`clarabel`
    /// backend) or the dual active-set solver's steps (`active_set` backend).
    WarmCorrected,
    /// Clarabel: the `clarabel` backend after the warm path was off or refused,
    /// or the `active_set` backend's last resort after a numerical failure.
    Clarabel,
    /// The hard QP was infeasible (status Infeasible); x solves the relaxed QP:
    /// collision rows softened by penalised slacks, bounds hard.
    Relaxed,
    /// No solution: invalid input or a failed Clarabel solve.
    Failed,
}

/// What one solve did, for telemetry and fault handling.
#[derive(Clone, Copy, Debug)]
pub struct QpOutcome {
    /// Result status.
    pub status: QpStatus,
    /// Path that produced the answer.
    pub path: SolvePath,
    /// Clarabel interior-point iterations (0 when the warm path accepted).
    pub iterations: u32,
    /// Active-set steps: the certified warm path's corrections (tried, accepted
    /// or not) on the `clarabel` backend; the dual active-set solver's adds,
    /// drops and dual steps on the `active_set` backend (hard and relaxed solves).
    pub corrections: u32,
    /// ‖Px+g−Cᵀλ−μ_lb+μ_ub‖∞ of the returned answer (0 when there is none, and
    /// for a relaxed answer, which has no hard multipliers).
    pub stationarity_residual: f64,
    /// Largest violation of a row or bound of the hard QP by the returned answer
    /// (0 when none; for a relaxed answer, how far it gives up a row).
    pub max_violation: f64,
}

impl QpOutcome {
    /// True when x is to be used: the hard optimum, or the relaxed answer.
    pub fn has_answer(&self) -> bool {
        self.status.has_solution() || self.path == SolvePath::Relaxed
    }

    /// An outcome without a solution.
    pub(crate) fn failed(status: QpStatus, iterations: u32, corrections: u32) -> Self {
        Self {
            status,
            path: SolvePath::Failed,
            iterations,
            corrections,
            stationarity_residual: 0.0,
            max_violation: 0.0,
        }
    }
}

/// Why the solver could not be set up.
#[derive(Debug, Error)]
pub enum QpSetupError {
    /// A setting is out of range.
    #[error("solver setting `{key}` = {value} is invalid: {reason}")]
    InvalidSetting {
        /// Name of the `[solver]` key.
        key: &'static str,
        /// Offending value.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
    /// The variable count is 0 or above the capacity.
    #[error("a QP over {n_vars} variables: the solver takes 1 to {max}", max = super::problem::MAX_VARS)]
    Variables {
        /// Variables asked for.
        n_vars: usize,
    },
    /// Clarabel refused its settings or the problem layout.
    #[error("Clarabel setup failed for {n_rows} rows: {reason}")]
    Clarabel {
        /// Number of inequality rows asked for.
        n_rows: usize,
        /// Clarabel's own message.
        reason: String,
    },
    /// Clarabel's data updates would be refused (presolve or zero dropping active).
    #[error("Clarabel refuses in-place data updates with these settings")]
    UpdatesRefused,
}

impl QpSetupError {
    /// `value` of the setting `key` if it is finite and > 0 (a tolerance or weight).
    pub(crate) fn positive(key: &'static str, value: f64) -> Result<f64, Self> {
        Self::checked(key, value, value > 0.0, "must be finite and > 0")
    }

    /// `value` of the setting `key` if it is finite and ≥ 0.
    pub(crate) fn non_negative(key: &'static str, value: f64) -> Result<f64, Self> {
        Self::checked(key, value, value >= 0.0, "must be finite and ≥ 0")
    }

    /// `n` of the iteration limit `key` if it allows at least one iteration.
    pub(crate) fn iterations(key: &'static str, n: u32) -> Result<u32, Self> {
        if n == 0 {
            return Err(Self::InvalidSetting {
                key,
                value: 0.0,
                reason: "must be ≥ 1",
            });
        }
        Ok(n)
    }

    fn checked(key: &'static str, value: f64, ok: bool, reason: &'static str) -> Result<f64, Self> {
        if value.is_finite() && ok {
            Ok(value)
        } else {
            Err(Self::InvalidSetting { key, value, reason })
        }
    }
}

/// Largest constraint violation (row units, rad/s for bounds) accepted from a
/// Clarabel `AlmostSolved` answer: 1e-6 rad/s moves a joint 5 nrad in a 5 ms tick.
pub const ALMOST_SOLVED_MAX_VIOLATION: f64 = 1e-6;

/// Largest stationarity residual accepted from a Clarabel `AlmostSolved` answer,
/// relative to `1 + ‖g‖∞`.
pub const ALMOST_SOLVED_MAX_STATIONARITY_REL: f64 = 1e-6;
