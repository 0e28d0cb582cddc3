//! Clarabel, set up once with a fixed sparsity pattern and updated in place.
//!
//! Layout of Clarabel's `min ½xᵀPx + qᵀx, Ax + s = b, s ≥ 0` (one nonnegative
//! cone of m + 24 entries):
//! - P: the full dense upper triangle (78 stored entries, zeros kept);
//! - A = [−C; I; −I]: C's m × n block stored dense (zeros kept), the two
//!   identities diagonal; b = [−c; ub; −lb];
//! - so the duals are z = [λ (rows); μ_ub; μ_lb].
//!
//! Every solve copies the new values into buffers sized here and hands them to
//! `update_P/q/A/b`; nothing is rebuilt and this file allocates nothing per
//! solve. Clarabel's `solve()` itself makes one heap allocation in its timers
//! (measured by `tests/qp_alloc.rs`). Equilibration is off: Clarabel would
//! otherwise compute its scaling once from the (placeholder) set-up data and
//! reapply that stale scaling to every update.

use clarabel::solver::{DefaultSettings, DefaultSettingsBuilder, IPSolver, SolverStatus};

use super::clarabel_setup::{p_nnz_x, set_up_clarabel, ClarabelInstance, CscColumns};
use super::problem::QpProblem;
use super::types::{QpSetupError, SolverSettings};

/// Clarabel plus the value buffers its in-place updates read.
pub(crate) struct ClarabelBackend {
    c: ClarabelInstance,
    n_rows: usize,
}

impl ClarabelBackend {
    /// Builds Clarabel for `n_x` variables and `n_rows` inequality rows with
    /// placeholder data (P = I, C = 0, every constraint slack). Setup code:
    /// allocates.
    pub(crate) fn new(
        n_x: usize,
        n_rows: usize,
        settings: &SolverSettings,
    ) -> Result<Self, QpSetupError> {
        let n_cons = n_rows + 2 * n_x;
        let mut p = CscColumns::with_capacity(n_x, p_nnz_x(n_x));
        p.push_dense_upper_identity(n_x);
        // A: column j holds rows 0..m (−C), then m + j (I), then m + n + j (−I).
        let mut a = CscColumns::with_capacity(n_x, n_x * (n_rows + 2));
        a.push_x_columns(n_x, n_rows, n_rows);
        let settings = clarabel_settings(settings)?;
        let c = set_up_clarabel(n_rows, (n_x, n_x), n_cons, p, a, settings)?;
        Ok(Self { c, n_rows })
    }

    /// Copies `problem` into Clarabel in place. Returns false if Clarabel refused
    /// an update (cannot happen with the buffers sized in `new`). The caller has
    /// checked the shapes and finiteness.
    pub(crate) fn load(&mut self, problem: &QpProblem) -> bool {
        // The identity entries of A stay as `new` stored them; b = [−c; ub; −lb].
        self.c.load_x_part(problem, self.n_rows, self.n_rows);
        self.c.update()
    }

    /// Runs Clarabel on the loaded data: its status and iteration count.
    pub(crate) fn solve(&mut self) -> (SolverStatus, u32) {
        self.c.solver.solve();
        (
            self.c.solver.solution.status,
            self.c.solver.solution.iterations,
        )
    }

    /// Primal solution of the last solve (n).
    pub(crate) fn x(&self) -> &[f64] {
        &self.c.solver.solution.x
    }

    /// Duals of the last solve, `[λ (m); μ_ub (n); μ_lb (n)]`.
    pub(crate) fn z(&self) -> &[f64] {
        &self.c.solver.solution.z
    }

    /// Slacks of the last solve, same layout as `z`.
    pub(crate) fn s(&self) -> &[f64] {
        &self.c.solver.solution.s
    }
}

/// Clarabel settings that keep in-place updates allowed (DESIGN "Facts measured").
pub(crate) fn clarabel_settings(
    settings: &SolverSettings,
) -> Result<DefaultSettings<f64>, QpSetupError> {
    let check = QpSetupError::positive;
    let max_iter = QpSetupError::iterations("max_iter", settings.max_iter)?;
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .equilibrate_enable(false)
        .max_threads(1)
        .direct_kkt_solver(true)
        .direct_solve_method("qdldl".to_string())
        .max_iter(max_iter)
        .tol_feas(check("tol_feas", settings.tol_feas)?)
        .tol_gap_abs(check("tol_gap_abs", settings.tol_gap_abs)?)
        .tol_gap_rel(check("tol_gap_rel", settings.tol_gap_rel)?)
        .build()
        .map_err(|e| QpSetupError::Clarabel {
            n_rows: 0,
            reason: e.to_string(),
        })
}
