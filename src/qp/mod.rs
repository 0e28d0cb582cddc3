//! QP stage: the solver layer (Clarabel set up once and updated in place, with a
//! certified warm start). Task, bound and assembly code fill a [`QpProblem`]
//! every tick; [`QpSolver`] solves it without allocating.

pub mod bounds;
pub mod solver;
pub mod tasks;

pub use solver::{
    kkt_residuals, BoundState, KktResiduals, QpOutcome, QpProblem, QpSetupError, QpSolver,
    QpStatus, SolvePath, SolverSettings, VarMatrix, VarVector, N_VARS,
};
