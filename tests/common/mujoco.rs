//! Runs the service graph with the MuJoCo HAL (`demo::mujoco_graph`, the
//! graph `sidestep demo --hal mujoco` runs) from a test: the test binary's
//! `sidestep`, the tests' venv, a unique prefix, unpinned, no SCHED_FIFO.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use serde_json::Value;
use sidestep::demo::mujoco_graph::{read_json, run_mujoco_graph, MujocoGraphOptions};
use sidestep::service::pacing::Trigger;

use super::python::{python_env, Extras};

/// One finished run's outputs.
pub struct MujocoRun {
    pub out: PathBuf,
    pub hal: Value,
    pub timing: Value,
    pub control: Value,
    pub wall_s: f64,
}

/// A scratch output directory for `tag`, emptied.
pub fn out_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sidestep-mujoco-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `scenario` for `seconds` (simulated in lockstep, wall otherwise) in the
/// harness and reads the HAL's and the controller's summaries.
pub fn run(
    tag: &str,
    scenario: &str,
    lockstep: bool,
    avoidance: bool,
    trigger: Trigger,
    seconds: f64,
) -> MujocoRun {
    run_graph(tag, scenario, lockstep, avoidance, trigger, seconds, true)
}

/// A lockstep run of `scenario` with avoidance, free (no harness: the robot on
/// its own feet, the HAL's fall detector on), the gait's stabiliser on.
pub fn run_free(tag: &str, scenario: &str, seconds: f64) -> MujocoRun {
    run_graph(tag, scenario, true, true, Trigger::Sensor, seconds, false)
}

fn run_graph(
    tag: &str,
    scenario: &str,
    lockstep: bool,
    avoidance: bool,
    trigger: Trigger,
    seconds: f64,
    harness: bool,
) -> MujocoRun {
    let env = python_env(Extras::Mujoco);
    let out = out_dir(tag);
    let options = MujocoGraphOptions {
        exe: PathBuf::from(env!("CARGO_BIN_EXE_sidestep")),
        python: env.python,
        scenario: scenario.into(),
        out: out.clone(),
        prefix: format!("sidestep_test_mujoco_{tag}_{}", std::process::id()),
        lockstep,
        harness,
        // As the demo runs them: on when free, off in the harness.
        stabiliser: !harness,
        avoidance,
        trigger,
        seconds,
        monitor: false,
        control_args: ["--core", "-1", "--priority", "0"]
            .map(String::from)
            .to_vec(),
        hal_args: Vec::new(),
        gait_args: Vec::new(),
        timeout_s: 120.0 + 30.0 * seconds,
        // Process tests run without SCHED_FIFO (the README's contract).
        raise_lockstep_priority: false,
    };
    let report = run_mujoco_graph(&options, &AtomicBool::new(false))
        .unwrap_or_else(|e| panic!("{tag}: the MuJoCo graph failed: {e}"));
    MujocoRun {
        hal: read_json(&out, "hal_summary.json").unwrap(),
        timing: read_json(&out, "hal_timing.json").unwrap(),
        control: read_json(&out, "control_summary.json").unwrap(),
        out,
        wall_s: report.wall_s,
    }
}

/// `v[key]` as u64, or a panic naming it.
pub fn count(v: &Value, key: &str) -> u64 {
    v[key]
        .as_u64()
        .unwrap_or_else(|| panic!("no count {key:?} in {v}"))
}

/// `v[key]` as f64, or a panic naming it.
pub fn number(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("no number {key:?} in {v}"))
}

/// Ticks with a judge contact of `set:kind` (e.g. `capsule:leg_leg`).
pub fn contact_ticks(hal: &Value, key: &str) -> u64 {
    count(&hal["contacts"][key], "ticks")
}

/// The file's bytes.
pub fn bytes(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(file).display()))
}

/// Where two CSV (or text) files first differ: the line, and for a CSV with a
/// header the columns whose values differ there (so a failed determinism check
/// says what diverged, not only that something did).
pub fn first_difference(a: &[u8], b: &[u8]) -> String {
    let (a, b) = (String::from_utf8_lossy(a), String::from_utf8_lossy(b));
    let header: Vec<&str> = a.lines().next().unwrap_or("").split(',').collect();
    let (mut la, mut lb) = (a.lines(), b.lines());
    for line in 1usize.. {
        match (la.next(), lb.next()) {
            (None, None) => return "no difference".into(),
            (Some(x), Some(y)) if x == y => continue,
            (Some(x), Some(y)) => {
                let columns: Vec<String> = x
                    .split(',')
                    .zip(y.split(','))
                    .enumerate()
                    .filter(|(_, (u, v))| u != v)
                    .take(8)
                    .map(|(i, (u, v))| format!("{}: {u} vs {v}", header.get(i).unwrap_or(&"?")))
                    .collect();
                return format!("line {line}: {}", columns.join("; "));
            }
            (x, y) => return format!("line {line}: {x:?} vs {y:?} (one file is shorter)"),
        }
    }
    unreachable!()
}
