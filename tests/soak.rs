//! `sidestep soak`'s engine in `cargo test`: 30,000 ticks of randomized inputs, a
//! third of them bad in every kind (random bytes included), through the message
//! checks, the supervisor and the tick, with the counting allocator installed.

use sidestep::config::{default_config_path, load_controller_config};
use sidestep::service::alloc_counter::CountingAllocator;
use sidestep::service::soak::{run_soak, SoakOptions};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn a_soak_of_bad_inputs_never_panics_allocates_or_publishes_a_non_finite_target() {
    let loaded = load_controller_config(&default_config_path()).unwrap();
    let options = SoakOptions {
        ticks: 30_000,
        seed: 3,
        ..SoakOptions::default()
    };
    let r = run_soak(&loaded, &options).unwrap();
    eprintln!("{}", serde_json::to_string(&r).unwrap());
    assert_eq!(r.panics, 0);
    assert_eq!(r.non_finite_outputs, 0);
    assert!(r.allocation_counting);
    assert_eq!(
        r.allocations_other_ticks, 0,
        "a tick that never reached Clarabel allocated"
    );
    assert!(
        r.largest_target_offset_ratio <= 1.0 + 1e-9,
        "{}",
        r.largest_target_offset_ratio
    );
    assert!(r.bad_share >= 0.3, "{}", r.bad_share);
    let b = r.bad_sent;
    for (kind, n) in [
        ("nan", b.nan),
        ("out_of_range", b.out_of_range),
        ("wrong_version", b.wrong_version),
        ("backwards", b.backwards),
        ("freeze", b.freeze),
        ("seq_jump", b.seq_jump),
        ("garbage", b.garbage),
        ("glitch", b.glitch),
    ] {
        assert!(n > 100, "{kind}: {n}");
    }
    let s = r.sensor_rejects;
    assert!(
        s.non_finite > 0
            && s.out_of_range > 0
            && s.wrong_version > 0
            && s.sequence > 0
            && s.implausible > 0,
        "{s:?}"
    );
    assert!(
        r.solved_ticks > r.ticks / 2,
        "the inputs locked the controller out: {} solved",
        r.solved_ticks
    );
}
