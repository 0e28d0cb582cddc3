//! `sidestep scenario`: run the paper's experiments in-process and write their
//! trajectories, metrics and figures.

use std::path::{Path, PathBuf};

use sidestep::config::{default_config_path, load_controller_config, LoadedConfig};
use sidestep::control::ControllerModel;
use sidestep::gait::{
    list_scenarios, load_scenario, load_scenario_named, scenarios_dir, ScenarioSpec,
};
use sidestep::scenario::{run_scenario, write_outputs, RunOptions, ScenarioRun};
use sidestep::sim::Tracking;

/// The plant of `sidestep scenario`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ScenarioHal {
    /// In process, the kinematic plant.
    Kinematic,
    /// The MuJoCo HAL in lockstep (real processes), each beside the kinematic run.
    Mujoco,
}

/// `sidestep scenario`.
#[derive(clap::Args, Clone, Debug)]
pub struct ScenarioArgs {
    /// Scenario name (config/scenarios/) or file.
    pub scenario: Option<String>,
    /// All four, each with and without avoidance (`--hal mujoco`: with, or
    /// without given `--no-avoidance`).
    #[arg(long)]
    pub all: bool,
    /// The plant: `kinematic` (in process) or `mujoco` (the MuJoCo HAL in lockstep
    /// beside the kinematic run: one directory per scenario in --out and a summary
    /// table, `mujoco_summary.{md,json}`).
    #[arg(long, default_value = "kinematic")]
    pub hal: ScenarioHal,
    /// `--hal mujoco`: without the harness (the robot on its own feet; the HAL's
    /// fall detector ends a run that falls).
    #[arg(long)]
    pub free: bool,
    /// `--hal mujoco --free`: the gait's compliance stabiliser off (on in free
    /// runs, as in the paper's; off in the harness).
    #[arg(long)]
    pub no_stabiliser: bool,
    /// `--hal mujoco`: passed to `control --core` (-1: unpinned).
    #[arg(long, allow_hyphen_values = true)]
    pub core: Option<i64>,
    /// `--hal mujoco`: passed to `control --priority` (0: default scheduler, and
    /// the HAL and gait stay normal too).
    #[arg(long)]
    pub priority: Option<i32>,
    /// Switch the collision rows (and eq 31) off.
    #[arg(long)]
    pub no_avoidance: bool,
    #[arg(long, default_value = "out/scenarios")]
    pub out: PathBuf,
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// First-order joint lag of the plant (ms); default perfect tracking.
    #[arg(long)]
    pub lag_ms: Option<f64>,
    /// Skip the figures (CSV and JSON only).
    #[arg(long)]
    pub no_figures: bool,
    /// Also write the run as MCAP (Foxglove) to FILE; with several runs,
    /// one file each, named `<FILE stem>_<run>.mcap`.
    // The names come from `mcap_path`.
    #[arg(long, value_name = "FILE")]
    pub mcap: Option<PathBuf>,
}

/// Loads a scenario by file path or by name in `config/scenarios/`.
pub fn resolve_scenario(arg: &str) -> Result<ScenarioSpec, String> {
    let path = Path::new(arg);
    let spec = if path.is_file() {
        load_scenario(path)
    } else {
        load_scenario_named(&scenarios_dir(), arg)
    };
    spec.map_err(|e| {
        format!(
            "{e}(known scenarios: {})",
            list_scenarios(&scenarios_dir()).join(", ")
        )
    })
}

pub fn run(args: ScenarioArgs) -> Result<(), String> {
    if args.hal == ScenarioHal::Mujoco {
        return run_mujoco(args);
    }
    if args.free || args.no_stabiliser || args.core.is_some() || args.priority.is_some() {
        return Err(
            "--free, --no-stabiliser, --core and --priority are options of `--hal mujoco`".into(),
        );
    }
    let config_path = args.config.clone().unwrap_or_else(default_config_path);
    let loaded = load_controller_config(&config_path).map_err(|e| e.to_string())?;
    let names: Vec<String> = match (&args.scenario, args.all) {
        (_, true) => list_scenarios(&scenarios_dir()),
        (Some(s), false) => vec![s.clone()],
        (None, false) => return Err("name a scenario, or pass --all".into()),
    };
    let tracking = match args.lag_ms {
        Some(ms) if ms > 0.0 => Tracking::FirstOrderLag { tau_s: ms / 1e3 },
        _ => Tracking::Perfect,
    };
    let mut runs = Vec::new();
    let several = args.all || names.len() > 1;
    for name in &names {
        let spec = resolve_scenario(name)?;
        let modes: &[bool] = if args.all {
            &[true, false]
        } else if args.no_avoidance {
            &[false]
        } else {
            &[true]
        };
        for &avoidance in modes {
            let run = run_one(&loaded, &spec, avoidance, tracking, &args)?;
            if let Some(file) = &args.mcap {
                let path = mcap_path(file, &run, several);
                let started = std::time::Instant::now();
                let written = sidestep::record::write_scenario_mcap(&run, &path)
                    .map_err(|e| e.to_string())?;
                let counts: Vec<String> = written
                    .topics
                    .iter()
                    .map(|t| format!("{} {}", t.topic, t.messages))
                    .collect();
                eprintln!(
                    "mcap: {} ({} bytes in {:.2} s): {}",
                    path.display(),
                    written.bytes,
                    started.elapsed().as_secs_f64(),
                    counts.join(", ")
                );
            }
            runs.push(run);
        }
    }
    println!("{}", summary_table(&runs.iter().collect::<Vec<_>>()));
    println!("results in {}", args.out.display());
    Ok(())
}

