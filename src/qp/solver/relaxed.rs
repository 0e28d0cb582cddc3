//! The relaxed QP (issue 8 item 5): what the tick publishes when the hard QP is
//! infeasible. Every row is softened by a slack s ≥ 0, the bounds stay hard:
//!
//! `min ½xᵀPx + gᵀx + ρ Σ sᵢ + ½ε Σ sᵢ²  s.t.  C x + s ≥ c,  s ≥ 0,  lb ≤ x ≤ ub`.
//!
//! Feasible by construction whenever lb ≤ ub (take any x in the box and
//! s = max(0, c − Cx)), and strictly convex. The ℓ1 term is an exact penalty:
//! if the hard QP is feasible and every row multiplier is below ρ, the relaxed
//! optimum is the hard optimum with s = 0 (the quadratic term has zero slope at
//! s = 0, so it does not change that). ρ is scaled with the problem so that it
//! stays far above every task: a row is given up only as far as the joint
//! bounds force it, and the remaining violation is spread to minimise ρ Σ s.

use super::problem::QpProblem;
use super::types::SolverSettings;

/// The slack weights of one relaxed solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RelaxedWeights {
    /// ρ: ℓ1 weight (objective units per m/s of row violation).
    pub l1: f64,
    /// ε: quadratic weight (objective units per (m/s)²).
    pub quadratic: f64,
}

impl RelaxedWeights {
    /// ρ = `relaxed_weight_l1` · (1 + ‖g‖∞ + max|Pᵢⱼ|), ε = `relaxed_weight_quadratic`.
    /// The scale follows the task terms (g = −Aᵀb, P = AᵀA), so the penalty stays
    /// the same multiple of them whatever the gains.
    pub fn of(problem: &QpProblem, settings: &SolverSettings) -> Self {
        let mut p_max: f64 = 0.0;
        for j in 0..problem.n_vars() {
            for i in 0..=j {
                p_max = p_max.max(problem.hessian[(i, j)].abs());
            }
        }
        let scale = 1.0 + problem.gradient.amax() + p_max;
        Self {
            l1: settings.relaxed_weight_l1 * scale,
            quadratic: settings.relaxed_weight_quadratic,
        }
    }
}
