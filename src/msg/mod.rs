//! Wire messages: fixed-size `#[repr(C)]` payloads exchanged over iceoryx2, and
//! their validation.
//!
//! Every payload starts with a [`MessageHeader`] (format version, sequence,
//! publisher epoch, source and publish timestamps in `CLOCK_MONOTONIC` ns) and
//! carries a versioned iceoryx2 type name (`sidestep::SensorSnapshotV2`), so a peer
//! built against another layout is refused by iceoryx2 itself. Layouts have no
//! implicit padding (explicit `_pad*` fields instead: `layout`'s tests check that
//! the fields tile each struct) and are pinned by compile-time size asserts. Each
//! struct is declared once with [`wire::wire_struct!`], its field docs, units and
//! frames included; `bindings/c/sidestep.h`, `bindings/python/sidestep_msgs.py`
//! and the tables of docs/messages.md are generated from [`layout::layout`]
//! (`sidestep layout --emit`, `crate::bindgen`), and `tests/generated_files.rs`
//! fails when a committed copy differs.
//!
//! Frames: "pelvis" is the Waist link (x forward, y left, z up); "world" is the gait
//! world frame; "sole" is the `l_sole` / `r_sole` frame. Quaternions are `[w, x, y, z]`.
//! Joint arrays follow `config/robots/coman.toml`: the left leg's six joints, then the
//! right leg's. Per-foot arrays are indexed `[left, right]`.
//!
//! Validation (`validate`) is hot-path code: allocation-free and panic-free on any bit pattern; a bad sample
//! yields a small `Copy` [`RejectReason`]. This module never names an iceoryx2 type
//! other than the `ZeroCopySend` derive, and never does I/O.

#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

#[cfg(test)]
mod accepted;
mod check;
pub mod codes;
mod gait;
mod header;
mod landing;
pub mod layout;
mod limits;
mod obstacles;
mod reject;
mod sensor;
mod targets;
mod telemetry;
pub mod wire;

pub use codes::{Contact, Leg, SolvePath, SolverStatus, Support};
pub use gait::GaitReferenceV1;
pub use header::{fresh_publisher_epoch, MessageHeader, WireMessage};
pub use landing::LandingUpdateV1;
pub use limits::{JointRanges, JointRangesError};
pub use obstacles::{Obstacle, ObstaclesV1};
pub use reject::{MsgField, RejectCounters, RejectReason};
pub use sensor::SensorSnapshotV2;
pub use targets::JointTargetsV1;
pub use telemetry::TelemetryV2;

/// Version of the header layout and of the validation rules every message shares; a
/// receiver rejects any other value with [`RejectReason::WrongVersion`]. A payload's
/// own layout version is in its type name (`TelemetryV2`), which iceoryx2 matches.
pub const FORMAT_VERSION: u32 = 1;

/// Capacity of the joint arrays: two legs of up to 8 joints (COMAN's use 12).
pub const MAX_JOINTS: usize = 16;

/// Capacity of [`ObstaclesV1::obstacles`].
pub const MAX_OBSTACLES: usize = 16;

/// Capacity of the per-pair telemetry arrays: the 7 self-collision pairs plus
/// swing foot, calf and thigh against each obstacle.
pub const MAX_PAIRS: usize = 7 + 3 * MAX_OBSTACLES;

/// Identity quaternion `[w, x, y, z]`.
pub const IDENTITY_QUATERNION: [f64; 4] = [1.0, 0.0, 0.0, 0.0];

/// Sanity bounds used by `validate`. They lie far beyond anything the robot can
/// reach: a value outside them is a corrupt sample, not an unusual target.
pub mod bounds {
    /// Largest allowed `| ‖q‖ − 1 |` for a quaternion.
    pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;
    /// Largest coordinate of a position in the world frame (m).
    pub const MAX_WORLD_COORDINATE_M: f64 = 1.0e3;
    /// Largest coordinate of a sole position in the pelvis frame (m).
    pub const MAX_PELVIS_SOLE_COORDINATE_M: f64 = 2.0;
    /// Largest component of a linear velocity (m/s).
    pub const MAX_LINEAR_SPEED_M_S: f64 = 10.0;
    /// Largest component of an angular velocity (rad/s).
    pub const MAX_ANGULAR_SPEED_RAD_S: f64 = 100.0;
    /// Largest component of a measured specific force (m/s²), about 100 g.
    pub const MAX_ACCELERATION_M_S2: f64 = 1.0e3;
    /// Largest component of a measured foot force (N), about 30× COMAN's weight.
    pub const MAX_FOOT_FORCE_N: f64 = 1.0e4;
    /// Largest component of a measured foot torque (N·m).
    pub const MAX_FOOT_TORQUE_N_M: f64 = 1.0e3;
    /// Largest entry of the W_e diagonal (dimensionless).
    pub const MAX_W_E: f64 = 1.0e6;
    /// Largest obstacle half extent (m).
    pub const MAX_OBSTACLE_HALF_EXTENT_M: f64 = 50.0;
    /// Largest landing shift component |D_k − D_0| (m).
    pub const MAX_LANDING_SHIFT_M: f64 = 1.0;
    /// Largest gait time (s), about 11.6 days.
    pub const MAX_GAIT_TIME_S: f64 = 1.0e6;
}

#[cfg(test)]
pub(crate) mod test_util {
    /// A `T` built from arbitrary bytes, for "any bit pattern" tests. Only used
    /// with the message types, whose fields are all integers and floats: every
    /// bit pattern is a valid value of those.
    pub(crate) fn arbitrary<T: Copy>(bytes: &[u8]) -> T {
        assert_eq!(bytes.len(), core::mem::size_of::<T>());
        // SAFETY: the length matches, `read_unaligned` has no alignment demand,
        // and every bit pattern is a valid `T` for the POD message types above.
        unsafe { core::ptr::read_unaligned(bytes.as_ptr().cast::<T>()) }
    }
}
