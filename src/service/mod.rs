//! The processes around the tick: the real-time control service, the gait
//! publisher, the fake HAL and the demo that starts them all. They do the I/O
//! (iceoryx2 through `ipc`, scheduling through `rt`) that the pure tick never does.

pub mod alloc_counter;
pub mod control;
pub mod convert;
pub mod demo;
pub mod fake_hw;
pub mod gait_node;
pub mod input;
