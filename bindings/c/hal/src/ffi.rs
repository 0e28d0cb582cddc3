//! The C ABI: `sidestep_hal_*`, declared in `bindings/c/sidestep_hal.h`.
//!
//! Every entry returns a [`Status`] code, checks each pointer for NULL, reads
//! and writes the caller's structs unaligned-safe, and runs its body inside
//! `catch_unwind`: no panic ever crosses into C (one would become
//! `SIDESTEP_HAL_ERROR_INTERNAL`). Only `sidestep_hal_open` and
//! `sidestep_hal_close` allocate.

#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

use core::ffi::{c_char, c_int, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use sidestep::msg::{JointTargetsV1, SensorSnapshotV2, TelemetryV2};

use crate::endpoint::{Endpoint, OpenError};
use crate::slots;
use crate::status::{name_ptr, Status};

/// A HAL endpoint handle; [`SIDESTEP_HAL_INVALID_HANDLE`] (0) is never valid.
pub type SidestepHal = u64;

/// The value no open ever returns; a failed open writes it.
pub const SIDESTEP_HAL_INVALID_HANDLE: SidestepHal = 0;

/// Runs `body` and turns its outcome, or a panic, into a C code.
fn guarded(body: impl FnOnce() -> Result<(), Status>) -> c_int {
    let status = match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => Status::Ok,
        Ok(Err(status)) => status,
        Err(_) => Status::Internal,
    };
    status.code()
}

/// Opens a HAL endpoint on `prefix` (a NUL-terminated service-name prefix, e.g.
/// `"sidestep"`) for `joint_count` joints and writes its handle to `*handle`
/// (or [`SIDESTEP_HAL_INVALID_HANDLE`] on failure).
///
/// Creates or opens, with the controller's settings, `<prefix>/sensors`
/// (publisher), `<prefix>/sensors_ready` (notifier), `<prefix>/joint_targets`
/// and `<prefix>/telemetry` (subscribers). Cleans up dead nodes first. Allocates.
///
/// # Safety
/// `prefix` is NULL or a NUL-terminated string; `handle` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn sidestep_hal_open(
    prefix: *const c_char,
    joint_count: u32,
    handle: *mut SidestepHal,
) -> c_int {
    guarded(|| {
        if handle.is_null() {
            return Err(Status::NullPointer);
        }
        // SAFETY: checked non-null; the caller guarantees it is writable.
        unsafe { handle.write_unaligned(SIDESTEP_HAL_INVALID_HANDLE) };
        if prefix.is_null() {
            return Err(Status::NullPointer);
        }
        // SAFETY: checked non-null; the caller guarantees NUL termination.
        let prefix = unsafe { CStr::from_ptr(prefix) }
            .to_str()
            .map_err(|_| Status::InvalidPrefix)?;
        let endpoint = Endpoint::open(prefix, joint_count).map_err(|e| {
            if let OpenError::Ipc(reason) = &e {
                eprintln!("sidestep_hal_open({prefix:?}): {reason}");
            }
            e.status()
        })?;
        let opened = slots::insert(endpoint).ok_or(Status::TooManyHandles)?;
        // SAFETY: as above.
        unsafe { handle.write_unaligned(opened) };
        Ok(())
    })
}

/// Publishes `*snapshot` on `<prefix>/sensors`. The caller fills the data
/// (`joint_count` must equal the open's); the library fills the header: format
/// version, this open's publisher epoch, the next sequence (1, 2, ...), the
/// publish timestamp, and the source timestamp unless the caller set
/// `header.source_timestamp_ns` (when the encoders were read; 0: now). Every
/// other header field of `*snapshot` is ignored. Writes the sequence to
/// `*sequence` unless that is NULL. No allocation.
///
/// # Safety
/// `snapshot` is NULL or points to a readable `SidestepSensorSnapshotV2`;
/// `sequence` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn sidestep_hal_publish_sensors(
    handle: SidestepHal,
    snapshot: *const SensorSnapshotV2,
    sequence: *mut u64,
) -> c_int {
    guarded(|| {
        if snapshot.is_null() {
            return Err(Status::NullPointer);
        }
        // SAFETY: checked non-null; the caller guarantees it is readable.
        let data = unsafe { snapshot.read_unaligned() };
        let sent = slots::with_endpoint(handle, |ep| ep.publish_sensors(&data))?;
        if !sequence.is_null() {
            // SAFETY: checked non-null; the caller guarantees it is writable.
            unsafe { sequence.write_unaligned(sent) };
        }
        Ok(())
    })
}

