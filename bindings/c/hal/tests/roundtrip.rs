//! What the library puts on the wire and hands back: the snapshot header it
//! stamps, the newest target, every telemetry sample in order, the notification
//! — against a stand-in controller made with `sidestep::ipc`.

mod support;

use std::time::Duration;

use sidestep::msg::{JointTargetsV1, SensorSnapshotV2, TelemetryV2, FORMAT_VERSION};
use sidestep_hal::*;
use support::*;

#[test]
fn the_library_stamps_the_header_and_keeps_the_data() {
    let p = unique_prefix("stamp");
    let mut controller = FakeController::new(&p);
    let h = open_ok(&p, 12);
    let mut seen = SensorSnapshotV2::zeroed();
    let mut epoch = None;
    for k in 1..=5u64 {
        let mut s = snapshot(12);
        s.q_rad[3] = 0.5 + 0.01 * k as f64;
        // Garbage in the header is ignored; a source timestamp is kept.
        s.header.sequence = 999;
        s.header.format_version = 7;
        let before = sidestep::rt::monotonic_ns();
        if k == 3 {
            s.header.source_timestamp_ns = before - 1_000;
        }
        assert_eq!(publish(h, &s), (OK, k));
        let after = sidestep::rt::monotonic_ns();
        assert_eq!(controller.sensors.receive_latest(&mut seen), Ok(true));
        let hd = seen.header;
        assert_eq!((hd.format_version, hd.sequence), (FORMAT_VERSION, k));
        assert_ne!(hd.publisher_epoch, 0);
        assert_eq!(*epoch.get_or_insert(hd.publisher_epoch), hd.publisher_epoch);
        if k == 3 {
            assert_eq!(hd.source_timestamp_ns, before - 1_000);
        } else {
            assert!(before <= hd.source_timestamp_ns && hd.source_timestamp_ns <= after);
        }
        assert!(hd.source_timestamp_ns <= hd.publish_timestamp_ns);
        assert!(hd.publish_timestamp_ns <= after);
        assert_eq!(seen.q_rad, s.q_rad);
        assert_eq!(seen.world_q_pelvis, s.world_q_pelvis);
        assert_eq!(seen.joint_count, 12);
    }
    assert_eq!(sidestep_hal_close(h), OK);
    // A new open is a new publisher epoch, restarting the sequence.
    let h = open_ok(&p, 12);
    assert_eq!(publish(h, &snapshot(12)), (OK, 1));
    assert_eq!(controller.sensors.receive_latest(&mut seen), Ok(true));
    assert_ne!(Some(seen.header.publisher_epoch), epoch);
    assert_eq!(sidestep_hal_close(h), OK);
}

#[test]
fn targets_are_the_newest_and_telemetry_comes_in_order() {
    let p = unique_prefix("read");
    let mut controller = FakeController::new(&p);
    let h = open_ok(&p, 12);
    let mut out = JointTargetsV1::zeroed();
    assert_eq!(
        read_targets(h, &mut out),
        (OK, 0),
        "no controller output yet"
    );
    let mut last = out;
    for k in 1..=3 {
        last = controller.target(12, k);
        controller.targets.publish(&last).unwrap();
    }
    assert_eq!(read_targets(h, &mut out), (OK, 1));
    assert_eq!(out, last, "only the newest of three");
    assert_eq!(read_targets(h, &mut out), (OK, 0));

    let mut telemetry = TelemetryV2::zeroed();
    for tick in 0..10 {
        let t = controller.telemetry_sample(tick, 0.02 + 0.001 * tick as f64);
        controller.telemetry.publish(&t).unwrap();
    }
    for tick in 0..10 {
        assert_eq!(read_telemetry(h, &mut telemetry), (OK, 1));
        assert_eq!(telemetry.tick, tick, "every sample, oldest first");
    }
    assert_eq!(read_telemetry(h, &mut telemetry), (OK, 0));
    assert_eq!(sidestep_hal_close(h), OK);
}

#[test]
fn notify_reaches_the_sensors_ready_listener_and_nobody_listening_is_fine() {
    let p = unique_prefix("notify");
    let h = open_ok(&p, 12);
    assert_eq!(sidestep_hal_notify(h), OK, "no listener yet");
    let mut controller = FakeController::new(&p);
    assert_eq!(publish(h, &snapshot(12)).0, OK);
    assert_eq!(sidestep_hal_notify(h), OK);
    assert_eq!(
        controller
            .sensors_ready
            .timed_wait_one(Duration::from_secs(5)),
        Ok(true)
    );
    assert_eq!(controller.sensors_ready.drain(), Ok(false));
    assert_eq!(sidestep_hal_close(h), OK);
}

#[test]
fn a_handle_works_from_another_thread() {
    let p = unique_prefix("thread");
    let mut controller = FakeController::new(&p);
    let h = open_ok(&p, 12);
    let sent = std::thread::spawn(move || publish(h, &snapshot(12)))
        .join()
        .unwrap();
    assert_eq!(sent, (OK, 1));
    let mut seen = SensorSnapshotV2::zeroed();
    assert_eq!(controller.sensors.receive_latest(&mut seen), Ok(true));
    assert_eq!(
        std::thread::spawn(move || sidestep_hal_close(h))
            .join()
            .unwrap(),
        OK
    );
}
