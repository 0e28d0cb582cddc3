//! The service graph with the MuJoCo HAL instead of fake-hw: the Python HAL
//! (`python -m sidestep_hal.mujoco_hal`), `sidestep gait`, `sidestep control`
//! and optionally `sidestep monitor`, as child processes on one prefix. Used by
//! `sidestep demo --hal mujoco` and by the tests, so both run the same graph.
//!
//! - Lockstep: `gait --lockstep`, `control --trigger sensor` with
//!   `config/robots/coman_lockstep.toml` (the wall-clock fault rules widened, see that
//!   file), the HAL with `--lockstep`: deterministic, faster than real time.
//! - Real time: the gait on its own clock, the HAL on its own 5 ms schedule, the
//!   controller on either trigger, with `config/robots/coman.toml`.
//!
//! The HAL starts first and says when it is ready; then the gait, then the
//! controller (which waits for both before its first tick). The HAL ends the run
//! after its simulated seconds (in both modes) and says so; the
//! controller and the gait are then stopped with SIGTERM (before the last
//! snapshot goes stale, so no hold ticks pad the histograms), the HAL writes its
//! log and exits, the monitor is stopped last (it writes its dumps on exit).
//!
//! In lockstep the HAL and the gait node run at SCHED_FIFO
//! [`LOCKSTEP_FIFO_PRIORITY`], below the controller's 80 (or, without the
//! permission for that, at nice [`LOCKSTEP_NICE`]; a warning when neither is
//! allowed, and the run is the same, slower). The cycle is a chain of three
//! processes, each waiting on the one before, so a build beside it that takes
//! the CPU from any one of them stalls all three: cross-legged with a cargo
//! build beside it ran 2.4-4.1x real time at nice 0, 3.1-3.4x at nice -5 and
//! 5.5-5.8x at FIFO 70 (each blocks on an event between its turns, so the chain
//! holds at most one core at a time).

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use super::process::{poll, spawn, stop_in_order, terminate, Proc};
use crate::service::pacing::Trigger;
use crate::service::python_env::repo_dir;

/// The SCHED_FIFO priority of the lockstep HAL and gait node (below the
/// controller's `service.fifo_priority`, 80 in the shipped configs).
pub const LOCKSTEP_FIFO_PRIORITY: i32 = 70;
/// Their nice value where SCHED_FIFO is not permitted.
pub const LOCKSTEP_NICE: i32 = -5;

/// Raises a lockstep child's priority (its main thread, where both the HAL and
/// the gait node do their work): SCHED_FIFO, else nice; a warning when neither
/// is permitted.
fn raise_priority(p: &Proc) -> Option<String> {
    let Ok(pid) = libc::pid_t::try_from(p.child.id()) else {
        return Some(format!(
            "sidestep demo: warning: {}: pid out of range",
            p.name
        ));
    };
    let param = libc::sched_param {
        sched_priority: LOCKSTEP_FIFO_PRIORITY,
    };
    // SAFETY: a valid sched_param that outlives the call; a dead or foreign
    // pid is an error return, nothing else.
    if unsafe { libc::sched_setscheduler(pid, libc::SCHED_FIFO, &param) } == 0 {
        return None;
    }
    let fifo_error = std::io::Error::last_os_error();
    // SAFETY: setpriority reads no memory.
    if unsafe { libc::setpriority(libc::PRIO_PROCESS, pid.unsigned_abs(), LOCKSTEP_NICE) } == 0 {
        return None;
    }
    Some(format!(
        "sidestep demo: warning: {} at normal priority (SCHED_FIFO {LOCKSTEP_FIFO_PRIORITY}: {fifo_error}; nice {LOCKSTEP_NICE}: {})",
        p.name,
        std::io::Error::last_os_error()
    ))
}

/// The gait node's log in a run's directory (`gait --log`): the ZMP figure
/// reads the reference ZMP from it.
pub const GAIT_LOG_FILE: &str = "gait_log.csv";