/// Notifies `<prefix>/sensors_ready` (event id 0): "a new snapshot is
/// published". Call it after each `sidestep_hal_publish_sensors` when the HAL
/// owns the cycle (`sidestep control --trigger sensor`); a controller on its
/// own clock ignores it, and nobody listening is not an error. No allocation
/// once the listeners are connected.
#[no_mangle]
pub extern "C" fn sidestep_hal_notify(handle: SidestepHal) -> c_int {
    guarded(|| slots::with_endpoint(handle, |ep| ep.notify()))
}

/// Copies the newest joint targets into `*targets` and sets `*is_new` to 1 when
/// a new valid sample arrived since the last call; otherwise `*is_new` is 0 and
/// `*targets` untouched. A sample for another joint count
/// (`SIDESTEP_HAL_ERROR_JOINT_COUNT`) or breaking the wire contract
/// (`SIDESTEP_HAL_ERROR_SAMPLE_REJECTED`: version, timestamps, a non-finite
/// value, an unknown code, sequence not increasing) is dropped: `*is_new` 0,
/// `*targets` untouched. No allocation.
///
/// # Safety
/// `targets` and `is_new` are NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn sidestep_hal_read_targets(
    handle: SidestepHal,
    targets: *mut JointTargetsV1,
    is_new: *mut c_int,
) -> c_int {
    guarded(|| {
        if targets.is_null() || is_new.is_null() {
            return Err(Status::NullPointer);
        }
        // SAFETY: checked non-null; the caller guarantees it is writable.
        unsafe { is_new.write_unaligned(0) };
        slots::with_endpoint(handle, |ep| {
            if let Some(t) = ep.read_targets()? {
                // SAFETY: both checked non-null; the caller guarantees writability.
                unsafe {
                    targets.write_unaligned(*t);
                    is_new.write_unaligned(1);
                }
            }
            Ok(())
        })
    })
}

/// Copies the oldest unread telemetry sample (one per controller tick, queued up
/// to 1024 deep) into `*telemetry` and sets `*is_new` to 1; 0 with `*telemetry`
/// untouched when none is waiting. Call until `*is_new` is 0 to see every tick.
/// A sample breaking the wire contract is dropped
/// (`SIDESTEP_HAL_ERROR_SAMPLE_REJECTED`). No allocation.
///
/// # Safety
/// `telemetry` and `is_new` are NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn sidestep_hal_read_telemetry(
    handle: SidestepHal,
    telemetry: *mut TelemetryV2,
    is_new: *mut c_int,
) -> c_int {
    guarded(|| {
        if telemetry.is_null() || is_new.is_null() {
            return Err(Status::NullPointer);
        }
        // SAFETY: checked non-null; the caller guarantees it is writable.
        unsafe { is_new.write_unaligned(0) };
        slots::with_endpoint(handle, |ep| {
            if let Some(t) = ep.read_telemetry()? {
                // SAFETY: both checked non-null; the caller guarantees writability.
                unsafe {
                    telemetry.write_unaligned(*t);
                    is_new.write_unaligned(1);
                }
            }
            Ok(())
        })
    })
}

/// Closes the endpoint: drops its ports and node, which removes their iceoryx2
/// resources. The handle is invalid afterwards (every call with it returns
/// `SIDESTEP_HAL_ERROR_INVALID_HANDLE`, closing it again too).
#[no_mangle]
pub extern "C" fn sidestep_hal_close(handle: SidestepHal) -> c_int {
    guarded(|| slots::remove(handle).map(drop))
}

/// The name of a return code (`"SIDESTEP_HAL_OK"`, `"SIDESTEP_HAL_ERROR_..."`),
/// or `"SIDESTEP_HAL_UNKNOWN_STATUS"`: a static string, never NULL.
#[no_mangle]
pub extern "C" fn sidestep_hal_error_name(code: c_int) -> *const c_char {
    name_ptr(code)
}
