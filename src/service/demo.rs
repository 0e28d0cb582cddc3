//! `sidestep demo`: starts monitor, control, fake-hw and gait as child processes of
//! this same binary on one prefix, runs a scenario over real shared memory, stops
//! them cleanly (SIGTERM, then wait) and reports where the results are.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus};
use std::time::{Duration, Instant};

/// Demo options.
#[derive(Clone, Debug)]
pub struct DemoOptions {
    pub scenario: String,
    pub out: PathBuf,
    pub prefix: String,
    pub config: Option<PathBuf>,
    /// Extra arguments for `sidestep control` (e.g. `--core 1`).
    pub control_args: Vec<String>,
}

/// One started child.
struct Proc {
    name: &'static str,
    child: Child,
}

fn spawn(exe: &Path, name: &'static str, args: &[String]) -> Result<Proc, String> {
    let child = Command::new(exe)
        .args(args)
        .spawn()
        .map_err(|e| format!("cannot start `sidestep {name}`: {e}"))?;
    Ok(Proc { name, child })
}

fn terminate(p: &mut Proc, grace: Duration) -> Result<ExitStatus, String> {
    crate::rt::send_terminate(p.child.id());
    let start = Instant::now();
    loop {
        if let Some(status) = p.child.try_wait().map_err(|e| e.to_string())? {
            return Ok(status);
        }
        if start.elapsed() > grace {
            let _ = p.child.kill();
            return p.child.wait().map_err(|e| e.to_string());
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// What the demo started and where it wrote.
#[derive(Clone, Debug)]
pub struct DemoReport {
    pub out: PathBuf,
    pub statuses: Vec<(&'static str, Option<i32>)>,
}

/// Runs the demo; `stop` (Ctrl-C) ends it early, still cleanly.
pub fn run_demo(
    options: &DemoOptions,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<DemoReport, String> {
    use std::sync::atomic::Ordering;
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    std::fs::create_dir_all(&options.out).map_err(|e| e.to_string())?;
    let prefix = vec!["--prefix".to_string(), options.prefix.clone()];
    let config: Vec<String> = options
        .config
        .iter()
        .flat_map(|c| ["--config".to_string(), c.display().to_string()])
        .collect();
    let out = options.out.display().to_string();
    let mut monitor_args = vec!["monitor".to_string()];
    monitor_args.extend(prefix.clone());
    monitor_args.extend(["--out".into(), out.clone()]);
    let mut hw_args = vec!["fake-hw".to_string()];
    hw_args.extend(prefix.clone());
    hw_args.extend(config.clone());
    let mut control_args = vec!["control".to_string()];
    control_args.extend(prefix.clone());
    control_args.extend(config.clone());
    control_args.extend([
        "--summary".into(),
        options
            .out
            .join("control_summary.json")
            .display()
            .to_string(),
    ]);
    control_args.extend(options.control_args.iter().cloned());
    let mut gait_args = vec!["gait".to_string()];
    gait_args.extend(prefix);
    // The gait keeps publishing its final reference for 1 s after the plan ends, so
    // the controller (started last) runs through the end of the plan.
    gait_args.extend([
        "--scenario".into(),
        options.scenario.clone(),
        "--linger-s".into(),
        "1.0".into(),
    ]);

    // The peers first; the gait's opening double-support hold (1.7 s) covers the
    // controller's start-up.
    let mut procs = Vec::new();
    let started = (|| -> Result<(), String> {
        procs.push(spawn(&exe, "monitor", &monitor_args)?);
        procs.push(spawn(&exe, "fake-hw", &hw_args)?);
        procs.push(spawn(&exe, "gait", &gait_args)?);
        // The controller last: it connects to all of them before its first tick.
        std::thread::sleep(Duration::from_millis(200));
        procs.push(spawn(&exe, "control", &control_args)?);
        Ok(())
    })();
    let mut failure = started.err();
    // Wait for the gait to finish its scenario (or a child to die, or Ctrl-C).
    while failure.is_none() && !stop.load(Ordering::Relaxed) {
        let mut gait_done = false;
        for p in procs.iter_mut() {
            if let Some(status) = p.child.try_wait().map_err(|e| e.to_string())? {
                if p.name == "gait" && status.success() {
                    gait_done = true;
                } else {
                    failure = Some(format!("`sidestep {}` exited early: {status}", p.name));
                }
            }
        }
        if gait_done {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    // Stop in reverse order of dependency: control, then the HAL, then the monitor
    // (which writes its final dumps on SIGTERM).
    let mut statuses = Vec::new();
    for name in ["control", "fake-hw", "gait", "monitor"] {
        if let Some(p) = procs.iter_mut().find(|p| p.name == name) {
            let status = terminate(p, Duration::from_secs(5))?;
            statuses.push((p.name, status.code()));
        }
    }
    if let Some(f) = failure {
        return Err(f);
    }
    if let Some((name, code)) = statuses.iter().find(|(_, c)| *c != Some(0)) {
        return Err(format!("`sidestep {name}` ended with {code:?}"));
    }
    Ok(DemoReport {
        out: options.out.clone(),
        statuses,
    })
}
