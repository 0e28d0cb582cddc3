//! Unit tests of the dual active-set solver on its own (test code only).

use proptest::prelude::*;

use super::super::problem::VarVector;

/// Variables of the controller-shaped test QPs: COMAN's 6 + 6 joint velocities.
const N_VARS: usize = 12;
use super::super::random::{feasible_problem, TestRng};
use super::*;

const SETTINGS: DualSettings = DualSettings {
    tol: 1e-10,
    max_iter: 200,
};

/// A random problem over the 12 variables: G = AᵀA + εI, k dense rows tight or
/// slack at a point of the box (so it is feasible).
struct Random {
    g: Vec<f64>,
    grad: Vec<f64>,
    coeffs: Vec<f64>,
    rhs: Vec<f64>,
    lower: VarVector,
    upper: VarVector,
}

fn random(seed: u64, k: usize) -> Random {
    let p = feasible_problem(seed, N_VARS, k, 0.0);
    Random {
        // Column-major, as the solver reads it.
        g: (0..N_VARS)
            .flat_map(|c| (0..N_VARS).map(move |r| (r, c)))
            .map(|(r, c)| p.hessian[(r, c)])
            .collect(),
        grad: p.gradient.iter().take(N_VARS).copied().collect(),
        coeffs: (0..k)
            .flat_map(|i| (0..N_VARS).map(move |j| (i, j)))
            .map(|(i, j)| p.rows[(i, j)])
            .collect(),
        rhs: p.rows_rhs.as_slice().to_vec(),
        lower: p.lower,
        upper: p.upper,
    }
}

impl Random {
    /// Every row of the problem as constraints (no slacks).
    fn view(&self) -> ConstraintView<'_> {
        let k = self.rhs.len();
        ConstraintView::new(
            &self.coeffs,
            &self.rhs,
            &self.lower,
            &self.upper,
            (N_VARS, k),
            false,
        )
    }

    /// A solver sized for the rows and the box, holding the problem's objective.
    fn loaded_solver(&self) -> DualActiveSet {
        let mut solver = DualActiveSet::new(N_VARS, self.rhs.len() + 2 * N_VARS);
        load(&mut solver, self);
        solver
    }
}

fn load(solver: &mut DualActiveSet, p: &Random) {
    let (h, g) = solver.data_mut(N_VARS);
    h.copy_from_slice(&p.g);
    g.copy_from_slice(&p.grad);
}

/// KKT of the last solve: feasibility, u ≥ 0, complementarity, stationarity.
fn assert_kkt(solver: &mut DualActiveSet, view: &ConstraintView<'_>) -> Result<(), TestCaseError> {
    let x: Vec<f64> = solver.x().to_vec();
    for c in 0..view.len() {
        prop_assert!(
            view.slack(c, &x) >= -1e-9,
            "constraint {c} violated: {}",
            view.slack(c, &x)
        );
    }
    for (&c, &u) in solver.active().iter().zip(solver.multipliers()) {
        prop_assert!(u >= 0.0, "multiplier {u}");
        prop_assert!(view.slack(c, &x).abs() <= 1e-9, "active {c} not tight");
    }
    let stationarity = solver.stationarity(view);
    prop_assert!(stationarity <= 1e-8, "stationarity {stationarity}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn optimal_answers_meet_kkt(seed in any::<u64>(), k in 0usize..40) {
        let p = random(seed, k);
        let view = p.view();
        let mut solver = p.loaded_solver();
        let result = solver.solve(&view, &[], &SETTINGS);
        prop_assert_eq!(result.status, DualStatus::Optimal);
        assert_kkt(&mut solver, &view)?;
    }

    #[test]
    fn warm_start_from_the_optimal_set_takes_no_step(seed in any::<u64>(), k in 0usize..40) {
        let p = random(seed, k);
        let view = p.view();
        let mut solver = p.loaded_solver();
        prop_assert_eq!(solver.solve(&view, &[], &SETTINGS).status, DualStatus::Optimal);
        let active: Vec<usize> = solver.active().to_vec();
        let x: Vec<f64> = solver.x().to_vec();
        load(&mut solver, &p);
        let again = solver.solve(&view, &active, &SETTINGS);
        prop_assert_eq!(again.status, DualStatus::Optimal);
        prop_assert_eq!(again.iterations, 0);
        prop_assert!(again.warm_unchanged);
        for (a, b) in solver.x().iter().zip(&x) {
            prop_assert!((a - b).abs() <= 1e-9);
        }
    }

    #[test]
    fn any_warm_set_reaches_the_same_optimum(seed in any::<u64>(), k in 1usize..40, pick in any::<u64>()) {
        let p = random(seed, k);
        let view = p.view();
        let mut solver = p.loaded_solver();
        prop_assert_eq!(solver.solve(&view, &[], &SETTINGS).status, DualStatus::Optimal);
        let x: Vec<f64> = solver.x().to_vec();
        // A wrong warm set (random constraints, some of them dependent or repeated).
        let mut rng = TestRng::new(pick);
        let warm: Vec<usize> = (0..rng.range(1, 20)).map(|_| rng.range(0, view.len() - 1)).collect();
        load(&mut solver, &p);
        prop_assert_eq!(solver.solve(&view, &warm, &SETTINGS).status, DualStatus::Optimal);
        assert_kkt(&mut solver, &view)?;
        for (a, b) in solver.x().iter().zip(&x) {
            prop_assert!((a - b).abs() <= 1e-6 * (1.0 + b.abs()), "{a} vs {b}");
        }
    }
}

