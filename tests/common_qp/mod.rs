//! The differential check of issue 12, shared by `qp_differential.rs` (random
//! QPs) and `scenario_qp.rs` (every scenario tick): the `active_set` backend
//! against Clarabel at 1e-10 and at 1e-12.
//!
//! Per problem, where the backend answers Solved:
//! - constraint violation ≤ 1e-9;
//! - KKT: stationarity within the certificate's tolerance, multipliers ≥ 0;
//! - objective ≤ Clarabel's (1e-10) + 1e-9;
//! - within 1e-6 of Clarabel's (1e-12) answer — or, where Clarabel sits further
//!   away, the whole distance is Clarabel's own inaccuracy: with the certified
//!   (x*, λ*) and μ = λ_min(P), every x obeys
//!   L(x, λ*) − f(x*) ≥ ½μ‖x − x*‖² (L the Lagrangian), which bounds how far
//!   Clarabel's answer can be from the unique optimum x*, given also what
//!   rounding does to the objectives (1e-13 relative): where μ is tiny (the
//!   Tikhonov term down to 1e-6) a 1e-6 move changes the objective by less
//!   than that, and the optimum is unique only in exact arithmetic. Those
//!   cases are counted and printed.
//!
//! Where it answers Relaxed (hard QP infeasible): Clarabel must call the hard QP
//! infeasible too, the answer must stay inside the bounds, and it must match
//! Clarabel's relaxed solve (same objective up to 1e-8 relative, same x up to
//! 1e-6 or the same strong-convexity bound). Where Clarabel itself fails at
//! 1e-12 the 1e-10 answer is the reference (counted); where it fails at both on
//! a relaxed QP, only the bounds are checked (counted). Anything else fails.
#![allow(dead_code)]

use sidestep::qp::solver::{kkt_residuals, max_violation};
use sidestep::qp::{
    QpOutcome, QpProblem, QpSolver, QpStatus, RelaxedWeights, SolvePath, SolverBackend,
    SolverSettings, VarMatrix, VarVector,
};

/// Clarabel-only settings at `tolerance`.
pub fn clarabel_settings(tolerance: f64) -> SolverSettings {
    SolverSettings {
        backend: SolverBackend::Clarabel,
        warm_start_enabled: false,
        max_iter: 200,
        tol_feas: tolerance,
        tol_gap_abs: tolerance,
        tol_gap_rel: tolerance,
        ..SolverSettings::default()
    }
}

/// The backend under test and its two Clarabel references, for one row count.
pub struct Bench {
    pub under_test: QpSolver,
    loose: QpSolver,
    tight: QpSolver,
    p_sym: VarMatrix,
    x: VarVector,
    x_loose: VarVector,
    x_tight: VarVector,
}

impl Bench {
    /// The backend's answer to the last checked problem.
    pub fn last_x(&self) -> &VarVector {
        &self.x
    }

    pub fn new(n_vars: usize, n_rows: usize, settings: &SolverSettings) -> Self {
        Self {
            under_test: QpSolver::new(n_vars, n_rows, settings).expect("setup"),
            loose: QpSolver::new(n_vars, n_rows, &clarabel_settings(1e-10)).expect("setup"),
            tight: QpSolver::new(n_vars, n_rows, &clarabel_settings(1e-12)).expect("setup"),
            p_sym: VarMatrix::zeros(),
            x: VarVector::zeros(),
            x_loose: VarVector::zeros(),
            x_tight: VarVector::zeros(),
        }
    }
}

/// Figures over every checked problem.
#[derive(Debug, Default)]
pub struct Tally {
    pub solves: u64,
    pub warm: u64,
    pub stepped: u64,
    pub clarabel: u64,
    pub relaxed: u64,
    pub hard_fallbacks: u64,
    pub relaxed_fallbacks: u64,
    /// Solves with more than 12 rows within 1e-9 of equality at the optimum.
    pub degenerate_vertices: u64,
    /// Active-set steps per solve: `iterations[k]` solves took k steps.
    pub iterations: Vec<u64>,
    pub worst_violation: f64,
    pub worst_stationarity: f64,
    pub worst_objective_excess: f64,
    pub worst_distance: f64,
    pub beyond_1e6_explained: u64,
    pub tight_reference_failed: u64,
    pub relaxed_reference_failed: u64,
    pub worst_relaxed_objective_excess_rel: f64,
    pub worst_relaxed_distance: f64,
}

