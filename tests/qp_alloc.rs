//! Heap allocations per `QpSolver::solve`, counted by a global allocator.
//!
//! The `active_set` backend (the default) allocates nothing at all, on
//! drifting, degenerate and infeasible (relaxed) problems alike. On the
//! `clarabel` backend the solver layer allocates nothing either, but Clarabel
//! 0.11.1's `solve()` allocates in its internal timers; that number is stated
//! here (`CLARABEL_ALLOCATIONS_PER_SOLVE`) and checked exactly, so a change in
//! either shows up, and its warm path must allocate nothing.

use sidestep::qp::solver::random::{
    degenerate_problem, infeasible_problem, RandomQpSequence, TestRng,
};
use sidestep::qp::{QpProblem, QpSolver, SolvePath, SolverBackend, SolverSettings, VarVector};
use sidestep::service::alloc_counter::{self, CountingAllocator};

/// Heap allocations Clarabel 0.11.1 makes inside one `solve()` (its timers).
const CLARABEL_ALLOCATIONS_PER_SOLVE: usize = 1;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Allocations (count, bytes) made on this thread while `f` runs.
fn counted<R>(f: impl FnOnce() -> R) -> (R, usize, usize) {
    let (r, heap) = alloc_counter::counted(f);
    (r, heap.allocations as usize, heap.bytes as usize)
}

fn settings(backend: SolverBackend, warm: bool) -> SolverSettings {
    SolverSettings {
        backend,
        warm_start_enabled: warm,
        ..SolverSettings::default()
    }
}

/// Runs 1000 drifting problems with 31 rows (every 10th degenerate, every 10th
/// infeasible); returns (path, allocations, bytes) per solve.
fn run(settings: &SolverSettings, mixed: bool) -> Vec<(SolvePath, usize, usize)> {
    let n_rows = 31;
    let n_vars = 12;
    let mut solver = QpSolver::new(n_vars, n_rows, settings).expect("setup");
    let mut sequence = RandomQpSequence::new(5, n_vars, n_rows);
    let mut rng = TestRng::new(6);
    let mut problem = QpProblem::new(n_vars, n_rows);
    let mut x = VarVector::zeros();
    let mut log = Vec::with_capacity(1000);
    for k in 0..1000 {
        match k % 10 {
            3 if mixed => degenerate_problem(&mut rng, &mut problem),
            7 if mixed => infeasible_problem(&mut rng, &mut problem),
            _ => sequence.fill(&mut problem),
        }
        let (outcome, allocations, bytes) = counted(|| solver.solve(&problem, &mut x));
        log.push((outcome.path, allocations, bytes));
        sequence.step();
    }
    log
}

#[test]
fn active_set_backend_allocates_nothing_on_any_problem() {
    for warm in [true, false] {
        let log = run(&settings(SolverBackend::ActiveSet, warm), true);
        let relaxed = log.iter().filter(|e| e.0 == SolvePath::Relaxed).count();
        let clarabel = log.iter().filter(|e| e.0 == SolvePath::Clarabel).count();
        let allocations: usize = log.iter().map(|e| e.1).sum();
        println!(
            "active set (warm start {warm}): {} solves, {relaxed} relaxed, {clarabel} on Clarabel, {allocations} allocations",
            log.len()
        );
        assert!(
            relaxed >= 90,
            "the infeasible problems were not relaxed ({relaxed})"
        );
        assert_eq!(clarabel, 0);
        assert_eq!(allocations, 0);
    }
}

#[test]
fn clarabel_path_allocates_only_inside_clarabel() {
    let log = run(&settings(SolverBackend::Clarabel, false), false);
    let bytes: Vec<usize> = log.iter().map(|e| e.2).collect();
    println!(
        "Clarabel path: allocations per solve {:?}, bytes per solve min {} max {}",
        log.iter()
            .map(|e| e.1)
            .collect::<std::collections::BTreeSet<_>>(),
        bytes.iter().min().copied().unwrap_or(0),
        bytes.iter().max().copied().unwrap_or(0)
    );
    for (path, allocations, _) in &log {
        assert_eq!(*path, SolvePath::Clarabel);
        assert_eq!(*allocations, CLARABEL_ALLOCATIONS_PER_SOLVE);
    }
}

#[test]
fn clarabel_backend_warm_path_allocates_nothing() {
    let log = run(&settings(SolverBackend::Clarabel, true), false);
    let warm = log
        .iter()
        .filter(|e| matches!(e.0, SolvePath::Warm | SolvePath::WarmCorrected))
        .count();
    println!("warm path taken on {warm} of {} solves", log.len());
    assert!(
        warm > log.len() / 2,
        "the warm path should carry most drifting solves"
    );
    for (path, allocations, _) in &log {
        let expected = match path {
            SolvePath::Warm | SolvePath::WarmCorrected => 0,
            SolvePath::Clarabel | SolvePath::Relaxed | SolvePath::Failed => {
                CLARABEL_ALLOCATIONS_PER_SOLVE
            }
        };
        assert_eq!(*allocations, expected, "{path:?}");
    }
}
