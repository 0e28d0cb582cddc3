//! ipc: the iceoryx2 (=0.9.3) publish-subscribe services between processes.
//!
//! One [`IpcNode`] per process (dead nodes of crashed peers cleaned at its
//! start-up), latest-sample channels named `"<prefix>/<channel>"`
//! ([`ChannelSpec`], [`SENSORS`] … [`TELEMETRY`]), and generic ports over any
//! [`IpcPayload`]: [`LatestPublisher::publish`] and
//! [`LatestSubscriber::receive_latest`], which neither allocate nor panic.
//! Event services ([`EventSpec`], [`SENSORS_READY`]) carry the HAL's "snapshot
//! ready" notification for the sensor-triggered loop.
//!
//! Pinned to 0.9.3 because 0.10 allocates on every loan. Latest-sample
//! semantics: `subscriber_max_buffer_size(1)`, `buffer_size(1)`,
//! `history_size(0)`, `enable_safe_overflow(true)`.
//!
//! Must never: use `WaitSet` or `node.wait` in the RT thread (they allocate
//! or drift; the controller owns the clock, see `rt`), create a port after
//! the loop has started, or block on a peer.

mod channel;
mod error;
mod event;
mod node;
mod port;

pub use channel::{
    service_name, validate_prefix, ChannelSpec, ALL_CHANNELS, DEFAULT_PREFIX, GAIT_REF,
    JOINT_TARGETS, LANDING, MAX_PREFIX_LEN, OBSTACLES, SENSORS, TELEMETRY,
};
pub use error::{IpcError, PortFault};
pub use event::{EventListener, EventNotifier, EventSpec, SENSORS_READY};
pub use node::{iceoryx2_log_errors_only, CleanupReport, IpcNode};
pub use port::{IpcPayload, LatestPublisher, LatestSubscriber};

#[cfg(test)]
mod tests;
