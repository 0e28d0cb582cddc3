//! The tick: validated inputs -> kinematics -> distances -> QP -> joint targets.
//! Pure and preallocated: no I/O, no clock, no heap allocation, no panic.

pub mod faults;
mod io;
mod setup;
mod tick;
mod workspace;

pub use faults::FaultFlags;
pub use io::{GaitInput, ObstacleBox, ObstacleSet, TickInputs, TickOutput, TickReport};
pub use setup::{ControllerModel, RowKind, Segment, SetupError, VelocityDamper, PARTS};
pub use tick::{assemble, solve, tick, Assembled};
pub use workspace::{TickWorkspace, WorkspaceError};
