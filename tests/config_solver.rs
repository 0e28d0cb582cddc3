//! The `[solver]` keys of issue 12: `backend` selects the solver of the hard QP,
//! and a bad value is refused at start-up with its key and the choices.

use std::path::{Path, PathBuf};

use sidestep::config::{default_config_path, load_controller_config};
use sidestep::control::ControllerModel;
use sidestep::qp::SolverBackend;

fn write_config(tag: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "sidestep-config-solver-{tag}-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/coman.urdf");
    std::fs::copy(urdf, dir.join("coman.urdf")).unwrap();
    // As shipped: the config in robots/, the URDF one level up.
    std::fs::create_dir_all(dir.join("robots")).unwrap();
    let path = dir.join("robots/coman.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn shipped() -> String {
    std::fs::read_to_string(default_config_path()).unwrap()
}

#[test]
fn the_shipped_backend_is_the_active_set_solver() {
    let loaded = load_controller_config(&default_config_path()).unwrap();
    let model = ControllerModel::from_config(&loaded).unwrap();
    assert_eq!(model.solver.backend, SolverBackend::ActiveSet);
    assert_eq!(model.solver.active_set_max_iter, 200);
}

#[test]
fn clarabel_can_be_chosen() {
    let text = shipped().replace("backend = \"active_set\"", "backend = \"clarabel\"");
    let loaded = load_controller_config(&write_config("clarabel", &text)).unwrap();
    let model = ControllerModel::from_config(&loaded).unwrap();
    assert_eq!(model.solver.backend, SolverBackend::Clarabel);
}

#[test]
fn bad_solver_keys_are_refused_with_their_names() {
    let text = shipped()
        .replace("backend = \"active_set\"", "backend = \"daqp\"")
        .replace("active_set_max_iter = 200", "active_set_max_iter = 0")
        .replace("relaxed_weight_l1 = 1e4", "relaxed_weight_l1 = -1.0");
    let err = load_controller_config(&write_config("bad", &text)).unwrap_err();
    let shown = err.to_string();
    for key in [
        "solver.backend",
        "solver.active_set_max_iter",
        "solver.relaxed_weight_l1",
    ] {
        assert!(shown.contains(key), "{key} missing from:\n{shown}");
    }
    assert!(
        shown.contains("daqp") && shown.contains("active_set"),
        "{shown}"
    );
}
