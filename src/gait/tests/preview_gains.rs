//! Preview gains: Riccati solution, closed-loop stability, static consistency, tracking.

use nalgebra::Vector2;

use crate::gait::preview::{PreviewController, PreviewGains};

fn gains() -> PreviewGains {
    PreviewGains::new(0.005, 0.517, 1.0, 1e-6, 320).expect("gains")
}

#[test]
fn riccati_solution_satisfies_the_equation() {
    let g = gains();
    let residual = g.riccati_residual(1.0, 1e-6);
    assert!(
        residual < 1e-10,
        "relative DARE residual {residual:e} after {} iterations",
        g.iterations
    );
}

#[test]
fn closed_loop_is_stable() {
    let g = gains();
    let rho = g
        .closed_loop()
        .complex_eigenvalues()
        .iter()
        .map(|e| e.norm())
        .fold(0.0, f64::max);
    assert!(rho < 1.0, "spectral radius {rho}");
}

#[test]
fn preview_gains_sum_to_minus_the_position_gain() {
    // At rest on a constant reference the jerk must vanish: G_x[0] + Σ_{j≥1} G_p(j) = 0
    // for an infinite preview; a long preview gets there, 1.6 s leaves a small tail.
    let long = PreviewGains::new(0.005, 0.517, 1.0, 1e-6, 2000).expect("gains");
    let sum: f64 = long.g_p.iter().sum();
    assert!(
        (long.g_x[0] + sum).abs() < 1e-9 * long.g_x[0].abs(),
        "G_x[0] = {}, sum G_p = {sum}",
        long.g_x[0]
    );
    let short = gains();
    for (a, b) in short.g_p.iter().zip(&long.g_p) {
        assert_eq!(a, b, "the 1.6 s gains are a prefix of the long ones");
    }
    let tail = (short.g_x[0] + short.g_p.iter().sum::<f64>()) / short.g_x[0];
    assert!(
        tail.abs() < 0.01,
        "1.6 s preview leaves {tail} of the position gain"
    );
}

#[test]
fn at_rest_on_a_constant_reference_stays_at_rest() {
    // The integral state is initialised to cancel the truncated preview's tail.
    let start = Vector2::new(0.01, -0.03);
    let mut c = PreviewController::new(gains(), start);
    for _ in 0..500 {
        c.advance(&start);
    }
    let (com, vel, acc) = c.com();
    assert!(
        (com - start).norm() < 1e-12 && vel.norm() < 1e-12 && acc.norm() < 1e-12,
        "{com} {vel} {acc}"
    );
}

#[test]
fn tracks_a_zmp_step_without_steady_state_error() {
    // Reference jumps from 0 to 0.1 m at tick 400; the CoM starts at rest at 0.
    let g = gains();
    let n = g.g_p.len() as u64;
    let reference = |k: u64| {
        if k >= 400 {
            Vector2::new(0.1, -0.05)
        } else {
            Vector2::zeros()
        }
    };
    let mut c = PreviewController::new(g, Vector2::zeros());
    c.refill(reference);
    for k in 0..2000u64 {
        c.advance(&reference(k + 1 + n));
    }
    let err = (c.zmp_m() - Vector2::new(0.1, -0.05)).norm();
    let (com, vel, _) = c.com();
    assert!(err < 1e-6, "ZMP error {err}");
    assert!((com - Vector2::new(0.1, -0.05)).norm() < 1e-6 && vel.norm() < 1e-6);
}

#[test]
fn bad_parameters_are_refused() {
    assert!(PreviewGains::new(0.0, 0.5, 1.0, 1e-6, 10).is_err());
    assert!(PreviewGains::new(0.005, f64::NAN, 1.0, 1e-6, 10).is_err());
    assert!(PreviewGains::new(0.005, 0.5, 1.0, -1.0, 10).is_err());
    assert!(PreviewGains::new(0.005, 0.5, 1.0, 1e-6, 0).is_err());
}
