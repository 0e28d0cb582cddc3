//! sidestep-hal: the C ABI a C or C++ HAL links to talk to `sidestep control`.
//!
//! Five calls and a close, declared in `bindings/c/sidestep_hal.h`:
//! `sidestep_hal_open` (node and ports on a prefix, with the controller's
//! service settings), `sidestep_hal_publish_sensors` (the library stamps the
//! header), `sidestep_hal_notify` (for the HAL-triggered loop),
//! `sidestep_hal_read_targets` (newest `JointTargetsV1`, validated),
//! `sidestep_hal_read_telemetry` (queued `TelemetryV2`), `sidestep_hal_close`,
//! and `sidestep_hal_error_name`. The messages are `bindings/c/sidestep.h`'s.
//!
//! Built by cargo as `libsidestep_hal.so` and `libsidestep_hal.a` on the
//! controller's own iceoryx2 (=0.9.3) and ports (`sidestep::ipc`), so there is
//! no second implementation of the wire to drift.
//!
//! Must never: let a panic cross into C, allocate after open (except once per
//! peer that connects later, when iceoryx2 maps its memory), or touch memory
//! through a closed handle (handles are generation-checked slots, see `slots`).

pub mod endpoint;
pub mod ffi;
pub mod slots;
pub mod status;

pub use ffi::{
    sidestep_hal_close, sidestep_hal_error_name, sidestep_hal_notify, sidestep_hal_open,
    sidestep_hal_publish_sensors, sidestep_hal_read_targets, sidestep_hal_read_telemetry,
    SidestepHal, SIDESTEP_HAL_INVALID_HANDLE,
};
pub use slots::MAX_HANDLES;
pub use status::Status;
