//! The shipped config loads; broken configs are refused with every problem, each
//! naming the file, the key and the reason.

use std::path::{Path, PathBuf};

use sidestep::config::{default_config_path, load_controller_config, ConfigError};

/// Writes `text` as a config next to a copy of the URDF in a fresh temp dir.
fn write_config(tag: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sidestep-config-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/coman.urdf");
    std::fs::copy(urdf, dir.join("coman.urdf")).unwrap();
    // As shipped: the config in robots/, the URDF one level up.
    std::fs::create_dir_all(dir.join("robots")).unwrap();
    let path = dir.join("robots/coman.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// True when `err` has a problem at exactly `key` whose reason contains `word`.
fn has_problem(err: &ConfigError, key: &str, word: &str) -> bool {
    err.problems
        .iter()
        .any(|p| p.key == key && p.reason.contains(word))
}

fn shipped() -> String {
    std::fs::read_to_string(default_config_path()).unwrap()
}

#[test]
fn shipped_config_loads() {
    let loaded = load_controller_config(&default_config_path()).unwrap();
    assert_eq!(loaded.config.segments.len(), 8);
    assert_eq!(loaded.config.collision.pairs.len(), 7);
}

#[test]
fn every_semantic_problem_is_reported_at_once() {
    let text = shipped()
        .replace("d_s_m = 0.010", "d_s_m = 0.060")
        .replace("a_previous = 0.3", "a_previous = 0.4")
        .replace("radius_m = 0.045", "radius_m = -0.045")
        .replace("\"LKneeSag\"", "\"LKneeSagg\"");
    let path = write_config("semantic", &text);
    let err = load_controller_config(&path).unwrap_err();
    let shown = err.to_string();
    assert_eq!(err.file, path);
    let keys: Vec<&str> = err.problems.iter().map(|p| p.key.as_str()).collect();
    // The unknown joint stops the model, so segment checks can't run; the rest all show.
    assert!(keys.contains(&"robot.legs[0].joints[3]"), "{shown}");
    assert!(keys.contains(&"velocity_damper.d_s_m"), "{shown}");
    assert!(keys.contains(&"joint_tasks"), "{shown}");
    assert!(shown.contains("LKneeSagg"), "{shown}");
    assert!(shown.contains(&path.display().to_string()), "{shown}");
}

#[test]
fn segment_problems_are_reported_with_their_index() {
    let text = shipped()
        .replace("radius_m = 0.045", "radius_m = -0.045")
        .replace("link = \"LLowLeg\"", "link = \"RLowLeg\"")
        .replace("kind = \"round_box\"", "kind = \"sphere\"");
    let path = write_config("segments", &text);
    let err = load_controller_config(&path).unwrap_err();
    let shown = err.to_string();
    let has = |key: &str, word: &str| has_problem(&err, key, word);
    assert!(has("segments[0].radius_m", "radius"), "{shown}");
    assert!(has("segments[4].radius_m", "radius"), "{shown}");
    assert!(has("segments[1].link", "not on the left leg"), "{shown}");
    assert!(has("segments[3].kind", "sphere"), "{shown}");
}

#[test]
fn every_unknown_key_is_reported() {
    let text = shipped()
        .replace("xi_m_s = 1.0", "xi_m_s = 1.0\nzeta = 2")
        .replace("w_cart = 1.0", "w_kart = 1.0");
    let path = write_config("unknown", &text);
    let err = load_controller_config(&path).unwrap_err();
    // Compared as a set; the renamed `w_cart` is also reported missing.
    let mut keys: Vec<&str> = err
        .problems
        .iter()
        .filter(|p| p.reason.starts_with("unknown key"))
        .map(|p| p.key.as_str())
        .collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        vec!["cartesian.w_kart", "velocity_damper.zeta"],
        "{err}"
    );
    let typo = err.problems.iter().find(|p| p.key == "cartesian.w_kart");
    assert!(typo.is_some_and(|p| p.reason.contains("w_cart")), "{err}");
}

#[test]
fn one_file_with_problems_of_every_kind_reports_all_of_them() {
    // Two unknown keys (one a typo, so its right key is missing too), a wrong
    // type, a removed key and a negative count: all six come in one refusal (the
    // semantic checks wait for a file whose values all have their types).
    let text = shipped()
        .replace("w_cart = 1.0", "w_kart = 1.0")
        .replace("xi_m_s = 1.0", "xi_m_s = 1.0\nzeta = 2")
        .replace("period_s = 0.005", "period_s = \"fast\"")
        .replace("max_iter = 50\n", "")
        .replace("max_obstacles = 8", "max_obstacles = -8");
    let path = write_config("several", &text);
    let err = load_controller_config(&path).unwrap_err();
    let shown = err.to_string();
    let has = |key: &str, word: &str| has_problem(&err, key, word);
    assert!(has("cartesian.w_kart", "did you mean `w_cart`"), "{shown}");
    assert!(
        has("cartesian.w_cart", "required key is missing"),
        "{shown}"
    );
    assert!(has("velocity_damper.zeta", "unknown key"), "{shown}");
    assert!(has("robot.period_s", "invalid type"), "{shown}");
    assert!(has("solver.max_iter", "required key is missing"), "{shown}");
    assert!(has("collision.max_obstacles", "invalid value"), "{shown}");
    assert_eq!(err.problems.len(), 6, "{shown}");
    // Every problem is one line `file: key: reason`.
    let file = path.display().to_string();
    for p in &err.problems {
        let line = format!("{file}: {}: {}", p.key, p.reason);
        assert!(shown.contains(&line), "{line} in\n{shown}");
    }
}

#[test]
fn a_missing_key_and_a_wrong_type_name_their_key() {
    let path = write_config("missing", &shipped().replace("max_iter = 50\n", ""));
    let err = load_controller_config(&path).unwrap_err();
    assert!(err.to_string().contains("max_iter"), "{err}");
    let path = write_config(
        "type",
        &shipped().replace("period_s = 0.005", "period_s = \"fast\""),
    );
    let err = load_controller_config(&path).unwrap_err();
    assert!(err.problems[0].key.contains("period_s"), "{err}");
}

#[test]
fn a_missing_urdf_is_named() {
    let path = write_config(
        "urdf",
        &shipped().replace("urdf = \"../coman.urdf\"", "urdf = \"nope.urdf\""),
    );
    let err = load_controller_config(&path).unwrap_err();
    assert_eq!(err.problems[0].key, "robot.urdf", "{err}");
}

/// The cross-legged scenario with `table` appended (a `[stabiliser]` table).
fn scenario_with(table: &str) -> Result<sidestep::gait::ScenarioSpec, ConfigError> {
    let dir = sidestep::gait::scenarios_dir();
    let text = std::fs::read_to_string(dir.join("cross_legged.toml")).unwrap() + table;
    sidestep::gait::ScenarioSpec::from_toml_str(&text, Path::new("stab.toml"))
}

#[test]
fn the_stabiliser_table_is_optional_and_its_keys_default() {
    let plain = scenario_with("").unwrap();
    assert_eq!(plain.stabiliser, sidestep::gait::StabiliserSpec::default());
    assert!(plain.stabiliser.enabled);
    let tuned = scenario_with("\n[stabiliser]\nenabled = false\nstiffness_n_m = 2000.0\n").unwrap();
    assert!(!tuned.stabiliser.enabled);
    assert_eq!(tuned.stabiliser.stiffness_n_m, 2000.0);
    assert_eq!(
        tuned.stabiliser.damping_n_s_m,
        sidestep::gait::StabiliserSpec::default().damping_n_s_m
    );
}

#[test]
fn bad_stabiliser_values_are_each_reported_with_their_key() {
    let err = scenario_with(
        "\n[stabiliser]\nmass_kg = -1.0\nvirtual_mass_kg = 0.0\ndamping_n_s_m = nan\n\
         stiffness_n_m = -5.0\nmax_offset_m = 0.0\nmax_velocity_m_s = inf\n\
         vertical_stiffness_n_m = 1e6\nvertical_damping_n_s_m = 9000.0\n\
         min_total_force_fraction = 1.5\ncontact_on_n = 20.0\ncontact_off_n = 30.0\n",
    )
    .unwrap_err();
    let shown = err.to_string();
    for (key, word) in [
        ("stabiliser.mass_kg", "(0, "),
        ("stabiliser.virtual_mass_kg", "(0, "),
        ("stabiliser.damping_n_s_m", "finite"),
        ("stabiliser.stiffness_n_m", "outside"),
        ("stabiliser.max_offset_m", "(0, "),
        ("stabiliser.max_velocity_m_s", "finite"),
        ("stabiliser.vertical_stiffness_n_m", "too stiff"),
        ("stabiliser.vertical_damping_n_s_m", "too much damping"),
        ("stabiliser.min_total_force_fraction", "(0, 1]"),
        ("stabiliser.contact_off_n", "hysteresis"),
    ] {
        assert!(has_problem(&err, key, word), "{key}: {shown}");
    }
    assert_eq!(err.file, Path::new("stab.toml"));
    // Unknown keys and wrong types go through the one loader.
    let err = scenario_with("\n[stabiliser]\nstifness_n_m = 1.0\nenabled = \"yes\"\n").unwrap_err();
    assert!(
        has_problem(
            &err,
            "stabiliser.stifness_n_m",
            "did you mean `stiffness_n_m`"
        ),
        "{err}"
    );
    assert!(
        has_problem(&err, "stabiliser.enabled", "invalid type"),
        "{err}"
    );
}
