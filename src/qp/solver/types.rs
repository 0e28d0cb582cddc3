//! Settings, statuses and the per-solve outcome of the QP solver layer.
//!
//! A solve never fails with an `Err`: it reports a `Copy` status and the path it
//! took (telemetry publishes both). Only setup can fail, with [`QpSetupError`].

use thiserror::Error;

/// Solver settings, from the `[solver]` table of the controller config.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSettings {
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
}

impl Default for SolverSettings {
    /// The values of `config/coman.toml` `[solver]`, warm start on.
    fn default() -> Self {
        Self {
            max_iter: 50,
            tol_feas: 1e-8,
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
            warm_tol_stationarity: 1e-9,
            warm_tol_feasibility: 1e-9,
            warm_max_corrections: 4,
            warm_start_enabled: true,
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
    /// The constraints cannot all hold (Clarabel's certificate).
    Infeasible,
    /// Clarabel failed numerically, or its answer failed the residual check.
    NumericalError,
    /// Clarabel hit `max_iter`.
    IterationLimit,
    /// Non-finite data, lb > ub or a shape mismatch: Clarabel was not called.
    InvalidInput,
}

impl QpStatus {
    /// True when the solution vector is meaningful (Solved or AlmostSolved).
    pub fn has_solution(self) -> bool {
        matches!(self, Self::Solved | Self::AlmostSolved)
    }
}

/// Which path produced the answer of a solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolvePath {
    /// The previous active set, certified without change.
    Warm,
    /// The previous active set after one or more certified corrections.
    WarmCorrected,
    /// Clarabel (the warm path was off or refused).
    Clarabel,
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
    /// Warm-path active-set corrections tried (accepted or not).
    pub corrections: u32,
    /// ‖Px+g−Cᵀλ−μ_lb+μ_ub‖∞ of the returned answer (0 when there is none).
    pub stationarity_residual: f64,
    /// Largest violation of a row or bound by the returned answer (0 when none).
    pub max_violation: f64,
}

impl QpOutcome {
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
