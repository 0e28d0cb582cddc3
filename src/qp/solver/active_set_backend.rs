//! The `active_set` backend: the tick's QP and its relaxed form on the dual
//! active-set solver of `dual/`, with every buffer sized at setup.
//!
//! Rows that are disabled (all coefficients zero, c ≤ 0: always satisfied) are
//! left out before the solve, so a tick pays only for the pairs within d_i; the
//! others keep their slot in the problem. Two solver instances: the hard QP
//! over the n joint velocities, and the relaxed QP over [q̇ (n); s (k)] with a
//! slack per live row (capacity n + m), so the relaxed solve allocates nothing
//! either. No allocation after `new`, no panic.

use super::active_set::{BoundState, SolutionState};
use super::dual::{ConstraintView, DualActiveSet, DualResult, DualSettings, DualStatus, Kind};
use super::problem::{QpProblem, VarMatrix, VarVector, MAX_VARS};
use super::relaxed::RelaxedWeights;

/// The hard and relaxed instances and the live-row buffers.
pub(crate) struct ActiveSetBackend {
    hard: DualActiveSet,
    relaxed: DualActiveSet,
    /// Problem row index of each live row.
    live: Vec<usize>,
    /// Per problem row: the OR of its coefficients' bits, sign dropped.
    nonzero: Vec<u64>,
    /// Live rows' coefficients, row-major (k × n).
    coeffs: Vec<f64>,
    /// Variables n of the problems this backend solves.
    n: usize,
    /// Live rows' right-hand sides.
    rhs: Vec<f64>,
    n_live: usize,
    /// Warm set as constraint indices.
    warm: Vec<usize>,
}

impl ActiveSetBackend {
    /// Buffers for `n_vars` variables (clamped to the capacity) and `n_rows`
    /// rows. Setup code: allocates.
    pub(crate) fn new(n_vars: usize, n_rows: usize) -> Self {
        let n = n_vars.clamp(1, MAX_VARS);
        Self {
            hard: DualActiveSet::new(n, n_rows + 2 * n),
            relaxed: DualActiveSet::new(n + n_rows, 2 * n_rows + 2 * n),
            live: vec![0; n_rows],
            nonzero: vec![0; n_rows],
            coeffs: vec![0.0; n_rows * n],
            n,
            rhs: vec![0.0; n_rows],
            n_live: 0,
            warm: Vec::with_capacity(2 * n_rows + 2 * n),
        }
    }

    /// Copies the rows in use (any nonzero coefficient, or c > 0) row-major.
    /// Reads C column by column, in its storage order: per row, an OR of its
    /// coefficients' bits without the sign (zero iff every one is ±0), which
    /// the compiler vectorises.
    fn load_rows(&mut self, problem: &QpProblem) {
        let m = problem
            .rows
            .nrows()
            .min(problem.rows_rhs.len())
            .min(self.live.len())
            .min(self.nonzero.len());
        let nonzero = &mut self.nonzero[..m];
        nonzero.fill(0);
        let data = problem.rows.as_slice();
        let stride = problem.rows.nrows();
        let n = self.n;
        for j in 0..n {
            let Some(column) = data.get(j * stride..j * stride + m) else {
                break;
            };
            for (u, v) in nonzero.iter_mut().zip(column) {
                *u |= v.to_bits() << 1;
            }
        }
        let mut k = 0;
        for (i, (bits, c)) in nonzero.iter().zip(problem.rows_rhs.iter()).enumerate() {
            if *bits == 0 && *c <= 0.0 {
                continue;
            }
            self.live[k] = i;
            self.rhs[k] = *c;
            for j in 0..n {
                self.coeffs[k * n + j] = data.get(j * stride + i).copied().unwrap_or(0.0);
            }
            k += 1;
        }
        self.n_live = k;
    }

    /// ‖P x + g − Σ u n‖∞ of the last hard solve over its live constraints (the
    /// other rows are disabled: zero multiplier, always satisfied).
    pub(crate) fn hard_stationarity(&mut self, problem: &QpProblem) -> f64 {
        let view = view_of(
            &self.coeffs,
            &self.rhs,
            problem,
            (self.n, self.n_live),
            false,
        );
        self.hard.stationarity(&view)
    }

    /// Solves the hard QP from the warm set `start` (None: cold). On Optimal, x
    /// and `state` (active set and multipliers, every row and bound) hold the
    /// answer; the caller certifies it.
    pub(crate) fn solve_hard(
        &mut self,
        problem: &QpProblem,
        start: Option<&SolutionState>,
        settings: &DualSettings,
        x: &mut VarVector,
        state: &mut SolutionState,
    ) -> DualResult {
        self.load_rows(problem);
        let n = self.n;
        let (h, g) = self.hard.data_mut(n);
        // P's upper triangle, mirrored straight into the solver's buffer.
        if h.len() == n * n {
            for col in 0..n {
                for row in 0..=col {
                    let v = problem.hessian[(row, col)];
                    h[col * n + row] = v;
                    h[row * n + col] = v;
                }
            }
        }
        for (dst, src) in g.iter_mut().zip(problem.gradient.iter()) {
            *dst = *src;
        }
        self.warm.clear();
        let view = view_of(&self.coeffs, &self.rhs, problem, (n, self.n_live), false);
        let live = self.live.get(..self.n_live).unwrap_or(&[]);
        push_warm_set(&view, live, start, &mut self.warm);
        let dual = self.hard.solve(&view, &self.warm, settings);
        if dual.status == DualStatus::Optimal {
            for (dst, src) in x.iter_mut().zip(self.hard.x()) {
                *dst = *src;
            }
            write_state(&view, &self.live, &self.hard, state);
        }
        dual
    }

