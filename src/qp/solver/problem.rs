//! The QP data the assembly stage fills every tick, sized once at start-up.
//!
//! `min ½ xᵀP x + gᵀx  s.t.  C x ≥ c,  lb ≤ x ≤ ub`, with x = q̇ (rad/s). The row
//! count is fixed when the problem is made; a row that is not in use is disabled
//! (zero coefficients, always satisfied), never removed, so the solver's sparsity
//! pattern never changes. Nothing here allocates after `new`.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};

/// Number of QP variables: the joint velocities of both legs (6 + 6), rad/s.
pub const N_VARS: usize = 12;

/// A vector over the QP variables (joint velocities, rad/s, or their gradients).
pub type VarVector = SVector<f64, N_VARS>;

/// Hessian-sized matrix over the QP variables.
pub type VarMatrix = SMatrix<f64, N_VARS, N_VARS>;

/// Right-hand side given to a disabled row: `0·x ≥ −1` always holds with slack 1.
pub const DISABLED_ROW_RHS: f64 = -1.0;

/// Problem data of one tick, filled in place by the assembly stage.
#[derive(Clone, Debug)]
pub struct QpProblem {
    /// P: symmetric positive definite Hessian (1/(rad/s)² in objective units).
    /// Only its upper triangle is read; the solver mirrors it.
    pub hessian: VarMatrix,
    /// g: linear term of the objective.
    pub gradient: VarVector,
    /// C: m × 12 inequality rows (`C x ≥ c`); allocated in `new`, never resized.
    pub rows: DMatrix<f64>,
    /// c: right-hand side of the inequality rows (m).
    pub rows_rhs: DVector<f64>,
    /// lb: lower bounds on x (rad/s), finite, lb ≤ ub.
    pub lower: VarVector,
    /// ub: upper bounds on x (rad/s), finite, lb ≤ ub.
    pub upper: VarVector,
}

impl QpProblem {
    /// A problem with `n_rows` inequality rows, all disabled, P = I, g = 0 and
    /// bounds ±1. Setup code: allocates the row storage once.
    pub fn new(n_rows: usize) -> Self {
        let mut problem = Self {
            hessian: VarMatrix::identity(),
            gradient: VarVector::zeros(),
            rows: DMatrix::zeros(n_rows, N_VARS),
            rows_rhs: DVector::zeros(n_rows),
            lower: VarVector::from_element(-1.0),
            upper: VarVector::from_element(1.0),
        };
        for i in 0..n_rows {
            problem.disable_row(i);
        }
        problem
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
        self.rows.row_mut(i).fill(0.0);
        if let Some(rhs) = self.rows_rhs.get_mut(i) {
            *rhs = DISABLED_ROW_RHS;
        }
    }

    /// True when every entry (P's upper triangle, g, C, c, lb, ub) is finite, the
    /// shapes match `n_rows` and lb ≤ ub. Hot-path safe.
    pub fn is_valid(&self, n_rows: usize) -> bool {
        if self.rows.nrows() != n_rows
            || self.rows.ncols() != N_VARS
            || self.rows_rhs.len() != n_rows
        {
            return false;
        }
        // v · 0 is 0 for a finite v and NaN otherwise: one branch-free pass over
        // each contiguous buffer (the element iterators of nalgebra cost more
        // than the check itself).
        let all_finite = |values: &[f64]| values.iter().fold(0.0, |acc, v| acc + v * 0.0) == 0.0;
        let upper_finite = (0..N_VARS).all(|j| (0..=j).all(|i| self.hessian[(i, j)].is_finite()));
        upper_finite
            && all_finite(self.gradient.as_slice())
            && all_finite(self.rows.as_slice())
            && all_finite(self.rows_rhs.as_slice())
            && self
                .lower
                .iter()
                .zip(self.upper.iter())
                .all(|(l, u)| l.is_finite() && u.is_finite() && l <= u)
    }

    /// Writes the symmetric Hessian mirrored from P's upper triangle into `out`.
    pub fn symmetric_hessian_to(&self, out: &mut VarMatrix) {
        for j in 0..N_VARS {
            for i in 0..=j {
                let v = self.hessian[(i, j)];
                out[(i, j)] = v;
                out[(j, i)] = v;
            }
        }
    }
}
