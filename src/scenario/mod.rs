//! The scenario runner: gait generator → tick → kinematic plant in one process at
//! Δt = 5 ms, deterministic and faster than real time; its trajectories, metrics and
//! the paper's figures (Sec III). Tests and `sidestep scenario` use it.

mod bridge;
mod metrics;
mod output;
pub mod plots;
mod record;
mod runner;

pub use bridge::{gait_input_from_sample, obstacle_set_from, support_leg, LandingFollower};
pub use metrics::{Landing, Metrics, PairMinimum};
pub use output::{csv_text, file_stem, write_csv, write_outputs};
pub use record::TickRecord;
pub use runner::{run_scenario, RecordedInputs, RunOptions, ScenarioRun};
