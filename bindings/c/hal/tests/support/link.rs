//! How the tests that compile C and C++ find libsidestep_hal and link it: the
//! library in the cargo profile directory (`target/<profile>`, wherever
//! `CARGO_TARGET_DIR` puts it), refused when older than its sources, and the
//! flags of `bindings/c/hal/sidestep-hal.pc.in` with its directories filled in.
//! Shared by bindings/c/hal/tests and the root's tests/c_hal_example.rs.

#![allow(dead_code)] // each test binary uses its own part

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

/// The built library in one profile directory.
pub struct Library {
    /// The directory holding both files.
    pub dir: PathBuf,
    /// `libsidestep_hal.so`.
    pub shared: PathBuf,
    /// `libsidestep_hal.a`.
    pub archive: PathBuf,
}

/// Finds both library files of `profile_dir` (`target/<profile>`) and checks
/// they are newer than every source they were built from. Cargo writes them to
/// `deps/` when it builds the library for tests, and copies them up for `cargo
/// build -p sidestep-hal`: the newer of the two places is the current build.
pub fn find_library(repo: &Path, profile_dir: &Path) -> Result<Library, String> {
    let dir = [profile_dir.join("deps"), profile_dir.to_path_buf()]
        .into_iter()
        .filter_map(|d| modified(&d.join("libsidestep_hal.a")).map(|t| (t, d)))
        .max_by_key(|(t, _)| *t)
        .map(|(_, d)| d)
        .ok_or_else(|| {
            format!(
                "no libsidestep_hal.a in {} or its deps/: build the library first with \
                 `cargo build -p sidestep-hal` (a plain `cargo test` at the repository root \
                 builds it)",
                profile_dir.display()
            )
        })?;
    let lib = Library {
        shared: dir.join("libsidestep_hal.so"),
        archive: dir.join("libsidestep_hal.a"),
        dir,
    };
    let newest = library_sources(repo, &profile_dir.join("deps"))
        .into_iter()
        .filter_map(|p| modified(&p).map(|t| (t, p)))
        .max_by_key(|(t, _)| *t);
    for file in [&lib.shared, &lib.archive] {
        let built = modified(file).ok_or_else(|| {
            format!(
                "{} is missing: build the library with `cargo build -p sidestep-hal`",
                file.display()
            )
        })?;
        if let Some((t, source)) = &newest {
            if *t > built {
                return Err(format!(
                    "{} is older than {}: rebuild it with `cargo build -p sidestep-hal` \
                     (a plain `cargo test` at the repository root does)",
                    file.display(),
                    source.display()
                ));
            }
        }
    }
    Ok(lib)
}

fn modified(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// The source files the library was compiled from, read from cargo's dep-info
/// in `deps`: the crate's own (`sidestep_hal.d`) and those of the newest build of
/// the `sidestep` library it links (a `sidestep-<hash>.d` naming a `.rlib`).
/// Files compiled only for tests or binaries are not among them.
fn library_sources(repo: &Path, deps: &Path) -> Vec<PathBuf> {
    let names_rlib = |p: &Path| {
        std::fs::read_to_string(p).is_ok_and(|t| {
            t.lines()
                .any(|l| l.contains("/libsidestep-") && l.contains(".rlib:"))
        })
    };
    let sidestep_info = std::fs::read_dir(deps)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .map(|n| n.to_string_lossy())
                .is_some_and(|n| n.starts_with("sidestep-") && n.ends_with(".d"))
        })
        .filter(|p| names_rlib(p))
        .filter_map(|p| modified(&p).map(|t| (t, p)))
        .max_by_key(|(t, _)| *t)
        .map(|(_, p)| p);
    let mut sources = Vec::new();
    for info in [Some(deps.join("sidestep_hal.d")), sidestep_info]
        .into_iter()
        .flatten()
    {
        let Ok(text) = std::fs::read_to_string(&info) else {
            continue;
        };
        // Each source is listed alone on a line as "path:".
        for path in text.lines().filter_map(|l| l.strip_suffix(':')) {
            if !path.contains(' ') {
                let path = Path::new(path);
                sources.push(if path.is_absolute() {
                    path.to_path_buf()
                } else {
                    repo.join(path)
                });
            }
        }
    }
    sources
}

/// The compile and link flags of the pkg-config template.
pub struct PkgConfig {
    pub cflags: Vec<String>,
    pub libs: Vec<String>,
    pub libs_private: Vec<String>,
}

/// Reads `bindings/c/hal/sidestep-hal.pc.in` with `@LIBDIR@` and `@INCLUDEDIR@`
/// filled in, expanding `${var}` as pkg-config does.
pub fn pkg_config(repo: &Path, libdir: &Path) -> PkgConfig {
    let template = repo.join("bindings/c/hal/sidestep-hal.pc.in");
    let text = std::fs::read_to_string(&template)
        .unwrap_or_else(|e| panic!("{}: {e}", template.display()))
        .replace("@LIBDIR@", &libdir.display().to_string())
        .replace(
            "@INCLUDEDIR@",
            &repo.join("bindings/c").display().to_string(),
        );
    let mut vars: Vec<(String, String)> = Vec::new();
    let expand = |value: &str, vars: &[(String, String)]| {
        vars.iter().fold(value.to_owned(), |v, (k, x)| {
            v.replace(&format!("${{{k}}}"), x)
        })
    };
    let (mut cflags, mut libs, mut libs_private) = (None, None, None);
    for line in text.lines().map(str::trim) {
        if line.starts_with('#') || line.is_empty() {
            continue;
        }
        if let Some((key, value)) = line.split_once(':') {
            let words: Vec<String> = expand(value.trim(), &vars)
                .split_whitespace()
                .map(str::to_owned)
                .collect();
            match key {
                "Cflags" => cflags = Some(words),
                "Libs" => libs = Some(words),
                "Libs.private" => libs_private = Some(words),
                _ => {}
            }
        } else if let Some((key, value)) = line.split_once('=') {
            let value = expand(value.trim(), &vars);
            vars.push((key.trim().to_owned(), value));
        }
    }
    let need = |v: Option<Vec<String>>, key: &str| {
        v.unwrap_or_else(|| panic!("{}: no {key}: line", template.display()))
    };
    PkgConfig {
        cflags: need(cflags, "Cflags"),
        libs: need(libs, "Libs"),
        libs_private: need(libs_private, "Libs.private"),
    }
}

/// Fails with a clear message when `tool` cannot be run.
pub fn require_tool(tool: &str, why: &str) {
    match Command::new(tool).arg("--version").output() {
        Ok(out) if out.status.success() => {}
        Ok(out) => panic!("`{tool} --version` failed ({}): {why}", out.status),
        Err(e) => panic!("{tool} is required {why}, but cannot be run: {e}"),
    }
}

/// Runs a compiler command; panics with its output when it fails.
pub fn compile(mut cmd: Command) {
    let shown = format!("{cmd:?}");
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {shown}: {e}"));
    assert!(
        out.status.success(),
        "{shown} failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}