impl Tally {
    /// p-quantile of the steps per solve.
    pub fn iteration_quantile(&self, p: f64) -> usize {
        let total: u64 = self.iterations.iter().sum();
        let target = (p * total as f64).ceil() as u64;
        let mut seen = 0;
        for (k, n) in self.iterations.iter().enumerate() {
            seen += n;
            if seen >= target.max(1) {
                return k;
            }
        }
        self.iterations.len().saturating_sub(1)
    }

    pub fn max_iterations(&self) -> usize {
        self.iterations.iter().rposition(|n| *n > 0).unwrap_or(0)
    }

    pub fn merge(&mut self, other: &Tally) {
        self.solves += other.solves;
        self.warm += other.warm;
        self.stepped += other.stepped;
        self.clarabel += other.clarabel;
        self.relaxed += other.relaxed;
        self.hard_fallbacks += other.hard_fallbacks;
        self.relaxed_fallbacks += other.relaxed_fallbacks;
        self.degenerate_vertices += other.degenerate_vertices;
        if self.iterations.len() < other.iterations.len() {
            self.iterations.resize(other.iterations.len(), 0);
        }
        for (a, b) in self.iterations.iter_mut().zip(&other.iterations) {
            *a += b;
        }
        self.worst_violation = self.worst_violation.max(other.worst_violation);
        self.worst_stationarity = self.worst_stationarity.max(other.worst_stationarity);
        self.worst_objective_excess = self
            .worst_objective_excess
            .max(other.worst_objective_excess);
        self.worst_distance = self.worst_distance.max(other.worst_distance);
        self.beyond_1e6_explained += other.beyond_1e6_explained;
        self.tight_reference_failed += other.tight_reference_failed;
        self.relaxed_reference_failed += other.relaxed_reference_failed;
        self.worst_relaxed_objective_excess_rel = self
            .worst_relaxed_objective_excess_rel
            .max(other.worst_relaxed_objective_excess_rel);
        self.worst_relaxed_distance = self
            .worst_relaxed_distance
            .max(other.worst_relaxed_distance);
    }

    pub fn summary(&self) -> String {
        format!(
            "{} solves: {} warm (no step), {} after steps, {} relaxed, {} on Clarabel \
             (fallbacks: {} hard, {} relaxed); {} degenerate vertices (> 12 rows tight); \
             steps per solve p50 {} p99 {} max {}; worst violation {:.1e}, stationarity {:.1e}, \
             objective excess over Clarabel(1e-10) {:.1e}, distance to Clarabel(1e-12) {:.1e} \
             ({} beyond 1e-6, each within Clarabel's own strong-convexity bound); \
             Clarabel(1e-12) failed {} times (1e-10 used), on the relaxed QP at both {} times \
             (not compared); relaxed: objective excess {:.1e} (rel), distance {:.1e}",
            self.solves,
            self.warm,
            self.stepped,
            self.relaxed,
            self.clarabel,
            self.hard_fallbacks,
            self.relaxed_fallbacks,
            self.degenerate_vertices,
            self.iteration_quantile(0.5),
            self.iteration_quantile(0.99),
            self.max_iterations(),
            self.worst_violation,
            self.worst_stationarity,
            self.worst_objective_excess,
            self.worst_distance,
            self.beyond_1e6_explained,
            self.tight_reference_failed,
            self.relaxed_reference_failed,
            self.worst_relaxed_objective_excess_rel,
            self.worst_relaxed_distance,
        )
    }
}

/// What rounding alone can move an objective of size `f` by: the distance
/// bound allows it, since below it two answers cannot be told apart.
fn rounding(f: f64) -> f64 {
    1e-13 * (1.0 + f.abs())
}

/// λ_min of P over the problem's n variables (the padding past n is zero).
fn smallest_eigenvalue(p_sym: &VarMatrix, problem: &QpProblem) -> f64 {
    let n = problem.n_vars();
    p_sym
        .view((0, 0), (n, n))
        .into_owned()
        .symmetric_eigenvalues()
        .min()
}

