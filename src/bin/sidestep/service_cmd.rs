//! `control`, `gait`, `fake-hw` and `demo`: the processes of the service graph.

use std::path::PathBuf;

use sidestep::service::error::ServiceError;

use sidestep::config::{default_config_path, load_controller_config, LoadedConfig};
use sidestep::control::ControllerModel;
use sidestep::demo::{run_demo, DemoOptions};
use sidestep::rt::{install_shutdown_handler, RtConfig};
use sidestep::service::accepted_joint_ranges;
use sidestep::service::control::{ControlOptions, ControlService};
use sidestep::service::fake_hw::{run_fake_hw, FakeHwOptions};
use sidestep::service::gait_lockstep::run_gait_lockstep;
use sidestep::service::gait_node::{run_gait, GaitCorruption};
use sidestep::service::gait_sensors::GaitSensing;
use sidestep::service::soak::{run_soak, SoakOptions};
use sidestep::sim::corrupt::{Corruption, Schedule};
use sidestep::sim::Tracking;

use crate::DEFAULT_PREFIX;

/// Why a service command stopped; printed as `sidestep: <message>`.
#[derive(Debug, thiserror::Error)]
pub enum CmdError {
    /// The flags do not fit together.
    #[error("{0}")]
    Usage(&'static str),
    #[error(transparent)]
    Service(#[from] ServiceError),
    /// A step the service layer does not own (config and scenario loading, the
    /// demo, the monitor), with its own message.
    #[error(transparent)]
    Step(Box<dyn std::error::Error + Send + Sync>),
    /// An output file cannot be written.
    #[error("{}: {reason}", path.display())]
    Output { path: PathBuf, reason: String },
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// The run ended but found what it looks for.
    #[error("{0}")]
    Failed(String),
}

impl CmdError {
    fn step(e: impl Into<Box<dyn std::error::Error + Send + Sync>>) -> Self {
        Self::Step(e.into())
    }

    fn write(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.to_path_buf();
        move |e| Self::Output {
            path,
            reason: e.to_string(),
        }
    }
}

fn load(config: Option<PathBuf>) -> Result<LoadedConfig, CmdError> {
    let path = config.unwrap_or_else(default_config_path);
    load_controller_config(&path).map_err(CmdError::step)
}

/// `sidestep control`.
#[derive(clap::Args, Clone, Debug)]
pub struct ControlArgs {
    #[arg(long)]
    pub config: Option<PathBuf>,
    #[arg(long, default_value = DEFAULT_PREFIX)]
    pub prefix: String,
    /// Core to pin to (overrides service.cpu_core; -1: unpinned).
    #[arg(long, allow_hyphen_values = true)]
    pub core: Option<i64>,
    /// SCHED_FIFO priority (overrides service.fifo_priority; 0: default scheduler).
    #[arg(long)]
    pub priority: Option<i32>,
    /// Stop after this many ticks (default: run until SIGINT/SIGTERM).
    #[arg(long)]
    pub ticks: Option<u64>,
    /// Tick period in ms (default: robot.period_s).
    #[arg(long)]
    pub period_ms: Option<f64>,
    /// Write the exit summary as JSON here.
    #[arg(long)]
    pub summary: Option<PathBuf>,
    /// Wait up to this long (s) for the sensor and gait publishers before the
    /// first tick, so connecting to them happens outside the loop.
    #[arg(long, default_value_t = 10.0)]
    pub connect_timeout_s: f64,
    /// What releases a tick: `clock` (the controller's absolute-deadline
    /// period) or `sensor` (the HAL's `<prefix>/sensors_ready` event, waited
    /// for at most one period plus `service.stale_after_s`).
    #[arg(long, default_value = "clock")]
    pub trigger: sidestep::service::pacing::Trigger,
    /// Clock trigger: wake this many µs before each release and rehearse the
    /// tick (overrides service.rehearse_lead_s; 0: off).
    #[arg(long)]
    pub rehearse_lead_us: Option<f64>,
}

/// The rehearsal lead (ns): `--rehearse-lead-us` or the config's; at most one period.
fn rehearse_lead_ns(flag_us: Option<f64>, config_s: f64, period_s: f64) -> Result<u64, CmdError> {
    let lead_s = flag_us.map_or(config_s, |us| us * 1e-6);
    if !(0.0..=period_s).contains(&lead_s) {
        return Err(CmdError::Usage(
            "--rehearse-lead-us must be within 0 and one period",
        ));
    }
    Ok((lead_s * 1e9).round() as u64)
}

pub fn control(a: ControlArgs) -> Result<(), CmdError> {
    sidestep::ipc::iceoryx2_log_errors_only();
    let stop = install_shutdown_handler();
    let loaded = load(a.config)?;
    let svc = &loaded.config.service;
    let period_s = a
        .period_ms
        .map_or(loaded.config.robot.period_s, |ms| ms / 1e3);
    if !period_s.is_finite() || period_s <= 0.0 {
        return Err(CmdError::Usage("--period-ms must be > 0"));
    }
    let options = ControlOptions {
        prefix: a.prefix,
        max_ticks: a.ticks,
        period_ns: (period_s * 1e9).round() as u64,
        connect_timeout_s: a.connect_timeout_s,
        trigger: a.trigger,
        rt: RtConfig::from_service_keys(
            a.core.unwrap_or(svc.cpu_core),
            a.priority.unwrap_or(svc.fifo_priority),
            svc.lock_memory,
        ),
        rehearse_lead_ns: rehearse_lead_ns(a.rehearse_lead_us, svc.rehearse_lead_s, period_s)?,
    };
    let summary_path = a.summary.map(checked_output).transpose()?;
    let mut service = ControlService::new(&loaded, &options)?;
    eprintln!(
        "sidestep control: prefix {}, period {} ms, trigger {}",
        options.prefix,
        period_s * 1e3,
        options.trigger
    );
    let summary = service.run(&options, stop);
    let json = serde_json::to_string_pretty(&summary)?;
    if let Some(path) = summary_path {
        std::fs::write(&path, &json).map_err(CmdError::write(&path))?;
    }
    eprintln!(
        "sidestep control: {} ticks, {} targets, {} deadline misses, {} holds, allocations: {} on {} Clarabel ticks, {} on the others",
        summary.ticks,
        summary.targets_published,
        summary.deadline_misses,
        summary.outcome.hold_ticks,
        summary.allocations_clarabel_ticks,
        summary.outcome.clarabel_ticks,
        summary.allocations_other_ticks
    );
    Ok(())
}

/// `sidestep gait`.
#[derive(clap::Args, Clone, Debug)]
pub struct GaitArgs {
    #[arg(long)]
    scenario: String,
    #[arg(long, default_value = DEFAULT_PREFIX)]
    prefix: String,
    /// Keep publishing the final reference this long after the plan ends (s).
    #[arg(long, default_value_t = 0.5)]
    linger_s: f64,
    /// Every Nth gait reference is bad in a way drawn at random (NaN, out of range,
    /// wrong version, backwards, frozen, poisoned sequence, random bytes).
    #[arg(long, default_value_t = 0)]
    corrupt_gait_every: u64,
    /// Every Nth obstacle set is bad in a way drawn at random, as above.
    #[arg(long, default_value_t = 0)]
    corrupt_obstacles_every: u64,
    /// Corrupt only the first N samples of each.
    #[arg(long)]
    corrupt_until: Option<u64>,
    /// Seed of the corruption draws.
    #[arg(long, default_value_t = 2)]
    seed: u64,
    /// Step once per controller tick (read from telemetry) instead of every 5 ms: for
    /// a simulator HAL in lockstep with `control --trigger sensor`.
    #[arg(long)]
    lockstep: bool,
    /// The active compliance stabiliser: `on` or `off` (default: the scenario's
    /// `stabiliser.enabled`, itself true by default). It acts only on valid sole
    /// wrenches in the sensor snapshots.
    #[arg(long)]
    stabiliser: Option<OnOff>,
    /// Write one CSV row per generator step here (the stabiliser's measured ZMP,
    /// support, CoM offset, measured tilt).
    #[arg(long)]
    log: Option<PathBuf>,
    /// Controller config of the robot: the scenario is scaled to it and the sensor
    /// snapshots' joint ranges are checked against it (default config/robots/coman.toml).
    #[arg(long)]
    config: Option<PathBuf>,
}

/// A switch on the command line.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnOff {
    On,
    Off,
}

pub fn gait(a: GaitArgs) -> Result<(), CmdError> {
    sidestep::ipc::iceoryx2_log_errors_only();
    let stop = install_shutdown_handler();
    let mut spec = crate::scenario_cmd::resolve_scenario(&a.scenario).map_err(CmdError::step)?;
    if let Some(on) = a.stabiliser {
        spec.stabiliser.enabled = on == OnOff::On;
    }
    let loaded = load(a.config)?;
    let model = ControllerModel::from_config(&loaded).map_err(ServiceError::from)?;
    // COMAN's scenarios carried to the configured robot (gait::scaling).
    let spec = sidestep::scenario::scenario_for_robot(&spec, &model).map_err(CmdError::step)?;
    let sensing = GaitSensing {
        ranges: accepted_joint_ranges(&model).map_err(ServiceError::from)?,
        stale_after_ns: model.supervision.sensor_stale_after_ns,
        log: a.log.map(checked_output).transpose()?,
    };
    let stabiliser = if spec.stabiliser.enabled { "on" } else { "off" };
    if a.lockstep {
        let s = run_gait_lockstep(&spec, &a.prefix, a.linger_s, &sensing, stop)?;
        eprintln!(
            "sidestep gait --lockstep: {} steps of {} (+{} lingering), {} references published ({} heartbeats, {} repeats), {} landing updates applied, {} refused; stabiliser {stabiliser}: {} steps measured, {} not, {} snapshots refused",
            s.steps, spec.name, s.linger_ticks, s.published, s.heartbeats, s.repeats, s.landing_updates, s.landing_rejected,
            s.sensors.measured_steps, s.sensors.unmeasured_steps, s.sensors.rejected
        );
        return Ok(());
    }
    let kinds = Corruption::all(false);
    let corruption = GaitCorruption {
        gait: Schedule::mixed(a.corrupt_gait_every, kinds, a.corrupt_until),
        obstacles: Schedule::mixed(a.corrupt_obstacles_every, kinds, a.corrupt_until),
        seed: a.seed,
    };
    let s = run_gait(&spec, &a.prefix, a.linger_s, &corruption, &sensing, stop)?;
    eprintln!(
        "sidestep gait: {} ticks of {}, {} landing updates applied, {} refused; {} gait and {} obstacle samples corrupted; stabiliser {stabiliser}: {} steps measured, {} not, {} snapshots refused",
        s.ticks,
        spec.name,
        s.landing_updates,
        s.landing_rejected,
        s.gait_corrupted.total(),
        s.obstacles_corrupted.total(),
        s.sensors.measured_steps,
        s.sensors.unmeasured_steps,
        s.sensors.rejected
    );
    Ok(())
}

/// Corruption schedule shared by `fake-hw` and `gait`: every Nth sample is bad in
/// one way (0: never; where several match, the one with the largest N wins).
#[derive(clap::Args, Clone, Debug)]
pub struct CorruptArgs {
    /// Every Nth sample: random bytes over the whole payload.
    #[arg(long, default_value_t = 0)]
    pub garbage_every: u64,
    /// Every Nth sample: a NaN in a used float.
    #[arg(long, default_value_t = 0)]
    pub nan_every: u64,
    /// Every Nth sample: a value out of its documented range.
    #[arg(long, default_value_t = 0)]
    pub out_of_range_every: u64,
    /// Every Nth sample: a wrong format version.
    #[arg(long, default_value_t = 0)]
    pub wrong_version_every: u64,
    /// Every Nth sample: a sequence number 10 behind.
    #[arg(long, default_value_t = 0)]
    pub backwards_every: u64,
    /// Every Nth sample: the last good sample again, verbatim (a stuck buffer).
    #[arg(long, default_value_t = 0)]
    pub freeze_every: u64,
    /// Every Nth sample: its sequence poisoned to 2^64 - 1.
    #[arg(long, default_value_t = 0)]
    pub seq_jump: u64,
    /// Corrupt only the first N samples (then everything is good again).
    #[arg(long)]
    pub corrupt_until: Option<u64>,
    /// Seed of the corruption draws.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

impl CorruptArgs {
    /// The schedule these flags describe (`glitch_every` only for sensors).
    pub fn schedule(&self, glitch_every: u64) -> Schedule {
        Schedule {
            every: vec![
                (Corruption::Garbage, self.garbage_every),
                (Corruption::NaN, self.nan_every),
                (Corruption::OutOfRange, self.out_of_range_every),
                (Corruption::WrongVersion, self.wrong_version_every),
                (Corruption::Backwards, self.backwards_every),
                (Corruption::Freeze, self.freeze_every),
                (Corruption::SeqJump, self.seq_jump),
                (Corruption::Glitch, glitch_every),
            ],
            until: self.corrupt_until,
            ..Schedule::default()
        }
    }
}

/// `sidestep fake-hw`.
#[derive(clap::Args, Clone, Debug)]
pub struct FakeHwArgs {
    #[arg(long)]
    config: Option<PathBuf>,
    #[arg(long, default_value = DEFAULT_PREFIX)]
    prefix: String,
    /// First-order lag of the joints (ms); default perfect tracking.
    #[arg(long)]
    lag_ms: Option<f64>,
    /// Stop after this many snapshots.
    #[arg(long)]
    samples: Option<u64>,
    /// Publish rate (Hz); default 1 / robot.period_s.
    #[arg(long)]
    rate_hz: Option<f64>,
    /// Publish each snapshot up to this late after its release (ms, uniform).
    #[arg(long, default_value_t = 0.0)]
    jitter_ms: f64,
    /// Every Nth snapshot starts a drop-out of --dropout-ms without publishing.
    #[arg(long, default_value_t = 0)]
    dropout_every: u64,
    #[arg(long, default_value_t = 100.0)]
    dropout_ms: f64,
    #[command(flatten)]
    corrupt: CorruptArgs,
    /// Every Nth snapshot: one joint jumps 0.1-0.5 rad inside its limits (a glitch).
    #[arg(long, default_value_t = 0)]
    glitch_every: u64,
    /// Write the exit summary as JSON here.
    #[arg(long)]
    summary: Option<PathBuf>,
}

pub fn fake_hw(a: FakeHwArgs) -> Result<(), CmdError> {
    sidestep::ipc::iceoryx2_log_errors_only();
    let stop = install_shutdown_handler();
    let loaded = load(a.config)?;
    let model = ControllerModel::from_config(&loaded).map_err(ServiceError::from)?;
    let period_s = match a.rate_hz {
        Some(hz) if hz.is_finite() && hz > 0.0 => 1.0 / hz,
        Some(_) => return Err(CmdError::Usage("--rate-hz must be > 0")),
        None => loaded.config.robot.period_s,
    };
    let ms_to_ns = |ms: f64| (ms.max(0.0) * 1e6).round() as u64;
    let options = FakeHwOptions {
        prefix: a.prefix,
        period_ns: (period_s * 1e9).round() as u64,
        tracking: match a.lag_ms {
            Some(ms) if ms > 0.0 => Tracking::FirstOrderLag { tau_s: ms / 1e3 },
            _ => Tracking::Perfect,
        },
        corruption: a.corrupt.schedule(a.glitch_every),
        jitter_ns: ms_to_ns(a.jitter_ms),
        dropout_every: a.dropout_every,
        dropout_ns: ms_to_ns(a.dropout_ms),
        seed: a.corrupt.seed,
        max_samples: a.samples,
    };
    let summary_path = a.summary.map(checked_output).transpose()?;
    let s = run_fake_hw(&model, &options, stop)?;
    if let Some(path) = summary_path {
        let json = serde_json::to_string_pretty(&s)?;
        std::fs::write(&path, json).map_err(CmdError::write(&path))?;
    }
    eprintln!(
        "sidestep fake-hw: {} snapshots ({} corrupted, {} drop-outs), {} targets taken, {} refused",
        s.published,
        s.corrupted.total(),
        s.dropouts,
        s.targets_received,
        s.targets_rejected
    );
    Ok(())
}

/// `sidestep soak`.
#[derive(clap::Args, Clone, Debug)]
pub struct SoakArgs {
    /// Ticks to run.
    #[arg(long, default_value_t = 1_000_000)]
    ticks: u64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Probability that a channel's sample is bad.
    #[arg(long, default_value_t = 0.35)]
    bad_fraction: f64,
    #[arg(long)]
    config: Option<PathBuf>,
    /// Write soak.json and tick_ns.hgrm here.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn soak(a: SoakArgs) -> Result<(), CmdError> {
    if !(0.0..=1.0).contains(&a.bad_fraction) {
        return Err(CmdError::Usage("--bad-fraction must be within [0, 1]"));
    }
    let loaded = load(a.config)?;
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).map_err(CmdError::write(dir))?;
        checked_output(dir.join("soak.json"))?;
    }
    let options = SoakOptions {
        ticks: a.ticks,
        seed: a.seed,
        bad_fraction: a.bad_fraction,
        ..SoakOptions::default()
    };
    let r = run_soak(&loaded, &options)?;
    let json = serde_json::to_string_pretty(&r)?;
    if let Some(dir) = &a.out {
        let (soak_json, hgrm) = (dir.join("soak.json"), dir.join("tick_ns.hgrm"));
        std::fs::write(&soak_json, &json).map_err(CmdError::write(&soak_json))?;
        if let Some(h) = &r.tick_ns {
            let text = sidestep::telemetry::percentile_distribution(&h.hist, 5, 1e3);
            std::fs::write(&hgrm, text).map_err(CmdError::write(&hgrm))?;
        }
    }
    println!("{json}");
    println!(
        "soak: {} ticks in {:.1} s ({:.0} ticks/s), tick p50 {:.1} us, p99 {:.1} us, p99.9 {:.1} us, max {:.1} us; \
         {:.1} % bad samples; panics {}, non-finite outputs {}, largest target step {:.4} rad; \
         allocations {} on non-Clarabel ticks, {} on {} Clarabel ticks{}",
        r.ticks,
        r.seconds,
        r.ticks_per_s,
        r.tick_ns_p50 as f64 / 1e3,
        r.tick_ns_p99 as f64 / 1e3,
        r.tick_ns_p999 as f64 / 1e3,
        r.tick_ns_max as f64 / 1e3,
        100.0 * r.bad_share,
        r.panics,
        r.non_finite_outputs,
        r.largest_target_step_rad,
        r.allocations_other_ticks,
        r.allocations_clarabel_ticks,
        r.clarabel_ticks,
        if r.allocation_counting { "" } else { " (allocation counting inactive)" }
    );
    if r.panics > 0 || r.non_finite_outputs > 0 {
        return Err(CmdError::Failed(
            "the soak found panics or non-finite outputs".into(),
        ));
    }
    if r.solved_ticks < r.ticks / 2 {
        return Err(CmdError::Failed(format!(
            "only {} of {} ticks followed the QP: the inputs locked the controller out",
            r.solved_ticks, r.ticks
        )));
    }
    Ok(())
}