fn run_one(
    loaded: &LoadedConfig,
    spec: &ScenarioSpec,
    avoidance: bool,
    tracking: Tracking,
    args: &ScenarioArgs,
) -> Result<ScenarioRun, String> {
    let model = ControllerModel::from_config(loaded).map_err(|e| e.to_string())?;
    // COMAN's scenarios, carried to this robot by the one scaling rule (gait::scaling).
    let spec = &sidestep::scenario::scenario_for_robot(spec, &model)?;
    let run = run_scenario(
        spec,
        &model,
        RunOptions {
            avoidance,
            tracking,
            record_inputs: false,
            obstacles_to_controller_only: false,
        },
    )?;
    let mut files = write_outputs(&run, &args.out).map_err(|e| e.to_string())?;
    if !args.no_figures {
        files.extend(
            sidestep::scenario::plots::write_figures(
                &run,
                &model,
                &loaded.config.segments,
                &args.out,
            )
            .map_err(|e| e.to_string())?,
        );
    }
    eprintln!(
        "{} ({}): {} files",
        spec.name,
        if avoidance {
            "avoidance"
        } else {
            "no avoidance"
        },
        files.len()
    );
    Ok(run)
}

/// `sidestep scenario --hal mujoco`.
fn run_mujoco(args: ScenarioArgs) -> Result<(), String> {
    use sidestep::demo::mujoco_batch::{run_mujoco_batch, MujocoBatchOptions};
    if args.lag_ms.is_some() || args.mcap.is_some() || args.config.is_some() {
        return Err("--lag-ms, --mcap and --config are options of the kinematic plant (the MuJoCo runs use config/robots/coman_lockstep.toml)".into());
    }
    if args.no_stabiliser && !args.free {
        return Err(
            "--no-stabiliser is an option of `--free` (in the harness the stabiliser is off)"
                .into(),
        );
    }
    let scenarios = match (&args.scenario, args.all) {
        (_, true) => list_scenarios(&scenarios_dir()),
        (Some(s), false) => {
            resolve_scenario(s)?;
            vec![s.clone()]
        }
        (None, false) => return Err("name a scenario, or pass --all".into()),
    };
    let mut control_args = Vec::new();
    if let Some(c) = args.core {
        control_args.extend(["--core".to_string(), c.to_string()]);
    }
    if let Some(p) = args.priority {
        control_args.extend(["--priority".to_string(), p.to_string()]);
    }
    let stop = sidestep::rt::install_shutdown_handler();
    let report = run_mujoco_batch(
        &MujocoBatchOptions {
            scenarios,
            out: args.out.clone(),
            avoidance: !args.no_avoidance,
            free: args.free,
            stabiliser: !args.no_stabiliser,
            figures: !args.no_figures,
            control_args,
            hal_args: Vec::new(),
            gait_args: Vec::new(),
            // Never above the controller: with `--priority 0` all stay normal.
            raise_lockstep_priority: args.priority != Some(0),
        },
        stop,
    )?;
    println!("{}", report.table);
    println!(
        "summary: {} and {}",
        report.markdown.display(),
        report.json.display()
    );
    Ok(())
}

/// `file` itself for a single run; `<stem>_<run stem>.<ext>` beside it when
/// the command runs several.
fn mcap_path(file: &Path, run: &ScenarioRun, several: bool) -> PathBuf {
    if !several {
        return file.to_owned();
    }
    let stem = file
        .file_stem()
        .map_or("run".into(), |s| s.to_string_lossy());
    let ext = file
        .extension()
        .map_or("mcap".into(), |e| e.to_string_lossy());
    file.with_file_name(format!(
        "{stem}_{}.{ext}",
        sidestep::scenario::file_stem(run)
    ))
}

/// The summary table of several runs.
pub fn summary_table(runs: &[&ScenarioRun]) -> String {
    sidestep::scenario::plots::write_summary_table(runs)
}
