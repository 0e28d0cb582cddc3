//! The paper's four experiments, with and without avoidance (issue 3's regression tests).

use sidestep::config::{default_config_path, load_controller_config};
use sidestep::control::ControllerModel;
use sidestep::gait::{load_scenario_named, scenarios_dir};
use sidestep::scenario::{run_scenario, RunOptions, ScenarioRun};

fn run(name: &str, avoidance: bool) -> ScenarioRun {
    let loaded = load_controller_config(&default_config_path()).unwrap();
    let mut model = ControllerModel::from_config(&loaded).unwrap();
    let spec = load_scenario_named(&scenarios_dir(), name).unwrap();
    let run = run_scenario(&spec, &mut model, RunOptions { avoidance, ..Default::default() }).unwrap();
    let m = &run.metrics;
    eprintln!(
        "{name} avoidance={avoidance}: min {:.4} m, pairs {:?}, obstacles {:?}, landings {:?}, hip rise {:.4}, swing h {:.4}, solver {:?}, faults {:?}, track {:?}",
        m.min_distance_m,
        m.pairs.iter().map(|p| (p.name.clone(), (p.min_distance_m * 1e4).round() / 1e4)).collect::<Vec<_>>(),
        m.obstacles.iter().map(|p| (p.min_distance_m * 1e4).round() / 1e4).collect::<Vec<_>>(),
        m.landings.iter().map(|l| ((l.error_m * 1e4).round() / 1e4, l.modified)).collect::<Vec<_>>(),
        m.max_hip_rise_m, m.max_swing_height_m, m.solver, m.faults_seen, m.max_tracking_error_m
    );
    run
}

#[test]
fn cross_legged_smoke() {
    run("cross_legged", true);
    run("cross_legged", false);
}

#[test]
fn others_smoke() {
    for name in ["obstacle_avoidance", "overstepping", "landing_modification"] {
        run(name, true);
        run(name, false);
    }
}
