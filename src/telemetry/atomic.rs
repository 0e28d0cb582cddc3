//! Atomic file replacement: write a temporary file next to the target, then
//! rename it over the target, so a reader sees the old file or the new one,
//! never half of either.

use std::io;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically (temporary file in the same directory,
/// flushed, then renamed over `path`).
pub fn atomic_write(path: &Path, bytes: &[u8]) -> io::Result<()> {
    atomic_write_with(path, |tmp| {
        use std::io::Write as _;
        let mut file = std::fs::File::create(tmp)?;
        file.write_all(bytes)?;
        file.sync_all()
    })
}

/// Lets `write` create the file at a temporary path (same directory, same
/// extension, so encoders that pick the format from it still work), then
/// renames it over `path`. The temporary file is removed if `write` fails.
pub(crate) fn atomic_write_with(
    path: &Path,
    write: impl FnOnce(&Path) -> io::Result<()>,
) -> io::Result<()> {
    let tmp = temp_path_for(path)?;
    let result = write(&tmp).and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        // Best effort: the temporary may not exist if `write` failed early.
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// `dir/.<stem>.<pid>.tmp.<ext>` for `dir/<stem>.<ext>`.
fn temp_path_for(path: &Path) -> io::Result<PathBuf> {
    let stem = path.file_stem().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} has no file name", path.display()),
        )
    })?;
    let mut name = std::ffi::OsString::from(".");
    name.push(stem);
    name.push(format!(".{}.tmp", std::process::id()));
    if let Some(ext) = path.extension() {
        name.push(".");
        name.push(ext);
    }
    Ok(path.with_file_name(name))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_keeps_directory_and_extension() {
        let t = temp_path_for(Path::new("/a/b/latency.png")).unwrap();
        assert_eq!(t.parent(), Some(Path::new("/a/b")));
        assert_eq!(t.extension().and_then(|e| e.to_str()), Some("png"));
        assert_ne!(t.file_name(), Path::new("latency.png").file_name());
        assert!(temp_path_for(Path::new("/")).is_err());
    }

    #[test]
    fn replaces_the_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("sidestep_atomic_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("x.json");
        atomic_write(&path, b"one").unwrap();
        atomic_write(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let failed = atomic_write_with(&path, |tmp| {
            std::fs::write(tmp, b"half")?;
            Err(io::Error::other("writer failed"))
        });
        assert!(failed.is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
