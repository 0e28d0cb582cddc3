//! The counting allocator around the tick for each shipped robot and the 7-joint test
//! fixture (issue 13): the scaled cross-legged walk's recorded inputs replayed through a
//! fresh workspace, avoidance on and off, ≥ 10,000 ticks per robot. A tick that took Clarabel's path
//! may allocate inside Clarabel; every other tick must make 0 allocations.

use sidestep::config::{default_config_path, load_controller_config};
use sidestep::control::{obstacle_set_from, tick, ControllerModel, TickOutput, TickWorkspace};
use sidestep::gait::{load_scenario_named, scenarios_dir};
use sidestep::qp::SolvePath;
use sidestep::scenario::{run_scenario, scenario_for_robot, RunOptions};
use sidestep::service::alloc_counter::{counted, CountingAllocator};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

const TICKS: usize = 10_000;

fn allocating_ticks(config: std::path::PathBuf) -> (usize, usize) {
    let model = ControllerModel::from_config(&load_controller_config(&config).unwrap()).unwrap();
    let mut inputs = Vec::new();
    let mut obstacles = Vec::new();
    for name in ["cross_legged", "obstacle_avoidance"] {
        let spec = load_scenario_named(&scenarios_dir(), name).unwrap();
        let spec = scenario_for_robot(&spec, &model).unwrap();
        for avoidance in [true, false] {
            let options = RunOptions {
                avoidance,
                record_inputs: true,
                ..Default::default()
            };
            let run = run_scenario(&spec, &model, options).unwrap();
            let set = obstacle_set_from(&run.obstacles);
            obstacles.push(set);
            let slot = obstacles.len() - 1;
            inputs.extend(run.inputs.into_iter().map(|i| (i, slot)));
        }
    }
    let mut ws = TickWorkspace::new(&model).unwrap();
    let mut out = TickOutput::new(model.n_rows());
    let (mut ticks, mut bad) = (0, 0);
    while ticks < TICKS {
        for (recorded, slot) in &inputs {
            let tick_inputs = recorded.tick_inputs(&obstacles[*slot]);
            let ((), heap) = counted(|| tick(&model, &mut ws, &tick_inputs, &mut out));
            let clarabel = out.report.qp.path == SolvePath::Clarabel;
            bad += usize::from(heap.allocations > 0 && !clarabel);
            ticks += 1;
        }
    }
    (ticks, bad)
}

#[test]
fn no_tick_allocates_outside_clarabel_on_any_robot() {
    let robots = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/robots");
    for config in [
        default_config_path(),
        robots.join("talos.toml"),
        robots.join("g1.toml"),
        // Legs of seven joints: the 14-variable QP and the SVD form of eq 16's gradient.
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/leg7/leg7.toml"),
    ] {
        let (ticks, bad) = allocating_ticks(config.clone());
        assert!(ticks >= TICKS);
        assert_eq!(
            bad,
            0,
            "{}: {bad} of {ticks} ticks allocated",
            config.display()
        );
    }
}
