//! Misuse of the C ABI: NULL pointers, closed and made-up handles, wrong joint
//! counts, bad prefixes, bad samples. Each call returns its error code; nothing
//! crashes (this process survives every call) and nothing is written where it
//! must not be.

mod support;

use std::ffi::CString;

use sidestep::msg::{JointTargetsV1, TelemetryV2};
use sidestep_hal::*;
use support::*;

const NULL_POINTER: i32 = Status::NullPointer.code();
const INVALID_HANDLE: i32 = Status::InvalidHandle.code();
const JOINT_COUNT: i32 = Status::JointCount.code();

#[test]
fn null_pointers_are_refused() {
    let p = unique_prefix("null");
    let c = CString::new(p.as_str()).unwrap();
    let mut handle = 99;
    // SAFETY: NULL is allowed for every pointer argument; the others are valid.
    unsafe {
        assert_eq!(
            sidestep_hal_open(std::ptr::null(), 12, &mut handle),
            NULL_POINTER
        );
        assert_eq!(
            handle, SIDESTEP_HAL_INVALID_HANDLE,
            "a failed open writes 0"
        );
        assert_eq!(
            sidestep_hal_open(c.as_ptr(), 12, std::ptr::null_mut()),
            NULL_POINTER
        );
    }
    let h = open_ok(&p, 12);
    let (mut targets, mut telemetry, mut is_new) =
        (JointTargetsV1::zeroed(), TelemetryV2::zeroed(), 0);
    // SAFETY: as above.
    unsafe {
        assert_eq!(
            sidestep_hal_publish_sensors(h, std::ptr::null(), std::ptr::null_mut()),
            NULL_POINTER
        );
        assert_eq!(
            sidestep_hal_read_targets(h, std::ptr::null_mut(), &mut is_new),
            NULL_POINTER
        );
        assert_eq!(
            sidestep_hal_read_targets(h, &mut targets, std::ptr::null_mut()),
            NULL_POINTER
        );
        assert_eq!(
            sidestep_hal_read_telemetry(h, std::ptr::null_mut(), &mut is_new),
            NULL_POINTER
        );
        assert_eq!(
            sidestep_hal_read_telemetry(h, &mut telemetry, std::ptr::null_mut()),
            NULL_POINTER
        );
        // The sequence output is optional.
        assert_eq!(
            sidestep_hal_publish_sensors(h, &snapshot(12), std::ptr::null_mut()),
            OK
        );
    }
    assert_eq!(publish(h, &snapshot(12)), (OK, 2));
    assert_eq!(sidestep_hal_close(h), OK);
}

#[test]
fn a_closed_or_made_up_handle_is_refused_by_every_call() {
    let p = unique_prefix("closed");
    let h = open_ok(&p, 12);
    assert_eq!(sidestep_hal_close(h), OK);
    let made_up = [
        h,                  // closed
        0,                  // SIDESTEP_HAL_INVALID_HANDLE
        1,                  // slot 0, generation 0: never handed out
        h + (1 << 40),      // the same slot, a generation not reached
        (h & !0xff) | 0xff, // slot 254: beyond the table
        u64::MAX,
    ];
    let (mut targets, mut telemetry) = (JointTargetsV1::zeroed(), TelemetryV2::zeroed());
    let untouched = targets;
    for handle in made_up {
        assert_eq!(publish(handle, &snapshot(12)), (INVALID_HANDLE, 0));
        assert_eq!(sidestep_hal_notify(handle), INVALID_HANDLE);
        assert_eq!(read_targets(handle, &mut targets), (INVALID_HANDLE, 0));
        assert_eq!(read_telemetry(handle, &mut telemetry), (INVALID_HANDLE, 0));
        assert_eq!(sidestep_hal_close(handle), INVALID_HANDLE, "{handle:#x}");
    }
    assert_eq!(targets, untouched);
    // A new open may reuse the slot, never the handle; the old one stays dead.
    let h2 = open_ok(&p, 12);
    assert_ne!(h2, h);
    assert_eq!(sidestep_hal_notify(h), INVALID_HANDLE);
    assert_eq!(sidestep_hal_notify(h2), OK);
    assert_eq!(sidestep_hal_close(h2), OK);
    assert_eq!(sidestep_hal_close(h2), INVALID_HANDLE);
}

