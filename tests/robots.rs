//! COMAN, TALOS and the Unitree G1, each from its URDF and one TOML
//! (`config/robots/coman.toml`, `config/robots/*.toml`, issue 13): Jacobians against finite
//! differences of the forward kinematics, soles at q = 0 against the URDF's joint
//! origins composed here by hand, and the scaled scenarios.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use sidestep::config::{default_config_path, load_controller_config};
use sidestep::control::ControllerModel;
use sidestep::gait::scaling::BodyDimensions;
use sidestep::gait::{load_scenario_named, scenarios_dir};
use sidestep::model::{forward_kinematics, JointVector, KinematicsWorkspace, MAX_JOINTS};
use sidestep::scenario::{body_dimensions, scenario_for_robot, ScenarioRun};

mod common;

fn config(robot: &str) -> std::path::PathBuf {
    match robot {
        "coman" => default_config_path(),
        other => std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("config/robots")
            .join(format!("{other}.toml")),
    }
}

fn model(robot: &str) -> ControllerModel {
    ControllerModel::from_config(&load_controller_config(&config(robot)).unwrap()).unwrap()
}

const ROBOTS: [&str; 3] = ["coman", "talos", "g1"];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn jacobians_equal_finite_differences_on_every_robot(
        robot in 0usize..3,
        u in proptest::collection::vec(0.0f64..1.0, MAX_JOINTS),
    ) {
        let m = model(ROBOTS[robot]);
        let (lo, hi) = (m.robot.lower_limits_rad(), m.robot.upper_limits_rad());
        let q = JointVector::from_fn(|i, _| lo[i] + u[i] * (hi[i] - lo[i]));
        let err = common::kinematics::sole_jacobian_fd_error(&m.robot, &q);
        prop_assert!(err <= 1e-6, "{}: |J - J_fd| = {err:e}", ROBOTS[robot]);
    }
}

fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    // URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll), composed here axis by axis.
    let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), rpy[2])
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), rpy[1])
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), rpy[0]);
    Isometry3::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), r)
}

/// The URDF joint origins base → sole (left leg; the right mirrors y), copied from
/// the URDF files by hand.
fn hand_chain(robot: &str, side: f64) -> Vec<Isometry3<f64>> {
    let o = |x: f64, y: f64, z: f64| origin([x, side * y, z], [0.0; 3]);
    match robot {
        // Waist → HipSag → HipLat → HipYaw → KneeSag → AnkLat → AnkSag → sole.
        "coman" => vec![
            o(0.0, 0.023, 0.0),
            o(0.0, 0.0496, 0.0),
            o(0.0, 0.0, -0.1024),
            o(0.0, 0.0, -0.1234),
            o(0.0, 0.0, -0.201),
            o(0.0, 0.0, 0.0),
            o(0.0, 0.0, -0.09),
        ],
        // base_link → leg_1 .. leg_6 → sole_fix.
        "talos" => vec![
            o(-0.02, 0.085, -0.27105),
            o(0.0, 0.0, 0.0),
            o(0.0, 0.0, 0.0),
            o(0.0, 0.0, -0.38),
            o(0.0, 0.0, -0.325),
            o(0.0, 0.0, 0.0),
            o(0.0, 0.0, -0.107),
        ],
        // pelvis → hip pitch, roll (pitched -0.1749), yaw, knee (pitched back), ankle
        // pitch, roll → the config's sole offset (no sole link in this URDF).
        "g1" => vec![
            o(0.0, 0.064452, -0.1027),
            origin([0.0, side * 0.052, -0.030465], [0.0, -0.1749, 0.0]),
            o(0.025001, 0.0, -0.12412),
            origin([-0.078273, side * 0.0021489, -0.17734], [0.0, 0.1749, 0.0]),
            o(0.0, -9.4445e-05, -0.30001),
            o(0.0, 0.0, -0.017558),
            o(0.0, 0.0, -0.035),
        ],
        _ => unreachable!(),
    }
}

