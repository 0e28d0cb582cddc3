//! Criterion benches of the tick, per stage and whole, on the real cross-legged
//! inputs: kinematics, assembly (validation + kinematics + distances + objective),
//! the solve, and the whole tick on each solver path (see `PATHS`); scaling with
//! 0..16 obstacles; and the whole tick per robot (COMAN, TALOS, G1, the 7-joint test
//! fixture: each robot's config and its scaled cross-legged walk, no obstacles).
//! Inputs are generated
//! outside the timed closures.

mod common;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use sidestep::control::{assemble, tick, TickOutput, TickWorkspace};
use sidestep::model::{forward_kinematics, sole_jacobians, KinematicsWorkspace};
use sidestep::qp::SolverBackend;

/// Solver paths compared: the active-set backend (warm, and cold from an empty
/// set), the certified warm start + Clarabel (the path before issue 12), Clarabel only.
const PATHS: [(&str, SolverBackend, bool); 4] = [
    ("active_set", SolverBackend::ActiveSet, true),
    ("active_set_cold", SolverBackend::ActiveSet, false),
    ("warm_clarabel", SolverBackend::Clarabel, true),
    ("clarabel_only", SolverBackend::Clarabel, false),
];

fn stages(c: &mut Criterion) {
    let inputs = common::cross_legged_inputs();
    let model = common::controller(8);
    let obstacles = common::obstacles(2);
    let mut kin = KinematicsWorkspace::new(&model.robot);
    let mut k = 0usize;
    c.bench_function("stage/kinematics (FK + 2 sole Jacobians)", |b| {
        b.iter(|| {
            let r = &inputs[k % inputs.len()];
            k += 1;
            forward_kinematics(&model.robot, &mut kin, &r.q_rad);
            sole_jacobians(&model.robot, &mut kin);
        })
    });
    let mut ws = TickWorkspace::new(&model).expect("workspace");
    let mut out = TickOutput::new(model.n_rows());
    c.bench_function(
        "stage/assemble (kinematics + 13 distances + objective + bounds)",
        |b| {
            b.iter(|| {
                let r = &inputs[k % inputs.len()];
                k += 1;
                let i = r.tick_inputs(&obstacles);
                assemble(&model, &mut ws, &i, &mut out)
            })
        },
    );
    for (name, backend, warm) in PATHS {
        let mut ws = TickWorkspace::new(&model).expect("workspace");
        ws.solver_mut().set_backend(backend);
        ws.solver_mut().set_warm_start_enabled(warm);
        let mut out = TickOutput::new(model.n_rows());
        // Only the solve is timed: each iteration assembles the next tick's QP first.
        c.bench_function(&format!("stage/solve ({name})"), |b| {
            b.iter_custom(|iters| {
                let mut total = std::time::Duration::ZERO;
                for _ in 0..iters {
                    let r = &inputs[k % inputs.len()];
                    k += 1;
                    let i = r.tick_inputs(&obstacles);
                    if let Some(a) = assemble(&model, &mut ws, &i, &mut out) {
                        let t0 = std::time::Instant::now();
                        sidestep::control::solve(&model, &mut ws, &a, &mut out);
                        total += t0.elapsed();
                    }
                }
                total
            })
        });
    }
}

fn whole_tick(c: &mut Criterion) {
    let inputs = common::cross_legged_inputs();
    let mut group = c.benchmark_group("tick");
    for &n in &common::SCALING {
        let model = common::controller(n.max(1));
        let obstacles = common::obstacles(n);
        for (name, backend, warm) in PATHS {
            let mut ws = TickWorkspace::new(&model).expect("workspace");
            ws.solver_mut().set_backend(backend);
            ws.solver_mut().set_warm_start_enabled(warm);
            let id = BenchmarkId::new(name, format!("{n}_obstacles"));
            bench_ticks(&mut group, id, &model, &mut ws, &inputs, &obstacles);
        }
    }
    group.finish();
}

/// Times whole ticks over `inputs`, in turn.
fn bench_ticks(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    id: BenchmarkId,
    model: &sidestep::control::ControllerModel,
    ws: &mut TickWorkspace,
    inputs: &[sidestep::scenario::RecordedInputs],
    obstacles: &sidestep::control::ObstacleSet,
) {
    let mut out = TickOutput::new(model.n_rows());
    let mut k = 0usize;
    group.bench_function(id, |b| {
        b.iter(|| {
            let r = &inputs[k % inputs.len()];
            k += 1;
            let i = r.tick_inputs(obstacles);
            tick(model, ws, &i, &mut out);
        })
    });
}

/// The whole tick on each shipped robot, default backend, on the inputs of that
/// robot's cross-legged walk (the scenario scaled to it), no obstacles.
fn per_robot(c: &mut Criterion) {
    use sidestep::config::load_controller_config;
    use sidestep::control::{ControllerModel, ObstacleSet};
    use sidestep::gait::{load_scenario_named, scenarios_dir};
    use sidestep::scenario::{run_scenario, scenario_for_robot, RunOptions};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let obstacles = ObstacleSet::default();
    let mut group = c.benchmark_group("robot");
    // The three robots (6 + 6 joints) and the 7 + 7 test fixture: the QP over 14.
    for (robot, config) in [
        ("coman", "config/robots/coman.toml"),
        ("talos", "config/robots/talos.toml"),
        ("g1", "config/robots/g1.toml"),
        ("leg7_fixture", "tests/fixtures/leg7/leg7.toml"),
    ] {
        let loaded = load_controller_config(&root.join(config)).expect("config");
        let model = ControllerModel::from_config(&loaded).expect("model");
        let spec = load_scenario_named(&scenarios_dir(), "cross_legged").expect("scenario");
        let spec = scenario_for_robot(&spec, &model).expect("scaled");
        let options = RunOptions {
            record_inputs: true,
            ..Default::default()
        };
        let inputs = run_scenario(&spec, &model, options).expect("run").inputs;
        let mut ws = TickWorkspace::new(&model).expect("workspace");
        let id = BenchmarkId::new("tick", robot);
        bench_ticks(&mut group, id, &model, &mut ws, &inputs, &obstacles);
    }
    group.finish();
}

criterion_group!(benches, stages, whole_tick, per_robot);
criterion_main!(benches);
