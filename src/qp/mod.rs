//! QP stage: the solver layer (Clarabel set up once and updated in place, with a
//! certified warm start). Task, bound and assembly code fill a [`QpProblem`]
//! every tick; [`QpSolver`] solves it without allocating.

pub mod bounds;
pub mod solver;
pub mod tasks;

pub use solver::{
    kkt_residuals, BoundState, FallbackCounts, KktResiduals, QpOutcome, QpProblem, QpSetupError,
    QpSolver, QpStatus, RelaxedWeights, SolvePath, SolverBackend, SolverSettings, VarMatrix,
    VarVector, MAX_VARS,
};
