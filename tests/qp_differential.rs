//! Differential test of the certified warm start against Clarabel (issue 5).
//!
//! Over 100,000 random QPs shaped like the controller's (P = AᵀA + εI with A
//! 24 × 12, 7–31 velocity-damper rows, 500 drifting sequences of 200 problems
//! with jumps), wherever the warm path accepts, its answer must
//! - violate no constraint by more than 1e-9,
//! - meet the KKT conditions within the configured tolerances,
//! - have an objective no higher than Clarabel's by more than 1e-9,
//! - lie within 1e-5 of Clarabel's answer.
//!
//! Two Clarabel references solve every problem: one at the 1e-9 tolerances of
//! issue 5 and one at 1e-12. The objective is checked against both. The
//! distance is checked against the 1e-12 one: at 1e-9 Clarabel's own answer can
//! be more than 1e-5 from the optimum when a constraint is weakly active (seen:
//! a bound with multiplier 4e-5 and complementarity 4.5e-10 left 1.1e-5 of slack,
//! while the certified warm answer sits on the bound with a lower objective).
//! The distance to the 1e-9 answer is printed, not asserted.
//! The warm path must also carry most solves, so the test cannot pass by
//! never accepting.

use std::time::Instant;

use sidestep::qp::solver::random::RandomQpSequence;
use sidestep::qp::solver::{kkt_residuals, max_violation, VarMatrix};
use sidestep::qp::{QpProblem, QpSolver, QpStatus, SolvePath, SolverSettings, VarVector};

const SEQUENCES: usize = 500;
const STEPS_PER_SEQUENCE: usize = 200;

fn objective(p_sym: &VarMatrix, problem: &QpProblem, x: &VarVector) -> f64 {
    0.5 * x.dot(&(p_sym * x)) + problem.gradient.dot(x)
}

fn reference_settings(tolerance: f64) -> SolverSettings {
    SolverSettings {
        max_iter: 200,
        tol_feas: tolerance,
        tol_gap_abs: tolerance,
        tol_gap_rel: tolerance,
        warm_start_enabled: false,
        ..SolverSettings::default()
    }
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
    worst_complementarity: f64,
    worst_objective_excess_1e9: f64,
    worst_objective_excess_1e12: f64,
    worst_distance_1e12: f64,
    worst_distance_1e9: f64,
    beyond_1e5_of_the_1e9_answer: usize,
}

#[test]
fn warm_path_agrees_with_clarabel_on_100k_qps() {
    let started = Instant::now();
    let settings = SolverSettings::default();
    let mut tally = Tally::default();
    let (mut x_warm, mut x_loose, mut x_tight) =
        (VarVector::zeros(), VarVector::zeros(), VarVector::zeros());
    let mut p_sym = VarMatrix::zeros();
    for s in 0..SEQUENCES {
        let n_rows = 7 + s % 25;
        let mut warm = QpSolver::new(n_rows, &settings).expect("setup");
        let mut loose = QpSolver::new(n_rows, &reference_settings(1e-9)).expect("setup");
        let mut tight = QpSolver::new(n_rows, &reference_settings(1e-12)).expect("setup");
        let mut sequence = RandomQpSequence::new(0x5eed_0000 + s as u64, n_rows);
        let mut problem = QpProblem::new(n_rows);
        for step in 0..STEPS_PER_SEQUENCE {
            sequence.fill(&mut problem);
            sequence.step();
            let outcome = warm.solve(&problem, &mut x_warm);
            tally.solves += 1;
            match outcome.path {
                SolvePath::Warm => tally.warm += 1,
                SolvePath::WarmCorrected => tally.warm_corrected += 1,
                SolvePath::Clarabel => {
                    tally.clarabel += 1;
                    continue;
                }
                SolvePath::Relaxed | SolvePath::Failed => {
                    tally.failed += 1;
                    continue;
                }
            }
            let at = format!(
                "sequence {s} step {step} rows {n_rows} ({:?})",
                outcome.path
            );
            assert_eq!(outcome.status, QpStatus::Solved, "{at}");
            let loose_outcome = loose.solve(&problem, &mut x_loose);
            let tight_outcome = tight.solve(&problem, &mut x_tight);
            assert_eq!(
                loose_outcome.status,
                QpStatus::Solved,
                "{at}: Clarabel (1e-9) did not solve"
            );
            assert_eq!(
                tight_outcome.status,
                QpStatus::Solved,
                "{at}: Clarabel (1e-12) did not solve"
            );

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
            assert!(
                violation <= settings.warm_tol_feasibility,
                "{at}: violation {violation:e}"
            );
            assert!(
                r.stationarity <= settings.warm_tol_stationarity,
                "{at}: stationarity {:e}",
                r.stationarity
            );
            assert!(
                r.min_multiplier >= 0.0,
                "{at}: multiplier {:e}",
                r.min_multiplier
            );
            assert!(
                r.complementarity <= settings.warm_tol_stationarity,
                "{at}: complementarity {:e}",
                r.complementarity
            );

            let f_warm = objective(&p_sym, &problem, &x_warm);
            let excess_loose = f_warm - objective(&p_sym, &problem, &x_loose);
            let excess_tight = f_warm - objective(&p_sym, &problem, &x_tight);
            assert!(
                excess_loose <= 1e-9,
                "{at}: objective above Clarabel's (1e-9) by {excess_loose:e}"
            );
            assert!(
                excess_tight <= 1e-9,
                "{at}: objective above Clarabel's (1e-12) by {excess_tight:e}"
            );
            let distance_tight = (x_warm - x_tight).amax();
            assert!(
                distance_tight <= 1e-5,
                "{at}: {distance_tight:e} from Clarabel's (1e-12) answer"
            );
            let distance_loose = (x_warm - x_loose).amax();

            tally.worst_violation = tally.worst_violation.max(violation);
            tally.worst_stationarity = tally.worst_stationarity.max(r.stationarity);
            tally.worst_complementarity = tally.worst_complementarity.max(r.complementarity);
            tally.worst_objective_excess_1e9 = tally.worst_objective_excess_1e9.max(excess_loose);
            tally.worst_objective_excess_1e12 = tally.worst_objective_excess_1e12.max(excess_tight);
            tally.worst_distance_1e12 = tally.worst_distance_1e12.max(distance_tight);
            tally.worst_distance_1e9 = tally.worst_distance_1e9.max(distance_loose);
            tally.beyond_1e5_of_the_1e9_answer += usize::from(distance_loose > 1e-5);
        }
    }
    println!(
        "{tally:#?}\nelapsed {:.1} s",
        started.elapsed().as_secs_f64()
    );
    assert!(tally.solves >= 100_000);
    assert!(
        tally.warm + tally.warm_corrected > tally.solves / 2,
        "the warm path should carry most drifting solves: {tally:?}"
    );
}
