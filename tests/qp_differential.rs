//! Differential test of the `active_set` backend against Clarabel (issue 12),
//! over random QPs shaped like the controller's; the checks are those of
//! `common_qp` (violation ≤ 1e-9, objective ≤ Clarabel(1e-10) + 1e-9, within
//! 1e-6 of Clarabel(1e-12) or provably Clarabel's own error, KKT, and the
//! relaxed answer against Clarabel's relaxed solve where the QP is infeasible).
//!
//! Families, by sequence index s mod 20:
//! - 0..=13: drifting sequences (`RandomQpSequence`, 7–31 rows, 2 % jumps), so
//!   the warm start sees tick-to-tick drift, jumps and fresh problems;
//! - 14..=15: the same with 30 % jumps;
//! - 16..=17: degenerate vertices: 13–24 rows tight at the optimum (more than
//!   the 12 variables), a third of them weakly active;
//! - 18..=19: infeasible QPs (contradicting rows, a damper inside d_s beyond
//!   the velocity bounds, a row beyond the box), answered by the relaxed solve.
//!
//! Every 25th feasible problem is also solved relaxed: the exact penalty must
//! return the hard optimum (within 1e-6).
//!
//! Count: `cargo test` runs 10,000 problems (about 8 s in the test profile on
//! 2 cores: each problem is solved three times, twice by Clarabel). The issue's
//! 10⁶ runs in the release profile:
//!
//!     SIDESTEP_QP_DIFFERENTIAL_COUNT=1000000 cargo test --release --test qp_differential -- --nocapture
//!
//! (figures in the report of issue 12 and the README's Performance section).

mod common_qp;

use std::time::Instant;

use common_qp::{check, Bench, Tally};
use sidestep::qp::solver::random::{
    degenerate_problem, infeasible_problem, RandomQpSequence, TestRng,
};
use sidestep::qp::{QpProblem, SolvePath, SolverSettings, VarVector};

/// Problems per sequence.
const STEPS: usize = 100;

fn count() -> usize {
    std::env::var("SIDESTEP_QP_DIFFERENTIAL_COUNT")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000)
}

/// Runs sequences `first..end` (every `stride`-th), returning the tally or the first failure.
fn run(first: usize, stride: usize, end: usize) -> Result<([Tally; 4], u64), String> {
    let settings = SolverSettings::default();
    let mut tallies: [Tally; 4] = Default::default();
    let mut exactness_checked = 0u64;
    let mut s = first;
    while s < end {
        let family = s % 20;
        let n_rows = match family {
            16..=17 => 16 + s % 16,
            _ => 7 + s % 25,
        };
        // COMAN's 6 + 6 joints mostly; every fourth sequence another robot's
        // 5 + 5, 7 + 7 or 8 + 8 (the QP's dimension follows the legs).
        let n_vars = if s % 4 == 3 {
            [10, 14, 16][(s / 4) % 3]
        } else {
            12
        };
        let mut bench = Bench::new(n_vars, n_rows, &settings);
        let mut problem = QpProblem::new(n_vars, n_rows);
        let mut rng = TestRng::new(0x1234_5678 ^ (s as u64).wrapping_mul(0x9E37_79B9));
        let mut sequence = RandomQpSequence::new(0xd1ff_0000 + s as u64, n_vars, n_rows);
        if (14..=15).contains(&family) {
            sequence.jump_probability = 0.3;
        }
        let mut x_relaxed = VarVector::zeros();
        for step in 0..STEPS {
            match family {
                16..=17 => degenerate_problem(&mut rng, &mut problem),
                18..=19 => infeasible_problem(&mut rng, &mut problem),
                _ => {
                    sequence.fill(&mut problem);
                    sequence.step();
                }
            }
            let at = |e: String| {
                format!(
                    "sequence {s} (family {family}) step {step} vars {n_vars} rows {n_rows}: {e}"
                )
            };
            let tally = &mut tallies[family_group(family)];
            let outcome = check(&mut bench, &problem, tally).map_err(at)?;
            if outcome.status.has_solution() && step % 25 == 0 {
                let x_hard = *bench.last_x();
                let relaxed = bench
                    .under_test
                    .solve_relaxed_only(&problem, &mut x_relaxed);
                if relaxed.path != SolvePath::Relaxed || (x_relaxed - x_hard).amax() > 1e-6 {
                    return Err(at(format!(
                        "relaxed optimum {:.3e} from the hard one ({relaxed:?})",
                        (x_relaxed - x_hard).amax()
                    )));
                }
                exactness_checked += 1;
            }
        }
        s += stride;
    }
    Ok((tallies, exactness_checked))
}

/// Index of a family's tally: drifting, jumpy, degenerate, infeasible.
fn family_group(family: usize) -> usize {
    match family {
        0..=13 => 0,
        14..=15 => 1,
        16..=17 => 2,
        _ => 3,
    }
}

const FAMILY_NAMES: [&str; 4] = ["drifting", "30 % jumps", "degenerate", "infeasible"];

#[test]
fn active_set_agrees_with_clarabel_on_random_controller_qps() {
    let started = Instant::now();
    let sequences = count().div_ceil(STEPS).max(20);
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, 8);
    let results: Vec<Result<([Tally; 4], u64), String>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| scope.spawn(move || run(t, threads, sequences)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| Err("a worker panicked".into())))
            .collect()
    });
    let mut tally = Tally::default();
    let mut families: [Tally; 4] = Default::default();
    let mut exactness = 0;
    for r in results {
        let (t, e) = r.unwrap_or_else(|e| panic!("{e}"));
        for (all, one) in families.iter_mut().zip(&t) {
            all.merge(one);
            tally.merge(one);
        }
        exactness += e;
    }
    for (name, t) in FAMILY_NAMES.iter().zip(&families) {
        println!(
            "{name}: {} solves, steps p50 {} p99 {} max {}",
            t.solves,
            t.iteration_quantile(0.5),
            t.iteration_quantile(0.99),
            t.max_iterations()
        );
    }
    println!(
        "{}\nrelaxed = hard on {exactness} feasible problems\nelapsed {:.1} s on {threads} threads",
        tally.summary(),
        started.elapsed().as_secs_f64()
    );
    assert!(tally.solves as usize >= sequences * STEPS);
    assert_eq!(
        tally.hard_fallbacks, 0,
        "the active set fell back to Clarabel"
    );
    assert_eq!(
        tally.relaxed_fallbacks, 0,
        "the relaxed active set fell back to Clarabel"
    );
    // Every family was exercised.
    assert!(
        tally.relaxed as usize >= sequences * STEPS / 20,
        "{}",
        tally.summary()
    );
    assert!(
        tally.degenerate_vertices as usize >= sequences * STEPS / 20,
        "{}",
        tally.summary()
    );
    assert!(tally.warm > tally.solves / 4, "{}", tally.summary());
    assert!(exactness > 0);
    // Clarabel may fail as a reference now and then, not as a habit.
    assert!(
        tally.relaxed_reference_failed * 100 <= tally.relaxed,
        "{}",
        tally.summary()
    );
}
