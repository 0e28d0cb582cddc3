//! QP solve time: Clarabel every tick, the certified warm path (then Clarabel), and
//! the dual active-set solver warm and cold, on drifting
//! sequences of controller-shaped problems with 7–31 rows.
//!
//! Each iteration solves the next problem of a pre-generated sequence (made
//! outside the timed closure), so the warm path sees the tick-to-tick drift it
//! is built for, including the occasional jump that sends it to Clarabel.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use sidestep::qp::solver::random::RandomQpSequence;
use sidestep::qp::{QpProblem, QpSolver, SolverBackend, SolverSettings, VarVector};

/// Problems per pre-generated sequence (cycled through).
const SEQUENCE_LEN: usize = 2000;

/// Variables of the benched QPs: COMAN's 6 + 6 joint velocities.
const N_VARS: usize = 12;

fn sequence(n_rows: usize) -> Vec<QpProblem> {
    let mut generator = RandomQpSequence::new(0xbe_0000 + n_rows as u64, N_VARS, n_rows);
    (0..SEQUENCE_LEN)
        .map(|_| {
            let mut problem = QpProblem::new(N_VARS, n_rows);
            generator.fill(&mut problem);
            generator.step();
            problem
        })
        .collect()
}

fn solve(c: &mut Criterion) {
    let mut group = c.benchmark_group("qp_solve");
    for n_rows in [7, 15, 23, 31] {
        let problems = sequence(n_rows);
        for (name, backend, warm) in [
            ("clarabel", SolverBackend::Clarabel, false),
            ("warm_clarabel", SolverBackend::Clarabel, true),
            ("active_set", SolverBackend::ActiveSet, true),
            ("active_set_cold", SolverBackend::ActiveSet, false),
        ] {
            let settings = SolverSettings {
                backend,
                warm_start_enabled: warm,
                ..SolverSettings::default()
            };
            let mut solver = QpSolver::new(N_VARS, n_rows, &settings).expect("solver setup");
            let mut x = VarVector::zeros();
            let mut k = 0;
            group.bench_with_input(BenchmarkId::new(name, n_rows), &problems, |b, problems| {
                b.iter(|| {
                    let problem = &problems[k % problems.len()];
                    k += 1;
                    black_box(solver.solve(black_box(problem), &mut x))
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, solve);
criterion_main!(benches);
