//! KKT residuals of a candidate answer, with the multiplier convention of the
//! solver layer: `P x + g − Cᵀλ − μ_lb + μ_ub = 0`, λ, μ_lb, μ_ub ≥ 0.
//!
//! Used to certify the warm path, to check Clarabel's reduced-accuracy answers,
//! and by the tests. Pure arithmetic on caller storage: no allocation, no panic.

use super::problem::{QpProblem, VarMatrix, VarVector};

/// Residuals of one candidate (x, λ, μ_lb, μ_ub).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KktResiduals {
    /// ‖P x + g − Cᵀλ − μ_lb + μ_ub‖∞.
    pub stationarity: f64,
    /// Largest violation of a row (c − C x) or bound (lb − x, x − ub), ≥ 0.
    pub max_violation: f64,
    /// Largest |multiplier × slack| over rows and bounds.
    pub complementarity: f64,
    /// Most negative multiplier (0 when all are ≥ 0), reported as a value ≤ 0.
    pub min_multiplier: f64,
}

/// A candidate primal-dual point (x, λ, μ_lb, μ_ub), borrowed from its owner.
#[derive(Clone, Copy, Debug)]
pub struct KktPoint<'a> {
    /// The primal answer x.
    pub x: &'a VarVector,
    /// λ, one per row; extra entries are ignored, missing ones count as 0.
    pub row_multipliers: &'a [f64],
    /// μ_lb, one per variable.
    pub lower_multipliers: &'a VarVector,
    /// μ_ub, one per variable.
    pub upper_multipliers: &'a VarVector,
}

/// Writes the stationarity residual `P x + g − Cᵀλ − μ_lb + μ_ub` of `point` into
/// `out`; `p_sym` is the symmetric Hessian. Entries past the problem's n are zero.
pub fn stationarity_to(
    problem: &QpProblem,
    p_sym: &VarMatrix,
    point: &KktPoint<'_>,
    out: &mut VarVector,
) {
    let KktPoint {
        x,
        row_multipliers,
        lower_multipliers,
        upper_multipliers,
    } = *point;
    p_sym.mul_to(x, out);
    *out += problem.gradient;
    *out -= lower_multipliers;
    *out += upper_multipliers;
    for (o, column) in out.iter_mut().zip(problem.rows.column_iter()) {
        let ct_lambda: f64 = column
            .iter()
            .zip(row_multipliers.iter())
            .map(|(c, l)| c * l)
            .sum();
        *o -= ct_lambda;
    }
    for o in out.iter_mut().skip(problem.n_vars()) {
        *o = 0.0;
    }
}

/// All KKT residuals of a candidate `point`; `p_sym` is the symmetric Hessian.
pub fn kkt_residuals(problem: &QpProblem, p_sym: &VarMatrix, point: &KktPoint<'_>) -> KktResiduals {
    let mut r = VarVector::zeros();
    stationarity_to(problem, p_sym, point, &mut r);
    let KktPoint {
        x,
        row_multipliers,
        lower_multipliers,
        upper_multipliers,
    } = *point;
    let mut out = KktResiduals {
        stationarity: r.amax(),
        ..KktResiduals::default()
    };
    let mut note = |slack: f64, multiplier: f64| {
        out.max_violation = out.max_violation.max(-slack);
        out.complementarity = out.complementarity.max((slack * multiplier).abs());
        out.min_multiplier = out.min_multiplier.min(multiplier);
    };
    for i in 0..n_checked_rows(problem) {
        let lambda = row_multipliers.get(i).copied().unwrap_or(0.0);
        note(row_dot(problem, i, x) - problem.rows_rhs[i], lambda);
    }
    for j in 0..problem.n_vars() {
        note(x[j] - problem.lower[j], lower_multipliers[j]);
        note(problem.upper[j] - x[j], upper_multipliers[j]);
    }
    out
}

/// Largest constraint violation of `x` alone (rows and bounds), ≥ 0.
pub fn max_violation(problem: &QpProblem, x: &VarVector) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..n_checked_rows(problem) {
        worst = worst.max(problem.rows_rhs[i] - row_dot(problem, i, x));
    }
    for j in 0..problem.n_vars() {
        worst = worst
            .max(problem.lower[j] - x[j])
            .max(x[j] - problem.upper[j]);
    }
    worst
}

/// Rows present in both C and c (they agree for a valid problem).
pub(crate) fn n_checked_rows(problem: &QpProblem) -> usize {
    problem.rows.nrows().min(problem.rows_rhs.len())
}

/// C_i x for a row index below `n_checked_rows`.
pub(crate) fn row_dot(problem: &QpProblem, i: usize, x: &VarVector) -> f64 {
    problem
        .rows
        .row(i)
        .iter()
        .zip(x.iter())
        .map(|(c, v)| c * v)
        .sum()
}
