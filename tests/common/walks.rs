//! A scenario walked by a robot it is scaled to, and the checks the robot tests make
//! of it (`tests/robots.rs`, `tests/leg7.rs`).

use sidestep::control::ControllerModel;
use sidestep::gait::{load_scenario_named, scenarios_dir};
use sidestep::scenario::{run_scenario, scenario_for_robot, RunOptions, ScenarioRun};

/// The scenario `name` scaled to `model` and run on the kinematic plant.
pub fn run_scaled(model: &ControllerModel, name: &str, avoidance: bool) -> ScenarioRun {
    let spec = load_scenario_named(&scenarios_dir(), name).unwrap();
    let spec = scenario_for_robot(&spec, model).unwrap();
    let options = RunOptions {
        avoidance,
        ..Default::default()
    };
    run_scenario(&spec, model, options).unwrap()
}

/// Every self pair and obstacle distance of `run` stays at d_s − 1 mm or more.
pub fn assert_safe(run: &ScenarioRun, label: &str) {
    let m = &run.metrics;
    for p in m.pairs.iter().chain(&m.obstacles) {
        assert!(
            p.min_distance_m >= m.d_s_m - 1e-3,
            "{label}: {} reached {:.5} m at {} s",
            p.name,
            p.min_distance_m,
            p.at_time_s
        );
    }
}

/// `run` landed at least once, and every landing within 0.2 mm of its plan.
pub fn assert_on_plan(run: &ScenarioRun, label: &str) {
    let m = &run.metrics;
    assert!(!m.landings.is_empty(), "{label}: no landing");
    for l in &m.landings {
        assert!(
            l.error_m <= 2e-4,
            "{label}: landing {} off by {:.5} m",
            l.landing.step,
            l.error_m
        );
    }
}
