//! Setting up a Clarabel instance with a fixed sparsity pattern: shared by the
//! hard QP (`clarabel.rs`) and the relaxed QP (`relaxed_clarabel.rs`), which
//! differ only in their layout. Setup code: allocates.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SupportedConeT};

use super::problem::QpProblem;
use super::types::QpSetupError;

/// Stored entries of P's dense upper triangle over `n_x` variables x.
pub(crate) const fn p_nnz_x(n_x: usize) -> usize {
    n_x * (n_x + 1) / 2
}

/// A compressed-sparse-column matrix being filled column by column.
pub(crate) struct CscColumns {
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    values: Vec<f64>,
}

impl CscColumns {
    /// An empty matrix with room for `n_cols` columns and `nnz` entries.
    pub fn with_capacity(n_cols: usize, nnz: usize) -> Self {
        let mut colptr = Vec::with_capacity(n_cols + 1);
        colptr.push(0);
        Self {
            colptr,
            rowval: Vec::with_capacity(nnz),
            values: Vec::with_capacity(nnz),
        }
    }

    /// Stores `value` at `row` of the current column.
    pub fn push(&mut self, row: usize, value: f64) {
        self.rowval.push(row);
        self.values.push(value);
    }

    /// Closes the current column.
    pub fn end_column(&mut self) {
        self.colptr.push(self.rowval.len());
    }

    /// The `n_x` columns of x's dense upper triangle (column j holds rows 0..=j),
    /// holding the identity as placeholder.
    pub fn push_dense_upper_identity(&mut self, n_x: usize) {
        for j in 0..n_x {
            for i in 0..=j {
                self.push(i, if i == j { 1.0 } else { 0.0 });
            }
            self.end_column();
        }
    }
}

impl CscColumns {
    /// The `n_x` columns of x in A: the `n_rows` rows of −C (zero placeholders),
    /// then +1 at `bounds_at + j` (x ≤ ub) and −1 at `bounds_at + n_x + j` (x ≥ lb).
    pub fn push_x_columns(&mut self, n_x: usize, n_rows: usize, bounds_at: usize) {
        for j in 0..n_x {
            for i in 0..n_rows {
                self.push(i, 0.0);
            }
            self.push(bounds_at + j, 1.0);
            self.push(bounds_at + n_x + j, -1.0);
            self.end_column();
        }
    }
}

/// A Clarabel instance and the value buffers its in-place updates read.
pub(crate) struct ClarabelInstance {
    pub solver: DefaultSolver<f64>,
    pub p_values: Vec<f64>,
    pub q_values: Vec<f64>,
    pub a_values: Vec<f64>,
    pub b_values: Vec<f64>,
    /// Variables x of the tick's QP (the first `n_x` of Clarabel's).
    pub n_x: usize,
}

impl ClarabelInstance {
    /// Hands every value buffer to Clarabel in place; false if it refused one
    /// (cannot happen with buffers sized at set-up).
    pub fn update(&mut self) -> bool {
        self.solver.update_P(&self.p_values).is_ok()
            && self.solver.update_q(&self.q_values).is_ok()
            && self.solver.update_A(&self.a_values).is_ok()
            && self.solver.update_b(&self.b_values).is_ok()
    }

    /// Copies the hard QP's data over x into the value buffers, in the layout
    /// both instances share: the Hessian's dense upper triangle into P's first
    /// [`p_nnz_x`] values, the gradient into q's first n_x, −C into the first
    /// `n_rows` entries of each of x's A columns (`n_rows + 2` entries each, see
    /// [`CscColumns::push_x_columns`]), −c into b's first `n_rows`, and
    /// `[ub; −lb]` into b from `bounds_at`. The caller has checked the shapes.
    pub fn load_x_part(&mut self, problem: &QpProblem, n_rows: usize, bounds_at: usize) {
        let n_x = self.n_x;
        let mut k = 0;
        for j in 0..n_x {
            for i in 0..=j {
                if let Some(v) = self.p_values.get_mut(k) {
                    *v = problem.hessian[(i, j)];
                }
                k += 1;
            }
        }
        for (dst, src) in self
            .q_values
            .iter_mut()
            .zip(problem.gradient.iter())
            .take(n_x)
        {
            *dst = *src;
        }
        let x_columns = self.a_values.chunks_exact_mut(n_rows + 2).take(n_x);
        for (j, column) in x_columns.enumerate() {
            for (dst, src) in column.iter_mut().zip(problem.rows.column(j).iter()) {
                *dst = -*src;
            }
        }
        for (dst, src) in self.b_values.iter_mut().zip(problem.rows_rhs.iter()) {
            *dst = -*src;
        }
        let (_, bound_part) = self.b_values.split_at_mut(bounds_at);
        let (upper_part, lower_part) = bound_part.split_at_mut(n_x.min(bound_part.len()));
        for (dst, src) in upper_part.iter_mut().zip(problem.upper.iter()) {
            *dst = *src;
        }
        for (dst, src) in lower_part.iter_mut().zip(problem.lower.iter()).take(n_x) {
            *dst = -*src;
        }
    }
}

/// Clarabel over `n_vars` variables (the first `n_x` the tick's x) and one
/// nonnegative cone of `n_cons` entries, with placeholder data (q = 0, b = 1:
/// every constraint slack), ready for in-place updates. `n_rows` only labels the
/// errors.
pub(crate) fn set_up_clarabel(
    n_rows: usize,
    (n_x, n_vars): (usize, usize),
    n_cons: usize,
    p: CscColumns,
    a: CscColumns,
    settings: DefaultSettings<f64>,
) -> Result<ClarabelInstance, QpSetupError> {
    let q_values = vec![0.0; n_vars];
    let b_values = vec![1.0; n_cons];
    let (p_values, a_values) = (p.values.clone(), a.values.clone());
    let p = CscMatrix::new(n_vars, n_vars, p.colptr, p.rowval, p.values);
    let a = CscMatrix::new(n_cons, n_vars, a.colptr, a.rowval, a.values);
    let cones = [SupportedConeT::NonnegativeConeT(n_cons)];
    let mut solver =
        DefaultSolver::new(&p, &q_values, &a, &b_values, &cones, settings).map_err(|e| {
            QpSetupError::Clarabel {
                n_rows,
                reason: e.to_string(),
            }
        })?;
    if !solver.is_data_update_allowed() {
        return Err(QpSetupError::UpdatesRefused);
    }
    // One solve on the placeholder data makes Clarabel create its timer tables
    // now: afterwards each solve allocates once (see tests/qp_alloc.rs).
    solver.solve();
    Ok(ClarabelInstance {
        solver,
        p_values,
        q_values,
        a_values,
        b_values,
        n_x,
    })
}
