//! One Python environment for every test that runs Python: a venv under the cargo
//! target dir (`<target>/py-venv`, so `CARGO_TARGET_DIR` and `--target-dir` are
//! honoured) with the `bindings/python` package installed from a copy of its
//! sources, and its dependencies from the package registry (iceoryx2 ==0.9.3, and
//! mujoco + numpy for [`Extras::Mujoco`]).
//!
//! Provisioned once: a lock file (`flock`) serialises test binaries running at the
//! same time, a mutex the threads of one binary, and a stamp file records what was
//! installed from which sources, so later runs only check it. When the package's
//! sources change, it is installed again.
//!
//! When provisioning is impossible (no `python3`, no `venv` module, no network) it
//! panics with the reason and what to do: a Python test never passes without
//! running.

use std::collections::hash_map::DefaultHasher;
use std::fs::File;
use std::hash::{Hash, Hasher};
use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

/// What the venv must hold beyond the package and iceoryx2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Extras {
    /// `sidestep-hal` and iceoryx2 only.
    Base,
    /// Also the MuJoCo HAL's dependencies (`sidestep-hal[mujoco]`).
    Mujoco,
}

impl Extras {
    fn pip_suffix(self) -> &'static str {
        match self {
            Extras::Base => "",
            Extras::Mujoco => "[mujoco]",
        }
    }

    fn stamp_name(self) -> &'static str {
        match self {
            Extras::Base => "base",
            Extras::Mujoco => "mujoco",
        }
    }

    fn imports(self) -> &'static str {
        match self {
            Extras::Base => "import iceoryx2, sidestep_hal, sidestep_msgs",
            Extras::Mujoco => "import iceoryx2, sidestep_hal, sidestep_msgs, mujoco, numpy",
        }
    }
}

/// A provisioned venv.
#[derive(Clone, Debug)]
pub struct PythonEnv {
    /// The venv's interpreter.
    pub python: PathBuf,
    /// The venv directory.
    pub venv: PathBuf,
}

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The cargo target dir this test binary was built into: the `sidestep` binary
/// lives in `<target>/<profile>/`.
pub fn target_dir() -> PathBuf {
    let exe = Path::new(env!("CARGO_BIN_EXE_sidestep"));
    exe.parent()
        .and_then(Path::parent)
        .map(Path::to_path_buf)
        .unwrap_or_else(|| repo().join("target"))
}

/// The package's sources, relative to `bindings/python`, sorted.
fn package_sources() -> Vec<PathBuf> {
    let root = repo().join("bindings/python");
    let mut out = vec![
        PathBuf::from("pyproject.toml"),
        PathBuf::from("README.md"),
        PathBuf::from("sidestep_msgs.py"),
    ];
    let mut stack = vec![PathBuf::from("sidestep_hal")];
    while let Some(dir) = stack.pop() {
        let entries = std::fs::read_dir(root.join(&dir))
            .unwrap_or_else(|e| panic!("cannot list {}: {e}", root.join(&dir).display()));
        for entry in entries.map_while(Result::ok) {
            let rel = dir.join(entry.file_name());
            let name = entry.file_name().to_string_lossy().into_owned();
            if entry.path().is_dir() {
                if name != "__pycache__" {
                    stack.push(rel);
                }
            } else if !name.ends_with(".pyc") {
                out.push(rel);
            }
        }
    }
    out.sort();
    out
}

/// A hash of the package's sources (paths and contents).
fn sources_hash(files: &[PathBuf]) -> u64 {
    let root = repo().join("bindings/python");
    let mut h = DefaultHasher::new();
    for f in files {
        f.hash(&mut h);
        std::fs::read(root.join(f))
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", root.join(f).display()))
            .hash(&mut h);
    }
    h.finish()
}

fn stamp_text(extras: Extras, hash: u64) -> String {
    format!("extras={}\nsources={hash:016x}\n", extras.stamp_name())
}

/// Whether the stamp says the venv holds at least `extras` from these sources.
fn stamp_covers(stamp: &str, extras: Extras, hash: u64) -> bool {
    [extras, Extras::Mujoco]
        .iter()
        .filter(|e| **e >= extras)
        .any(|e| stamp == stamp_text(*e, hash))
}

