//! `control`, `gait`, `fake-hw` and `demo`: the processes of the service graph.

use std::path::PathBuf;

use sidestep::config::{default_config_path, load_controller_config, LoadedConfig};
use sidestep::control::ControllerModel;
use sidestep::rt::{install_shutdown_handler, RtConfig};
use sidestep::service::control::{ControlOptions, ControlService};
use sidestep::service::demo::{run_demo, DemoOptions};
use sidestep::service::fake_hw::{run_fake_hw, FakeHwOptions, FaultInjection};
use sidestep::service::gait_lockstep::run_gait_lockstep;
use sidestep::service::gait_node::run_gait;
use sidestep::sim::Tracking;

fn load(config: Option<PathBuf>) -> Result<LoadedConfig, String> {
    let path = config.unwrap_or_else(default_config_path);
    load_controller_config(&path).map_err(|e| e.to_string())
}

/// `sidestep control`.
pub struct ControlArgs {
    pub config: Option<PathBuf>,
    pub prefix: String,
    pub core: Option<i64>,
    pub priority: Option<i32>,
    pub ticks: Option<u64>,
    pub period_ms: Option<f64>,
    pub summary: Option<PathBuf>,
    pub connect_timeout_s: f64,
    pub trigger: sidestep::service::pacing::Trigger,
}

