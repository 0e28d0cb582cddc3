//! The controller core: the supervisor (input fault policy), then the tick:
//! validated inputs -> kinematics -> distances -> QP -> joint targets.
//! Pure and preallocated: no I/O, no clock, no heap allocation, no panic.

mod command;
pub mod faults;
mod io;
mod landing;
mod obstacles;
mod setup;
pub mod supervisor;
mod tick;
mod workspace;

#[cfg(test)]
mod tests;

pub use faults::FaultFlags;
pub use io::{GaitInput, ObstacleBox, ObstacleSet, TickInputs, TickOutput, TickReport};
pub use obstacles::bounding_radius_m;
pub use setup::{ControllerModel, RowKind, Segment, SetupError, VelocityDamper, PARTS};
pub use supervisor::{
    ChannelVerdict, ControlCounters, Poll, RejectClass, RejectCounts, SequenceRule,
    SequenceVerdict, Stamp, Supervisor, SupervisorInputs, SupervisorReport, SupervisorSettings,
    ALL_REJECT_CLASSES,
};
pub use tick::{assemble, solve, tick, tick_staged, Assembled};
pub use workspace::{TickWorkspace, WorkspaceError};