fn objective(p_sym: &VarMatrix, problem: &QpProblem, x: &VarVector) -> f64 {
    0.5 * x.dot(&(p_sym * x)) + problem.gradient.dot(x)
}

/// f(x) − Σ λ_i (C_i x − c_i) − Σ μ_lb (x − lb) − Σ μ_ub (ub − x).
fn lagrangian(
    p_sym: &VarMatrix,
    problem: &QpProblem,
    x: &VarVector,
    lambda: &[f64],
    mu_lower: &VarVector,
    mu_upper: &VarVector,
) -> f64 {
    let mut l = objective(p_sym, problem, x);
    for (i, li) in lambda.iter().enumerate() {
        let ci: f64 = (0..problem.n_vars())
            .map(|j| problem.rows[(i, j)] * x[j])
            .sum();
        l -= li * (ci - problem.rows_rhs[i]);
    }
    for j in 0..problem.n_vars() {
        l -= mu_lower[j] * (x[j] - problem.lower[j]) + mu_upper[j] * (problem.upper[j] - x[j]);
    }
    l
}

/// The relaxed objective of x (slacks at their optimum s = max(0, c − Cx)).
fn relaxed_objective(
    p_sym: &VarMatrix,
    problem: &QpProblem,
    w: &RelaxedWeights,
    x: &VarVector,
) -> f64 {
    let mut f = objective(p_sym, problem, x);
    for i in 0..problem.n_rows() {
        let ci: f64 = (0..problem.n_vars())
            .map(|j| problem.rows[(i, j)] * x[j])
            .sum();
        let s = (problem.rows_rhs[i] - ci).max(0.0);
        f += w.l1 * s + 0.5 * w.quadratic * s * s;
    }
    f
}

