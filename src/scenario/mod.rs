//! The scenario runner: gait generator → tick → kinematic plant in one process at
//! Δt = 5 ms, deterministic and faster than real time; its trajectories, metrics and
//! the paper's figures (Sec III). Tests and `sidestep scenario` use it.

mod metrics;
mod output;
pub mod plots;
mod record;
mod robot_dimensions;
mod runner;

pub use metrics::{Metrics, PairMinimum};
pub use output::{csv_text, file_stem, write_csv, write_outputs};
pub use record::{Landing, TickRecord};
pub use robot_dimensions::{body_dimensions, scenario_for_robot};
pub use runner::{run_scenario, RecordedInputs, RunOptions, ScenarioRun};
