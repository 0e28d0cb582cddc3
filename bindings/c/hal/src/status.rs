//! The return codes of every `sidestep_hal_*` call and their names.
//!
//! `bindings/c/sidestep_hal.h` defines the same codes as `SIDESTEP_HAL_*` macros;
//! `tests/header.rs` compiles a program against it and compares every value and
//! name with [`Status::ALL`].

use core::ffi::c_char;

/// What a call did: 0 is success, every other value one kind of failure.
#[repr(i32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Done.
    Ok = 0,
    /// A required pointer argument was NULL.
    NullPointer = 1,
    /// The handle was never returned by `sidestep_hal_open`, or was closed.
    InvalidHandle = 2,
    /// The prefix is not UTF-8, or not a valid service prefix (1..=64 bytes of
    /// `[A-Za-z0-9_-]`, segments separated by single `/`).
    InvalidPrefix = 3,
    /// `joint_count` outside 1..=`SIDESTEP_MAX_JOINTS` at open, or a snapshot or
    /// target whose `joint_count` differs from the one given at open.
    JointCount = 4,
    /// Every handle slot is in use; close one first.
    TooManyHandles = 5,
    /// iceoryx2 refused the node, a service or a port (e.g. another HAL already
    /// publishes on the prefix); the reason is printed on stderr.
    IpcSetup = 6,
    /// The snapshot could not be loaned or sent.
    Publish = 7,
    /// The notification could not be sent.
    Notify = 8,
    /// Receiving failed.
    Receive = 9,
    /// A received sample broke the wire contract (format version, timestamps,
    /// non-finite value, unknown code, sequence not increasing); it was dropped
    /// and the caller's buffer left untouched.
    SampleRejected = 10,
    /// The snapshot's `header.source_timestamp_ns` lies in the future of
    /// `CLOCK_MONOTONIC` (another clock?); nothing was published.
    Timestamp = 11,
    /// An internal error (a caught panic) broke this handle; close it.
    Internal = 12,
}

impl Status {
    /// Every code, in value order.
    pub const ALL: [Status; 13] = [
        Status::Ok,
        Status::NullPointer,
        Status::InvalidHandle,
        Status::InvalidPrefix,
        Status::JointCount,
        Status::TooManyHandles,
        Status::IpcSetup,
        Status::Publish,
        Status::Notify,
        Status::Receive,
        Status::SampleRejected,
        Status::Timestamp,
        Status::Internal,
    ];

    /// The C value.
    #[must_use]
    pub const fn code(self) -> i32 {
        self as i32
    }

    /// The macro name in `sidestep_hal.h`, NUL-terminated for C.
    #[must_use]
    pub const fn name_nul(self) -> &'static str {
        match self {
            Status::Ok => "SIDESTEP_HAL_OK\0",
            Status::NullPointer => "SIDESTEP_HAL_ERROR_NULL_POINTER\0",
            Status::InvalidHandle => "SIDESTEP_HAL_ERROR_INVALID_HANDLE\0",
            Status::InvalidPrefix => "SIDESTEP_HAL_ERROR_INVALID_PREFIX\0",
            Status::JointCount => "SIDESTEP_HAL_ERROR_JOINT_COUNT\0",
            Status::TooManyHandles => "SIDESTEP_HAL_ERROR_TOO_MANY_HANDLES\0",
            Status::IpcSetup => "SIDESTEP_HAL_ERROR_IPC_SETUP\0",
            Status::Publish => "SIDESTEP_HAL_ERROR_PUBLISH\0",
            Status::Notify => "SIDESTEP_HAL_ERROR_NOTIFY\0",
            Status::Receive => "SIDESTEP_HAL_ERROR_RECEIVE\0",
            Status::SampleRejected => "SIDESTEP_HAL_ERROR_SAMPLE_REJECTED\0",
            Status::Timestamp => "SIDESTEP_HAL_ERROR_TIMESTAMP\0",
            Status::Internal => "SIDESTEP_HAL_ERROR_INTERNAL\0",
        }
    }

    /// The macro name without its NUL.
    #[must_use]
    pub fn name(self) -> &'static str {
        let s = self.name_nul();
        s.strip_suffix('\0').unwrap_or(s)
    }

    /// The code with value `code`, if any.
    #[must_use]
    pub fn from_code(code: i32) -> Option<Status> {
        Status::ALL.iter().copied().find(|s| s.code() == code)
    }
}

/// What `sidestep_hal_error_name` returns for a value that is no code.
pub const UNKNOWN_NAME_NUL: &str = "SIDESTEP_HAL_UNKNOWN_STATUS\0";

/// The NUL-terminated name of `code` (static storage).
pub(crate) fn name_ptr(code: i32) -> *const c_char {
    Status::from_code(code)
        .map_or(UNKNOWN_NAME_NUL, Status::name_nul)
        .as_ptr()
        .cast()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_their_index_and_names_are_unique_and_terminated() {
        for (i, s) in Status::ALL.iter().enumerate() {
            assert_eq!(s.code() as usize, i);
            assert_eq!(Status::from_code(s.code()), Some(*s));
            assert!(s.name_nul().ends_with('\0'));
            assert!(!s.name().contains('\0'));
            assert!(s.name().starts_with("SIDESTEP_HAL_"));
        }
        let mut names: Vec<_> = Status::ALL.iter().map(|s| s.name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), Status::ALL.len());
        assert_eq!(Status::from_code(-1), None);
        assert_eq!(Status::from_code(Status::ALL.len() as i32), None);
    }
}
