//! Unit and property tests of the gait generator.

mod generator_runs;
mod geometry_props;
mod landing;
mod preview_gains;
mod spec_files;

use super::{load_scenario_named, scenarios_dir, GaitGenerator, GaitSample, ScenarioSpec};

/// The four scenario files of paper Sec III.
pub(super) const SCENARIOS: [&str; 4] = [
    "cross_legged",
    "obstacle_avoidance",
    "overstepping",
    "landing_modification",
];

pub(super) fn spec(name: &str) -> ScenarioSpec {
    match load_scenario_named(&scenarios_dir(), name) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}

/// Every sample of a whole run.
pub(super) fn run(spec: &ScenarioSpec) -> Vec<GaitSample> {
    let mut g = GaitGenerator::new(spec).expect("generator");
    let mut out = Vec::new();
    let mut s = GaitSample::default();
    while !g.finished() {
        g.step(&mut s);
        out.push(s);
    }
    out
}
