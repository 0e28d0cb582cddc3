//! Gait pattern generator (DESIGN.md "Gait generator"): footstep plan from a scenario
//! file → ZMP reference → CoM by preview control (Kajita et al. 2003) → conventional
//! swing trajectories → feet poses and twists in the pelvis frame, the W_e schedule
//! (paper Sec II-A.1) and the landing-modification flag (eq 31).
//!
//! It works in the world frame (x forward, y left, z up, ground z = 0; legs 0 = left,
//! 1 = right) and knows nothing of the robot model. Setup (`load_scenario`,
//! `GaitGenerator::new`) allocates and may fail with rich errors; the per-tick calls
//! (`GaitGenerator::step`, `apply_landing_update`) never allocate, never panic, and
//! never read a clock or a file.

// Hot path: no unwrap/expect/panic and no indexing that can go out of range.
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

pub mod foot_geometry;
pub mod foot_rectangle;
pub mod footstep_plan;
pub mod frames;
pub mod generator;
pub mod preview;
pub mod sample;
pub mod scaling;
mod scenario_load;
pub mod scenario_spec;
mod scenario_validate;
pub mod stabiliser;
pub mod stabiliser_spec;
pub mod support_polygon;
pub mod swing;
pub mod weights;
pub mod zmp_reference;

#[cfg(test)]
mod tests;

pub use foot_geometry::{landing_near_obstacle, ObstacleBox};
pub use foot_rectangle::FootRectangle;
pub use footstep_plan::{Footstep, FootstepPlan, LandingShiftError, Phase, PlannedStep};
pub use generator::{GaitError, GaitGenerator};
pub use preview::{PreviewController, PreviewError, PreviewGains};
pub use sample::{GaitSample, Support, W_E_LEN};
pub use scenario_load::{list_scenarios, load_scenario, load_scenario_named, scenarios_dir};
pub use scenario_spec::{
    CartesianDof, LegName, Problem, ScenarioError, ScenarioSpec, StabiliserSpec,
};
pub use scenario_validate::validate;
pub use stabiliser::{Measurement, SoleWrench, Stabiliser, StabiliserReport};
pub use support_polygon::{support_polygon, zmp_margin_m, ConvexPolygon};
pub use weights::WeightSchedule;
