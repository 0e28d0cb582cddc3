//! `sidestep control --trigger sensor` driven by the MuJoCo HAL on its own 5 ms
//! clock (real time, the gait on its clock, `config/robots/coman.toml`) for more than
//! 1000 ticks: every target is finite and applied, MuJoCo's judge sees no leg
//! contact, and the loop (event wait included) allocates nothing outside Clarabel.

mod common;

use common::mujoco::{contact_ticks, count, run};
use sidestep::service::pacing::Trigger;

#[test]
fn the_mujoco_hal_paces_the_sensor_trigger_for_1000_ticks() {
    // 7 s of simulated time on the HAL's 5 ms schedule: 1400 cycles, however late a
    // loaded VM makes the HAL's wall-clock releases.
    let r = run(
        "sensor_trigger",
        "cross_legged",
        false,
        true,
        Trigger::Sensor,
        7.0,
    );
    let (h, t, c) = (&r.hal, &r.timing, &r.control);
    eprintln!("HAL: {}\ntiming: {t}\ncontroller: {c}", h["contacts"]);
    let counts = &t["counts"];
    assert!(count(counts, "targets_applied") >= 1000, "{t}");
    assert_eq!(count(counts, "targets_refused"), 0, "{t}");
    assert_eq!(count(counts, "targets_with_nan"), 0, "{t}");
    assert_eq!(contact_ticks(h, "capsule:leg_leg"), 0, "{}", h["contacts"]);
    assert_eq!(c["trigger"], "sensor", "{c}");
    assert!(count(&c["pacing"], "event_ticks") >= 1000, "{c}");
    assert_eq!(count(&c["pacing"], "wait_errors"), 0, "{c}");
    assert!(c["allocation_counting"].as_bool().unwrap_or(false), "{c}");
    assert_eq!(count(c, "allocations_other_ticks"), 0, "{c}");
    for reason in ["non_finite", "out_of_range", "wrong_version", "sequence"] {
        assert_eq!(count(&c["sensor_rejects"], reason), 0, "{reason}: {c}");
    }
    std::fs::remove_dir_all(&r.out).ok();
}
