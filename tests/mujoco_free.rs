//! COMAN walking free in MuJoCo (no harness): the whole cross-legged plan in
//! lockstep through the real processes (`demo::mujoco_graph`: the Python HAL,
//! `gait --lockstep`, `control --trigger sensor`), and the HAL's fall detector
//! firing on a robot pushed over and its ZMP on wrenches with a known answer
//! (`python -m sidestep_hal.physics.falltest`, no IPC).

mod common;

use std::path::Path;

use common::mujoco::{contact_ticks, count, number, run_free};
use common::python::{python_env, run_json, Extras};
use serde_json::Value;

/// Every landing of the free walk within this of its plan. Measured with the
/// stabiliser on: 2.5 to 6.3 mm (cross-legged, lockstep, free; off: 2.9 to
/// 30.9 mm, growing with the heading drift). 15 mm is more than twice the worst
/// and half of what the robot lands without the stabiliser, so the test also
/// fails if the stabiliser stops acting.
const LANDING_TOLERANCE_M: f64 = 0.015;

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn cross_legged_walks_free_in_mujoco_without_falling_or_touching() {
    // Process tests run one at a time (the README's contract).
    let _serial = common::procs::serial();
    let spec =
        sidestep::gait::load_scenario_named(&sidestep::gait::scenarios_dir(), "cross_legged")
            .unwrap();
    let seconds = sidestep::demo::mujoco_graph::default_seconds(&spec).unwrap();
    let r = run_free("free", "cross_legged", seconds);
    let h = &r.hal;
    eprintln!(
        "{}\nwall {:.1} s",
        sidestep::demo::walk_report::walk_report(h),
        r.wall_s
    );
    assert_eq!(h["harness"], Value::Bool(false), "{}", h["harness"]);
    // The fall detector ran and saw no fall: the whole plan was simulated.
    let detector = &h["fall_detector"];
    assert_eq!(detector["enabled"], Value::Bool(true), "{detector}");
    assert!(number(detector, "min_pelvis_z_m") > 0.0, "{detector}");
    assert!(number(detector, "max_tilt_deg") > 0.0, "{detector}");
    assert!(h["fall"].is_null(), "fell: {}", h["fall"]);
    let ticks = (seconds / 0.005).round() as u64;
    assert_eq!(count(h, "ticks"), ticks, "{}", h["ticks"]);
    // MuJoCo's judge: no leg-leg contact, neither between the controller's
    // volumes nor between the URDF's leg meshes.
    for key in [
        "capsule:leg_leg",
        "mesh:leg_leg",
        "capsule:leg_obstacle",
        "mesh:leg_obstacle",
    ] {
        assert_eq!(contact_ticks(h, key), 0, "{key}: {}", h["contacts"]);
    }
    // Every planned step landed, each within the tolerance of its plan.
    let plan_steps = spec.footsteps.steps.len() + usize::from(spec.footsteps.closing_step);
    let landings = h["landings"].as_array().unwrap();
    assert_eq!(landings.len(), plan_steps, "{landings:?}");
    for l in landings {
        assert!(number(l, "error_m") <= LANDING_TOLERANCE_M, "{l}");
    }
    // The per-step metrics: one per step, each touchdown measured, the landing
    // impact a real force, the heading and tilt measured.
    let steps = h["steps"].as_array().unwrap();
    assert_eq!(steps.len(), plan_steps, "{steps:?}");
    for s in steps {
        assert!(s["touchdown_measured_s"].is_f64(), "{s}");
        assert!(number(s, "peak_vertical_force_n") > 50.0, "{s}");
        assert!(s["heading_drift_at_landing_rad"].is_f64(), "{s}");
        assert!(number(s, "max_tilt_deg") < 10.0, "{s}");
    }
    // The robot always stands on a foot: a ZMP every tick, never far outside
    // its support polygon (a tipping foot puts it on the polygon's edge).
    let walk = &h["walk"];
    assert_eq!(count(walk, "zmp_valid_ticks"), ticks, "{walk}");
    assert!(number(walk, "min_zmp_margin_m") > -0.010, "{walk}");
    let steps_csv = std::fs::read_to_string(r.out.join("hal_steps.csv")).unwrap();
    assert_eq!(steps_csv.lines().count(), plan_steps + 1, "{steps_csv}");
    let log = std::fs::read_to_string(r.out.join("hal_log.csv")).unwrap();
    let header = log.lines().next().unwrap();
    for col in ["measured_zmp_x_m", "measured_zmp_y_m", "zmp_margin_m"] {
        assert!(header.split(',').any(|c| c == col), "{col}");
    }
    // The gait's stabiliser measured the ZMP on (nearly) every step and moved
    // the CoM: its log (`gait --log`, written by every MuJoCo run).
    let gait_log = std::fs::read_to_string(r.out.join("gait_log.csv")).unwrap();
    let mut lines = gait_log.lines();
    let columns: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| columns.iter().position(|c| *c == name).unwrap();
    let (valid, offset_x) = (col("zmp_valid"), col("com_offset_x_m"));
    let (mut rows, mut measured, mut largest_offset_m) = (0u64, 0u64, 0.0f64);
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        rows += 1;
        measured += u64::from(cells[valid] == "1" || cells[valid] == "true");
        largest_offset_m = largest_offset_m.max(cells[offset_x].parse::<f64>().unwrap().abs());
    }
    // One row per generator step: the plan's ticks (the linger after it is not logged).
    let plan_s = sidestep::gait::GaitGenerator::new(&spec)
        .unwrap()
        .duration_s();
    let plan_ticks = (plan_s / 0.005).round() as u64;
    assert!(
        rows + 1 >= plan_ticks,
        "{rows} gait rows for {plan_ticks} plan ticks"
    );
    assert!(
        measured * 100 >= rows * 95,
        "{measured} of {rows} steps measured"
    );
    assert!(
        largest_offset_m > 1e-3,
        "largest CoM offset {largest_offset_m} m"
    );
    let final_drift = number(walk, "final_heading_drift_rad").to_degrees();
    assert!(
        final_drift.abs() < 2.0,
        "final heading drift {final_drift} deg"
    );
    std::fs::remove_dir_all(&r.out).ok();
}

