//! The constraints the dual active-set solver sees, over caller storage.
//!
//! Every constraint is `n_kᵀ v ≥ b_k`. Indices, in order:
//! - `0..k`: the live rows `C_i x (+ s_i) ≥ c_i` (the slack only in the relaxed
//!   form), coefficients row-major in `coeffs` (k × n);
//! - relaxed form only, `k..2k`: `s_i ≥ 0`;
//! - then n lower bounds `x_j ≥ lb_j` and n upper bounds `−x_j ≥ −ub_j`.
//!
//! Variables are `[x (n); s (k)]` in the relaxed form, `x` otherwise. A
//! normal is never stored: the few products the solver needs are written out
//! per kind (a bound's normal is a unit vector, so `Jᵀ n` is a row of J).
//! No allocation; every index is checked against the lengths given in `new`.

use super::super::problem::{VarVector, MAX_VARS};

/// What constraint `k` is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    /// Live row `i` (position in the live list).
    Row(usize),
    /// `s_i ≥ 0` (relaxed form).
    Slack(usize),
    /// `x_j ≥ lb_j`.
    Lower(usize),
    /// `x_j ≤ ub_j`.
    Upper(usize),
}

/// A borrowed constraint set.
#[derive(Clone, Copy)]
pub(crate) struct ConstraintView<'a> {
    coeffs: &'a [f64],
    rhs: &'a [f64],
    lower: &'a VarVector,
    upper: &'a VarVector,
    /// Variables x (the problem's n), also the row stride of `coeffs`.
    n: usize,
    k: usize,
    relaxed: bool,
}

impl<'a> ConstraintView<'a> {
    /// `k` live rows over `n` variables (`coeffs` ≥ n k entries row-major, `rhs` ≥
    /// k), bounds, and whether each row carries its own slack variable.
    pub(crate) fn new(
        coeffs: &'a [f64],
        rhs: &'a [f64],
        lower: &'a VarVector,
        upper: &'a VarVector,
        (n, k): (usize, usize),
        relaxed: bool,
    ) -> Self {
        let n = n.clamp(1, MAX_VARS);
        let k = k.min(rhs.len()).min(coeffs.len() / n);
        Self {
            coeffs,
            rhs,
            lower,
            upper,
            n,
            k,
            relaxed,
        }
    }

    /// Number of variables: n, plus one slack per live row in the relaxed form.
    pub(crate) fn n_vars(&self) -> usize {
        self.n + if self.relaxed { self.k } else { 0 }
    }

    /// Number of constraints.
    pub(crate) fn len(&self) -> usize {
        self.k * if self.relaxed { 2 } else { 1 } + 2 * self.n
    }

    /// What constraint `c` is (indices past the end read as the last upper bound,
    /// never used: callers loop below `len()`).
    pub(crate) fn kind(&self, c: usize) -> Kind {
        let slacks = if self.relaxed { self.k } else { 0 };
        if c < self.k {
            Kind::Row(c)
        } else if c < self.k + slacks {
            Kind::Slack(c - self.k)
        } else if c < self.k + slacks + self.n {
            Kind::Lower(c - self.k - slacks)
        } else {
            Kind::Upper((c - self.k - slacks - self.n).min(self.n - 1))
        }
    }

    /// Index of a kind (inverse of [`Self::kind`]).
    pub(crate) fn index(&self, kind: Kind) -> usize {
        let slacks = if self.relaxed { self.k } else { 0 };
        match kind {
            Kind::Row(i) => i,
            Kind::Slack(i) => self.k + i,
            Kind::Lower(j) => self.k + slacks + j,
            Kind::Upper(j) => self.k + slacks + self.n + j,
        }
    }

    fn row(&self, i: usize) -> &[f64] {
        self.coeffs.get(i * self.n..(i + 1) * self.n).unwrap_or(&[])
    }

    /// Right-hand side b_c.
    pub(crate) fn rhs(&self, c: usize) -> f64 {
        match self.kind(c) {
            Kind::Row(i) => self.rhs.get(i).copied().unwrap_or(0.0),
            Kind::Slack(_) => 0.0,
            Kind::Lower(j) => self.lower[j],
            Kind::Upper(j) => -self.upper[j],
        }
    }

    /// n_cᵀ v (v has `n_vars()` entries).
    pub(crate) fn dot(&self, c: usize, v: &[f64]) -> f64 {
        match self.kind(c) {
            Kind::Row(i) => {
                let mut s: f64 = self.row(i).iter().zip(v).map(|(a, b)| a * b).sum();
                if self.relaxed {
                    s += v.get(self.n + i).copied().unwrap_or(0.0);
                }
                s
            }
            Kind::Slack(i) => v.get(self.n + i).copied().unwrap_or(0.0),
            Kind::Lower(j) => v.get(j).copied().unwrap_or(0.0),
            Kind::Upper(j) => -v.get(j).copied().unwrap_or(0.0),
        }
    }

    /// Slack n_cᵀ v − b_c (negative: violated).
    pub(crate) fn slack(&self, c: usize, v: &[f64]) -> f64 {
        self.dot(c, v) - self.rhs(c)
    }

    /// out = Jᵀ n_c for J n × n column-major (column a at `a·n..a·n + n`).
    pub(crate) fn jt_times(&self, c: usize, j: &[f64], n: usize, out: &mut [f64]) {
        for (o, column) in out.iter_mut().zip(j.chunks_exact(n.max(1))) {
            *o = self.dot(c, column);
        }
    }

    /// out += α n_c.
    pub(crate) fn axpy(&self, c: usize, alpha: f64, out: &mut [f64]) {
        match self.kind(c) {
            Kind::Row(i) => {
                for (o, a) in out.iter_mut().zip(self.row(i)) {
                    *o += alpha * a;
                }
                if self.relaxed {
                    if let Some(o) = out.get_mut(self.n + i) {
                        *o += alpha;
                    }
                }
            }
            Kind::Slack(i) => {
                if let Some(o) = out.get_mut(self.n + i) {
                    *o += alpha;
                }
            }
            Kind::Lower(j) => {
                if let Some(o) = out.get_mut(j) {
                    *o += alpha;
                }
            }
            Kind::Upper(j) => {
                if let Some(o) = out.get_mut(j) {
                    *o -= alpha;
                }
            }
        }
    }
}
