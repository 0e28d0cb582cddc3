//! A dual active-set QP solver (Goldfarb & Idnani 1983, the family of
//! quadprog, eiquadprog and DAQP) over preallocated storage.
//!
//! Solves `min ½vᵀGv + gᵀv  s.t.  n_cᵀv ≥ b_c` for G positive definite (checked:
//! the Cholesky factorisation refuses anything else). It starts from a dual
//! feasible point — the unconstrained minimum, or the minimum over a warm set
//! of constraints held as equalities after dropping those with negative
//! multipliers — and adds violated constraints one at a time, each step keeping
//! the multipliers ≥ 0 and the working set linearly independent: a primal step
//! along the null space of the active normals, a dual step when the added
//! normal depends on active ones, a drop when a multiplier would turn
//! negative. It stops at the exact optimum (every constraint within `tol`)
//! or with a certificate of infeasibility: a violated constraint whose normal
//! is a nonpositive combination of the active ones (then no point satisfies
//! them all).
//!
//! Anti-cycling. Every full step strictly increases the objective, by
//! t‖d₂‖²(½t + u⁺) > 0 (t > 0 because the added constraint is violated by more
//! than `tol`; u⁺ ≥ 0 is its multiplier before the step), the objective at a
//! dual feasible point depends only on the working set, and between two full
//! steps at most q drops happen (each shrinks the set); so no working set can
//! repeat and the method terminates. Degenerate vertices (more than n
//! constraints through the optimum, e.g. > 12 active rows for COMAN) cannot stall it
//! either: a dependent constraint is handled by a dual step and a drop, never
//! added, so the set stays independent. To make the choices deterministic,
//! ties go to the lowest index: the most violated
//! constraint with the lowest index is added, and the blocking multiplier with
//! the lowest position is dropped. Rounding is what could still loop, so the
//! iteration cap (`max_iter`) ends the solve with `IterationLimit`; the caller
//! then falls back (counted).
//!
//! No allocation after `new`, no panic: every buffer index stays below the
//! sizes checked at the start of `solve`.

// Dense triangular updates index several arrays by one counter: range loops
// say what the algebra says.
#![allow(clippy::needless_range_loop)]

mod constraints;
mod factor;

pub(crate) use constraints::{ConstraintView, Kind};
use factor::Factor;

/// Relative size of `Jᵀn`'s null-space part below which a normal counts as
/// dependent on the active ones.
const DEPENDENCE_TOL: f64 = 1e-10;

/// Relative size of a dual-direction entry below which it is treated as zero.
const DUAL_DIRECTION_TOL: f64 = 1e-12;

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum DualStatus {
    /// Every constraint holds within `tol`; multipliers ≥ 0.
    Optimal,
    /// The constraints cannot all hold (certificate found).
    Infeasible,
    /// `max_iter` steps without an answer.
    IterationLimit,
    /// G not positive definite, sizes out of range, or a zero pivot.
    Numerical,
}

/// Result of one solve.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DualResult {
    pub(crate) status: DualStatus,
    /// Adds, drops and dual steps taken (warm-set drops included).
    pub(crate) iterations: u32,
    /// The warm set was kept as it was and no step was needed.
    pub(crate) warm_unchanged: bool,
    /// Optimal: the largest violation of any constraint at x (≤ `tol` for the
    /// inactive ones; rounding for the active ones, which hold with equality).
    pub(crate) max_violation: f64,
}

/// Tolerances and limits of one solve.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DualSettings {
    /// Largest accepted violation of a constraint (its units).
    pub(crate) tol: f64,
    /// Most steps before giving up.
    pub(crate) max_iter: u32,
}

/// The solver and its workspace, sized for `capacity` variables and
/// `max_constraints` constraints.
pub(crate) struct DualActiveSet {
    factor: Factor,
    /// G, n × n column-major (both triangles), filled by the caller.
    hessian: Vec<f64>,
    /// g, filled by the caller.
    gradient: Vec<f64>,
    x: Vec<f64>,
    d: Vec<f64>,
    z: Vec<f64>,
    dual_direction: Vec<f64>,
    multipliers: Vec<f64>,
    work: Vec<f64>,
    work2: Vec<f64>,
    active: Vec<usize>,
    is_active: Vec<bool>,
    n: usize,
}

