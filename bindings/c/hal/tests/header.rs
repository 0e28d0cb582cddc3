//! `bindings/c/sidestep_hal.h` agrees with the library.
//!
//! A C program generated from `Status::ALL` is compiled against the header as C11
//! with `cc` (linked to `libsidestep_hal.so` with the pkg-config template's flags)
//! and as C++17 with `c++` (linked to `libsidestep_hal.a` with its private libs),
//! both `-Wall -Wextra -Werror -pedantic`. It prints every code macro with the
//! name `sidestep_hal_error_name` gives it, the other constants, and the codes of
//! a round trip of every call on a real endpoint; all must equal the Rust side.
//! The header's set of `SIDESTEP_HAL_*` code macros must be exactly Rust's.

mod support;

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::{json, Value};
use sidestep_hal::*;
use support::link::{compile, find_library, pkg_config, require_tool};
use support::unique_prefix;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../..")
        .canonicalize()
        .unwrap()
}

fn header() -> PathBuf {
    repo().join("bindings/c/sidestep_hal.h")
}

/// `target/<profile>`: this test runs from `target/<profile>/deps`.
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().and_then(Path::parent).unwrap().to_path_buf()
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sidestep-hal-header-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The C program: prints the header's view as JSON; argv[1] is a prefix for the
/// round trip.
fn program() -> String {
    let mut codes = String::new();
    for (i, s) in Status::ALL.iter().enumerate() {
        let sep = if i == 0 { "" } else { ", " };
        writeln!(
            codes,
            "  printf(\"{sep}\\\"{n}\\\": [%d, \\\"%s\\\"]\", {n}, sidestep_hal_error_name({n}));",
            n = s.name()
        )
        .unwrap();
    }
    format!(
        r#"#include <stdio.h>
#include <string.h>
#include "sidestep_hal.h"

int main(int argc, char **argv) {{
  SidestepHal hal = 42;
  SidestepSensorSnapshotV2 snapshot;
  SidestepJointTargetsV1 targets;
  SidestepTelemetryV2 telemetry;
  int is_new = -1;
  uint64_t sequence = 0;
  int rc[9];
  if (argc != 2) return 2;
  memset(&snapshot, 0, sizeof snapshot);
  snapshot.joint_count = 12;
  snapshot.foot_contact[0] = SIDESTEP_CONTACT_UNKNOWN;
  snapshot.foot_contact[1] = SIDESTEP_CONTACT_UNKNOWN;
  rc[0] = sidestep_hal_open(NULL, 12, &hal);
  rc[1] = sidestep_hal_open(argv[1], 12, &hal);
  rc[2] = sidestep_hal_publish_sensors(hal, &snapshot, &sequence);
  rc[3] = sidestep_hal_notify(hal);
  rc[4] = sidestep_hal_read_targets(hal, &targets, &is_new);
  rc[5] = sidestep_hal_read_telemetry(hal, &telemetry, &is_new);
  rc[6] = sidestep_hal_close(hal);
  rc[7] = sidestep_hal_close(hal);
  rc[8] = sidestep_hal_notify(SIDESTEP_HAL_INVALID_HANDLE);
  printf("{{\"codes\": {{");
{codes}  printf("}}, \"max_handles\": %d, \"invalid_handle\": %llu, \"handle_size\": %u",
         SIDESTEP_HAL_MAX_HANDLES, (unsigned long long)SIDESTEP_HAL_INVALID_HANDLE,
         (unsigned)sizeof(SidestepHal));
  printf(", \"unknown\": \"%s\"", sidestep_hal_error_name(-1));
  printf(", \"round_trip\": [%d, %d, %d, %d, %d, %d, %d, %d, %d], \"sequence\": %llu, \"is_new\": %d}}\n",
         rc[0], rc[1], rc[2], rc[3], rc[4], rc[5], rc[6], rc[7], rc[8],
         (unsigned long long)sequence, is_new);
  return 0;
}}
"#
    )
}

fn expected() -> Value {
    let codes: serde_json::Map<String, Value> = Status::ALL
        .iter()
        .map(|s| (s.name().to_owned(), json!([s.code(), s.name()])))
        .collect();
    let (ok, null_pointer, invalid) = (
        Status::Ok.code(),
        Status::NullPointer.code(),
        Status::InvalidHandle.code(),
    );
    json!({
        "codes": codes,
        "max_handles": MAX_HANDLES,
        "invalid_handle": SIDESTEP_HAL_INVALID_HANDLE,
        "handle_size": core::mem::size_of::<SidestepHal>(),
        "unknown": "SIDESTEP_HAL_UNKNOWN_STATUS",
        "round_trip": [null_pointer, ok, ok, ok, ok, ok, ok, invalid, invalid],
        "sequence": 1,
        "is_new": 0,
    })
}

/// Compiles `source` with `compiler` and the extra flags, runs it, parses its JSON.
fn build_and_run(compiler: &str, std: &str, source_ext: &str, link: &[String], tag: &str) -> Value {
    let dir = scratch(tag);
    let source = dir.join(format!("header_check.{source_ext}"));
    std::fs::write(&source, program()).unwrap();
    let exe = dir.join("header_check");
    let mut cmd = Command::new(compiler);
    cmd.arg(format!("-std={std}"))
        .args(["-Wall", "-Wextra", "-Werror", "-pedantic"])
        .arg(&source)
        .arg("-o")
        .arg(&exe)
        .args(link);
    compile(cmd);
    let out = Command::new(&exe).arg(unique_prefix(tag)).output().unwrap();
    assert!(out.status.success(), "{tag}: {out:?}");
    let text = String::from_utf8(out.stdout).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{tag}: {e}\n{text}"))
}

#[test]
fn the_header_matches_the_library_in_c11_and_cxx17() {
    require_tool("cc", "to compile the header check (C11)");
    require_tool("c++", "to compile the header check (C++17)");
    let lib = find_library(&repo(), &profile_dir()).unwrap_or_else(|e| panic!("{e}"));
    let pc = pkg_config(&repo(), &lib.dir);
    let shared: Vec<String> = pc.cflags.iter().chain(&pc.libs).cloned().collect();
    let mut archive: Vec<String> = pc.cflags.clone();
    archive.push(lib.archive.display().to_string());
    archive.extend(pc.libs_private.iter().cloned());
    let want = expected();
    for (compiler, std, ext, link, tag) in [
        ("cc", "c11", "c", &shared, "c11_shared"),
        ("c++", "c++17", "cpp", &archive, "cxx17_static"),
    ] {
        let got = build_and_run(compiler, std, ext, link, tag);
        assert_eq!(got, want, "{tag}");
    }
}

#[test]
fn the_header_defines_exactly_the_rust_codes() {
    let text = std::fs::read_to_string(header()).unwrap();
    let in_header: BTreeSet<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("#define "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|n| *n == "SIDESTEP_HAL_OK" || n.starts_with("SIDESTEP_HAL_ERROR_"))
        .collect();
    let in_rust: BTreeSet<&str> = Status::ALL.iter().map(|s| s.name()).collect();
    assert_eq!(in_header, in_rust);
}
