//! The service as separate processes over real iceoryx2 shared memory, each test on
//! its own prefix, one at a time, control unpinned and without SCHED_FIFO: the demo
//! end to end, a HAL that dies and comes back, and a HAL that publishes bad samples.
//! Every wait is for a condition, with a generous timeout; nothing is counted in a
//! wall-clock window.

mod common;

use std::process::Command;

use common::procs::{json, out_dir, prefix, serial, Proc, Watcher, EXE};
use sidestep::control::FaultFlags;
use sidestep::msg::TelemetryV2;
use sidestep::telemetry::{parse_hgrm, MonitorSummary};

const STALE_AFTER_NS: i64 = 20_000_000; // config/robots/coman.toml service.stale_after_s

fn flags(t: &TelemetryV2) -> FaultFlags {
    FaultFlags(t.fault_flags)
}

fn controlling(t: &TelemetryV2) -> bool {
    !flags(t).contains(FaultFlags::HOLD)
}

#[test]
fn demo_runs_the_cross_legged_scenario_over_shared_memory() {
    let _one = serial();
    let out = out_dir("demo");
    let p = prefix("demo");
    let status = Command::new(EXE)
        .args(["demo", "--scenario", "cross_legged", "--prefix", &p])
        .args(["--core", "-1", "--priority", "0", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success(), "demo failed: {status}");

    let control = json(&out.join("control_summary.json"));
    let summary: MonitorSummary =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let ticks = control["ticks"].as_u64().unwrap();
    // The scenario is 1661 gait ticks (8.3 s) plus a 1 s linger; the controller starts
    // a moment after the gait and runs until the demo stops it.
    assert!(ticks >= 1600, "only {ticks} control ticks");
    // A target on every tick from the first accepted snapshot on (the connect wait
    // hands the first tick a snapshot unless the machine stalled right then).
    let targets = control["targets_published"].as_u64().unwrap();
    assert!(
        targets + 10 >= ticks && targets <= ticks,
        "{targets} targets in {ticks} ticks"
    );
    // The monitor's counts agree with the controller's; a sample it lost (its queue
    // holds 5 s) is counted as a gap, never silently.
    assert_eq!(
        summary.samples.ticks_seen + summary.samples.gaps,
        ticks,
        "{:?}",
        summary.samples
    );
    assert!(summary.deadline.consistent, "{:?}", summary.deadline);
    assert_eq!(
        Some(summary.deadline.misses_reported),
        control["deadline_misses"].as_u64()
    );
    assert_eq!(
        Some(summary.deadline.missed_cycles),
        control["missed_cycles"].as_u64()
    );
    // The legs never came closer than d_s − 1 mm.
    let min = summary.min_distance_m.expect("distances reported");
    assert!(min >= 0.010 - 1e-3, "min pair distance {min} m");
    // The .hgrm dumps parse and hold every sample the monitor saw.
    for name in ["compute_ns", "wake_latency_ns"] {
        let text = std::fs::read_to_string(out.join(format!("{name}.hgrm"))).unwrap();
        let rows = parse_hgrm(&text).unwrap();
        assert_eq!(rows.last().unwrap().2, summary.samples.ticks_seen, "{name}");
        assert!(rows
            .windows(2)
            .all(|w| w[0].0 <= w[1].0 && w[0].1 <= w[1].1));
    }
    assert!(out.join("latency.svg").is_file());
    // The demo's MCAP recording holds every telemetry sample the monitor counted.
    let recording = common::recording::read(&out.join(sidestep::record::DEMO_MCAP_FILE));
    common::recording::check_channels(&recording);
    assert_eq!(
        recording[sidestep::record::TOPIC_TELEMETRY].messages.len() as u64,
        summary.samples.received
    );
    // Every child exited 0 after SIGTERM (the demo fails otherwise), which drops its
    // iceoryx2 ports and node; that this leaves no files behind is shown by
    // tests/ipc_processes.rs, which can tell iceoryx2's hashed file names apart.
}

#[test]
fn a_dead_hal_makes_the_controller_hold_and_a_restarted_one_resumes_control() {
    let _one = serial();
    let p = prefix("stale");
    let gait = Proc::gait_lingering(&p);
    let hw = Proc::start(&["fake-hw", "--prefix", &p]);
    let mut w = Watcher::new(&p);
    let control = Proc::control(&["--prefix", &p]);
    w.wait_for("100 controlled ticks", |w| {
        w.count_since(0, controlling) >= 100
    });

    hw.kill();
    let killed_at = w.seen.len();
    w.wait_for("30 stale ticks after the HAL died", |w| {
        w.count_since(killed_at, |t| flags(t).contains(FaultFlags::STALE_SENSOR)) >= 30
    });
    // Never a tick on a sample older than stale_after; stale ticks hold.
    for t in &w.seen {
        if flags(t).contains(FaultFlags::STALE_SENSOR) {
            assert!(flags(t).contains(FaultFlags::HOLD), "tick {}", t.tick);
        } else {
            assert!(
                t.sensor_age_ns <= STALE_AFTER_NS,
                "tick {} used a {} ns old snapshot",
                t.tick,
                t.sensor_age_ns
            );
        }
    }

    let hw2 = Proc::start(&["fake-hw", "--prefix", &p]);
    let restarted_at = w.seen.len();
    w.wait_for("100 controlled ticks after the restart", |w| {
        w.count_since(restarted_at, controlling) >= 100
    });
    assert!(controlling(w.last().unwrap()));
    assert_eq!(w.targets_non_finite, 0);
    assert!(control.terminate().success());
    assert!(hw2.terminate().success());
    assert!(gait.terminate().success());
}

#[test]
fn bad_samples_are_rejected_and_counted_and_no_target_carries_a_nan() {
    let _one = serial();
    let p = prefix("faults");
    let out = out_dir("faults");
    let gait = Proc::start(&[
        "gait",
        "--scenario",
        "cross_legged",
        "--prefix",
        &p,
        "--linger-s",
        "600",
    ]);
    let hw_summary = out.join("hw.json");
    let hw = Proc::start(&[
        "fake-hw",
        "--prefix",
        &p,
        "--nan-every",
        "7",
        "--wrong-version-every",
        "11",
        "--backwards-every",
        "13",
        "--summary",
        hw_summary.to_str().unwrap(),
    ]);
    let control_summary = out.join("control.json");
    let mut w = Watcher::new(&p);
    let control = Proc::control(&[
        "--prefix",
        &p,
        "--summary",
        control_summary.to_str().unwrap(),
    ]);
    w.wait_for("every kind refused and 300 targets", |w| {
        w.last().is_some_and(|t| {
            let r = t.sensor_rejects;
            r.non_finite > 5 && r.wrong_version > 5 && r.sequence > 5 && t.targets_published > 300
        })
    });
    assert!(control.terminate().success());
    assert!(hw.terminate().success());
    assert!(gait.terminate().success());
    let c = json(&control_summary);
    let h = json(&hw_summary);
    let sent = |k: &str| h["corrupted"][k].as_u64().unwrap();
    let got = |k: &str| c["sensor_rejects"][k].as_u64().unwrap();
    // The controller polls on its own clock, so it may miss a sample the HAL sent; it
    // must never take a bad one, nor count one under another reason.
    assert!(got("non_finite") <= sent("nan"), "{c}\n{h}");
    assert!(got("wrong_version") <= sent("wrong_version"), "{c}\n{h}");
    assert!(got("sequence") <= sent("backwards"), "{c}\n{h}");
    assert_eq!(got("out_of_range") + got("implausible"), 0, "{c}");
    // Rejected samples were treated as missing, never as data: control went on.
    assert!(c["targets_published"].as_u64().unwrap() > 300, "{c}");
    // The HAL validates every target it takes: none was refused (no NaN, in range).
    assert_eq!(h["targets_rejected"].as_u64(), Some(0), "{h}");
    assert_eq!(w.targets_non_finite, 0);
}