impl DualActiveSet {
    /// Setup code: allocates every buffer.
    pub(crate) fn new(capacity: usize, max_constraints: usize) -> Self {
        Self {
            factor: Factor::new(capacity),
            hessian: vec![0.0; capacity * capacity],
            gradient: vec![0.0; capacity],
            x: vec![0.0; capacity],
            d: vec![0.0; capacity],
            z: vec![0.0; capacity],
            dual_direction: vec![0.0; capacity],
            multipliers: vec![0.0; capacity + 1],
            work: vec![0.0; capacity],
            work2: vec![0.0; capacity],
            active: vec![0; capacity],
            is_active: vec![false; max_constraints],
            n: 0,
        }
    }

    /// G (n × n column-major, fill both triangles) and g (n) for the next solve.
    /// Returns empty slices if n exceeds the capacity.
    pub(crate) fn data_mut(&mut self, n: usize) -> (&mut [f64], &mut [f64]) {
        if n > self.factor.capacity() {
            return (&mut [], &mut []);
        }
        self.n = n;
        let (h, g) = (&mut self.hessian, &mut self.gradient);
        (
            h.get_mut(..n * n).unwrap_or(&mut []),
            g.get_mut(..n).unwrap_or(&mut []),
        )
    }

    /// The solution (n entries) of the last solve.
    pub(crate) fn x(&self) -> &[f64] {
        self.x.get(..self.n).unwrap_or(&[])
    }

    /// Active constraints of the last solve, in working-set order.
    pub(crate) fn active(&self) -> &[usize] {
        self.active.get(..self.factor.active()).unwrap_or(&[])
    }

    /// Their multipliers (≥ 0 after an Optimal solve).
    pub(crate) fn multipliers(&self) -> &[f64] {
        self.multipliers.get(..self.factor.active()).unwrap_or(&[])
    }

    /// ‖G x + g − Σ u_c n_c‖∞ of the last solve: its stationarity residual.
    pub(crate) fn stationarity(&mut self, cons: &ConstraintView<'_>) -> f64 {
        let n = self.n;
        if n > self.work.len() || cons.n_vars() != n {
            return f64::INFINITY;
        }
        let q = self.factor.active();
        let residual = &mut self.work[..n];
        for (row, r) in residual.iter_mut().enumerate() {
            let mut s = self.gradient[row];
            for col in 0..n {
                s += self.hessian[col * n + row] * self.x[col];
            }
            *r = s;
        }
        for a in 0..q {
            cons.axpy(self.active[a], -self.multipliers[a], residual);
        }
        residual.iter().fold(0.0, |m, v| m.max(v.abs()))
    }

