//! A HAL written in Python with the installed `sidestep_hal` package
//! (`bindings/python`, `pip install`ed into the tests' venv by `common::python`)
//! drives the real `sidestep control` over shared memory, on its own prefix: the
//! controller takes its snapshots, the HAL takes the controller's targets, and the
//! robot moves.
//!
//! The venv is provisioned by the test itself (iceoryx2==0.9.3 from the package
//! registry); when that is impossible the test fails and says why.

mod common;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use common::python::{python_env, Extras};
use serde_json::Value;
use sidestep::config::{default_config_path, load_controller_config};
use sidestep::control::{ControllerModel, FaultFlags};
use sidestep::ipc::{self, ChannelSpec};
use sidestep::msg::{
    GaitReferenceV1, JointTargetsV1, LandingUpdateV1, ObstaclesV1, SensorSnapshotV2, TelemetryV2,
    WireMessage,
};

const EXE: &str = env!("CARGO_BIN_EXE_sidestep");

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A child process killed (SIGKILL) when dropped, so a failing test leaves nothing.
struct Proc(Child);

impl Proc {
    fn start(args: &[&str]) -> Self {
        let child = Command::new(EXE)
            .args(args)
            .stdout(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start sidestep {args:?}: {e}"));
        Proc(child)
    }

    /// Waits for the process to exit by itself within `limit`.
    fn wait(&mut self, limit: Duration, what: &str) -> std::process::ExitStatus {
        let t0 = Instant::now();
        loop {
            if let Some(s) = self.0.try_wait().unwrap() {
                return s;
            }
            assert!(t0.elapsed() < limit, "{what} still running after {limit:?}");
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// SIGTERM, then waits up to 10 s for the exit.
    fn terminate(mut self, what: &str) -> std::process::ExitStatus {
        sidestep::rt::send_terminate(self.0.id());
        self.wait(Duration::from_secs(10), what)
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}\n{text}", path.display()))
}

fn u64_of(v: &Value, key: &str) -> u64 {
    v[key]
        .as_u64()
        .unwrap_or_else(|| panic!("no count {key:?} in {v}"))
}

fn f64s(v: &Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("no array {key:?} in {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect()
}

fn out_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "sidestep-python-client-{tag}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Starts the example HAL (run from a scratch directory, so only the installed
/// package can be imported) and waits up to 60 s for its readiness line on stderr;
/// the rest of its stderr goes to the returned channel.
fn start_hal(
    python: &Path,
    cwd: &Path,
    prefix: &str,
    report: &Path,
    extra: &[&str],
) -> (Proc, mpsc::Receiver<String>) {
    let mut child = Command::new(python)
        .arg(repo().join("bindings/python/examples/example_hal.py"))
        .args(["--prefix", prefix, "--report"])
        .arg(report)
        .args(extra)
        .current_dir(cwd)
        .env_remove("PYTHONPATH")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", python.display()));
    let stderr = child.stderr.take().unwrap();
    let hal = Proc(child);
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut seen = Vec::new();
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        match rx.recv_timeout(left) {
            Ok(line) if line.starts_with("example_hal: ready") => return (hal, rx),
            Ok(line) => seen.push(line),
            Err(e) => panic!("the Python HAL never got ready ({e}):\n{}", seen.join("\n")),
        }
    }
}

/// The controller's summary and the HAL's report of one run.
struct Run {
    control: Value,
    hal: Value,
}

/// Runs `sidestep gait`, the example HAL (with `hal_args`, on `python`) and
/// `sidestep control` (with `--trigger trigger`) on a fresh prefix, waits up to
/// `limit` for the HAL to stop by itself, stops the others, and reads both
/// reports from `out`. Panics with the HAL's stderr when it failed.
fn drive(python: &Path, out: &Path, hal_args: &[&str], trigger: &str, limit: Duration) -> Run {
    let p = format!(
        "sidestep_test_python_{}_{}",
        out.file_name().unwrap().to_string_lossy().replace('-', "_"),
        std::process::id()
    );
    let (hal_report, control_summary) = (out.join("hal.json"), out.join("control.json"));
    let gait = Proc::start(&[
        "gait",
        "--scenario",
        "cross_legged",
        "--prefix",
        &p,
        "--linger-s",
        "240",
    ]);
    let (mut hal, hal_stderr) = start_hal(python, out, &p, &hal_report, hal_args);
    let control = Proc::start(&[
        "control",
        "--prefix",
        &p,
        "--trigger",
        trigger,
        "--core",
        "-1",
        "--priority",
        "0",
        "--summary",
        control_summary.to_str().unwrap(),
    ]);
    let hal_status = hal.wait(limit, "the Python HAL");
    assert!(control.terminate("sidestep control").success());
    assert!(gait.terminate("sidestep gait").success());
    let hal_log: Vec<String> = hal_stderr.try_iter().collect();
    assert!(
        hal_status.success(),
        "the Python HAL failed: {hal_status}\n{}",
        hal_log.join("\n")
    );
    let run = Run {
        control: json(&control_summary),
        hal: json(&hal_report),
    };
    eprintln!("controller: {}\nPython HAL: {}", run.control, run.hal);
    run
}

/// The checks every run passes: the HAL ran on the package installed in `venv`,
/// refused no target and saw no NaN, named only known fault bits, and every
/// snapshot the controller took was well formed (only timing can make one stale).
fn assert_clean(run: &Run, venv: &Path) {
    let (c, h) = (&run.control, &run.hal);
    for module in ["sidestep_hal", "sidestep_msgs"] {
        let file = h["modules"][module].as_str().unwrap_or("");
        assert!(Path::new(file).starts_with(venv), "{module}: {file}");
    }
    assert_eq!(u64_of(h, "targets_refused"), 0, "{h}");
    assert_eq!(u64_of(h, "targets_with_nan"), 0, "{h}");
    let known: Vec<&str> = FaultFlags::NAMES.iter().map(|(_, n)| *n).collect();
    let seen = h["fault_names_seen"].as_array().unwrap().iter();
    for name in seen.chain(
        h["telemetry"]["fault_names_seen"]
            .as_array()
            .into_iter()
            .flatten(),
    ) {
        assert!(
            known.contains(&name.as_str().unwrap_or("")),
            "unknown fault {name}: {h}"
        );
    }
    let rejects = &c["sensor_rejects"];
    for reason in ["non_finite", "out_of_range", "wrong_version", "sequence"] {
        assert_eq!(u64_of(rejects, reason), 0, "{reason}: {c}");
    }
}

/// The Rust channel specs with their payload type names, in the schema of
/// `sidestep_hal.channels.as_json()`.
fn rust_channels() -> Value {
    let entry = |c: &ChannelSpec, payload: &str| {
        serde_json::json!({
            "name": c.name,
            "payload": payload,
            "max_publishers": c.max_publishers,
            "max_subscribers": c.max_subscribers,
            "queue_depth": c.queue_depth,
        })
    };
    let payloads = [
        SensorSnapshotV2::TYPE_NAME,
        GaitReferenceV1::TYPE_NAME,
        ObstaclesV1::TYPE_NAME,
        JointTargetsV1::TYPE_NAME,
        LandingUpdateV1::TYPE_NAME,
        TelemetryV2::TYPE_NAME,
    ];
    let channels: Vec<Value> = ipc::ALL_CHANNELS
        .iter()
        .zip(payloads)
        .map(|(c, p)| entry(c, p))
        .collect();
    serde_json::json!(channels)
}

/// The Rust event specs in the schema of `sidestep_hal.channels.as_json()`.
fn rust_events() -> Value {
    let events: Vec<Value> = ipc::ALL_EVENTS
        .iter()
        .map(|e| {
            serde_json::json!({
                "name": e.name,
                "max_notifiers": e.max_notifiers,
                "max_listeners": e.max_listeners,
                "event_id": e.event_id,
            })
        })
        .collect();
    serde_json::json!(events)
}

/// The venv imports the package from site-packages (not from the source tree),
/// and its channel and event specs are the Rust ones, payload type names
/// included.
#[test]
fn the_installed_package_mirrors_the_rust_channels() {
    let env = python_env(Extras::Base);
    let scratch = out_dir("channels");
    let out = Command::new(&env.python)
        .args([
            "-c",
            "import json, sidestep_hal, sidestep_msgs\n\
             from sidestep_hal import channels\n\
             print(json.dumps({'files': [sidestep_hal.__file__, sidestep_msgs.__file__], **channels.as_json()}))",
        ])
        .current_dir(&scratch)
        .env_remove("PYTHONPATH")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let py: Value = serde_json::from_slice(&out.stdout).unwrap();
    for file in py["files"].as_array().unwrap() {
        let file = Path::new(file.as_str().unwrap());
        assert!(
            file.starts_with(&env.venv),
            "{} is not the installed copy in {}",
            file.display(),
            env.venv.display()
        );
    }
    assert_eq!(py["channels"], rust_channels());
    assert_eq!(py["events"], rust_events());
    std::fs::remove_dir_all(scratch).ok();
}

#[test]
fn a_python_hal_drives_the_controller_over_shared_memory() {
    // Process tests run one at a time (the README's contract).
    let _serial = common::procs::serial();
    let env = python_env(Extras::Base);
    let loaded = load_controller_config(&default_config_path()).unwrap();
    let model = ControllerModel::from_config(&loaded).unwrap();
    let out = out_dir("clock");
    // Runs until it has applied 300 targets; 120 s is only the give-up time.
    let run = drive(
        &env.python,
        &out,
        &["--targets", "300", "--seconds", "120"],
        "clock",
        Duration::from_secs(150),
    );
    assert_clean(&run, &env.venv);
    let (c, h) = (&run.control, &run.hal);
    // The HAL stopped because it applied its 300 targets, not at its give-up time.
    assert!(u64_of(h, "targets_applied") >= 300, "{h}");
    let ticks = u64_of(c, "ticks");
    assert!(u64_of(c, "targets_published") >= 300, "{c}");
    assert!(u64_of(c, "hold_ticks") < ticks, "{c}");
    // It started at the configured stance, and the robot moved as commanded.
    let stance = model.stance_rad;
    let n_joints = model.robot.n_joints();
    let (start, last) = (f64s(h, "stance_rad"), f64s(h, "last_q_rad"));
    assert_eq!((start.len(), last.len()), (n_joints, n_joints), "{h}");
    let (lower, upper) = (
        model.robot.lower_limits_rad(),
        model.robot.upper_limits_rad(),
    );
    let margin_rad = model.joint_range_margin_rad;
    let mut change_rad = 0.0_f64;
    for i in 0..n_joints {
        assert!(
            (start[i] - stance[i]).abs() < 1e-9,
            "joint {i}: HAL stance {} vs config {}",
            start[i],
            stance[i]
        );
        assert!(
            last[i].is_finite()
                && last[i] >= lower[i] - margin_rad
                && last[i] <= upper[i] + margin_rad,
            "joint {i}: {h}"
        );
        change_rad = change_rad.max((last[i] - stance[i]).abs());
    }
    assert!(
        change_rad > 1e-4,
        "the robot did not move: {change_rad} rad from the stance"
    );
    std::fs::remove_dir_all(out).ok();
}

/// `sidestep control --trigger sensor` ticks on the Python HAL's `sensors_ready`
/// notifications: in lockstep (the HAL publishes snapshot k, waits for the target
/// computed from k, applies it, repeats) for 1000 ticks, every target answers its
/// own snapshot and the loop allocates nothing outside Clarabel.
#[test]
fn the_sensor_trigger_runs_a_python_hal_in_lockstep_for_1000_ticks() {
    // Process tests run one at a time (the README's contract).
    let _serial = common::procs::serial();
    let env = python_env(Extras::Base);
    let out = out_dir("lockstep");
    let run = drive(
        &env.python,
        &out,
        &["--lockstep", "--targets", "1000", "--seconds", "240"],
        "sensor",
        Duration::from_secs(300),
    );
    assert_clean(&run, &env.venv);
    let (c, h) = (&run.control, &run.hal);
    assert!(u64_of(h, "targets_applied") >= 1000, "{h}");
    // In lockstep each applied target is the answer to the snapshot just sent.
    assert!(u64_of(h, "targets_for_their_snapshot") >= 1000, "{h}");
    assert_eq!(c["trigger"], "sensor", "{c}");
    assert!(u64_of(&c["pacing"], "event_ticks") >= 1000, "{c}");
    assert_eq!(u64_of(&c["pacing"], "wait_errors"), 0, "{c}");
    assert!(c["allocation_counting"].as_bool().unwrap_or(false), "{c}");
    assert_eq!(u64_of(c, "allocations_other_ticks"), 0, "{c}");
    std::fs::remove_dir_all(out).ok();
}

/// Copies the package sources (no build output, caches or egg-info).
fn copy_package(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap().map_while(Result::ok) {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name == "build" || name == "__pycache__" || name.ends_with(".egg-info") {
            continue;
        }
        let (src, dst) = (entry.path(), to.join(&name));
        if src.is_dir() {
            copy_package(&src, &dst);
        } else {
            std::fs::copy(&src, &dst).unwrap();
        }
    }
}

/// Runs `cmd`; panics with its output, and what is needed, when it fails.
fn run_or_explain(mut cmd: Command, what: &str) {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot {what}: {e} (needs python3 with venv on PATH)"));
    assert!(
        out.status.success(),
        "cannot {what} ({}; needs python3 with venv, and PyPI for iceoryx2==0.9.3):\n{}{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// What a HAL author does: a new venv, `pip install ./bindings/python` (a clean copy
/// of the package at that path, so pip's in-tree build leaves the work tree alone),
/// then a HAL on nothing but the installed package drives `sidestep control` in
/// lockstep and reads its telemetry through the package's client.
#[test]
fn pip_install_into_a_fresh_venv_then_the_hal_drives_the_controller() {
    // Process tests run one at a time (the README's contract).
    let _serial = common::procs::serial();
    let root = out_dir("fresh-venv");
    copy_package(
        &repo().join("bindings/python"),
        &root.join("bindings/python"),
    );
    let venv = root.join("venv");
    let mut create = Command::new("python3");
    create.args(["-m", "venv"]).arg(&venv);
    run_or_explain(create, "create a venv");
    let python = venv.join("bin/python");
    let mut install = Command::new(&python);
    install
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "./bindings/python",
        ])
        .current_dir(&root);
    run_or_explain(install, "pip install ./bindings/python");

    let run_dir = root.join("run");
    std::fs::create_dir_all(&run_dir).unwrap();
    let run = drive(
        &python,
        &run_dir,
        &[
            "--lockstep",
            "--read-telemetry",
            "--targets",
            "300",
            "--seconds",
            "240",
        ],
        "sensor",
        Duration::from_secs(300),
    );
    assert_clean(&run, &venv);
    let (c, h) = (&run.control, &run.hal);
    assert!(u64_of(h, "targets_for_their_snapshot") >= 300, "{h}");
    // Telemetry arrived through the client, every sample in tick order (its fault
    // bits named from the package's table: `assert_clean`).
    let t = &h["telemetry"];
    assert!(u64_of(t, "received") > 0, "{h}");
    assert_eq!(t["in_order"], true, "{h}");
    assert!(u64_of(t, "last_tick") <= u64_of(c, "ticks"), "{h}\n{c}");
    std::fs::remove_dir_all(root).ok();
}