/// Solves `problem` on the backend under test and checks it (see the module
/// header). Returns the backend's outcome, or a description of the failure.
pub fn check(
    bench: &mut Bench,
    problem: &QpProblem,
    tally: &mut Tally,
) -> Result<QpOutcome, String> {
    let before = bench.under_test.fallbacks();
    let outcome = bench.under_test.solve(problem, &mut bench.x);
    let after = bench.under_test.fallbacks();
    tally.hard_fallbacks += after.hard - before.hard;
    tally.relaxed_fallbacks += after.relaxed - before.relaxed;
    tally.solves += 1;
    let steps = outcome.corrections as usize;
    if tally.iterations.len() <= steps {
        tally.iterations.resize(steps + 1, 0);
    }
    tally.iterations[steps] += 1;
    match outcome.path {
        SolvePath::Warm => tally.warm += 1,
        SolvePath::WarmCorrected => tally.stepped += 1,
        SolvePath::Clarabel => tally.clarabel += 1,
        SolvePath::Relaxed => tally.relaxed += 1,
        SolvePath::Failed => return Err(format!("no answer: {outcome:?}")),
    }
    problem.symmetric_hessian_to(&mut bench.p_sym);
    let loose = bench.loose.solve(problem, &mut bench.x_loose);
    let tight = bench.tight.solve(problem, &mut bench.x_tight);
    let p_sym = bench.p_sym;
    let x = bench.x;

    if outcome.path == SolvePath::Relaxed {
        if loose.status != QpStatus::Infeasible && tight.status != QpStatus::Infeasible {
            return Err(format!(
                "infeasible per the active set, Clarabel says {:?} / {:?}",
                loose.status, tight.status
            ));
        }
        for j in 0..problem.n_vars() {
            if !(x[j] >= problem.lower[j] && x[j] <= problem.upper[j]) {
                return Err(format!("relaxed x[{j}] = {} outside its bounds", x[j]));
            }
        }
        let mut x_ref = VarVector::zeros();
        let mut reference = bench.tight.solve_relaxed_only(problem, &mut x_ref);
        if reference.status != QpStatus::Solved {
            tally.tight_reference_failed += 1;
            reference = bench.loose.solve_relaxed_only(problem, &mut x_ref);
        }
        if reference.status != QpStatus::Solved {
            // Clarabel cannot give a reference: the bounds check above is all.
            tally.relaxed_reference_failed += 1;
            return Ok(outcome);
        }
        let w = RelaxedWeights::of(problem, bench.under_test.settings());
        let (f, f_ref) = (
            relaxed_objective(&p_sym, problem, &w, &x),
            relaxed_objective(&p_sym, problem, &w, &x_ref),
        );
        let excess = (f - f_ref) / f_ref.abs().max(1.0);
        // The relaxed objective is dominated by ρ Σ s (ρ ~ 1e4 × the task scale),
        // so rounding alone moves it by ~1e-10 relative.
        if excess > 1e-8 {
            return Err(format!("relaxed objective {f} above Clarabel's {f_ref}"));
        }
        let d = (x - x_ref).amax();
        if d > 1e-6 {
            // Strong convexity of the relaxed objective in x (μ = λ_min(P)) and
            // optimality of ours bound how far Clarabel's can be, up to its own excess.
            let mu = smallest_eigenvalue(&p_sym, problem);
            let bound = (2.0 * ((f_ref - f).max(0.0) + rounding(f)) / mu).sqrt();
            if !(mu > 0.0 && d <= bound * (1.0 + 1e-6) + 1e-12) {
                return Err(format!(
                    "relaxed answers differ by {d:.3e}, beyond Clarabel's own bound {bound:.3e}"
                ));
            }
            tally.beyond_1e6_explained += 1;
        }
        tally.worst_relaxed_objective_excess_rel =
            tally.worst_relaxed_objective_excess_rel.max(excess);
        tally.worst_relaxed_distance = tally.worst_relaxed_distance.max(d);
        return Ok(outcome);
    }

    if !outcome.status.has_solution() {
        return Err(format!("unexpected outcome {outcome:?}"));
    }
    if !loose.status.has_solution() {
        return Err(format!("Clarabel (1e-10) did not solve: {loose:?}"));
    }
    let x_ref = if tight.status.has_solution() {
        bench.x_tight
    } else {
        tally.tight_reference_failed += 1;
        bench.x_loose
    };
    let violation = max_violation(problem, &x);
    if violation > 1e-9 {
        return Err(format!("violation {violation:e}"));
    }
    let solver = &bench.under_test;
    let r = kkt_residuals(problem, &p_sym, &solver.answer(&x));
    let settings = solver.settings();
    if r.stationarity > settings.warm_tol_stationarity * (1.0 + problem.gradient.amax()) {
        return Err(format!("stationarity {:e}", r.stationarity));
    }
    if r.min_multiplier < 0.0 {
        return Err(format!("multiplier {:e}", r.min_multiplier));
    }
    let f = objective(&p_sym, problem, &x);
    let excess = f - objective(&p_sym, problem, &bench.x_loose);
    if excess > 1e-9 {
        return Err(format!("objective above Clarabel's (1e-10) by {excess:e}"));
    }
    let d = (x - x_ref).amax();
    if d > 1e-6 {
        let mu = smallest_eigenvalue(&p_sym, problem);
        let l_ref = lagrangian(
            &p_sym,
            problem,
            &x_ref,
            solver.row_multipliers(),
            solver.lower_multipliers(),
            solver.upper_multipliers(),
        );
        let bound = (2.0 * ((l_ref - f).max(0.0) + rounding(f)) / mu).sqrt();
        if !(mu > 0.0 && d <= bound * (1.0 + 1e-6) + 1e-12) {
            return Err(format!(
                "{d:.3e} from Clarabel's answer, beyond its own bound {bound:.3e} (μ {mu:.1e})"
            ));
        }
        tally.beyond_1e6_explained += 1;
    }
    let tight_rows = (0..problem.n_rows())
        .filter(|&i| {
            let ci: f64 = (0..problem.n_vars())
                .map(|j| problem.rows[(i, j)] * x[j])
                .sum();
            problem.rows.row(i).iter().any(|v| *v != 0.0)
                && (ci - problem.rows_rhs[i]).abs() <= 1e-9
        })
        .count();
    tally.degenerate_vertices += u64::from(tight_rows > problem.n_vars());
    tally.worst_violation = tally.worst_violation.max(violation);
    tally.worst_stationarity = tally.worst_stationarity.max(r.stationarity);
    tally.worst_objective_excess = tally.worst_objective_excess.max(excess);
    tally.worst_distance = tally.worst_distance.max(d);
    Ok(outcome)
}