    /// Solves the problem loaded by [`Self::data_mut`] under `cons`, starting
    /// from the constraints `warm` (indices into `cons`; dependent or invalid
    /// ones are skipped).
    pub(crate) fn solve(
        &mut self,
        cons: &ConstraintView<'_>,
        warm: &[usize],
        settings: &DualSettings,
    ) -> DualResult {
        let mut result = DualResult {
            status: DualStatus::Numerical,
            iterations: 0,
            warm_unchanged: true,
            max_violation: 0.0,
        };
        let n = self.n;
        let m = cons.len();
        if n != cons.n_vars() || n > self.factor.capacity() || m > self.is_active.len() {
            return result;
        }
        if !self.factor.reset(n, &self.hessian[..n * n]) {
            return result;
        }
        for flag in self.is_active.iter_mut() {
            *flag = false;
        }
        self.unconstrained_minimum();

        // Warm phase: hold the warm set as equalities, then drop the
        // constraints whose multipliers come out negative, most negative first.
        let mut warm_added = 0;
        for &c in warm {
            if c < m && !self.is_active[c] && self.try_add_to_factor(cons, c) {
                warm_added += 1;
            }
        }
        if warm_added != warm.len() {
            result.warm_unchanged = false;
        }
        if self.factor.active() > 0 {
            loop {
                if !self.face_minimum(cons) {
                    return result;
                }
                let q = self.factor.active();
                let mut worst = (0.0, None);
                for a in 0..q {
                    if self.multipliers[a] < worst.0 {
                        worst = (self.multipliers[a], Some(a));
                    }
                }
                let Some(pos) = worst.1 else { break };
                self.drop_at(pos);
                result.iterations += 1;
                result.warm_unchanged = false;
            }
        }

        // Main phase.
        loop {
            let (candidate, worst_slack) = self.most_violated(cons, m, settings.tol);
            let Some(p) = candidate else {
                result.status = DualStatus::Optimal;
                result.max_violation = (-worst_slack).max(0.0);
                return result;
            };
            result.warm_unchanged = false;
            let mut u_p = 0.0;
            loop {
                if result.iterations >= settings.max_iter {
                    result.status = DualStatus::IterationLimit;
                    return result;
                }
                result.iterations += 1;
                let q = self.factor.active();
                cons.jt_times(p, self.factor.j(), n, &mut self.d[..n]);
                let (tail, total) = tail_and_total(&self.d[..n], q);
                let primal_step_exists =
                    total > 0.0 && tail > DEPENDENCE_TOL * DEPENDENCE_TOL * total;
                // Dual direction r = R⁻¹ d₁ and the step that keeps u ≥ 0.
                if !self
                    .factor
                    .solve_r(&self.d[..q], &mut self.dual_direction[..q])
                {
                    return result;
                }
                let r_scale = self.dual_direction[..q]
                    .iter()
                    .fold(0.0_f64, |s, v| s.max(v.abs()));
                let mut dual_step = (f64::INFINITY, None);
                for a in 0..q {
                    let ra = self.dual_direction[a];
                    if ra > DUAL_DIRECTION_TOL * r_scale {
                        let ratio = self.multipliers[a] / ra;
                        if ratio < dual_step.0 {
                            dual_step = (ratio, Some(a));
                        }
                    }
                }
                if !primal_step_exists {
                    let Some(pos) = dual_step.1 else {
                        result.status = DualStatus::Infeasible;
                        return result;
                    };
                    let t = dual_step.0;
                    self.shift_multipliers(q, t);
                    u_p += t;
                    self.drop_at(pos);
                    continue;
                }
                // Primal direction z = J₂ d₂; the full step makes p hold exactly.
                let z = &mut self.z[..n];
                z.fill(0.0);
                let j = self.factor.j();
                for (i, column) in j.chunks_exact(n.max(1)).enumerate().skip(q) {
                    let di = self.d[i];
                    for (zr, jr) in z.iter_mut().zip(column) {
                        *zr += di * jr;
                    }
                }
                let full_step = -cons.slack(p, &self.x[..n]) / tail;
                let t = full_step.min(dual_step.0);
                if !t.is_finite() {
                    return result;
                }
                for (x, z) in self.x[..n].iter_mut().zip(self.z[..n].iter()) {
                    *x += t * z;
                }
                self.shift_multipliers(q, t);
                u_p += t;
                if full_step <= dual_step.0 {
                    if !self.factor.add(&mut self.d[..n]) {
                        return result;
                    }
                    self.active[q] = p;
                    self.multipliers[q] = u_p;
                    self.is_active[p] = true;
                    break;
                }
                if let Some(pos) = dual_step.1 {
                    self.drop_at(pos);
                }
            }
        }
    }

    /// w = Jᵀg into `work[..n]`.
    fn j_transpose_gradient(&mut self) {
        let n = self.n;
        let j = self.factor.j();
        for (wi, column) in self.work[..n].iter_mut().zip(j.chunks_exact(n.max(1))) {
            *wi = column
                .iter()
                .zip(&self.gradient[..n])
                .map(|(a, b)| a * b)
                .sum();
        }
    }

    /// x = −G⁻¹g = −J Jᵀ g.
    fn unconstrained_minimum(&mut self) {
        self.j_transpose_gradient();
        let n = self.n;
        let j = self.factor.j();
        let x = &mut self.x[..n];
        x.fill(0.0);
        for (wi, column) in self.work[..n].iter().zip(j.chunks_exact(n.max(1))) {
            for (xr, jr) in x.iter_mut().zip(column) {
                *xr -= wi * jr;
            }
        }
    }

