//! `sidestep demo`: starts monitor, control, fake-hw and gait as child processes of
//! this same binary on one prefix, runs a scenario over real shared memory, stops
//! them cleanly (SIGTERM, then wait) and reports where the results are.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use super::process::{poll, spawn, stop_in_order, Proc};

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

fn spawn_sidestep(exe: &Path, name: &'static str, args: &[String]) -> Result<Proc, String> {
    spawn(name, Command::new(exe).args(args))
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
    // One MCAP recording of the run (Foxglove), written by the monitor.
    let mcap = options.out.join(crate::record::DEMO_MCAP_FILE);
    monitor_args.extend(["--mcap".into(), mcap.display().to_string()]);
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
    // The gait scales the scenario to the configured robot.
    gait_args.extend(config.clone());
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
        procs.push(spawn_sidestep(&exe, "sidestep monitor", &monitor_args)?);
        procs.push(spawn_sidestep(&exe, "sidestep fake-hw", &hw_args)?);
        procs.push(spawn_sidestep(&exe, "sidestep gait", &gait_args)?);
        // The controller last: it connects to all of them before its first tick.
        std::thread::sleep(Duration::from_millis(200));
        procs.push(spawn_sidestep(&exe, "sidestep control", &control_args)?);
        Ok(())
    })();
    let mut failure = started.err();
    // Wait for the gait to finish its scenario (or a child to die, or Ctrl-C).
    while failure.is_none() && !stop.load(Ordering::Relaxed) {
        let (gait_done, ended) = poll(&mut procs, "sidestep gait")?;
        failure = ended;
        if gait_done {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    // Stop in reverse order of dependency: control, then the HAL, then the monitor
    // (which writes its final dumps on SIGTERM).
    let mut statuses = Vec::new();
    let order = [
        "sidestep control",
        "sidestep fake-hw",
        "sidestep gait",
        "sidestep monitor",
    ];
    stop_in_order(&mut procs, &order, Duration::from_secs(5), &mut statuses)?;
    if let Some(f) = failure {
        return Err(f);
    }
    if let Some((name, code)) = statuses.iter().find(|(_, c)| *c != Some(0)) {
        return Err(format!("{name} ended with {code:?}"));
    }
    Ok(DemoReport {
        out: options.out.clone(),
        statuses,
    })
}

/// `sidestep demo --hal mujoco` options.
#[derive(Clone, Debug)]
pub struct MujocoDemoOptions {
    pub scenario: String,
    pub out: PathBuf,
    pub prefix: String,
    pub lockstep: bool,
    pub avoidance: bool,
    /// Without the harness: the robot walks on its own feet (and may fall).
    pub free: bool,
    /// The gait's compliance stabiliser (free runs only; see
    /// [`super::mujoco_graph::MujocoGraphOptions::stabiliser`]).
    pub stabiliser: bool,
    pub trigger: crate::service::pacing::Trigger,
    /// Simulated seconds (lockstep and real time); default: the plan's duration.
    pub seconds: Option<f64>,
    /// Extra arguments for `sidestep control`, the HAL and `sidestep gait`.
    pub control_args: Vec<String>,
    pub hal_args: Vec<String>,
    pub gait_args: Vec<String>,
    /// Lockstep: the HAL and the gait above normal processes (see
    /// [`MujocoGraphOptions::raise_lockstep_priority`]).
    pub raise_lockstep_priority: bool,
}

/// What the MuJoCo demo wrote.
#[derive(Clone, Debug)]
pub struct MujocoDemoReport {
    pub graph: super::mujoco_graph::MujocoGraphReport,
    pub figures: Vec<PathBuf>,
}

/// Runs the graph with the MuJoCo HAL (setting up its Python environment first:
/// a venv under the target dir with `bindings/python[mujoco]`), then draws the
/// MuJoCo figures against the reference and the kinematic plant.
pub fn run_mujoco_demo(
    options: &MujocoDemoOptions,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<MujocoDemoReport, String> {
    use super::mujoco_graph::{default_seconds, run_mujoco_graph, MujocoGraphOptions};
    use crate::service::python_env::{provision, target_dir_of, Extras};
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let env = provision(&target_dir_of(&exe), Extras::Mujoco).map_err(|e| e.to_string())?;
    let spec = resolve_scenario(&options.scenario)?;
    let seconds = match options.seconds {
        Some(s) => s,
        None => default_seconds(&spec)?,
    };
    let graph = run_mujoco_graph(
        &MujocoGraphOptions {
            exe,
            python: env.python,
            scenario: options.scenario.clone(),
            out: options.out.clone(),
            prefix: options.prefix.clone(),
            lockstep: options.lockstep,
            harness: !options.free,
            stabiliser: options.free && options.stabiliser,
            avoidance: options.avoidance,
            trigger: options.trigger,
            seconds,
            monitor: true,
            control_args: options.control_args.clone(),
            hal_args: options.hal_args.clone(),
            gait_args: options.gait_args.clone(),
            timeout_s: 60.0 + 20.0 * seconds,
            raise_lockstep_priority: options.raise_lockstep_priority,
        },
        stop,
    )?;
    let (kin, _, _) = kinematic_run(&spec, options.avoidance, &graph.control_config)?;
    let figures = mujoco_figures(&kin, &options.out)?;
    Ok(MujocoDemoReport { graph, figures })
}

/// A scenario by name (config/scenarios) or file.
pub(crate) fn resolve_scenario(arg: &str) -> Result<crate::gait::ScenarioSpec, String> {
    let path = Path::new(arg);
    if path.is_file() {
        crate::gait::load_scenario(path)
    } else {
        crate::gait::load_scenario_named(&crate::gait::scenarios_dir(), arg)
    }
    .map_err(|e| e.to_string())
}

/// The same scenario on the kinematic plant (in process, with the run's
/// controller config): the run, the model and the loaded config it used.
pub(crate) fn kinematic_run(
    spec: &crate::gait::ScenarioSpec,
    avoidance: bool,
    control_config: &Path,
) -> Result<
    (
        crate::scenario::ScenarioRun,
        crate::control::ControllerModel,
        crate::config::LoadedConfig,
    ),
    String,
> {
    use crate::scenario::{run_scenario, RunOptions};
    let loaded =
        crate::config::load_controller_config(control_config).map_err(|e| e.to_string())?;
    let model = crate::control::ControllerModel::from_config(&loaded).map_err(|e| e.to_string())?;
    let run = run_scenario(
        spec,
        &model,
        RunOptions {
            avoidance,
            ..RunOptions::default()
        },
    )?;
    Ok((run, model, loaded))
}

/// The MuJoCo figures of the run in `out` against the kinematic run `kin`: top
/// view, heights and ZMP (with the gait's reference ZMP when `out` holds a
/// `gait_log.csv`), named after `kin` (`<scenario>[_no_avoidance]_mujoco_*`).
pub(crate) fn mujoco_figures(
    kin: &crate::scenario::ScenarioRun,
    out: &Path,
) -> Result<Vec<PathBuf>, String> {
    let trace = super::mujoco_figures::HalTrace::read(out)?;
    let stem = crate::scenario::file_stem(kin);
    let mut figures =
        super::mujoco_figures::write_mujoco_figures(out, &stem, &trace, kin, &kin.obstacles)?;
    let reference = super::mujoco_figures::GaitZmpLog::read(out);
    figures.extend(super::mujoco_zmp_figure::write_zmp_figure(
        out,
        &stem,
        &trace,
        reference.as_ref(),
    )?);
    Ok(figures)
}
