//! The command line: check-config, kinematics and scenario refuse bad input with
//! file, key and reason, and print what they promise.

mod common;

use std::process::Command;

const EXE: &str = env!("CARGO_BIN_EXE_sidestep");

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(EXE).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn check_config_prints_the_model_or_every_problem() {
    let (code, out, _) = run(&["check-config"]);
    assert_eq!(code, 0);
    for word in ["LKneeSag", "left_foot-right_foot", "QP rows: 31"] {
        assert!(out.contains(word), "missing {word}:\n{out}");
    }
    // The volumes are a table in mm, not Rust Debug dumps.
    assert!(!out.contains("CollisionVolume {"), "{out}");
    let row = |segment: &str| -> Vec<String> {
        out.lines()
            .find(|l| l.trim_start().starts_with(&format!("{segment} ")))
            .unwrap_or_else(|| panic!("no row for {segment}:\n{out}"))
            .split_whitespace()
            .map(str::to_string)
            .collect()
    };
    let header = row("segment");
    assert_eq!(&header[..4], ["segment", "link", "shape", "size"], "{out}");
    // The shipped thigh: a capsule 102.4 mm above to 123.4 mm below the knee
    // link's origin, 45 mm radius (the config's a_m, b_m, radius_m).
    let thigh = row("left_thigh").join(" ");
    assert!(
        thigh.starts_with("left_thigh LThighLowLeg capsule length 225.8, 315.8 45.0"),
        "{thigh}"
    );
    assert!(
        thigh.ends_with("a (0.0, 0.0, 102.4) to b (0.0, 0.0, -123.4)"),
        "{thigh}"
    );
    // The foot: a 100 × 50 × 0 mm core rounded by 20 mm (140 × 90 × 40 outside).
    let foot = row("right_foot").join(" ");
    assert!(
        foot.starts_with("right_foot RFoot round box 100×50×0, 140×90×40 20.0"),
        "{foot}"
    );
    assert!(foot.ends_with("centre (10.0, 0.0, -70.0)"), "{foot}");
    assert!(out.contains("d_s 10 mm, d_i 50 mm"), "{out}");
    let dir = std::env::temp_dir().join(format!("sidestep-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(sidestep::config::default_config_path()).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        text.replace("d_i_m = 0.050", "d_i_m = 0.005")
            .replace("xi_m_s = 1.0", "xi_m_s = 1.0\nxii = 3"),
    )
    .unwrap();
    let (code, _, err) = run(&["check-config", bad.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("velocity_damper.xii: unknown key"), "{err}");
    assert!(err.contains(bad.to_str().unwrap()), "{err}");
}

#[test]
fn kinematics_json_gives_the_urdf_soles_at_zero() {
    let q = ["0"; 12].join(",");
    let (code, out, err) = run(&["kinematics", "--q", &q, "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for (leg, y) in [(0, 0.0726), (1, -0.0726)] {
        let p = &v["soles"][leg]["position_m"];
        assert!((p[1].as_f64().unwrap() - y).abs() < 1e-9, "{p}");
        assert!((p[2].as_f64().unwrap() + 0.5168).abs() < 1e-9, "{p}");
        assert_eq!(v["soles"][leg]["jacobian"].as_array().unwrap().len(), 6);
    }
    let (code, _, err) = run(&["kinematics", "--q", "0,0,0"]);
    assert_eq!(code, 2);
    assert!(err.contains("12 joint angles"), "{err}");
}

#[test]
fn a_bad_scenario_file_is_refused_with_key_and_reason() {
    let dir = std::env::temp_dir().join(format!("sidestep-cli-scn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text =
        std::fs::read_to_string(sidestep::gait::scenarios_dir().join("cross_legged.toml")).unwrap();
    let bad = dir.join("cross_legged.toml");
    std::fs::write(
        &bad,
        text.replace("clearance_m = 0.05", "clearance_m = -0.05"),
    )
    .unwrap();
    let (code, _, err) = run(&[
        "scenario",
        bad.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--no-figures",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("feet.clearance_m"), "{err}");
}

/// An output path is checked before the service starts, not found broken at exit.
#[test]
fn a_summary_path_in_a_missing_directory_is_refused_at_start() {
    // Process tests run one at a time (the README's contract).
    let _serial = common::procs::serial();
    let missing = std::env::temp_dir()
        .join(format!("sidestep-nodir-{}", std::process::id()))
        .join("s.json");
    let p = format!("sidestep_test_cli_summary_{}", std::process::id());
    for cmd in ["control", "fake-hw"] {
        // Without --ticks/--samples these would run until stopped: they must end at once.
        let (code, _, err) = run(&[cmd, "--prefix", &p, "--summary", missing.to_str().unwrap()]);
        assert_ne!(code, 0, "{cmd}: {err}");
        assert!(err.contains("does not exist"), "{cmd}: {err}");
        assert!(
            !err.contains("prefix sidestep_test"),
            "{cmd} started before refusing: {err}"
        );
    }
    let (code, _, err) = run(&["soak", "--ticks", "10", "--out", "/proc/sidestep-no"]);
    assert_ne!(code, 0, "{err}");
}

/// `--period-ms` sets both the timer and the tick's integration step.
#[test]
fn the_period_option_sets_the_integration_step_too() {
    // Process tests run one at a time (the README's contract).
    let _serial = common::procs::serial();
    use sidestep::config::{default_config_path, load_controller_config};
    use sidestep::service::control::{ControlOptions, ControlService};
    let loaded = load_controller_config(&default_config_path()).unwrap();
    for period_ns in [1_000_000u64, 5_000_000, 2_500_000] {
        let options = ControlOptions {
            prefix: format!(
                "sidestep_test_cli_period_{}_{period_ns}",
                std::process::id()
            ),
            max_ticks: Some(1),
            period_ns,
            connect_timeout_s: 0.0,
            trigger: Default::default(),
            rt: sidestep::rt::RtConfig::from_service_keys(-1, 0, false),
            rehearse_lead_ns: 0,
        };
        let service = ControlService::new(&loaded, &options).unwrap();
        assert_eq!(service.model().period_s, period_ns as f64 * 1e-9);
    }
}

#[test]
fn the_free_and_mujoco_batch_options_are_refused_where_they_mean_nothing() {
    // --free is the MuJoCo HAL's (fake-hw has no harness to take off).
    let (code, _, err) = run(&["demo", "--free"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--free"), "{err}");
    // --no-stabiliser only means something free (in the harness it is off).
    let (code, _, err) = run(&["demo", "--hal", "mujoco", "--no-stabiliser"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--no-stabiliser"), "{err}");
    let (code, _, err) = run(&[
        "scenario",
        "cross_legged",
        "--hal",
        "mujoco",
        "--no-stabiliser",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--free"), "{err}");
    // The kinematic scenario runs have no MuJoCo options ...
    let (code, _, err) = run(&["scenario", "cross_legged", "--free", "--no-figures"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--hal mujoco"), "{err}");
    // ... and the MuJoCo batch none of the kinematic plant's, nor a name it
    // does not know (refused before any process starts).
    let (code, _, err) = run(&[
        "scenario",
        "cross_legged",
        "--hal",
        "mujoco",
        "--lag-ms",
        "5",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--lag-ms"), "{err}");
    let (code, _, err) = run(&["scenario", "no_such_scenario", "--hal", "mujoco"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("known scenarios"), "{err}");
}

#[test]
fn gait_refuses_a_bad_stabiliser_switch_and_an_unwritable_log_at_start() {
    let p = format!("sidestep_test_cli_gait_{}", std::process::id());
    let (code, _, err) = run(&[
        "gait",
        "--scenario",
        "cross_legged",
        "--prefix",
        &p,
        "--stabiliser",
        "maybe",
    ]);
    assert_ne!(code, 0, "{err}");
    assert!(err.contains("--stabiliser") && err.contains("on"), "{err}");
    let missing = std::env::temp_dir()
        .join(format!("sidestep-nodir-gait-{}", std::process::id()))
        .join("gait_log.csv");
    // Without the check this would run the whole plan: it must end at once.
    let (code, _, err) = run(&[
        "gait",
        "--scenario",
        "cross_legged",
        "--prefix",
        &p,
        "--stabiliser",
        "off",
        "--log",
        missing.to_str().unwrap(),
    ]);
    assert_ne!(code, 0, "{err}");
    assert!(err.contains("does not exist"), "{err}");
}

/// TALOS and G1 from their TOMLs: check-config prints each leg's chain (URDF axes) and
/// sole (a URDF link, or G1's ankle-roll link plus its offset); kinematics reads them.
#[test]
fn check_config_prints_each_legs_chain_and_sole_for_every_robot() {
    let root = env!("CARGO_MANIFEST_DIR");
    let talos = format!("{root}/config/robots/talos.toml");
    let (code, out, err) = run(&["check-config", &talos]);
    assert_eq!(code, 0, "{err}");
    for line in [
        "left leg chain: base_link",
        "-> leg_left_1_joint (axis +0.000 +0.000 +1.000)",
        "-> leg_right_6_joint (axis +1.000 +0.000 +0.000)",
        "-> sole: URDF link left_sole_link",
        "sole at the stance: [-0.0088 -0.0850 -1.0193] m in base_link",
    ] {
        assert!(out.contains(line), "missing {line}:\n{out}");
    }
    let g1 = format!("{root}/config/robots/g1.toml");
    let (code, out, err) = run(&["check-config", &g1]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains(
            "-> sole: URDF link right_ankle_roll_link + offset xyz [0.0000 0.0000 -0.0350] m"
        ),
        "{out}"
    );
    let zeros = "0,0,0,0,0,0,0,0,0,0,0,0";
    let (code, out, err) = run(&["kinematics", "--config", &g1, "--q", zeros, "--json"]);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["frame"], "pelvis");
    let z = doc["soles"][0]["position_m"][2].as_f64().unwrap();
    assert!((z + 0.79186).abs() < 1e-4, "{z}");
}