    /// The minimum with the active set held as equalities, and its multipliers:
    /// with w = Jᵀg, y₁ = R⁻ᵀ b_A, x = J [y₁; −w₂], u = R⁻¹(y₁ + w₁).
    fn face_minimum(&mut self, cons: &ConstraintView<'_>) -> bool {
        self.j_transpose_gradient();
        let n = self.n;
        let q = self.factor.active();
        let j = self.factor.j();
        for a in 0..q {
            self.d[a] = cons.rhs(self.active[a]);
        }
        // y (in work2): y₁ = R⁻ᵀ b_A, y₂ = −w₂.
        if !self.factor.solve_rt(&self.d[..q], &mut self.work2[..q]) {
            return false;
        }
        for i in q..n {
            self.work2[i] = -self.work[i];
        }
        let x = &mut self.x[..n];
        x.fill(0.0);
        for (yi, column) in self.work2[..n].iter().zip(j.chunks_exact(n.max(1))) {
            for (xr, jr) in x.iter_mut().zip(column) {
                *xr += yi * jr;
            }
        }
        for a in 0..q {
            self.d[a] = self.work2[a] + self.work[a];
        }
        self.factor
            .solve_r(&self.d[..q], &mut self.multipliers[..q])
    }

    /// Adds `c` to the factor without moving x (warm phase). False if its
    /// normal depends on the active ones.
    fn try_add_to_factor(&mut self, cons: &ConstraintView<'_>, c: usize) -> bool {
        let n = self.n;
        let q = self.factor.active();
        cons.jt_times(c, self.factor.j(), n, &mut self.d[..n]);
        let (tail, total) = tail_and_total(&self.d[..n], q);
        if !(total > 0.0 && tail > DEPENDENCE_TOL * DEPENDENCE_TOL * total) {
            return false;
        }
        if !self.factor.add(&mut self.d[..n]) {
            return false;
        }
        self.active[q] = c;
        self.multipliers[q] = 0.0;
        self.is_active[c] = true;
        true
    }

    /// u_a −= t r_a over the q active constraints.
    fn shift_multipliers(&mut self, q: usize, t: f64) {
        for (u, r) in self.multipliers[..q]
            .iter_mut()
            .zip(self.dual_direction[..q].iter())
        {
            *u -= t * r;
        }
    }

    /// Removes the active constraint at `pos` from the factor and the lists.
    fn drop_at(&mut self, pos: usize) {
        let q = self.factor.active();
        if pos >= q {
            return;
        }
        if let Some(flag) = self.is_active.get_mut(self.active[pos]) {
            *flag = false;
        }
        for a in pos..(q - 1) {
            self.active[a] = self.active[a + 1];
            self.multipliers[a] = self.multipliers[a + 1];
        }
        self.factor.remove(pos);
    }

    /// The inactive constraint violated the most beyond `tol` (lowest index on a
    /// tie), and the smallest slack over every constraint, active ones included.
    fn most_violated(&self, cons: &ConstraintView<'_>, m: usize, tol: f64) -> (Option<usize>, f64) {
        let x = &self.x[..self.n];
        let mut worst = (-tol, None);
        let mut smallest = f64::INFINITY;
        for c in 0..m {
            let s = cons.slack(c, x);
            smallest = smallest.min(s);
            if self.is_active[c] {
                continue;
            }
            if s < worst.0 {
                worst = (s, Some(c));
            }
        }
        (worst.1, smallest)
    }
}

#[cfg(test)]
mod tests;

/// (‖d[q..]‖², ‖d‖²): how much of a new normal lies outside the span of the q
/// active ones, and its whole size.
fn tail_and_total(d: &[f64], q: usize) -> (f64, f64) {
    let total = d.iter().map(|v| v * v).sum();
    let tail = d.get(q..).unwrap_or(&[]).iter().map(|v| v * v).sum();
    (tail, total)
}
