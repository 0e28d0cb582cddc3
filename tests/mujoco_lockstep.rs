//! The MuJoCo HAL in lockstep with real processes (`gait --lockstep`, `control
//! --trigger sensor`, the Python HAL; `demo::mujoco_graph`): the first three
//! cross-legged steps (4.5 s simulated), run twice.
//!
//! With avoidance MuJoCo's own judge sees no contact between the config's leg
//! volumes, the controller's minimum distance stays within 2 mm of d_s, every
//! footstep lands within 10 mm of its plan, no target is refused or carries a
//! NaN, the loop allocates nothing, and the two runs' logs are byte-identical.
//! Without avoidance the same steps make the legs collide in MuJoCo.

mod common;

use std::path::Path;

use common::mujoco::{bytes, contact_ticks, count, first_difference, number, run};
use sidestep::config::{default_config_path, load_controller_config};
use sidestep::service::pacing::Trigger;

/// The first three swings of cross_legged end at 4.4 s.
const SECONDS: f64 = 4.5;

fn d_s_m() -> f64 {
    load_controller_config(&default_config_path())
        .unwrap()
        .config
        .velocity_damper
        .d_s_m
}

#[test]
fn lockstep_cross_legged_in_mujoco_is_collision_free_and_deterministic() {
    // Process tests run one at a time (the README's contract).
    let _serial = common::procs::serial();
    let a = run(
        "lockstep_a",
        "cross_legged",
        true,
        true,
        Trigger::Sensor,
        SECONDS,
    );
    let b = run(
        "lockstep_b",
        "cross_legged",
        true,
        true,
        Trigger::Sensor,
        SECONDS,
    );
    for r in [&a, &b] {
        let (h, t, c) = (&r.hal, &r.timing, &r.control);
        eprintln!(
            "HAL: {}\ntiming: {t}\ncontroller: {c}\nwall {:.2} s",
            serde_json::json!({"contacts": h["contacts"], "min_distance_m": h["min_distance_m"],
                               "landings": h["landings"], "tracking_error": h["tracking_error"]}),
            r.wall_s
        );
        assert_eq!(count(h, "ticks"), 900, "{h}");
        // MuJoCo's judge: no contact between the controller's volumes.
        assert_eq!(contact_ticks(h, "capsule:leg_leg"), 0, "{}", h["contacts"]);
        // The controller's minimum distance, and MuJoCo's on the same poses.
        let min_m = number(c, "min_distance_m");
        assert!(min_m >= d_s_m() - 0.002, "min distance {min_m} m");
        let mujoco_min_m = number(&h["min_distance_m"], "capsule:leg_leg");
        assert!(
            (mujoco_min_m - min_m).abs() < 1e-9,
            "MuJoCo {mujoco_min_m} m vs controller {min_m} m"
        );
        // Every footstep of the three swings lands within 10 mm of its plan.
        let landings = h["landings"].as_array().unwrap();
        assert_eq!(landings.len(), 3, "{landings:?}");
        for l in landings {
            assert!(number(l, "error_m") <= 0.010, "{l}");
        }
        // Every target was applied: none refused, none with a NaN, each the answer
        // to its own snapshot, and the gait stepped once per tick.
        let counts = &t["counts"];
        for key in [
            "targets_refused",
            "targets_with_nan",
            "lockstep_timeouts",
            "gait_timeouts",
            "lockstep_gait_mismatches",
        ] {
            assert_eq!(count(counts, key), 0, "{key}: {t}");
        }
        assert_eq!(count(counts, "targets_applied"), 900, "{t}");
        // The controller's loop: counted, no allocation off the Clarabel path,
        // no rejected snapshot.
        assert!(c["allocation_counting"].as_bool().unwrap_or(false), "{c}");
        assert_eq!(count(c, "allocations_other_ticks"), 0, "{c}");
        assert_eq!(count(c, "qp_failures"), 0, "{c}");
        for reason in [
            "non_finite",
            "out_of_range",
            "wrong_version",
            "sequence",
            "implausible",
        ] {
            assert_eq!(count(&c["sensor_rejects"], reason), 0, "{reason}: {c}");
        }
        assert!(count(&c["pacing"], "event_ticks") >= 900, "{c}");
    }
    // Deterministic: the same logs, byte for byte.
    for file in [
        "hal_log.csv",
        "hal_contacts.csv",
        "hal_landings.csv",
        "hal_summary.json",
    ] {
        let (x, y) = (bytes(&a.out, file), bytes(&b.out, file));
        assert!(
            x == y,
            "{file} differs between {} and {}: {}",
            a.out.display(),
            b.out.display(),
            first_difference(&x, &y)
        );
    }
    for r in [a, b] {
        std::fs::remove_dir_all(r.out).ok();
    }
}

#[test]
fn without_avoidance_the_legs_collide_in_mujoco() {
    // Process tests run one at a time (the README's contract).
    let _serial = common::procs::serial();
    // The second swing (2.8 to 3.5 s): the right foot crosses the left one.
    let r = run(
        "no_avoidance",
        "cross_legged",
        true,
        false,
        Trigger::Sensor,
        3.6,
    );
    let h = &r.hal;
    eprintln!("{}", h["contacts"]);
    assert!(
        contact_ticks(h, "capsule:leg_leg") > 10,
        "{}",
        h["contacts"]
    );
    let depth = number(&h["contacts"]["capsule:leg_leg"], "max_depth_m");
    assert!(depth > 0.01, "depth {depth} m");
    let contacts = std::fs::read_to_string(r.out.join("hal_contacts.csv")).unwrap();
    assert!(contacts.lines().count() > 10);
    assert!(
        contacts.contains("RFoot") && contacts.contains("LFoot"),
        "{contacts}"
    );
    std::fs::remove_dir_all(r.out).ok();
}

/// The lockstep configs differ from the product config only where they say.
#[test]
fn the_lockstep_configs_change_only_their_sections() {
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/robots");
    let read = |f: &str| -> toml::Table {
        toml::from_str(&std::fs::read_to_string(config.join(f)).unwrap()).unwrap()
    };
    let (product, lockstep, no_avoidance) = (
        read("coman.toml"),
        read("coman_lockstep.toml"),
        read("coman_lockstep_no_avoidance.toml"),
    );
    for (section, value) in &product {
        if section != "service" {
            assert_eq!(Some(value), lockstep.get(section), "[{section}]");
        }
    }
    assert_eq!(product.len(), lockstep.len());
    for (section, value) in &lockstep {
        if section != "collision" {
            assert_eq!(Some(value), no_avoidance.get(section), "[{section}]");
        }
    }
    let collision = no_avoidance["collision"].as_table().unwrap();
    assert!(collision["pairs"].as_array().unwrap().is_empty());
    assert!(collision["obstacle_segments"]
        .as_array()
        .unwrap()
        .is_empty());
    assert_eq!(
        collision["max_obstacles"],
        lockstep["collision"]["max_obstacles"]
    );
    // Every lockstep config loads and validates.
    for f in ["coman_lockstep.toml", "coman_lockstep_no_avoidance.toml"] {
        load_controller_config(&config.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    }
}