/// Checks at start that `path` can be written (its directory exists and takes a
/// file), so a long run is not lost at exit.
pub fn checked_output(path: PathBuf) -> Result<PathBuf, CmdError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let refuse = |reason: String| CmdError::Output {
        path: path.clone(),
        reason,
    };
    if !dir.is_dir() {
        return Err(refuse(format!(
            "directory {} does not exist",
            dir.display()
        )));
    }
    if path.is_dir() {
        return Err(refuse("is a directory".into()));
    }
    let probe = dir.join(format!(".sidestep-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .map_err(|e| refuse(format!("cannot write in {}: {e}", dir.display())))?;
    let _ = std::fs::remove_file(&probe);
    Ok(path)
}

pub fn demo(
    scenario: String,
    out: PathBuf,
    prefix: Option<String>,
    config: Option<PathBuf>,
    control_args: Vec<String>,
) -> Result<(), CmdError> {
    let stop = install_shutdown_handler();
    let options = DemoOptions {
        scenario,
        out: out.clone(),
        prefix: prefix.unwrap_or_else(|| format!("sidestep_demo_{}", std::process::id())),
        config,
        control_args,
    };
    eprintln!(
        "sidestep demo: {} over iceoryx2 prefix {}, writing to {}",
        options.scenario,
        options.prefix,
        out.display()
    );
    run_demo(&options, stop).map_err(CmdError::step)?;
    println!(
        "{}",
        sidestep::telemetry::print_latency_summary(&out.join(sidestep::telemetry::SUMMARY_FILE))
    );
    println!("results: {}", out.display());
    Ok(())
}

/// `sidestep demo --hal mujoco`.
pub struct MujocoDemoArgs {
    pub scenario: String,
    pub out: PathBuf,
    pub prefix: Option<String>,
    pub config: Option<PathBuf>,
    /// Extra `sidestep control` arguments (`--core`, `--priority`).
    pub control_args: Vec<String>,
    /// Lockstep: the HAL and gait at SCHED_FIFO 70 (else nice −5).
    pub raise_lockstep_priority: bool,
    pub lockstep: bool,
    pub no_avoidance: bool,
    /// Without the harness (the fall detector on).
    pub free: bool,
    /// The gait's compliance stabiliser (free runs only).
    pub stabiliser: bool,
    pub seconds: Option<f64>,
    pub trigger: sidestep::service::pacing::Trigger,
}

pub fn demo_mujoco(a: MujocoDemoArgs) -> Result<(), CmdError> {
    use sidestep::demo::{run_mujoco_demo, MujocoDemoOptions};
    use sidestep::service::pacing::Trigger;
    if a.config.is_some() {
        return Err(CmdError::Usage("--config: the MuJoCo demo uses config/robots/coman.toml (config/robots/coman_lockstep.toml in lockstep)"));
    }
    if a.no_avoidance && !a.lockstep {
        return Err(CmdError::Usage("--no-avoidance needs --lockstep"));
    }
    let stop = install_shutdown_handler();
    let options = MujocoDemoOptions {
        scenario: a.scenario,
        out: a.out.clone(),
        prefix: a
            .prefix
            .unwrap_or_else(|| format!("sidestep_demo_mujoco_{}", std::process::id())),
        lockstep: a.lockstep,
        avoidance: !a.no_avoidance,
        free: a.free,
        stabiliser: a.stabiliser,
        trigger: if a.lockstep {
            Trigger::Sensor
        } else {
            a.trigger
        },
        seconds: a.seconds,
        control_args: a.control_args,
        hal_args: Vec::new(),
        gait_args: Vec::new(),
        raise_lockstep_priority: a.raise_lockstep_priority,
    };
    eprintln!(
        "sidestep demo --hal mujoco: {} ({}, {}, trigger {}, avoidance {}) over iceoryx2 prefix {}, writing to {}",
        options.scenario,
        if options.lockstep { "lockstep" } else { "real time" },
        match (options.free, options.stabiliser) {
            (true, true) => "free, stabiliser on",
            (true, false) => "free, stabiliser off",
            (false, _) => "harness",
        },
        options.trigger,
        if options.avoidance { "on" } else { "off" },
        options.prefix,
        a.out.display()
    );
    let report = run_mujoco_demo(&options, stop).map_err(CmdError::step)?;
    println!(
        "{}",
        sidestep::telemetry::print_latency_summary(&a.out.join(sidestep::telemetry::SUMMARY_FILE))
    );
    let read = |file| sidestep::demo::mujoco_graph::read_json(&a.out, file).map_err(CmdError::step);
    let (hal, timing) = (read("hal_summary.json")?, read("hal_timing.json")?);
    println!(
        "MuJoCo: {} ticks, {:.2} s simulated, real-time factor {}, contacts {}, worst landing error {} m",
        hal["ticks"],
        hal["sim_time_s"].as_f64().unwrap_or(f64::NAN),
        timing["real_time_factor"],
        hal["contacts"],
        hal["max_landing_error_m"]
    );
    println!("{}", sidestep::demo::walk_report::walk_report(&hal));
    for f in &report.figures {
        println!("figure: {}", f.display());
    }
    println!("results: {}", a.out.display());
    Ok(())
}

pub fn monitor(
    prefix: &str,
    out: &std::path::Path,
    dump_every_s: f64,
    mcap: Option<&std::path::Path>,
) -> Result<(), CmdError> {
    sidestep::ipc::iceoryx2_log_errors_only();
    let stop = install_shutdown_handler();
    let report = sidestep::telemetry::run_monitor(prefix, out, dump_every_s, mcap, stop)
        .map_err(CmdError::step)?;
    eprintln!(
        "sidestep monitor: {} samples, {} gaps, {} dumps written to {}",
        report.summary.samples.recorded,
        report.summary.samples.gaps,
        report.dumps,
        out.display()
    );
    if let Some(r) = &report.recording {
        let streams: Vec<String> = r
            .streams
            .iter()
            .map(|s| {
                format!(
                    "{} {} ({} gaps, {} dropped)",
                    s.topic, s.recorded, s.sequence_gaps, s.dropped
                )
            })
            .collect();
        eprintln!(
            "sidestep monitor: recorded {} ({} bytes, writer busy {:.3} s): {}",
            r.file.path.display(),
            r.file.bytes,
            r.busy_s,
            streams.join(", ")
        );
    }
    Ok(())
}