    /// Solves the relaxed QP (see `relaxed.rs`) from every slack at zero plus
    /// the warm set `start`. On Optimal writes x
    /// (clamped into [lb, ub], which the solver meets to its tolerance) and
    /// returns the stationarity residual of the relaxed problem too.
    pub(crate) fn solve_relaxed(
        &mut self,
        problem: &QpProblem,
        p_sym: &VarMatrix,
        weights: &RelaxedWeights,
        start: Option<&SolutionState>,
        settings: &DualSettings,
        x: &mut VarVector,
    ) -> (DualResult, f64) {
        self.load_rows(problem);
        let k = self.n_live;
        let n_x = self.n;
        let n = n_x + k;
        let (h, g) = self.relaxed.data_mut(n);
        if h.len() != n * n || g.len() != n {
            return (
                DualResult {
                    status: DualStatus::Numerical,
                    iterations: 0,
                    warm_unchanged: false,
                    max_violation: 0.0,
                },
                f64::INFINITY,
            );
        }
        h.fill(0.0);
        for col in 0..n_x {
            for row in 0..n_x {
                h[col * n + row] = p_sym[(row, col)];
            }
        }
        for i in n_x..n {
            h[i * n + i] = weights.quadratic;
        }
        for (dst, src) in g.iter_mut().zip(problem.gradient.iter()).take(n_x) {
            *dst = *src;
        }
        for v in g.iter_mut().skip(n_x) {
            *v = weights.l1;
        }
        let view = view_of(&self.coeffs, &self.rhs, problem, (n_x, k), true);
        // Warm set: every slack at zero (the relaxed QP then starts as the hard
        // one, and gives up rows by dropping their slack bound), plus the last
        // hard active set.
        self.warm.clear();
        for i in 0..k {
            if self.warm.len() < self.warm.capacity() {
                self.warm.push(view.index(Kind::Slack(i)));
            }
        }
        let live = self.live.get(..k).unwrap_or(&[]);
        push_warm_set(&view, live, start, &mut self.warm);
        let dual = self.relaxed.solve(&view, &self.warm, settings);
        let mut stationarity = f64::INFINITY;
        if dual.status == DualStatus::Optimal {
            stationarity = self.relaxed.stationarity(&view);
            for (j, (dst, src)) in x.iter_mut().zip(self.relaxed.x()).enumerate().take(n_x) {
                *dst = src.clamp(problem.lower[j], problem.upper[j]);
            }
        }
        (dual, stationarity)
    }
}

/// Appends the active rows and bounds of `start` as constraint indices of
/// `view` (never beyond the capacity of `warm`: no allocation).
/// The constraints of `problem` as the dual solver sees them: `n_rows` loaded
/// rows (`coeffs`, `rhs`), then the bounds; `relaxed` adds one slack per row.
fn view_of<'a>(
    coeffs: &'a [f64],
    rhs: &'a [f64],
    problem: &'a QpProblem,
    shape: (usize, usize),
    relaxed: bool,
) -> ConstraintView<'a> {
    ConstraintView::new(coeffs, rhs, &problem.lower, &problem.upper, shape, relaxed)
}

fn push_warm_set(
    view: &ConstraintView<'_>,
    live: &[usize],
    start: Option<&SolutionState>,
    warm: &mut Vec<usize>,
) {
    let Some(start) = start else { return };
    for (pos, &row) in live.iter().enumerate() {
        if start.rows.get(row).copied().unwrap_or(false) && warm.len() < warm.capacity() {
            warm.push(view.index(Kind::Row(pos)));
        }
    }
    for (j, bound) in start.bounds.iter().enumerate() {
        let kind = match bound {
            BoundState::Free => continue,
            BoundState::Lower => Kind::Lower(j),
            BoundState::Upper => Kind::Upper(j),
        };
        if warm.len() < warm.capacity() {
            warm.push(view.index(kind));
        }
    }
}

/// The active set and multipliers of the hard instance, over every row and bound.
fn write_state(
    view: &ConstraintView<'_>,
    live: &[usize],
    solver: &DualActiveSet,
    state: &mut SolutionState,
) {
    state.rows.iter_mut().for_each(|a| *a = false);
    state.row_multipliers.iter_mut().for_each(|l| *l = 0.0);
    state.bounds = [BoundState::Free; MAX_VARS];
    state.lower = VarVector::zeros();
    state.upper = VarVector::zeros();
    for (&c, &u) in solver.active().iter().zip(solver.multipliers()) {
        let u = u.max(0.0);
        match view.kind(c) {
            Kind::Row(pos) => {
                if let Some(&row) = live.get(pos) {
                    if let Some(a) = state.rows.get_mut(row) {
                        *a = true;
                    }
                    if let Some(l) = state.row_multipliers.get_mut(row) {
                        *l = u;
                    }
                }
            }
            Kind::Slack(_) => {}
            Kind::Lower(j) if j < MAX_VARS => {
                state.bounds[j] = BoundState::Lower;
                state.lower[j] = u;
            }
            Kind::Upper(j) if j < MAX_VARS => {
                state.bounds[j] = BoundState::Upper;
                state.upper[j] = u;
            }
            Kind::Lower(_) | Kind::Upper(_) => {}
        }
    }
}
