//! The service as separate processes over real iceoryx2 shared memory, each test on
//! its own prefix: the demo end to end, a HAL that dies and comes back, and a HAL
//! that publishes bad samples.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use sidestep::control::FaultFlags;
use sidestep::ipc::{self, IpcNode};
use sidestep::msg::TelemetryV2;
use sidestep::telemetry::{parse_hgrm, MonitorSummary};

const EXE: &str = env!("CARGO_BIN_EXE_sidestep");

fn prefix(tag: &str) -> String {
    format!("sidestep_test_{tag}_{}", std::process::id())
}

fn out_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sidestep-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A child process killed (SIGKILL) when dropped, so a failing test leaves nothing.
struct Proc(Child);

impl Proc {
    fn start(args: &[&str]) -> Self {
        let child = Command::new(EXE)
            .args(args)
            .stdout(Stdio::null())
            .spawn()
            .unwrap();
        Proc(child)
    }
    fn terminate(mut self) -> std::process::ExitStatus {
        sidestep::rt::send_terminate(self.0.id());
        let t0 = Instant::now();
        loop {
            if let Some(s) = self.0.try_wait().unwrap() {
                return s;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(10),
                "process ignored SIGTERM"
            );
            std::thread::sleep(Duration::from_millis(10));
        }
    }
    fn kill(mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

#[test]
fn demo_runs_the_cross_legged_scenario_over_shared_memory() {
    let out = out_dir("demo");
    let p = prefix("demo");
    let status = Command::new(EXE)
        .args([
            "demo",
            "--scenario",
            "cross_legged",
            "--prefix",
            &p,
            "--out",
        ])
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
    assert!(
        summary
            .faults
            .get("NO_GAIT_REFERENCE")
            .copied()
            .unwrap_or(0)
            < ticks / 20,
        "{:?}",
        summary.faults
    );
    // A target every tick (the controller waits for a first snapshot before its first tick).
    assert_eq!(
        control["targets_published"].as_u64(),
        Some(ticks),
        "{control}"
    );
    // The monitor saw every tick, and its counts agree with the controller's.
    assert_eq!(summary.samples.ticks_seen, ticks);
    assert_eq!(summary.samples.gaps, 0);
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
    // The .hgrm dumps parse and hold every sample.
    for name in ["compute_ns", "wake_latency_ns"] {
        let text = std::fs::read_to_string(out.join(format!("{name}.hgrm"))).unwrap();
        let rows = parse_hgrm(&text).unwrap();
        assert_eq!(rows.last().unwrap().2, ticks, "{name}");
        assert!(rows
            .windows(2)
            .all(|w| w[0].0 <= w[1].0 && w[0].1 <= w[1].1));
    }
    assert!(out.join("latency.svg").is_file());
    // Every child exited 0 after SIGTERM (the demo fails otherwise), which drops its
    // iceoryx2 ports and node; that this leaves no files behind is shown by
    // tests/ipc_processes.rs, which can tell iceoryx2's hashed file names apart.
}

/// Reads telemetry of the controller on `prefix`.
struct TelemetryReader {
    _node: IpcNode,
    sub: ipc::LatestSubscriber<TelemetryV2>,
    sample: TelemetryV2,
}

impl TelemetryReader {
    fn new(prefix: &str) -> Self {
        let node = IpcNode::new(prefix, "test_reader").unwrap();
        let sub = node.subscriber::<TelemetryV2>(&ipc::TELEMETRY).unwrap();
        Self {
            _node: node,
            sub,
            sample: TelemetryV2::zeroed(),
        }
    }
    /// Every sample that arrived within `wait`, oldest first.
    fn collect(&mut self, wait: Duration) -> Vec<TelemetryV2> {
        let t0 = Instant::now();
        let mut v = Vec::new();
        while t0.elapsed() < wait {
            while let Ok(true) = self.sub.receive_next(&mut self.sample) {
                v.push(self.sample);
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        v
    }
}

const STALE_AFTER_NS: i64 = 20_000_000; // config/coman.toml service.stale_after_s

#[test]
fn a_dead_hal_makes_the_controller_hold_and_a_restarted_one_resumes_control() {
    let p = prefix("stale");
    let gait = Proc::start(&[
        "gait",
        "--scenario",
        "cross_legged",
        "--prefix",
        &p,
        "--linger-s",
        "60",
    ]);
    let hw = Proc::start(&["fake-hw", "--prefix", &p]);
    let mut reader = TelemetryReader::new(&p);
    let control = Proc::start(&["control", "--prefix", &p]);
    let before = reader.collect(Duration::from_millis(1500));
    assert!(
        before.len() > 100,
        "controller published {} samples",
        before.len()
    );
    let controlling = |t: &TelemetryV2| !FaultFlags(t.fault_flags).contains(FaultFlags::HOLD);
    assert!(before.iter().filter(|t| controlling(t)).count() > 100);

    hw.kill();
    let during = reader.collect(Duration::from_millis(500));
    // Never a tick on a sample older than stale_after; then STALE_SENSOR and a hold.
    for t in before.iter().chain(&during) {
        let f = FaultFlags(t.fault_flags);
        if !f.contains(FaultFlags::STALE_SENSOR) {
            assert!(
                t.sensor_age_ns <= STALE_AFTER_NS,
                "tick {} used a {} ns old snapshot",
                t.tick,
                t.sensor_age_ns
            );
        }
    }
    let stale: Vec<_> = during
        .iter()
        .filter(|t| FaultFlags(t.fault_flags).contains(FaultFlags::STALE_SENSOR))
        .collect();
    assert!(
        stale.len() > 50,
        "only {} stale ticks after the HAL died",
        stale.len()
    );
    assert!(stale
        .iter()
        .all(|t| FaultFlags(t.fault_flags).contains(FaultFlags::HOLD)));
    assert!(during
        .last()
        .map(|t| FaultFlags(t.fault_flags).contains(FaultFlags::STALE_SENSOR))
        .unwrap());

    let hw2 = Proc::start(&["fake-hw", "--prefix", &p]);
    let after = reader.collect(Duration::from_millis(1500));
    let resumed = after.iter().filter(|t| controlling(t)).count();
    assert!(resumed > 100, "control resumed on only {resumed} ticks");
    assert!(controlling(after.last().unwrap()));
    assert!(control.terminate().success());
    assert!(hw2.terminate().success());
    assert!(gait.terminate().success());
}

#[test]
fn bad_samples_are_rejected_and_counted_and_no_target_carries_a_nan() {
    let p = prefix("faults");
    let out = out_dir("faults");
    let gait = Proc::start(&[
        "gait",
        "--scenario",
        "cross_legged",
        "--prefix",
        &p,
        "--linger-s",
        "60",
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
    let control = Proc::start(&[
        "control",
        "--prefix",
        &p,
        "--summary",
        control_summary.to_str().unwrap(),
    ]);
    std::thread::sleep(Duration::from_secs(3));
    assert!(control.terminate().success());
    assert!(hw.terminate().success());
    assert!(gait.terminate().success());
    let c = json(&control_summary);
    let h = json(&hw_summary);
    let rejects = &c["sensor_rejects"];
    let sent = |k: &str| h[k].as_u64().unwrap();
    let got = |k: &str| rejects[k].as_u64().unwrap();
    // The controller polls every 5 ms on its own clock, so it may miss a sample the HAL
    // sent; it must never take a bad one. Each kind was sent dozens of times.
    assert!(
        sent("nan_sent") > 30 && sent("wrong_version_sent") > 20 && sent("backwards_sent") > 15,
        "{h}"
    );
    assert!(
        got("non_finite") > 0 && got("non_finite") <= sent("nan_sent"),
        "{c}"
    );
    assert!(
        got("wrong_version") > 0 && got("wrong_version") <= sent("wrong_version_sent"),
        "{c}"
    );
    assert!(
        got("sequence") > 0 && got("sequence") <= sent("backwards_sent"),
        "{c}"
    );
    // Rejected samples were treated as missing, never as data: control went on.
    assert!(c["targets_published"].as_u64().unwrap() > 300, "{c}");
    // The HAL validates every target it takes: none was refused (no NaN, in range).
    assert_eq!(h["targets_rejected"].as_u64(), Some(0), "{h}");
    assert!(h["targets_received"].as_u64().unwrap() > 300, "{h}");
}
