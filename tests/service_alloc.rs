//! The service loop over real shared memory allocates nothing outside the Clarabel
//! call, iceoryx2 receive/loan/send included: `sidestep control` counts every heap
//! allocation of every tick with the binary's counting allocator. 10,000 ticks at a
//! 1 ms period against a real fake-hw and gait.

use std::process::{Command, Stdio};
use std::time::Duration;

const EXE: &str = env!("CARGO_BIN_EXE_sidestep");

#[test]
fn ten_thousand_service_ticks_allocate_only_in_clarabel() {
    let prefix = format!("sidestep_test_alloc_{}", std::process::id());
    let summary = std::env::temp_dir().join(format!("sidestep-alloc-{}.json", std::process::id()));
    let spawn = |args: &[&str]| {
        Command::new(EXE)
            .args(args)
            .stdout(Stdio::null())
            .spawn()
            .unwrap()
    };
    let mut gait = spawn(&[
        "gait",
        "--scenario",
        "landing_modification",
        "--prefix",
        &prefix,
        "--linger-s",
        "60",
    ]);
    let mut hw = spawn(&["fake-hw", "--prefix", &prefix]);
    std::thread::sleep(Duration::from_millis(200));
    let status = Command::new(EXE)
        .args([
            "control",
            "--prefix",
            &prefix,
            "--ticks",
            "10000",
            "--period-ms",
            "1",
            "--summary",
        ])
        .arg(&summary)
        .status()
        .unwrap();
    for p in [&mut gait, &mut hw] {
        sidestep::rt::send_terminate(p.id());
        let _ = p.wait();
    }
    assert!(status.success());
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    println!("{s}");
    let get = |k: &str| s[k].as_u64().unwrap();
    assert_eq!(get("ticks"), 10_000);
    assert_eq!(
        s["allocation_counting"], true,
        "the counting allocator is not installed"
    );
    assert_eq!(
        get("allocations_other_ticks"),
        0,
        "allocating ticks: {}",
        s["allocating_ticks"]
    );
    // Clarabel 0.11 allocates once per solve (its timers); nothing else does.
    assert!(
        get("allocations_clarabel_ticks") <= get("clarabel_ticks"),
        "{s}"
    );
    assert!(get("warm_ticks") > 9_000, "{s}");
}