/// How to run the graph.
#[derive(Clone, Debug)]
pub struct MujocoGraphOptions {
    /// The `sidestep` binary (the children are its subcommands).
    pub exe: PathBuf,
    /// The venv's Python with `sidestep-hal[mujoco]` installed.
    pub python: PathBuf,
    /// Scenario name (`config/scenarios/`) or file.
    pub scenario: String,
    /// Where every output goes (created).
    pub out: PathBuf,
    pub prefix: String,
    pub lockstep: bool,
    /// The pelvis in the harness; false runs free (the HAL's fall detector ends
    /// the run when the robot falls, and says so in `hal_summary.json`).
    pub harness: bool,
    /// The gait node's compliance stabiliser (`gait --stabiliser on|off`). Free
    /// runs want it (the paper's runs have it on throughout); in the harness it
    /// stays off: the rig carries part of the weight, so the feet's wrenches are
    /// not the robot's ZMP and the stabiliser would answer a wrong signal.
    pub stabiliser: bool,
    /// false: the controller without collision rows (lockstep only).
    pub avoidance: bool,
    /// `--trigger` of the controller (lockstep needs `sensor`).
    pub trigger: Trigger,
    /// Simulated seconds the HAL runs (in real time a loaded machine takes longer on
    /// the wall clock: missed releases are skipped, not simulated away).
    pub seconds: f64,
    /// Start `sidestep monitor` too (histograms and `recording.mcap` in `out`).
    pub monitor: bool,
    /// Extra arguments for `sidestep control` (e.g. `--core -1 --priority 0`).
    pub control_args: Vec<String>,
    /// Extra arguments for the HAL (e.g. `--servo-kp 1000`).
    pub hal_args: Vec<String>,
    /// Extra arguments for `sidestep gait` (e.g. its stabiliser's options).
    pub gait_args: Vec<String>,
    /// Give up when the HAL has not finished after this long (wall seconds).
    pub timeout_s: f64,
    /// Lockstep: raise the HAL and the gait node above normal processes
    /// (SCHED_FIFO [`LOCKSTEP_FIFO_PRIORITY`], else nice [`LOCKSTEP_NICE`]). The demo
    /// does; the tests do not (process tests run without SCHED_FIFO).
    pub raise_lockstep_priority: bool,
}

/// What ran and how it ended.
#[derive(Clone, Debug)]
pub struct MujocoGraphReport {
    pub out: PathBuf,
    pub statuses: Vec<(&'static str, Option<i32>)>,
    /// Wall time from the controller's start to the end of the simulation (s).
    pub wall_s: f64,
    /// The controller config the run used.
    pub control_config: PathBuf,
}

/// The controller config of a run: lockstep configs relax the wall-clock rules.
pub fn control_config(lockstep: bool, avoidance: bool) -> Result<PathBuf, String> {
    let config = repo_dir().join("config/robots");
    match (lockstep, avoidance) {
        (true, true) => Ok(config.join("coman_lockstep.toml")),
        (true, false) => Ok(config.join("coman_lockstep_no_avoidance.toml")),
        (false, true) => Ok(config.join("coman.toml")),
        (false, false) => Err("runs without avoidance are lockstep runs (--lockstep)".into()),
    }
}

/// Starts the HAL and waits for its readiness line; its stderr goes on to
/// `out/hal_stderr.txt`, and `finished` is set when it says the simulation ended.
fn start_hal(
    o: &MujocoGraphOptions,
    stop: &AtomicBool,
    finished: Arc<AtomicBool>,
) -> Result<Proc, String> {
    let mut cmd = Command::new(&o.python);
    cmd.args([
        "-m",
        "sidestep_hal.mujoco_hal",
        "--prefix",
        &o.prefix,
        "--config",
    ])
    .arg(repo_dir().join("config/robots/coman.toml"))
    .args(["--scenario", &o.scenario, "--out"])
    // Absolute: the HAL runs in `o.out`, where a relative path would nest.
    .arg(std::path::absolute(&o.out).unwrap_or_else(|_| o.out.clone()))
    .args(["--seconds", &o.seconds.to_string()]);
    if o.lockstep {
        cmd.arg("--lockstep");
    }
    if o.harness {
        cmd.arg("--harness");
    }
    cmd.args(&o.hal_args)
        // Only the installed package may be imported: run outside the sources.
        .current_dir(&o.out)
        .env_remove("PYTHONPATH")
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let mut hal = spawn("the MuJoCo HAL", &mut cmd)?;
    let stderr = hal.child.stderr.take().ok_or("no HAL stderr")?;
    let log_path = o.out.join("hal_stderr.txt");
    let mut log =
        std::fs::File::create(&log_path).map_err(|e| format!("{}: {e}", log_path.display()))?;
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            let _ = writeln!(log, "{line}");
            if line.starts_with("mujoco_hal: ready") {
                let _ = tx.send(());
            }
            if line.starts_with("mujoco_hal: finished") {
                finished.store(true, Ordering::Relaxed);
            }
        }
    });
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        if rx.recv_timeout(Duration::from_millis(50)).is_ok() {
            return Ok(hal);
        }
        if let Some(status) = hal.child.try_wait().map_err(|e| e.to_string())? {
            let text = std::fs::read_to_string(&log_path).unwrap_or_default();
            return Err(format!(
                "the MuJoCo HAL exited ({status}) before it was ready:\n{text}"
            ));
        }
        if Instant::now() > deadline || stop.load(Ordering::Relaxed) {
            let _ = hal.child.kill();
            let _ = hal.child.wait();
            return Err("the MuJoCo HAL did not get ready within 120 s".into());
        }
    }
}

