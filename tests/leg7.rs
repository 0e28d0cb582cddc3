//! A leg other than six joints (issue 13): the synthetic 7 + 7 biped of
//! `tests/fixtures/leg7/` (URDF and one TOML, like a shipped robot). Its Jacobians
//! against central differences of the forward kinematics, its soles at q = 0 against
//! the URDF's joint origins composed by hand, the manipulability gradient (the SVD form
//! a 7-joint leg takes) against central differences, and the scaled cross-legged walk
//! on the 14-variable QP: safe and on plan with avoidance, colliding without.

use nalgebra::{Isometry3, Translation3, Vector3};
use proptest::prelude::*;
use sidestep::config::load_controller_config;
use sidestep::control::ControllerModel;
use sidestep::model::{
    forward_kinematics, manipulability, manipulability_gradient_to, sole_jacobians, JointVector,
    KinematicsWorkspace, MAX_JOINTS,
};

mod common;

fn fixture() -> ControllerModel {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/leg7/leg7.toml");
    ControllerModel::from_config(&load_controller_config(&path).unwrap()).unwrap()
}

/// q within the joint limits from fractions of each range (zero past n).
fn q_from(m: &ControllerModel, u: &[f64]) -> JointVector {
    let (lo, hi) = (m.robot.lower_limits_rad(), m.robot.upper_limits_rad());
    let n = m.robot.n_joints();
    JointVector::from_fn(|i, _| {
        if i < n {
            lo[i] + u[i] * (hi[i] - lo[i])
        } else {
            0.0
        }
    })
}

#[test]
fn the_fixture_has_two_seven_joint_legs_and_a_fourteen_variable_qp() {
    let m = fixture();
    assert_eq!(m.robot.n_joints(), 14);
    assert_eq!(m.robot.leg_joints(0), 0..7);
    assert_eq!(m.robot.leg_joints(1), 7..14);
    assert_eq!(m.robot.joint_names()[3], "l_thigh_twist");
    assert_eq!(m.robot.joint_names()[10], "r_thigh_twist");
    // The stance fills both legs; the capacity past n stays zero.
    assert!((m.stance_rad[4] - 0.8726646).abs() < 1e-12);
    assert!((m.stance_rad[11] - 0.8726646).abs() < 1e-12);
    assert!(m.stance_rad.iter().skip(14).all(|v| *v == 0.0));
    let ws = sidestep::control::TickWorkspace::new(&m).unwrap();
    assert_eq!(ws.problem().n_vars(), 14);
    assert_eq!(ws.solver().n_vars(), 14);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Every column of both 6 × 14 sole Jacobians, against central differences.
    #[test]
    fn jacobians_equal_finite_differences(u in proptest::collection::vec(0.0f64..1.0, MAX_JOINTS)) {
        let m = fixture();
        let err = common::kinematics::sole_jacobian_fd_error(&m.robot, &q_from(&m, &u));
        prop_assert!(err <= 1e-6, "|J - J_fd| = {err:e}");
    }

    /// ∇f of eq 16 (the product of each 6 × 7 block's singular values) against
    /// central differences of f, away from the singular straight knee.
    #[test]
    fn manipulability_gradient_equals_finite_differences(
        u in proptest::collection::vec(0.15f64..0.85, MAX_JOINTS),
    ) {
        let m = fixture();
        let robot = &m.robot;
        let mut q = q_from(&m, &u);
        // Knees well bent (0.5..1.8 rad): the measure is smooth there.
        for knee in [4, 11] {
            q[knee] = 0.5 + 1.3 * u[knee];
        }
        let mut ws = KinematicsWorkspace::new(robot);
        let mut gradient = JointVector::zeros();
        manipulability_gradient_to(robot, &mut ws, &q, &mut gradient);
        let f_at = |ws: &mut KinematicsWorkspace, q: &JointVector| {
            forward_kinematics(robot, ws, q);
            sole_jacobians(robot, ws);
            manipulability(ws)
        };
        prop_assert!(f_at(&mut ws, &q) > 0.0);
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for j in 0..MAX_JOINTS {
            let (qp, qm) = common::kinematics::nudged(&q, j, h);
            let fd = (f_at(&mut ws, &qp) - f_at(&mut ws, &qm)) / (2.0 * h);
            worst = worst.max((gradient[j] - fd).abs());
        }
        let scale = gradient.amax().max(1e-3);
        prop_assert!(worst <= 1e-6 * scale, "|grad - fd| = {worst:e} (|grad| {scale:e})");
    }
}

/// The worst Jacobian error over 200 seeded random q within limits, printed (the figure
/// the README quotes) and within the bound.
#[test]
fn the_worst_jacobian_error_over_200_random_q_is_far_below_the_bound() {
    use sidestep::sim::rng::{seeded, RngExt};
    let m = fixture();
    let mut rng = seeded(0x1e97);
    let worst = (0..200)
        .map(|_| {
            let u: Vec<f64> = (0..MAX_JOINTS)
                .map(|_| rng.random_range(0.0..1.0))
                .collect();
            common::kinematics::sole_jacobian_fd_error(&m.robot, &q_from(&m, &u))
        })
        .fold(0.0, f64::max);
    eprintln!("7-joint fixture: worst |J - J_fd| over 200 random q = {worst:.1e}");
    assert!(worst <= 1e-6, "{worst:e}");
}

#[test]
fn soles_at_zero_equal_the_urdf_composed_by_hand() {
    let m = fixture();
    let mut ws = KinematicsWorkspace::new(&m.robot);
    forward_kinematics(&m.robot, &mut ws, &JointVector::zeros());
    for (leg, side) in [(0, 1.0), (1, -1.0)] {
        // pelvis → hip yaw, roll, pitch, thigh twist, knee (+10 mm forward), ankle pitch
        // (10 mm back), ankle roll → l_sole / r_sole, every rpy zero (leg7.urdf).
        let origins = [
            [0.0, side * 0.0726, -0.05],
            [0.0, 0.0, -0.03],
            [0.0, 0.0, -0.02],
            [0.0, 0.0, -0.11],
            [0.01, 0.0, -0.12],
            [-0.01, 0.0, -0.2],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, -0.07],
        ];
        let want = origins
            .iter()
            .fold(Isometry3::identity(), |acc, [x, y, z]| {
                acc * Translation3::new(*x, *y, *z)
            });
        let got = ws.pelvis_T_sole(leg);
        let expected = Vector3::new(0.0, side * 0.0726, -0.60);
        assert!((want.translation.vector - expected).norm() < 1e-12);
        let dp = (got.translation.vector - want.translation.vector).norm();
        let dr = got.rotation.angle_to(&want.rotation);
        assert!(dp < 1e-12 && dr < 1e-12, "leg {leg}: {dp:e} m, {dr:e} rad");
    }
}

#[test]
fn the_scaled_cross_legged_walk_is_safe_and_on_plan_and_collides_without_avoidance() {
    let m = fixture();
    let on = common::walks::run_scaled(&m, "cross_legged", true);
    common::walks::assert_safe(&on, "leg7 cross_legged");
    common::walks::assert_on_plan(&on, "leg7 cross_legged");
    let off = common::walks::run_scaled(&m, "cross_legged", false);
    let worst = off
        .metrics
        .pairs
        .iter()
        .map(|p| p.min_distance_m)
        .fold(f64::INFINITY, f64::min);
    assert!(
        worst < 0.0,
        "without avoidance the legs stay {worst} m apart"
    );
}