#[test]
fn wrong_joint_counts_are_refused() {
    let p = unique_prefix("joints");
    for bad in [0, 17, u32::MAX] {
        let (rc, handle) = open(&p, bad);
        assert_eq!(
            (rc, handle),
            (JOINT_COUNT, SIDESTEP_HAL_INVALID_HANDLE),
            "{bad}"
        );
    }
    // A snapshot for another joint count is not published.
    let mut controller = FakeController::new(&p);
    let h = open_ok(&p, 12);
    assert_eq!(publish(h, &snapshot(11)), (JOINT_COUNT, 0));
    let mut seen = snapshot(0);
    assert_eq!(controller.sensors.receive_latest(&mut seen), Ok(false));
    assert_eq!(publish(h, &snapshot(12)), (OK, 1));
    assert_eq!(controller.sensors.receive_latest(&mut seen), Ok(true));
    assert_eq!(sidestep_hal_close(h), OK);

    // A HAL opened for 10 joints refuses a 12-joint controller's targets.
    let h = open_ok(&p, 10);
    let t = controller.target(12, 1);
    controller.targets.publish(&t).unwrap();
    let mut out = JointTargetsV1::zeroed();
    assert_eq!(read_targets(h, &mut out), (JOINT_COUNT, 0));
    assert_eq!(
        out,
        JointTargetsV1::zeroed(),
        "a refused target is not copied"
    );
    // ... and takes a 10-joint one.
    let t = controller.target(10, 2);
    controller.targets.publish(&t).unwrap();
    assert_eq!(read_targets(h, &mut out), (OK, 1));
    assert_eq!(out, t);
    assert_eq!(sidestep_hal_close(h), OK);
}

#[test]
fn bad_prefixes_are_refused() {
    for bad in ["", "/a", "a/", "a//b", "a b", "ä", &"x".repeat(65)] {
        let (rc, handle) = open(bad, 12);
        assert_eq!(
            (rc, handle),
            (Status::InvalidPrefix.code(), SIDESTEP_HAL_INVALID_HANDLE),
            "{bad:?}"
        );
    }
    let not_utf8 = [0xffu8, 0xfe, 0];
    let mut handle = 5;
    // SAFETY: a NUL-terminated byte string and a writable handle.
    let rc = unsafe { sidestep_hal_open(not_utf8.as_ptr().cast(), 12, &mut handle) };
    assert_eq!(
        (rc, handle),
        (Status::InvalidPrefix.code(), SIDESTEP_HAL_INVALID_HANDLE)
    );
}

#[test]
fn bad_samples_are_refused_and_not_copied() {
    let p = unique_prefix("samples");
    let mut controller = FakeController::new(&p);
    let h = open_ok(&p, 12);
    let mut out = JointTargetsV1::zeroed();
    let rejected = (Status::SampleRejected.code(), 0);

    let good = controller.target(12, 1);
    controller.targets.publish(&good).unwrap();
    assert_eq!(read_targets(h, &mut out), (OK, 1));
    assert_eq!(read_targets(h, &mut out), (OK, 0), "nothing new");
    assert_eq!(out, good);

    let mut nan = controller.target(12, 2);
    nan.q_target_rad[4] = f64::NAN;
    controller.targets.publish(&nan).unwrap();
    assert_eq!(read_targets(h, &mut out), rejected);
    let mut version = controller.target(12, 3);
    version.header.format_version = 2;
    controller.targets.publish(&version).unwrap();
    assert_eq!(read_targets(h, &mut out), rejected);
    let mut backwards = controller.target(12, 4);
    backwards.header.sequence = good.header.sequence;
    controller.targets.publish(&backwards).unwrap();
    assert_eq!(read_targets(h, &mut out), rejected);
    assert_eq!(out, good, "no refused sample was copied");

    let mut telemetry = TelemetryV2::zeroed();
    let mut bad = controller.telemetry_sample(0, 0.02);
    bad.pair_distance_m[3] = f64::NAN; // +inf is a valid "not evaluated"
    controller.telemetry.publish(&bad).unwrap();
    assert_eq!(read_telemetry(h, &mut telemetry), rejected);
    assert_eq!(telemetry, TelemetryV2::zeroed());

    // A source timestamp in the future is refused before anything is sent.
    let mut future = snapshot(12);
    future.header.source_timestamp_ns = sidestep::rt::monotonic_ns() + 10_000_000_000;
    assert_eq!(publish(h, &future), (Status::Timestamp.code(), 0));
    let mut seen = snapshot(0);
    assert_eq!(controller.sensors.receive_latest(&mut seen), Ok(false));
    assert_eq!(sidestep_hal_close(h), OK);
}

#[test]
fn a_second_hal_on_one_prefix_is_refused() {
    let p = unique_prefix("second");
    let h = open_ok(&p, 12);
    assert_eq!(open(&p, 12), (Status::IpcSetup.code(), 0));
    assert_eq!(sidestep_hal_close(h), OK);
    // Once the first is closed, its publisher slot is free again.
    let h = open_ok(&p, 12);
    assert_eq!(sidestep_hal_close(h), OK);
}

#[test]
fn every_code_has_its_name_and_unknown_codes_a_fallback() {
    for s in Status::ALL {
        assert_eq!(name(s.code()), s.name());
    }
    for unknown in [-1, 13, 1000, i32::MIN, i32::MAX] {
        assert_eq!(name(unknown), "SIDESTEP_HAL_UNKNOWN_STATUS");
    }
}
