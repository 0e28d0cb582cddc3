//! Differential test of the certified warm start against Clarabel (issue 5).
//!
//! Over 100,000 random QPs shaped like the controller's (P = AᵀA + εI with A
//! 24 × 12, 7–31 velocity-damper rows, drifting sequences with jumps), wherever
//! the warm path accepts, its answer must
//! - violate no constraint by more than 1e-9,
//! - meet the KKT conditions within the configured tolerances,
//! - have an objective no higher than Clarabel's (solved at 1e-9) by more than 1e-9,
//! - lie within 1e-5 of Clarabel's answer.
//! It also requires the warm path to carry most of the drifting solves, so the
//! test cannot pass by never accepting.

use std::time::Instant;

use sidestep::qp::solver::random::RandomQpSequence;
use sidestep::qp::solver::{kkt_residuals, max_violation, VarMatrix};
use sidestep::qp::{QpProblem, QpSolver, QpStatus, SolvePath, SolverSettings, VarVector};

const SEQUENCES: usize = 500;
const STEPS_PER_SEQUENCE: usize = 200;

fn objective(p_sym: &VarMatrix, problem: &QpProblem, x: &VarVector) -> f64 {
    0.5 * x.dot(&(p_sym * x)) + problem.gradient.dot(x)
}

#[derive(Default, Debug)]
struct Tally {
    solves: usize,
    warm: usize,
    warm_corrected: usize,
    clarabel: usize,
    failed: usize,
    worst_violation: f64,
    worst_stationarity: f64,
    worst_objective_excess: f64,
    worst_distance: f64,
}

#[test]
fn warm_path_agrees_with_clarabel_on_100k_qps() {
    let started = Instant::now();
    let settings = SolverSettings::default();
    let reference_settings = SolverSettings {
        max_iter: 200,
        tol_feas: 1e-9,
        tol_gap_abs: 1e-9,
        tol_gap_rel: 1e-9,
        warm_start_enabled: false,
        ..SolverSettings::default()
    };
    let mut tally = Tally::default();
    let (mut x_warm, mut x_ref) = (VarVector::zeros(), VarVector::zeros());
    let mut p_sym = VarMatrix::zeros();
    for s in 0..SEQUENCES {
        let n_rows = 7 + s % 25;
        let mut warm = QpSolver::new(n_rows, &settings).expect("setup");
        let mut reference = QpSolver::new(n_rows, &reference_settings).expect("setup");
        let mut sequence = RandomQpSequence::new(0x5eed_0000 + s as u64, n_rows);
        let mut problem = QpProblem::new(n_rows);
        for step in 0..STEPS_PER_SEQUENCE {
            sequence.fill(&mut problem);
            sequence.step();
            let outcome = warm.solve(&problem, &mut x_warm);
            let truth = reference.solve(&problem, &mut x_ref);
            tally.solves += 1;
            match outcome.path {
                SolvePath::Warm => tally.warm += 1,
                SolvePath::WarmCorrected => tally.warm_corrected += 1,
                SolvePath::Clarabel => {
                    tally.clarabel += 1;
                    continue;
                }
                SolvePath::Failed => {
                    tally.failed += 1;
                    continue;
                }
            }
            let at = format!("sequence {s} step {step} rows {n_rows} ({:?})", outcome.path);
            assert_eq!(outcome.status, QpStatus::Solved, "{at}");
            assert_eq!(truth.status, QpStatus::Solved, "{at}: the warm path accepted a problem Clarabel did not solve");

            problem.symmetric_hessian_to(&mut p_sym);
            let r = kkt_residuals(
                &problem,
                &p_sym,
                &x_warm,
                warm.row_multipliers(),
                warm.lower_multipliers(),
                warm.upper_multipliers(),
            );
            let violation = max_violation(&problem, &x_warm);
            assert!(violation <= 1e-9, "{at}: violation {violation:e}");
            assert!(r.stationarity <= settings.warm_tol_stationarity, "{at}: stationarity {:e}", r.stationarity);
            assert!(r.min_multiplier >= 0.0, "{at}: multiplier {:e}", r.min_multiplier);
            assert!(r.complementarity <= 1e-9, "{at}: complementarity {:e}", r.complementarity);

            let excess = objective(&p_sym, &problem, &x_warm) - objective(&p_sym, &problem, &x_ref);
            assert!(excess <= 1e-9, "{at}: objective above Clarabel's by {excess:e}");
            let distance = (x_warm - x_ref).amax();
            assert!(distance <= 1e-5, "{at}: {distance:e} from Clarabel's answer");

            tally.worst_violation = tally.worst_violation.max(violation);
            tally.worst_stationarity = tally.worst_stationarity.max(r.stationarity);
            tally.worst_objective_excess = tally.worst_objective_excess.max(excess);
            tally.worst_distance = tally.worst_distance.max(distance);
        }
    }
    println!("{tally:#?}\nelapsed {:.1} s", started.elapsed().as_secs_f64());
    assert!(tally.solves >= 100_000);
    assert!(
        tally.warm + tally.warm_corrected > tally.solves / 2,
        "the warm path should carry most drifting solves: {tally:?}"
    );
}