#[test]
fn contradicting_rows_give_an_infeasibility_certificate() {
    let mut p = random(3, 2);
    p.coeffs.fill(0.0);
    // x0 ≥ 0.5 and −x0 ≥ 0.5.
    p.coeffs[0] = 1.0;
    p.coeffs[N_VARS] = -1.0;
    p.rhs = vec![0.5, 0.5];
    let view = p.view();
    let mut solver = p.loaded_solver();
    assert_eq!(
        solver.solve(&view, &[], &SETTINGS).status,
        DualStatus::Infeasible
    );
    // A row beyond the box: x3 ≥ ub3 + 1.
    p.coeffs.fill(0.0);
    p.coeffs[3] = 1.0;
    p.rhs = vec![p.upper[3] + 1.0, -1.0];
    let view = p.view();
    load(&mut solver, &p);
    assert_eq!(
        solver.solve(&view, &[], &SETTINGS).status,
        DualStatus::Infeasible
    );
}

#[test]
fn a_row_through_a_vertex_many_times_is_degenerate_but_solved() {
    // 36 rows, each of 12 distinct rows three times, all tight at the optimum.
    let base = random(11, 12);
    let mut coeffs = Vec::new();
    let mut rhs = Vec::new();
    for _ in 0..3 {
        coeffs.extend_from_slice(&base.coeffs);
        // Push every row through the unconstrained optimum's far side.
        rhs.extend(base.rhs.iter().map(|c| c + 0.5));
    }
    let view = ConstraintView::new(&coeffs, &rhs, &base.lower, &base.upper, (N_VARS, 36), false);
    let mut solver = DualActiveSet::new(N_VARS, 36 + 2 * N_VARS);
    load(&mut solver, &base);
    let result = solver.solve(&view, &[], &SETTINGS);
    assert_ne!(result.status, DualStatus::IterationLimit);
    assert_ne!(result.status, DualStatus::Numerical);
    assert!(solver.x().iter().all(|v| v.is_finite()));
    assert!(solver.active().len() <= N_VARS);
}

#[test]
fn the_iteration_cap_ends_the_solve() {
    let p = random(5, 30);
    let view = p.view();
    let mut solver = p.loaded_solver();
    let full = solver.solve(&view, &[], &SETTINGS);
    assert_eq!(full.status, DualStatus::Optimal);
    assert!(full.iterations >= 2, "{full:?}");
    load(&mut solver, &p);
    let capped = solver.solve(
        &view,
        &[],
        &DualSettings {
            max_iter: 1,
            ..SETTINGS
        },
    );
    assert_eq!(capped.status, DualStatus::IterationLimit);
    assert_eq!(capped.iterations, 1);
}

#[test]
fn an_indefinite_hessian_is_refused() {
    let mut p = random(9, 3);
    p.g.fill(0.0);
    for j in 0..N_VARS {
        p.g[j * N_VARS + j] = if j == 4 { -1.0 } else { 1.0 };
    }
    let view = p.view();
    let mut solver = p.loaded_solver();
    assert_eq!(
        solver.solve(&view, &[], &SETTINGS).status,
        DualStatus::Numerical
    );
}
