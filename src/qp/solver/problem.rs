//! The QP data the assembly stage fills every tick, sized once at start-up.
//!
//! `min ½ xᵀP x + gᵀx  s.t.  C x ≥ c,  lb ≤ x ≤ ub`, with x = q̇ (rad/s). The
//! variable count n (the robot's joints) and the row count are fixed when the
//! problem is made; a row that is not in use is disabled (zero coefficients,
//! always satisfied), never removed, so the solver's sparsity pattern never
//! changes. Nothing here allocates after `new`.
//!
//! Vectors and P have the fixed capacity [`MAX_VARS`]; the problem is the leading
//! n entries (n × n of P, n columns of C). The entries past n are padding the
//! assembly keeps at zero: solvers read only the leading n, and residual checks
//! that sum over the whole capacity see zeros there.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};

/// Capacity of the QP variables: the joint velocities of both legs (rad/s), two
/// legs of up to eight joints. `qp` imports nothing of the crate, so this is
/// `model::MAX_JOINTS` restated; `control` checks at compile time that they agree.
pub const MAX_VARS: usize = 16;

/// A vector over the QP variables (joint velocities, rad/s, or their gradients).
pub type VarVector = SVector<f64, MAX_VARS>;

/// Hessian-sized matrix over the QP variables.
pub type VarMatrix = SMatrix<f64, MAX_VARS, MAX_VARS>;

/// Right-hand side given to a disabled row: `0·x ≥ −1` always holds with slack 1.
pub const DISABLED_ROW_RHS: f64 = -1.0;

/// The exponent field of an f64: all ones for ±∞ and NaN.
const EXPONENT_BITS: u64 = 0x7ff0_0000_0000_0000;

/// Problem data of one tick, filled in place by the assembly stage.
#[derive(Clone, Debug)]
pub struct QpProblem {
    /// P: symmetric positive definite Hessian (1/(rad/s)² in objective units).
    /// Only its upper triangle is read; the solver mirrors it.
    pub hessian: VarMatrix,
    /// g: linear term of the objective.
    pub gradient: VarVector,
    /// C: m × capacity inequality rows (`C x ≥ c`), columns n.. zero; allocated in
    /// `new`, never resized.
    pub rows: DMatrix<f64>,
    /// c: right-hand side of the inequality rows (m).
    pub rows_rhs: DVector<f64>,
    /// lb: lower bounds on x (rad/s), finite, lb ≤ ub.
    pub lower: VarVector,
    /// ub: upper bounds on x (rad/s), finite, lb ≤ ub.
    pub upper: VarVector,
    /// n: the variables in use (0..n); fixed at construction.
    n_vars: usize,
}

impl QpProblem {
    /// A problem over `n_vars` variables (clamped to [`MAX_VARS`]) with `n_rows`
    /// inequality rows, all disabled, P = I, g = 0 and bounds ±1 over the
    /// variables in use, zero padding. Setup code: allocates the row storage once.
    pub fn new(n_vars: usize, n_rows: usize) -> Self {
        let n_vars = n_vars.min(MAX_VARS);
        let in_use = |j: usize| if j < n_vars { 1.0 } else { 0.0 };
        let mut problem = Self {
            hessian: VarMatrix::from_fn(|i, j| if i == j { in_use(j) } else { 0.0 }),
            gradient: VarVector::zeros(),
            rows: DMatrix::zeros(n_rows, MAX_VARS),
            rows_rhs: DVector::zeros(n_rows),
            lower: VarVector::from_fn(|j, _| -in_use(j)),
            upper: VarVector::from_fn(|j, _| in_use(j)),
            n_vars,
        };
        for i in 0..n_rows {
            problem.disable_row(i);
        }
        problem
    }

    /// Number of variables n in use (fixed at construction).
    pub fn n_vars(&self) -> usize {
        self.n_vars
    }

    /// Number of inequality rows m (fixed at construction).
    pub fn n_rows(&self) -> usize {
        self.rows_rhs.len()
    }

    /// Disables row `i`: zero coefficients and c = −1, so it always holds and the
    /// sparsity pattern stays the same. An index out of range is ignored.
    pub fn disable_row(&mut self, i: usize) {
        if i >= self.n_rows() || i >= self.rows.nrows() {
            return;
        }
        // Column-major: row i's coefficients at i, i + m, i + 2m, … (a plain
        // strided loop; nalgebra's row view iterates element by element).
        let m = self.rows.nrows();
        let data = self.rows.as_mut_slice();
        for j in 0..self.n_vars {
            if let Some(v) = data.get_mut(j * m + i) {
                *v = 0.0;
            }
        }
        if let Some(rhs) = self.rows_rhs.get_mut(i) {
            *rhs = DISABLED_ROW_RHS;
        }
    }

    /// True when every entry (P's upper triangle, g, C, c, lb, ub) is finite, the
    /// shapes match `n_vars` and `n_rows` and lb ≤ ub. Hot-path safe.
    pub fn is_valid(&self, n_vars: usize, n_rows: usize) -> bool {
        if self.n_vars != n_vars
            || self.rows.nrows() != n_rows
            || self.rows.ncols() != MAX_VARS
            || self.rows_rhs.len() != n_rows
        {
            return false;
        }
        // A value is finite when its exponent bits are not all ones. One `&` per
        // entry: associative, so the compiler vectorises the pass (a fold of
        // `acc + v·0` is a chain of dependent adds, 4 cycles an entry).
        let all_finite = |values: &[f64]| {
            values.iter().fold(true, |acc, v| {
                acc & (v.to_bits() & EXPONENT_BITS != EXPONENT_BITS)
            })
        };
        let mut upper_finite = true;
        for j in 0..MAX_VARS {
            upper_finite &= all_finite(&self.hessian.as_slice()[j * MAX_VARS..=j * MAX_VARS + j]);
        }
        upper_finite
            & all_finite(self.gradient.as_slice())
            & all_finite(self.rows.as_slice())
            & all_finite(self.rows_rhs.as_slice())
            & all_finite(self.lower.as_slice())
            & all_finite(self.upper.as_slice())
            & self
                .lower
                .iter()
                .zip(self.upper.iter())
                .fold(true, |acc, (l, u)| acc & (l <= u))
    }

    /// Writes the symmetric Hessian mirrored from P's upper triangle into `out`.
    pub fn symmetric_hessian_to(&self, out: &mut VarMatrix) {
        for j in 0..MAX_VARS {
            for i in 0..=j {
                let v = self.hessian[(i, j)];
                out[(i, j)] = v;
                out[(j, i)] = v;
            }
        }
    }
}