pub fn control(a: ControlArgs) -> Result<(), String> {
    sidestep::ipc::iceoryx2_log_errors_only();
    let stop = install_shutdown_handler();
    let loaded = load(a.config)?;
    let svc = &loaded.config.service;
    let period_s = a
        .period_ms
        .map_or(loaded.config.robot.period_s, |ms| ms / 1e3);
    if !period_s.is_finite() || period_s <= 0.0 {
        return Err("--period-ms must be > 0".into());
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
    };
    let mut service = ControlService::new(&loaded, &options)?;
    eprintln!(
        "sidestep control: prefix {}, period {} ms, trigger {}",
        options.prefix,
        period_s * 1e3,
        options.trigger
    );
    let summary = service.run(&options, stop);
    let json = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    if let Some(path) = a.summary {
        std::fs::write(&path, &json).map_err(|e| format!("{}: {e}", path.display()))?;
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

pub fn gait(scenario: &str, prefix: &str, linger_s: f64, lockstep: bool) -> Result<(), String> {
    sidestep::ipc::iceoryx2_log_errors_only();
    let stop = install_shutdown_handler();
    let spec = crate::scenario_cmd::resolve_scenario(scenario)?;
    if lockstep {
        let s = run_gait_lockstep(&spec, prefix, linger_s, stop)?;
        eprintln!(
            "sidestep gait --lockstep: {} steps of {} (+{} lingering), {} references published ({} heartbeats, {} repeats), {} landing updates applied, {} refused",
            s.steps, spec.name, s.linger_ticks, s.published, s.heartbeats, s.repeats, s.landing_updates, s.landing_rejected
        );
        return Ok(());
    }
    let s = run_gait(&spec, prefix, linger_s, stop)?;
    eprintln!(
        "sidestep gait: {} ticks of {}, {} landing updates applied, {} refused",
        s.ticks, spec.name, s.landing_updates, s.landing_rejected
    );
    Ok(())
}

/// `sidestep fake-hw`.
pub struct FakeHwArgs {
    pub config: Option<PathBuf>,
    pub prefix: String,
    pub lag_ms: Option<f64>,
    pub samples: Option<u64>,
    pub nan_every: u64,
    pub wrong_version_every: u64,
    pub backwards_every: u64,
    pub summary: Option<PathBuf>,
}

pub fn fake_hw(a: FakeHwArgs) -> Result<(), String> {
    sidestep::ipc::iceoryx2_log_errors_only();
    let stop = install_shutdown_handler();
    let loaded = load(a.config)?;
    let model = ControllerModel::from_config(&loaded).map_err(|e| e.to_string())?;
    let options = FakeHwOptions {
        prefix: a.prefix,
        period_ns: (loaded.config.robot.period_s * 1e9).round() as u64,
        tracking: match a.lag_ms {
            Some(ms) if ms > 0.0 => Tracking::FirstOrderLag { tau_s: ms / 1e3 },
            _ => Tracking::Perfect,
        },
        faults: FaultInjection {
            nan_every: a.nan_every,
            wrong_version_every: a.wrong_version_every,
            backwards_every: a.backwards_every,
        },
        max_samples: a.samples,
    };
    let s = run_fake_hw(&model, &options, stop)?;
    if let Some(path) = a.summary {
        let json = serde_json::to_string_pretty(&s).map_err(|e| e.to_string())?;
        std::fs::write(&path, json).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    eprintln!(
        "sidestep fake-hw: {} snapshots ({} NaN, {} wrong version, {} backwards), {} targets taken, {} refused",
        s.published, s.nan_sent, s.wrong_version_sent, s.backwards_sent, s.targets_received, s.targets_rejected
    );
    Ok(())
}

pub fn demo(
    scenario: String,
    out: PathBuf,
    prefix: Option<String>,
    config: Option<PathBuf>,
) -> Result<(), String> {
    let stop = install_shutdown_handler();
    let options = DemoOptions {
        scenario,
        out: out.clone(),
        prefix: prefix.unwrap_or_else(|| format!("sidestep_demo_{}", std::process::id())),
        config,
        control_args: Vec::new(),
    };
    eprintln!(
        "sidestep demo: {} over iceoryx2 prefix {}, writing to {}",
        options.scenario,
        options.prefix,
        out.display()
    );
    run_demo(&options, stop)?;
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
    pub lockstep: bool,
    pub no_avoidance: bool,
    pub seconds: Option<f64>,
    pub trigger: sidestep::service::pacing::Trigger,
}

pub fn demo_mujoco(a: MujocoDemoArgs) -> Result<(), String> {
    use sidestep::service::demo::{run_mujoco_demo, MujocoDemoOptions};
    use sidestep::service::pacing::Trigger;
    if a.config.is_some() {
        return Err("--config: the MuJoCo demo uses config/coman.toml (config/coman_lockstep.toml in lockstep)".into());
    }
    if a.no_avoidance && !a.lockstep {
        return Err("--no-avoidance needs --lockstep".into());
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
        trigger: if a.lockstep {
            Trigger::Sensor
        } else {
            a.trigger
        },
        seconds: a.seconds,
        control_args: Vec::new(),
        hal_args: Vec::new(),
    };
    eprintln!(
        "sidestep demo --hal mujoco: {} ({}, trigger {}, avoidance {}) over iceoryx2 prefix {}, writing to {}",
        options.scenario,
        if options.lockstep { "lockstep" } else { "real time" },
        options.trigger,
        if options.avoidance { "on" } else { "off" },
        options.prefix,
        a.out.display()
    );
    let report = run_mujoco_demo(&options, stop)?;
    println!(
        "{}",
        sidestep::telemetry::print_latency_summary(&a.out.join(sidestep::telemetry::SUMMARY_FILE))
    );
    let hal = sidestep::service::mujoco_graph::read_json(&a.out, "hal_summary.json")?;
    let timing = sidestep::service::mujoco_graph::read_json(&a.out, "hal_timing.json")?;
    println!(
        "MuJoCo: {} ticks, {:.2} s simulated, real-time factor {}, contacts {}, worst landing error {} m",
        hal["ticks"],
        hal["sim_time_s"].as_f64().unwrap_or(f64::NAN),
        timing["real_time_factor"],
        hal["contacts"],
        hal["max_landing_error_m"]
    );
    for f in &report.figures {
        println!("figure: {}", f.display());
    }
    println!("results: {}", a.out.display());
    Ok(())
}

pub fn monitor(prefix: &str, out: &std::path::Path, dump_every_s: f64) -> Result<(), String> {
    sidestep::ipc::iceoryx2_log_errors_only();
    let stop = install_shutdown_handler();
    let report = sidestep::telemetry::run_monitor(prefix, out, dump_every_s, stop)?;
    eprintln!(
        "sidestep monitor: {} samples, {} gaps, {} dumps written to {}",
        report.summary.samples.recorded,
        report.summary.samples.gaps,
        report.dumps,
        out.display()
    );
    Ok(())
}