/// Runs `cmd`; on failure panics with `what`, the command's output and `hint`.
fn run(mut cmd: Command, what: &str, hint: &str) -> String {
    let shown = format!("{cmd:?}");
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("Python tests: cannot {what}: cannot run {shown}: {e}. {hint}"));
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr);
        let tail: Vec<&str> = stderr.lines().rev().take(25).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        panic!(
            "Python tests: cannot {what}: {shown} failed ({}):\n{}\n{hint}",
            out.status,
            tail.join("\n")
        );
    }
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Copies the package sources into a fresh build directory, so pip's in-place
/// build leaves the work tree clean and never installs a stale file.
fn staged_copy(files: &[PathBuf], dir: &Path) {
    let _ = std::fs::remove_dir_all(dir);
    let root = repo().join("bindings/python");
    for f in files {
        let to = dir.join(f);
        if let Some(parent) = to.parent() {
            std::fs::create_dir_all(parent)
                .unwrap_or_else(|e| panic!("cannot create {}: {e}", parent.display()));
        }
        std::fs::copy(root.join(f), &to)
            .unwrap_or_else(|e| panic!("cannot copy {} to {}: {e}", f.display(), to.display()));
    }
}

/// Holds an exclusive `flock` on a file until dropped.
struct FileLock(File);

impl FileLock {
    fn acquire(path: &Path) -> Self {
        let file = File::options()
            .create(true)
            .truncate(false)
            .write(true)
            .open(path)
            .unwrap_or_else(|e| panic!("cannot open the lock file {}: {e}", path.display()));
        // SAFETY: flock on a file descriptor this File owns; blocks until granted.
        let rc = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX) };
        assert_eq!(rc, 0, "cannot lock {}", path.display());
        FileLock(file)
    }
}

impl Drop for FileLock {
    fn drop(&mut self) {
        // SAFETY: the descriptor is still open; closing it would also unlock.
        unsafe { libc::flock(self.0.as_raw_fd(), libc::LOCK_UN) };
    }
}

/// The venv with the package and `extras` installed, provisioning it first if
/// needed. Panics, saying why and what to do, when that is impossible.
pub fn python_env(extras: Extras) -> PythonEnv {
    static IN_PROCESS: Mutex<()> = Mutex::new(());
    let _threads = IN_PROCESS
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let target = target_dir();
    std::fs::create_dir_all(&target)
        .unwrap_or_else(|e| panic!("cannot create {}: {e}", target.display()));
    let _processes = FileLock::acquire(&target.join("py-venv.lock"));
    let venv = target.join("py-venv");
    let python = venv.join("bin/python");
    let stamp_path = venv.join("sidestep-stamp");
    let files = package_sources();
    let hash = sources_hash(&files);
    let stamp = std::fs::read_to_string(&stamp_path).unwrap_or_default();
    if python.is_file() && stamp_covers(&stamp, extras, hash) {
        return PythonEnv { python, venv };
    }
    // Install the larger set when the venv already had it, so tests asking for
    // less do not shrink what others need (pip never uninstalls here anyway).
    let extras = if stamp.starts_with("extras=mujoco") {
        Extras::Mujoco
    } else {
        extras
    };
    let _ = std::fs::remove_file(&stamp_path);
    if !python.is_file() {
        let mut cmd = Command::new("python3");
        cmd.args(["-m", "venv"]).arg(&venv);
        run(
            cmd,
            &format!("create the venv {}", venv.display()),
            "The Python tests need Python 3 (>= 3.9) with its venv module on PATH as `python3` \
             (Debian: apt-get install python3 python3-venv).",
        );
    }
    let staged = target.join("py-build/sidestep-hal");
    staged_copy(&files, &staged);
    let mut cmd = Command::new(&python);
    cmd.args([
        "-m",
        "pip",
        "install",
        "--quiet",
        "--disable-pip-version-check",
    ])
    .arg(format!("{}{}", staged.display(), extras.pip_suffix()));
    run(
        cmd,
        &format!(
            "install bindings/python{} into {}",
            extras.pip_suffix(),
            venv.display()
        ),
        "The Python tests install iceoryx2==0.9.3 (and mujoco, numpy for the MuJoCo HAL) from \
         the package registry (PyPI): is the network reachable? Delete the venv to start over.",
    );
    let mut check = Command::new(&python);
    check.args(["-c", extras.imports()]).current_dir(&target);
    run(
        check,
        &format!("import the installed packages in {}", venv.display()),
        "The install finished but the packages do not import.",
    );
    std::fs::write(&stamp_path, stamp_text(extras, hash))
        .unwrap_or_else(|e| panic!("cannot write {}: {e}", stamp_path.display()));
    PythonEnv { python, venv }
}

#[test]
fn stamps_cover_what_they_should() {
    let (a, b) = (stamp_text(Extras::Base, 1), stamp_text(Extras::Mujoco, 1));
    assert!(stamp_covers(&a, Extras::Base, 1));
    assert!(!stamp_covers(&a, Extras::Mujoco, 1));
    assert!(stamp_covers(&b, Extras::Base, 1));
    assert!(stamp_covers(&b, Extras::Mujoco, 1));
    assert!(!stamp_covers(&b, Extras::Base, 2));
    assert!(!stamp_covers("", Extras::Base, 1));
}
