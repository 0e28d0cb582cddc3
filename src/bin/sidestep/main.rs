//! The `sidestep` command line: one binary, one subcommand per process or tool.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod inspect;

/// Reactive leg-collision avoidance for COMAN: one QP every 5 ms over iceoryx2.
#[derive(Parser)]
#[command(name = "sidestep", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a controller config and print the model summary, or every problem found.
    CheckConfig {
        /// Config file (default: the shipped config/coman.toml).
        file: Option<PathBuf>,
    },
    /// Forward kinematics at one joint vector: both sole poses, their 6×12 Jacobians and
    /// manipulabilities, in the pelvis frame.
    Kinematics {
        /// Twelve joint angles (rad), left leg then right leg, comma-separated.
        #[arg(long, value_delimiter = ',', num_args = 1.., allow_hyphen_values = true)]
        q: Vec<f64>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
        /// Controller config (default: config/coman.toml).
        #[arg(long)]
        config: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::CheckConfig { file } => inspect::check_config(file),
        Command::Kinematics { q, json, config } => inspect::kinematics(config, &q, json),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sidestep: {e}");
            ExitCode::from(2)
        }
    }
}