/// Runs the graph until the HAL has simulated `seconds` (or `stop`).
pub fn run_mujoco_graph(
    o: &MujocoGraphOptions,
    stop: &AtomicBool,
) -> Result<MujocoGraphReport, String> {
    if o.lockstep && o.trigger != Trigger::Sensor {
        return Err("lockstep needs the controller on --trigger sensor".into());
    }
    let config = control_config(o.lockstep, o.avoidance)?;
    std::fs::create_dir_all(&o.out).map_err(|e| format!("{}: {e}", o.out.display()))?;
    let out = o.out.display().to_string();
    let finished = Arc::new(AtomicBool::new(false));
    let mut procs = Vec::new();
    let started = (|| -> Result<(), String> {
        if o.monitor {
            // One MCAP recording of the run (Foxglove), as the fake-hw demo writes.
            let mcap = o.out.join(crate::record::DEMO_MCAP_FILE);
            procs.push(spawn(
                "sidestep monitor",
                Command::new(&o.exe)
                    .args(["monitor", "--prefix", &o.prefix, "--out", &out, "--mcap"])
                    .arg(&mcap),
            )?);
        }
        procs.push(start_hal(o, stop, Arc::clone(&finished))?);
        if o.lockstep && o.raise_lockstep_priority {
            if let Some(w) = procs.last().and_then(raise_priority) {
                eprintln!("{w}");
            }
        }
        // The gait outlives the HAL (stopped with SIGTERM when the HAL is done): its
        // final stance stays published however long a loaded machine takes.
        let linger = o.timeout_s.max(o.seconds + 60.0);
        let mut gait = Command::new(&o.exe);
        gait.args(["gait", "--scenario", &o.scenario, "--prefix", &o.prefix])
            .args(["--linger-s", &linger.to_string()]);
        if o.lockstep {
            gait.arg("--lockstep");
        }
        // Its log beside the HAL's: the ZMP figure draws the reference from it.
        let gait_log = o.out.join(GAIT_LOG_FILE);
        gait.args(["--stabiliser", if o.stabiliser { "on" } else { "off" }])
            .arg("--log")
            .arg(std::path::absolute(&gait_log).unwrap_or(gait_log))
            .args(&o.gait_args);
        procs.push(spawn("sidestep gait", &mut gait)?);
        if o.lockstep && o.raise_lockstep_priority {
            if let Some(w) = procs.last().and_then(raise_priority) {
                eprintln!("{w}");
            }
        }
        let mut control = Command::new(&o.exe);
        control
            .args(["control", "--prefix", &o.prefix, "--config"])
            .arg(&config)
            .args(["--trigger", &o.trigger.to_string(), "--summary"])
            .arg(o.out.join("control_summary.json"))
            .args(["--connect-timeout-s", "60"])
            .args(&o.control_args);
        procs.push(spawn("sidestep control", &mut control)?);
        Ok(())
    })();
    let t0 = Instant::now();
    let mut failure = started.err();
    while failure.is_none() && !stop.load(Ordering::Relaxed) {
        // The simulation is over: stop the controller before the HAL's snapshots
        // go stale (the HAL then writes its log and exits).
        let (hal_exited, ended) = poll(&mut procs, "the MuJoCo HAL")?;
        failure = ended;
        if hal_exited || finished.load(Ordering::Relaxed) {
            break;
        }
        if t0.elapsed().as_secs_f64() > o.timeout_s {
            failure = Some(format!(
                "the MuJoCo HAL was still running after {} s",
                o.timeout_s
            ));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let wall_s = t0.elapsed().as_secs_f64();
    let mut statuses = Vec::new();
    let grace = Duration::from_secs(10);
    stop_in_order(
        &mut procs,
        &["sidestep control", "sidestep gait"],
        grace,
        &mut statuses,
    )?;
    if let Some(p) = procs.iter_mut().find(|p| p.name == "the MuJoCo HAL") {
        // It exits by itself once its log is written; SIGTERM only after a wait.
        let deadline = Instant::now() + Duration::from_secs(60);
        while p.child.try_wait().map_err(|e| e.to_string())?.is_none()
            && Instant::now() < deadline
            && failure.is_none()
        {
            std::thread::sleep(Duration::from_millis(20));
        }
        let status = terminate(p, Duration::from_secs(10))?;
        statuses.push((p.name, status.code()));
    }
    stop_in_order(&mut procs, &["sidestep monitor"], grace, &mut statuses)?;
    if let Some(f) = failure {
        let hal_log = std::fs::read_to_string(o.out.join("hal_stderr.txt")).unwrap_or_default();
        return Err(format!("{f}\nHAL stderr:\n{hal_log}"));
    }
    if let Some((name, code)) = statuses.iter().find(|(_, c)| *c != Some(0)) {
        return Err(format!("{name} ended with {code:?}"));
    }
    Ok(MujocoGraphReport {
        out: o.out.clone(),
        statuses,
        wall_s,
        control_config: config,
    })
}

/// The simulated time a run of `spec` needs: the plan's duration plus a margin.
pub fn default_seconds(spec: &crate::gait::ScenarioSpec) -> Result<f64, String> {
    let g = crate::gait::GaitGenerator::new(spec).map_err(|e| e.to_string())?;
    Ok(g.duration_s() + 0.25)
}

/// `out/<file>` as JSON.
pub fn read_json(out: &Path, file: &str) -> Result<serde_json::Value, String> {
    let path = out.join(file);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}