#[test]
fn soles_at_zero_equal_the_urdf_composed_by_hand() {
    for robot in ROBOTS {
        let m = model(robot);
        let mut ws = KinematicsWorkspace::new(&m.robot);
        forward_kinematics(&m.robot, &mut ws, &JointVector::zeros());
        for (leg, side) in [(0, 1.0), (1, -1.0)] {
            let want = hand_chain(robot, side)
                .iter()
                .fold(Isometry3::identity(), |acc, t| acc * t);
            let got = ws.pelvis_T_sole(leg);
            let dp = (got.translation.vector - want.translation.vector).norm();
            let dr = got.rotation.angle_to(&want.rotation);
            assert!(
                dp < 1e-12 && dr < 1e-12,
                "{robot} leg {leg}: {dp:e} m, {dr:e} rad"
            );
        }
    }
}

fn run(robot: &str, name: &str, avoidance: bool) -> ScenarioRun {
    common::walks::run_scaled(&model(robot), name, avoidance)
}

/// Every self pair and obstacle distance of `robot`'s `name` run with avoidance stays
/// at d_s − 1 mm or more; the run, for further checks.
fn assert_safe(robot: &str, name: &str) -> ScenarioRun {
    let r = run(robot, name, true);
    common::walks::assert_safe(&r, &format!("{robot} {name}"));
    r
}

fn assert_safe_and_on_plan(robot: &str, name: &str) {
    let r = assert_safe(robot, name);
    common::walks::assert_on_plan(&r, &format!("{robot} {name}"));
}

#[test]
fn talos_walks_the_four_scaled_experiments_safely_and_on_plan() {
    for name in [
        "cross_legged",
        "obstacle_avoidance",
        "overstepping",
        "landing_modification",
    ] {
        assert_safe_and_on_plan("talos", name);
    }
}

#[test]
fn g1_walks_the_four_scaled_experiments_safely_and_on_plan() {
    for name in [
        "cross_legged",
        "obstacle_avoidance",
        "overstepping",
        "landing_modification",
    ] {
        assert_safe_and_on_plan("g1", name);
    }
}

/// The swing heights follow each robot's level-sole lift: COMAN's and TALOS's lift at
/// least as much as their leg ratio says (heights × s), G1's less (the bar and clearance
/// × its lift ratio, the tall box × s).
#[test]
fn swing_heights_follow_the_level_sole_lift() {
    let coman = BodyDimensions::COMAN;
    let spec = load_scenario_named(&scenarios_dir(), "overstepping").unwrap();
    for robot in ["coman", "talos", "g1"] {
        let dims = body_dimensions(&model(robot)).unwrap();
        let s = dims.leg_length_m / coman.leg_length_m;
        let lift = dims.level_lift_m / coman.level_lift_m;
        let scaled = scenario_for_robot(&spec, &model(robot)).unwrap();
        let want = s.min(lift);
        assert!(
            (scaled.feet.clearance_m - 0.1 * want).abs() < 1e-12,
            "{robot}"
        );
        assert!(
            (scaled.obstacles[0].size_m[2] - 0.1 * want).abs() < 1e-12,
            "{robot}"
        );
        match robot {
            "g1" => assert!(lift < 0.7 * s, "g1: lift {lift}, s {s}"),
            _ => assert!(lift > s, "{robot}: lift {lift}, s {s}"),
        }
    }
    let spec = load_scenario_named(&scenarios_dir(), "obstacle_avoidance").unwrap();
    let g1 = model("g1");
    let s = body_dimensions(&g1).unwrap().leg_length_m / coman.leg_length_m;
    let scaled = scenario_for_robot(&spec, &g1).unwrap();
    assert!((scaled.obstacles[0].size_m[2] - spec.obstacles[0].size_m[2] * s).abs() < 1e-12);
}

#[test]
fn without_avoidance_the_scaled_cross_legged_walk_collides() {
    for robot in ["talos", "g1"] {
        let r = run(robot, "cross_legged", false);
        assert!(
            r.metrics.min_distance_m < 0.0,
            "{robot}: min distance {} m",
            r.metrics.min_distance_m
        );
    }
}
