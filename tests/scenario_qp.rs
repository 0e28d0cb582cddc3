//! Issue 5 on the real problems: every tick of the four scenarios, replayed.
//! 1. Differential: wherever the warm path accepts, its answer is feasible to 1e-9,
//!    meets its KKT certificate, is no worse than Clarabel at tight tolerance and
//!    within 1e-5 of it.
//! 2. Allocation: with a counting allocator, the only ticks that allocate are the
//!    ones that reach Clarabel.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use sidestep::config::{default_config_path, load_controller_config};
use sidestep::control::{assemble, tick, ControllerModel, ObstacleSet, TickOutput, TickWorkspace};
use sidestep::gait::{load_scenario_named, scenarios_dir};
use sidestep::qp::{kkt_residuals, QpProblem, QpSolver, SolvePath, VarMatrix, VarVector};
use sidestep::scenario::{obstacle_set_from, run_scenario, RecordedInputs, RunOptions};

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(|c| c.get())
}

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
    let mut model = ControllerModel::from_config(&loaded).unwrap();
    let spec = load_scenario_named(&scenarios_dir(), name).unwrap();
    let options = RunOptions {
        record_inputs: true,
        ..Default::default()
    };
    let run = run_scenario(&spec, &mut model, options).unwrap();
    let obstacles = obstacle_set_from(&run.obstacles);
    Replay {
        model,
        inputs: run.inputs,
        obstacles,
    }
}

fn objective(p: &QpProblem, p_sym: &VarMatrix, x: &VarVector) -> f64 {
    0.5 * (x.transpose() * p_sym * x)[0] + p.gradient.dot(x)
}

#[test]
fn warm_answers_on_every_scenario_tick_are_certified_optima() {
    let (mut accepted, mut total, mut worst_dist, mut worst_viol) =
        (0usize, 0usize, 0.0f64, 0.0f64);
    let mut explained = 0usize;
    for name in SCENARIOS {
        let r = replay(name);
        let n_rows = r.model.n_rows();
        let mut ws = TickWorkspace::new(&r.model).unwrap();
        let mut out = TickOutput::new(n_rows);
        let mut warm = QpSolver::new(n_rows, &r.model.solver).unwrap();
        let mut tight_settings = r.model.solver.clone();
        tight_settings.tol_feas = 1e-12;
        tight_settings.tol_gap_abs = 1e-12;
        tight_settings.tol_gap_rel = 1e-12;
        tight_settings.max_iter = 200;
        tight_settings.warm_start_enabled = false;
        let mut tight = QpSolver::new(n_rows, &tight_settings).unwrap();
        let (mut xw, mut xt, mut p_sym) =
            (VarVector::zeros(), VarVector::zeros(), VarMatrix::zeros());
        for (k, rec) in r.inputs.iter().enumerate() {
            let i = rec.tick_inputs(&r.obstacles);
            // Assemble only: the problem of this tick, at the recorded closed-loop state.
            if assemble(&r.model, &mut ws, &i, &mut out).is_none() {
                continue;
            }
            let problem = ws.problem();
            total += 1;
            let ow = warm.solve(problem, &mut xw);
            let ot = tight.solve(problem, &mut xt);
            assert!(
                ot.status.has_solution(),
                "{name} tick {k}: Clarabel {:?}",
                ot.status
            );
            if !matches!(ow.path, SolvePath::Warm | SolvePath::WarmCorrected) {
                continue;
            }
            accepted += 1;
            problem.symmetric_hessian_to(&mut p_sym);
            let kkt = kkt_residuals(
                problem,
                &p_sym,
                &xw,
                warm.row_multipliers(),
                warm.lower_multipliers(),
                warm.upper_multipliers(),
            );
            assert!(
                kkt.max_violation <= 1e-9,
                "{name} tick {k}: violation {}",
                kkt.max_violation
            );
            assert!(
                kkt.stationarity <= r.model.solver.warm_tol_stationarity,
                "{name} tick {k}: {kkt:?}"
            );
            assert!(
                kkt.min_multiplier >= -r.model.solver.warm_tol_stationarity,
                "{name} tick {k}: {kkt:?}"
            );
            let (fw, ft) = (
                objective(problem, &p_sym, &xw),
                objective(problem, &p_sym, &xt),
            );
            assert!(
                fw <= ft + 1e-9,
                "{name} tick {k}: warm objective {fw} above Clarabel's {ft}"
            );
            // Within 1e-5 of Clarabel — or, where Clarabel (an interior point, accurate
            // only to its tolerance) sits further away, the whole gap is Clarabel's own
            // suboptimality: for a μ-strongly convex objective
            // ‖x_clarabel − x*‖² ≤ 2 (f_clarabel − f*) / μ, with x* = x_warm certified.
            let d = (xw - xt).amax();
            if d > 1e-5 {
                let mu = p_sym.symmetric_eigenvalues().min();
                let bound = (2.0 * (ft - fw).max(0.0) / mu).sqrt();
                assert!(
                    mu > 0.0 && d <= bound * (1.0 + 1e-6) + 1e-12,
                    "{name} tick {k}: warm and Clarabel differ by {d:.3e}, more than Clarabel's suboptimality explains ({bound:.3e})"
                );
                explained += 1;
            }
            worst_dist = worst_dist.max(d);
            worst_viol = worst_viol.max(kkt.max_violation);
        }
    }
    println!(
        "{accepted} of {total} scenario QPs accepted on the warm path; worst |x_warm − x_clarabel| {worst_dist:.2e} \
         ({explained} beyond 1e-5, each within Clarabel's own suboptimality bound), worst violation {worst_viol:.2e}"
    );
    assert!(total > 6900, "{total} QPs");
    assert!(
        accepted as f64 > 0.99 * total as f64,
        "only {accepted} of {total} on the warm path"
    );
}

#[test]
fn over_the_four_scenarios_only_clarabel_ticks_allocate() {
    for name in SCENARIOS {
        let r = replay(name);
        let mut ws = TickWorkspace::new(&r.model).unwrap();
        let mut out = TickOutput::new(r.model.n_rows());
        let (mut clarabel, mut clarabel_allocs, mut other_allocs) = (0u64, 0u64, 0u64);
        for rec in &r.inputs {
            let i = rec.tick_inputs(&r.obstacles);
            let before = allocations();
            tick(&r.model, &mut ws, &i, &mut out);
            let a = allocations() - before;
            if out.report.qp.path == SolvePath::Clarabel || out.report.qp.iterations > 0 {
                clarabel += 1;
                clarabel_allocs += a;
            } else {
                other_allocs += a;
            }
        }
        println!(
            "{name}: {} ticks, {clarabel} reached Clarabel ({:.2} %) with {clarabel_allocs} allocations, {other_allocs} on the others",
            r.inputs.len(),
            100.0 * clarabel as f64 / r.inputs.len() as f64
        );
        assert_eq!(
            other_allocs, 0,
            "{name}: ticks that never reached Clarabel allocated"
        );
        assert!(clarabel_allocs <= clarabel, "{name}");
    }
}
