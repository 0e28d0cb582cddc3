//! A HAL written in Python (`bindings/python/example_hal.py`, iceoryx2's Python
//! package and the ctypes messages of `sidestep_msgs.py`) drives the real
//! `sidestep control` over shared memory, on its own prefix: the controller takes
//! its snapshots, the HAL takes the controller's targets, and the robot moves.
//!
//! Needs `.venv/bin/python` with `iceoryx2==0.9.3` (`.ci/requirements.txt`).
//! Without it the test prints why and passes, unless the environment variable
//! `CI` is set: then it fails, so CI cannot skip it silently.

use std::io::{BufRead, BufReader, Write as _};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use serde_json::Value;
use sidestep::config::{default_config_path, load_controller_config};
use sidestep::control::{ControllerModel, FaultFlags};
use sidestep::model::N_JOINTS;

const EXE: &str = env!("CARGO_BIN_EXE_sidestep");

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The venv's Python when it imports iceoryx2; otherwise why not.
fn python_with_iceoryx2() -> Result<PathBuf, String> {
    let python = repo().join(".venv/bin/python");
    if !python.is_file() {
        return Err(format!("{} does not exist", python.display()));
    }
    let out = Command::new(&python)
        .args(["-c", "import iceoryx2"])
        .output()
        .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    if out.status.success() {
        Ok(python)
    } else {
        Err(format!(
            "{} cannot import iceoryx2: {}",
            python.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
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

fn out_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("sidestep-python-client-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Starts the Python HAL and waits (up to 20 s) for its readiness line on stderr;
/// the rest of its stderr goes to the returned channel.
fn start_hal(python: &Path, prefix: &str, report: &Path) -> (Proc, mpsc::Receiver<String>) {
    let mut child = Command::new(python)
        .arg(repo().join("bindings/python/example_hal.py"))
        .args(["--prefix", prefix, "--seconds", "4", "--report"])
        .arg(report)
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
    let deadline = Instant::now() + Duration::from_secs(20);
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

#[test]
fn a_python_hal_drives_the_controller_over_shared_memory() {
    let python = match python_with_iceoryx2() {
        Ok(p) => p,
        Err(why) if std::env::var_os("CI").is_some() => {
            panic!("CI is set and {why}: create .venv with `pip install -r .ci/requirements.txt`")
        }
        Err(why) => {
            // Straight to stderr: the test harness does not capture this.
            let _ = writeln!(
                std::io::stderr(),
                "python_client: SKIPPED, {why} (python3 -m venv .venv && .venv/bin/pip install -r .ci/requirements.txt)"
            );
            return;
        }
    };
    let loaded = load_controller_config(&default_config_path()).unwrap();
    let model = ControllerModel::from_config(&loaded).unwrap();
    let p = format!("sidestep_test_python_{}", std::process::id());
    let out = out_dir();
    let (hal_report, control_summary) = (out.join("hal.json"), out.join("control.json"));

    let gait = Proc::start(&[
        "gait",
        "--scenario",
        "cross_legged",
        "--prefix",
        &p,
        "--linger-s",
        "30",
    ]);
    let (mut hal, hal_stderr) = start_hal(&python, &p, &hal_report);
    let control = Proc::start(&[
        "control",
        "--prefix",
        &p,
        "--summary",
        control_summary.to_str().unwrap(),
    ]);
    let hal_status = hal.wait(Duration::from_secs(20), "the Python HAL");
    assert!(control.terminate("sidestep control").success());
    assert!(gait.terminate("sidestep gait").success());
    let hal_log: Vec<String> = hal_stderr.try_iter().collect();
    assert!(
        hal_status.success(),
        "the Python HAL failed: {hal_status}\n{}",
        hal_log.join("\n")
    );

    let c = json(&control_summary);
    let h = json(&hal_report);
    eprintln!("controller: {c}\nPython HAL: {h}");
    // The controller ran on the HAL's snapshots: a target every tick, few holds.
    let ticks = u64_of(&c, "ticks");
    assert!(u64_of(&c, "targets_published") > 300, "{c}");
    assert!(u64_of(&c, "hold_ticks") * 10 <= ticks, "{c}");
    // Every snapshot the controller took was well formed; only timing can make one stale.
    let rejects = &c["sensor_rejects"];
    for reason in ["non_finite", "out_of_range", "wrong_version", "sequence"] {
        assert_eq!(u64_of(rejects, reason), 0, "{reason}: {c}");
    }
    assert!(u64_of(rejects, "stale") * 10 <= ticks, "{c}");
    // The HAL took the targets, none refused, none with a NaN.
    assert!(u64_of(&h, "snapshots_sent") > 300, "{h}");
    assert!(u64_of(&h, "targets_received") > 300, "{h}");
    assert_eq!(u64_of(&h, "targets_with_nan"), 0, "{h}");
    assert_eq!(u64_of(&h, "targets_refused"), 0, "{h}");
    let known: Vec<&str> = FaultFlags::NAMES.iter().map(|(_, n)| *n).collect();
    for name in h["fault_names_seen"].as_array().unwrap() {
        assert!(
            known.contains(&name.as_str().unwrap_or("")),
            "unknown fault {name}: {h}"
        );
    }
    // It started at the configured stance, and the robot moved as commanded.
    let stance = model.stance_rad;
    let (start, last) = (f64s(&h, "stance_rad"), f64s(&h, "last_q_rad"));
    assert_eq!((start.len(), last.len()), (N_JOINTS, N_JOINTS), "{h}");
    let (lower, upper) = (
        model.robot.lower_limits_rad(),
        model.robot.upper_limits_rad(),
    );
    let margin_rad = model.joint_range_margin_rad;
    let mut change_rad = 0.0_f64;
    for i in 0..N_JOINTS {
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