/// `v` as an (x, y) pair.
fn xy(v: &Value) -> [f64; 2] {
    [0, 1].map(|i| {
        v[i].as_f64()
            .unwrap_or_else(|| panic!("not an (x, y) pair: {v}"))
    })
}

#[test]
fn the_fall_detector_reports_a_robot_pushed_over() {
    let env = python_env(Extras::Mujoco);
    let scratch = common::mujoco::out_dir("falltest");
    let config = repo().join("config/robots/coman.toml");
    let v = run_json(
        &env,
        &scratch,
        &[
            "-m".as_ref(),
            "sidestep_hal.physics.falltest".as_ref(),
            "--config".as_ref(),
            config.as_os_str(),
            "--out".as_ref(),
            scratch.as_os_str(),
        ],
    );
    eprintln!("{v}");
    // Standing free, the detector stays quiet.
    assert!(v["standing"]["fall"].is_null(), "{v}");
    // Pushed over, it reports the fall with its time, tick and reason.
    let fall = &v["pushed"]["fall"];
    assert!(fall.is_object(), "no fall reported: {v}");
    assert!(number(fall, "time_s") > 0.0, "{fall}");
    assert!(count(fall, "tick") > 0, "{fall}");
    assert!(
        number(fall, "tilt_deg") > 30.0 || number(fall, "pelvis_z_m") < 0.30,
        "{fall}"
    );
    assert!(fall["reason"].as_str().is_some_and(|s| !s.is_empty()));
    // And the HAL's log writes it into hal_summary.json.
    assert_eq!(&v["summary_fall"], fall, "{v}");
    assert_eq!(v["summary_fall_detector"]["enabled"], Value::Bool(true));
    // The measured ZMP: exact on a flat foot, two feet, a foot tilted on its
    // toe edge (a yaw-only projection would be 1.2 mm off there), a pulling
    // foot left out, none in the air; the margin + inside, - outside.
    let zmp = &v["zmp"];
    for case in ["flat", "two_feet", "tilted_on_toe", "pulling_foot_left_out"] {
        let (got, want) = (xy(&zmp[case]["zmp"]), xy(&zmp[case]["expected"]));
        assert!(
            (got[0] - want[0]).abs() < 1e-9 && (got[1] - want[1]).abs() < 1e-9,
            "{case}: {got:?} vs {want:?}"
        );
    }
    assert_eq!(zmp["airborne_is_nan"], Value::Bool(true), "{zmp}");
    assert!(
        (number(zmp, "margin_centre_m") - 0.045).abs() < 1e-12,
        "{zmp}"
    );
    assert!(
        (number(zmp, "margin_beyond_toe_m") + 0.010).abs() < 1e-12,
        "{zmp}"
    );
    std::fs::remove_dir_all(scratch).ok();
}
