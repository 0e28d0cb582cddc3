//! The tests' Python environment: the library's `service::python_env` (one venv
//! under the cargo target dir, `<target>/py-venv`, with `bindings/python`
//! installed and its dependencies from the package registry), provisioned once
//! for every test binary (a lock file serialises them).
//!
//! When provisioning is impossible (no `python3`, no `venv` module, no network) it
//! panics with the reason and what to do: a Python test never passes without
//! running.

use std::path::{Path, PathBuf};

pub use sidestep::service::python_env::{Extras, PythonEnv};

/// The cargo target dir this test binary was built into: the `sidestep` binary
/// lives in `<target>/<profile>/`.
pub fn target_dir() -> PathBuf {
    sidestep::service::python_env::target_dir_of(Path::new(env!("CARGO_BIN_EXE_sidestep")))
}

/// The venv with the package and `extras` installed, provisioning it first if
/// needed. Panics, saying why and what to do, when that is impossible.
pub fn python_env(extras: Extras) -> PythonEnv {
    sidestep::service::python_env::provision(&target_dir(), extras)
        .unwrap_or_else(|e| panic!("Python tests: {e}"))
}

/// Runs `python <args>` from `env` in `dir` (outside the sources, so only the
/// installed package is imported) and parses what it printed as JSON; panics
/// with its stderr when it fails.
pub fn run_json(env: &PythonEnv, dir: &Path, args: &[&std::ffi::OsStr]) -> serde_json::Value {
    let out = std::process::Command::new(&env.python)
        .args(args)
        .current_dir(dir)
        .env_remove("PYTHONPATH")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "python {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "python {args:?}: not JSON ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}
