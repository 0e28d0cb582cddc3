//! The figures of a real run: the `cross_legged` scenario through the closed loop.

use std::path::PathBuf;
use std::sync::OnceLock;

use super::instants::snapshot_ticks;
use super::poses::world_t_pelvis;
use super::render::{self, Figure};
use super::snapshots::Snapshots;
use super::{write_figures, write_summary_table};
use crate::config::schema::SegmentSection;
use crate::config::{default_config_path, load_controller_config};
use crate::control::ControllerModel;
use crate::gait::{load_scenario_named, scenarios_dir};
use crate::model::{forward_kinematics, joint_vector_from, KinematicsWorkspace};
use crate::scenario::{run_scenario, RunOptions, ScenarioRun};

struct Fixture {
    run: ScenarioRun,
    model: ControllerModel,
    segments: Vec<SegmentSection>,
}

/// One run of `cross_legged` with avoidance, shared by the tests.
fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let loaded = load_controller_config(&default_config_path()).unwrap();
        let model = ControllerModel::from_config(&loaded).unwrap();
        let spec = load_scenario_named(&scenarios_dir(), "cross_legged").unwrap();
        let run = run_scenario(&spec, &model, RunOptions::default()).unwrap();
        Fixture {
            run,
            model,
            segments: loaded.config.segments.clone(),
        }
    })
}

fn scratch_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sidestep_plots_{}_{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

#[test]
fn every_figure_is_written_as_svg_and_png() {
    let f = fixture();
    let dir = scratch_dir("all");
    let files = write_figures(&f.run, &f.model, &f.segments, &dir).unwrap();
    let mut names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut expected: Vec<String> = ["top", "heights", "snapshots", "distances"]
        .iter()
        .flat_map(|s| ["svg", "png"].map(|e| format!("cross_legged_{s}.{e}")))
        .collect();
    expected.sort();
    assert_eq!(names, expected);
    for path in &files {
        let bytes = std::fs::read(path).unwrap();
        assert!(!bytes.is_empty(), "{} is empty", path.display());
        match path.extension().and_then(|e| e.to_str()) {
            Some("svg") => {
                let text = String::from_utf8(bytes).unwrap();
                assert!(text.contains("<svg"), "{}", path.display());
                assert!(text.trim_end().ends_with("</svg>"), "{}", path.display());
                assert!(
                    text.matches('<').count() > 20,
                    "{} has almost nothing drawn",
                    path.display()
                );
                if render::fonts_available() {
                    assert!(text.contains("<text"), "{} has no text", path.display());
                }
            }
            Some("png") => assert_eq!(bytes[..8], PNG_SIGNATURE, "{}", path.display()),
            other => panic!("unexpected file type {other:?}"),
        }
    }
    let top = std::fs::read_to_string(dir.join("cross_legged_top.svg")).unwrap();
    if render::fonts_available() {
        assert!(top.contains("cross_legged") && top.contains("avoidance on"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The snapshots show the tick of the smallest distance (found here independently).
#[test]
fn snapshots_include_the_minimum_distance_tick() {
    let f = fixture();
    let mut best = (usize::MAX, f64::INFINITY);
    for (i, r) in f.run.records.iter().enumerate() {
        for d in r.row_distance_m.iter().flatten() {
            if *d < best.1 {
                best = (i, *d);
            }
        }
    }
    assert!(best.1.is_finite(), "no distance recorded");
    assert!((best.1 - f.run.metrics.min_distance_m).abs() < 1e-12);
    let ticks = snapshot_ticks(&f.run);
    assert!(ticks.contains(&best.0), "{ticks:?} lacks {}", best.0);
    assert!((3..=4).contains(&ticks.len()), "{ticks:?}");
    assert!(ticks.windows(2).all(|w| w[0] < w[1]));
    let snaps = Snapshots::new(&f.run, &f.model, &f.segments);
    assert_eq!(snaps.ticks(), ticks.as_slice());
}

/// Without fonts the figures carry no text at all, and still draw.
#[test]
fn figures_draw_without_text() {
    let f = fixture();
    let snaps = Snapshots::new(&f.run, &f.model, &f.segments);
    let mut s = String::new();
    {
        use plotters::prelude::*;
        let root = SVGBackend::with_string(&mut s, snaps.size_px()).into_drawing_area();
        root.fill(&WHITE).unwrap();
        snaps.draw(&root, false).unwrap();
        root.present().unwrap();
    }
    assert!(s.contains("<svg") && !s.contains("<text"));
    assert!(s.matches("<polygon").count() >= snaps.ticks().len() * 2 * f.segments.len());
}

/// world_T_pelvis (recorded pose, quaternion [w, x, y, z]) · pelvis_T_sole (FK at the
/// recorded q) lands on the recorded sole position: the snapshot poses are the plant's.
#[test]
fn snapshot_poses_match_the_recorded_soles() {
    let f = fixture();
    let mut ws = KinematicsWorkspace::new(&f.model.robot);
    for r in f.run.records.iter().step_by(37) {
        forward_kinematics(&f.model.robot, &mut ws, &joint_vector_from(&r.q_rad));
        let world_t_pelvis = world_t_pelvis(r);
        for leg in 0..2 {
            let p = (world_t_pelvis * ws.pelvis_T_sole(leg)).translation.vector;
            let err = (p - nalgebra::Vector3::from(r.sole_m[leg])).norm();
            assert!(err < 1e-9, "t = {} s, leg {leg}: {err} m", r.time_s);
        }
    }
}

#[test]
fn summary_table_has_a_row_per_run() {
    let f = fixture();
    let table = write_summary_table(&[&f.run, &f.run]);
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 4, "{table}");
    assert!(lines[0].starts_with("scenario") && lines[0].contains("tick p99 us"));
    let min_pair = f
        .run
        .metrics
        .pairs
        .iter()
        .map(|p| p.min_distance_m)
        .fold(f64::INFINITY, f64::min);
    for row in &lines[2..] {
        let cells: Vec<&str> = row.split_whitespace().collect();
        assert_eq!(cells[0], "cross_legged");
        assert_eq!(cells[1], "on");
        assert_eq!(cells[2], format!("{:.1}", min_pair * 1e3));
        assert_eq!(cells[4], if f.run.metrics.contact { "yes" } else { "no" });
    }
    // Columns line up: every line is as long as the header.
    assert!(lines
        .iter()
        .all(|l| l.chars().count() == lines[0].chars().count()));
}
