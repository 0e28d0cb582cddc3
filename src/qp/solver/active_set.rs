//! An accepted (or candidate) solution's active set and multipliers.
//!
//! Both solve paths write one of these; the warm path starts from the last
//! accepted one. Sized once; copying and swapping never allocate.

use super::problem::{VarVector, MAX_VARS};

/// Which bound of a variable is active.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BoundState {
    /// Neither bound is active.
    #[default]
    Free,
    /// x = lb (multiplier μ_lb).
    Lower,
    /// x = ub (multiplier μ_ub).
    Upper,
}

/// Active rows and bounds of a solution with their multipliers (all ≥ 0).
#[derive(Clone, Debug)]
pub(crate) struct SolutionState {
    /// Row i holds with equality (m entries).
    pub rows: Vec<bool>,
    /// Active bound of every variable (Free past n).
    pub bounds: [BoundState; MAX_VARS],
    /// λ, m entries, 0 for inactive rows.
    pub row_multipliers: Vec<f64>,
    /// μ_lb.
    pub lower: VarVector,
    /// μ_ub.
    pub upper: VarVector,
}

impl SolutionState {
    /// Empty active set, zero multipliers. Setup code: allocates.
    pub(crate) fn new(n_rows: usize) -> Self {
        Self {
            rows: vec![false; n_rows],
            bounds: [BoundState::Free; MAX_VARS],
            row_multipliers: vec![0.0; n_rows],
            lower: VarVector::zeros(),
            upper: VarVector::zeros(),
        }
    }

    /// Copies `other` into `self` without allocating (same row count).
    pub(crate) fn copy_from(&mut self, other: &Self) {
        for (dst, src) in self.rows.iter_mut().zip(other.rows.iter()) {
            *dst = *src;
        }
        for (dst, src) in self
            .row_multipliers
            .iter_mut()
            .zip(other.row_multipliers.iter())
        {
            *dst = *src;
        }
        self.bounds = other.bounds;
        self.lower = other.lower;
        self.upper = other.upper;
    }
}
