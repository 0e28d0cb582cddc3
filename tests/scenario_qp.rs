//! Issues 5 and 12 on the real problems: every tick of the four scenarios, replayed.
//! 1. Differential: at every tick's QP (assembled at the recorded closed-loop
//!    state), the `active_set` backend passes the checks of `common_qp` against
//!    Clarabel at 1e-10 and 1e-12 (violation ≤ 1e-9, objective ≤ Clarabel + 1e-9,
//!    within 1e-6 or Clarabel's own bound, KKT), without a fallback.
//! 2. Allocation: with a counting allocator and the default backend, no tick
//!    allocates; on the `clarabel` backend only the ticks that reach Clarabel do.

mod common_qp;

use common_qp::{check, Bench, Tally};

use sidestep::config::{default_config_path, load_controller_config};
use sidestep::control::obstacle_set_from;
use sidestep::control::{assemble, tick, ControllerModel, ObstacleSet, TickOutput, TickWorkspace};
use sidestep::gait::{load_scenario_named, scenarios_dir};
use sidestep::qp::{SolvePath, SolverBackend};
use sidestep::scenario::{run_scenario, RecordedInputs, RunOptions};
use sidestep::service::alloc_counter::{counted, CountingAllocator};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

const SCENARIOS: [&str; 4] = [
    "cross_legged",
    "obstacle_avoidance",
    "overstepping",
    "landing_modification",
];

struct Replay {
    model: ControllerModel,
    inputs: Vec<RecordedInputs>,
    obstacles: ObstacleSet,
}

fn replay(name: &str) -> Replay {
    let loaded = load_controller_config(&default_config_path()).unwrap();
    let model = ControllerModel::from_config(&loaded).unwrap();
    let spec = load_scenario_named(&scenarios_dir(), name).unwrap();
    let options = RunOptions {
        record_inputs: true,
        ..Default::default()
    };
    let run = run_scenario(&spec, &model, options).unwrap();
    let obstacles = obstacle_set_from(&run.obstacles);
    Replay {
        model,
        inputs: run.inputs,
        obstacles,
    }
}

#[test]
fn active_set_answers_on_every_scenario_tick_match_clarabel() {
    let mut all = Tally::default();
    for name in SCENARIOS {
        let r = replay(name);
        let n_rows = r.model.n_rows();
        let mut ws = TickWorkspace::new(&r.model).unwrap();
        let mut out = TickOutput::new(n_rows);
        let mut bench = Bench::new(r.model.robot.n_joints(), n_rows, &r.model.solver);
        let mut tally = Tally::default();
        for (k, rec) in r.inputs.iter().enumerate() {
            let i = rec.tick_inputs(&r.obstacles);
            if assemble(&r.model, &mut ws, &i, &mut out).is_none() {
                continue;
            }
            if let Err(e) = check(&mut bench, ws.problem(), &mut tally) {
                panic!("{name} tick {k}: {e}");
            }
        }
        println!("{name}: {}", tally.summary());
        assert_eq!(tally.hard_fallbacks + tally.relaxed_fallbacks, 0, "{name}");
        all.merge(&tally);
    }
    println!("all four: {}", all.summary());
    assert!(all.solves > 6900, "{} QPs", all.solves);
    assert!(
        all.warm as f64 > 0.9 * all.solves as f64,
        "{}",
        all.summary()
    );
}

#[test]
fn over_the_four_scenarios_no_tick_allocates_on_the_default_backend() {
    for backend in [SolverBackend::ActiveSet, SolverBackend::Clarabel] {
        for name in SCENARIOS {
            let mut r = replay(name);
            r.model.solver.backend = backend;
            let mut ws = TickWorkspace::new(&r.model).unwrap();
            let mut out = TickOutput::new(r.model.n_rows());
            let (mut clarabel, mut clarabel_allocs, mut other_allocs) = (0u64, 0u64, 0u64);
            for rec in &r.inputs {
                let i = rec.tick_inputs(&r.obstacles);
                let ((), heap) = counted(|| tick(&r.model, &mut ws, &i, &mut out));
                let a = heap.allocations;
                if out.report.qp.path == SolvePath::Clarabel || out.report.qp.iterations > 0 {
                    clarabel += 1;
                    clarabel_allocs += a;
                } else {
                    other_allocs += a;
                }
            }
            println!(
                "{backend:?} {name}: {} ticks, {clarabel} reached Clarabel ({:.2} %) with {clarabel_allocs} allocations, {other_allocs} on the others",
                r.inputs.len(),
                100.0 * clarabel as f64 / r.inputs.len() as f64
            );
            assert_eq!(
                other_allocs, 0,
                "{name}: ticks that never reached Clarabel allocated"
            );
            assert!(clarabel_allocs <= clarabel, "{name}");
            if backend == SolverBackend::ActiveSet {
                assert_eq!(clarabel + clarabel_allocs, 0, "{name}");
            }
        }
    }
}
