//! The `sidestep` command line: one binary, one subcommand per process or tool.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod inspect;
mod layout_cmd;
mod scenario_cmd;
mod service_cmd;
mod volume_table;

/// Counts every heap allocation, so the control loop can prove (and publish)
/// that it makes none.
#[global_allocator]
static ALLOCATOR: sidestep::service::alloc_counter::CountingAllocator =
    sidestep::service::alloc_counter::CountingAllocator;

/// Reactive leg-collision avoidance for COMAN: one QP every 5 ms over iceoryx2.
#[derive(Parser)]
#[command(name = "sidestep", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

const DEFAULT_PREFIX: &str = sidestep::ipc::DEFAULT_PREFIX;

/// The HAL of `sidestep demo`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum DemoHal {
    Fake,
    Mujoco,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario end to end over real shared memory: starts monitor, fake-hw,
    /// control and gait as child processes, stops them cleanly, prints the latency summary.
    Demo {
        /// Scenario name (config/scenarios/) or file.
        #[arg(long, default_value = "cross_legged")]
        scenario: String,
        /// Output directory (histograms, summaries, plots).
        #[arg(long, default_value = "out/demo")]
        out: PathBuf,
        /// iceoryx2 service-name prefix (default: unique per run).
        #[arg(long)]
        prefix: Option<String>,
        /// Controller config (default: config/robots/coman.toml).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Passed to `control --core` (-1: unpinned; default service.cpu_core).
        #[arg(long, allow_hyphen_values = true)]
        core: Option<i64>,
        /// Passed to `control --priority` (0: default scheduler).
        #[arg(long)]
        priority: Option<i32>,
        /// The HAL: `fake` (fake-hw, the kinematic plant) or `mujoco` (the MuJoCo
        /// HAL in Python, in the harness unless `--free`; its venv is set up under
        /// the target dir).
        #[arg(long, default_value = "fake")]
        hal: DemoHal,
        /// MuJoCo only: lockstep (gait --lockstep, control --trigger sensor):
        /// deterministic and faster than real time.
        #[arg(long)]
        lockstep: bool,
        /// MuJoCo lockstep only: the controller without collision rows.
        #[arg(long)]
        no_avoidance: bool,
        /// MuJoCo only: without the harness, the robot on its own feet; the HAL's
        /// fall detector ends the run if it falls.
        #[arg(long)]
        free: bool,
        /// MuJoCo `--free` only: the gait's compliance stabiliser off (it is on in
        /// free runs, as in the paper's; off in the harness).
        #[arg(long)]
        no_stabiliser: bool,
        /// MuJoCo only: simulated seconds, lockstep or real time (default: the plan's).
        #[arg(long)]
        seconds: Option<f64>,
        /// MuJoCo real time only: the controller's trigger.
        #[arg(long, default_value = "sensor")]
        trigger: sidestep::service::pacing::Trigger,
    },
    /// The real-time controller service.
    Control(service_cmd::ControlArgs),
    /// Publish a scenario's gait reference and obstacles in real time; apply landing
    /// updates. Optionally corrupts its own samples (the gait/perception stress tool).
    Gait(service_cmd::GaitArgs),
    /// The kinematic plant as a HAL stand-in, and the stress tool for the HAL side.
    FakeHw(service_cmd::FakeHwArgs),
    /// Soak the controller's input path in process: randomized valid, bad (every kind,
    /// random bytes included) and missing inputs; counts panics, non-finite outputs,
    /// target steps and allocations, and times every tick.
    Soak(service_cmd::SoakArgs),
    /// Read telemetry; write .hgrm dumps, a JSON summary and a latency plot.
    Monitor {
        #[arg(long, default_value = DEFAULT_PREFIX)]
        prefix: String,
        #[arg(long, default_value = "out/monitor")]
        out: PathBuf,
        /// Rewrite the dumps this often (s).
        #[arg(long, default_value_t = 2.0)]
        dump_every_s: f64,
        /// Also record every telemetry, target, sensor, gait and obstacle sample
        /// received to this MCAP file (JSON with schemas; Foxglove opens it).
        #[arg(long, value_name = "FILE")]
        mcap: Option<PathBuf>,
    },
    /// Run the paper's experiments in-process (deterministic, faster than real time).
    Scenario(scenario_cmd::ScenarioArgs),
    /// Validate a controller config and print the model summary, or every problem found.
    CheckConfig {
        /// Config file (default: the shipped config/robots/coman.toml).
        file: Option<PathBuf>,
    },
    /// Forward kinematics at one joint vector: both sole poses, their 6 × n Jacobians and
    /// manipulabilities, in the pelvis frame.
    Kinematics {
        /// Twelve joint angles (rad), left leg then right leg, comma-separated.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        q: Vec<f64>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// The wire layout: print it as JSON, or write the files generated from it (the C
    /// header, the Python message module, the tables of docs/messages.md), or check
    /// that the committed ones are up to date.
    #[command(group(clap::ArgGroup::new("what").required(true).args(["json", "emit", "check"])))]
    Layout {
        /// Print every message's size, alignment and fields (offset, size, element
        /// type, array shape), the constants, codes and fault bits as JSON.
        #[arg(long)]
        json: bool,
        /// Write this generated file under --root (repeat, or `all`).
        #[arg(long, value_enum)]
        emit: Vec<layout_cmd::EmitArg>,
        /// Fail, naming each file and its first differing line, when a
        /// committed generated file differs from what --emit would write.
        #[arg(long)]
        check: bool,
        /// The repository root the generated files live under.
        #[arg(long, default_value = ".")]
        root: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if matches!(
        cli.command,
        Command::CheckConfig { .. } | Command::Kinematics { .. } | Command::Layout { .. }
    ) {
        // Commands that print a report and nothing else end quietly when their
        // reader goes away (`sidestep check-config | head`), as Unix tools do,
        // instead of panicking on a broken pipe. The services keep Rust's default
        // (SIGPIPE ignored): a closed pipe is an error to report, not a death.
        // SAFETY: resetting a signal disposition to its default, before any thread.
        unsafe {
            libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        }
    }
    let result = match cli.command {
        Command::Demo {
            scenario,
            out,
            prefix,
            config,
            core,
            priority,
            hal,
            lockstep,
            no_avoidance,
            free,
            no_stabiliser,
            seconds,
            trigger,
        } => {
            let mut control_args = Vec::new();
            if let Some(c) = core {
                control_args.extend(["--core".to_string(), c.to_string()]);
            }
            if let Some(p) = priority {
                control_args.extend(["--priority".to_string(), p.to_string()]);
            }
            match hal {
                DemoHal::Fake
                    if lockstep || no_avoidance || free || no_stabiliser || seconds.is_some() =>
                {
                    Err("--lockstep, --no-avoidance, --free, --no-stabiliser and --seconds are options of `--hal mujoco`".into())
                }
                DemoHal::Mujoco if no_stabiliser && !free => Err(
                    "--no-stabiliser is an option of `--free` (in the harness the stabiliser is off)"
                        .into(),
                ),
                DemoHal::Fake => service_cmd::demo(scenario, out, prefix, config, control_args)
                    .map_err(|e| e.to_string()),
                DemoHal::Mujoco => service_cmd::demo_mujoco(service_cmd::MujocoDemoArgs {
                    scenario,
                    out,
                    prefix,
                    config,
                    control_args,
                    // Never above the controller: with `--priority 0` all stay normal.
                    raise_lockstep_priority: priority != Some(0),
                    lockstep,
                    no_avoidance,
                    free,
                    stabiliser: !no_stabiliser,
                    seconds,
                    trigger,
                })
                .map_err(|e| e.to_string()),
            }
        }
        Command::Control(args) => service_cmd::control(args).map_err(|e| e.to_string()),
        Command::Gait(args) => service_cmd::gait(args).map_err(|e| e.to_string()),
        Command::FakeHw(args) => service_cmd::fake_hw(args).map_err(|e| e.to_string()),
        Command::Soak(args) => service_cmd::soak(args).map_err(|e| e.to_string()),
        Command::Monitor {
            prefix,
            out,
            dump_every_s,
            mcap,
        } => service_cmd::monitor(&prefix, &out, dump_every_s, mcap.as_deref())
            .map_err(|e| e.to_string()),
        Command::Scenario(args) => scenario_cmd::run(args),
        Command::CheckConfig { file } => inspect::check_config(file),
        Command::Kinematics { q, json, config } => inspect::kinematics(config, &q, json),
        Command::Layout {
            json,
            emit,
            check,
            root,
        } => layout_cmd::run(json, &emit, check, &root),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sidestep: {e}");
            ExitCode::from(2)
        }
    }
}
