//! The MuJoCo HAL's model, without IPC (`python -m sidestep_hal.physics.selftest`,
//! from the package installed in the tests' venv with its `[mujoco]` extra): what
//! was built from `config/coman.urdf` and `config/robots/coman.toml`, the foot volume as
//! MuJoCo primitives is exactly the config's swept-sphere box, a robot standing in
//! the harness loads its feet with its weight, the servos hold the stance without
//! a steady error (also when each target is the measured angle, as the
//! controller integrates), the harness rope is slack above the plan, and crossed
//! legs make both judge sets report contacts (the judge can fail).

mod common;

use std::path::Path;

use common::python::{python_env, run_json, Extras};
use serde_json::Value;

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn the_mujoco_model_is_built_from_the_config_and_judges_contacts() {
    let env = python_env(Extras::Mujoco);
    let scratch =
        std::env::temp_dir().join(format!("sidestep-mujoco-model-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let config = repo().join("config/robots/coman.toml");
    let v = run_json(
        &env,
        &scratch,
        &[
            "-m".as_ref(),
            "sidestep_hal.physics.selftest".as_ref(),
            "--config".as_ref(),
            config.as_os_str(),
        ],
    );
    let model = &v["model"];
    // DESIGN.md: 32.05 kg; a free joint (7) plus the 12 leg joints (waist, arms locked).
    assert!(
        (f(&model["total_mass_kg"]) - 32.054).abs() < 0.01,
        "{model}"
    );
    assert_eq!(model["nq"], 19, "{model}");
    assert_eq!(model["nv"], 18, "{model}");
    assert_eq!(f(&model["timestep_s"]), 0.001);
    // Per leg: thigh, calf, ankle capsules and the foot as 1 box + 4 edge capsules;
    // the mesh set: the 4 leg meshes of each leg plus the same foot.
    assert_eq!(model["judge_geoms"]["capsule"], 16, "{model}");
    assert_eq!(model["judge_geoms"]["mesh"], 18, "{model}");
    let meshes: Vec<&str> = model["mesh_geoms"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|g| g.as_str())
        .filter(|g| g.ends_with(":mesh0"))
        .collect();
    assert_eq!(meshes.len(), 8, "{meshes:?}");
    for rb in v["round_box"].as_array().unwrap() {
        assert_eq!(rb["disagreements"], 0, "{rb}");
        assert_eq!(rb["samples"], 20000);
    }
    let st = &v["standing"];
    let fz: f64 = st["sole_force_z_n"].as_array().unwrap().iter().map(f).sum();
    let carried = fz + f(&st["harness_force_z_n"]);
    let weight = f(&st["weight_n"]);
    assert!(
        (carried - weight).abs() < 0.02 * weight,
        "feet {fz} N + harness: {carried} N vs weight {weight} N"
    );
    // The harness carries little: the feet take the weight.
    assert!(fz > 0.9 * weight, "{st}");
    let acc = st["accelerometer_m_s2"].as_array().unwrap();
    assert!((f(&acc[2]) - 9.81).abs() < 0.05, "{st}");
    assert_eq!(st["foot_contact"], serde_json::json!([true, true]), "{st}");
    assert_eq!(st["judge_contacts"], 0, "{st}");
    assert!(f(&st["judge_min_capsule_leg_leg_m"]) > 0.02, "{st}");
    // The servos' integral takes the load: no steady error at the stance (a
    // P+D servo: 3.0 mrad), and targets integrated from the measured angles, as
    // the controller's, hold the stance (a P+D servo: the knee creeps 33 mrad
    // in 0.5 s, losing its steady error every tick).
    assert!(f(&st["joint_error_rad"]) < 1e-4, "{st}");
    let held = &v["held_from_measured"];
    assert!(f(&held["max_drift_rad"]) < 1e-3, "{held}");
    // The harness's rope is slack above the plan and pulls up below it.
    let rope = &v["rope"];
    assert_eq!(f(&rope["above_n"]), 0.0, "{rope}");
    assert_eq!(f(&rope["above_rising_n"]), 0.0, "{rope}");
    assert!(f(&rope["below_n"]) > 0.0, "{rope}");
    for set in ["capsule", "mesh"] {
        let c = v["crossed"]["contacts"][set]
            .as_array()
            .unwrap_or_else(|| panic!("no {set} contact with crossed legs: {}", v["crossed"]));
        assert!(!c.is_empty(), "{set}");
        assert!(c.iter().all(|x| f(&x[2]) <= 0.0));
    }
    std::fs::remove_dir_all(scratch).ok();
}
