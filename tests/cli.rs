//! The command line: check-config, kinematics and scenario refuse bad input with
//! file, key and reason, and print what they promise.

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
