//! The gait generator's per-tick calls allocate nothing: a counting global allocator
//! wraps `step` and `apply_landing_update` over whole runs of every scenario file.

use nalgebra::Vector2;
use sidestep::gait::{load_scenario_named, scenarios_dir, GaitGenerator, GaitSample};
use sidestep::service::alloc_counter::{counted, CountingAllocator};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Heap events (allocations and frees) on this thread while `f` runs.
fn count<R>(f: impl FnOnce() -> R) -> (u64, R) {
    let (r, heap) = counted(f);
    (heap.events(), r)
}

#[test]
fn the_counter_sees_allocations() {
    let (n, v) = count(|| vec![1u8; 64]);
    assert!(n >= 1 && v.len() == 64);
}

#[test]
fn stepping_and_landing_updates_allocate_nothing() {
    for name in [
        "cross_legged",
        "obstacle_avoidance",
        "overstepping",
        "landing_modification",
    ] {
        let spec = load_scenario_named(&scenarios_dir(), name).expect("scenario");
        let mut g = GaitGenerator::new(&spec).expect("generator");
        let mut s = GaitSample::default();
        let shift = Vector2::new(-0.0004, 0.00002);
        let (events, (ticks, updates)) = count(|| {
            let (mut ticks, mut updates) = (0u64, 0u64);
            while !g.finished() {
                g.step(&mut s);
                ticks += 1;
                if s.landing_modification_armed
                    && g.apply_landing_update(s.step_index, &shift).is_ok()
                {
                    updates += 1;
                }
                // Refused updates take the same path without allocating.
                let _ = g.apply_landing_update(0, &shift);
            }
            for _ in 0..200 {
                g.step(&mut s);
                ticks += 1;
            }
            (ticks, updates)
        });
        assert_eq!(
            events, 0,
            "{name}: {events} allocation events over {ticks} ticks and {updates} landing updates"
        );
        if name == "landing_modification" {
            assert!(
                updates > 100,
                "the landing updates were exercised ({updates})"
            );
        }
    }
}

#[test]
fn stabiliser_steps_allocate_nothing() {
    use nalgebra::{Quaternion, UnitQuaternion, Vector3};
    use sidestep::gait::{Measurement, SoleWrench};
    for vertical in [false, true] {
        let mut spec = load_scenario_named(&scenarios_dir(), "cross_legged").expect("scenario");
        spec.stabiliser.vertical = vertical;
        let mut g = GaitGenerator::new(&spec).expect("generator");
        let mut s = GaitSample::default();
        let (events, (ticks, moved, tilted)) = count(|| {
            let (mut ticks, mut moved, mut tilted) = (0u64, 0u64, 0u64);
            while !g.finished() {
                // A measurement that changes every tick: ZMP off its reference, an
                // impact now and then, a tilted IMU, and invalid ticks in between.
                let k = ticks as f64;
                let fz = 157.0 + 200.0 * f64::from(u8::from(ticks % 180 < 5));
                let w = SoleWrench {
                    force_n: Vector3::new(1.0, -2.0, fz),
                    torque_n_m: Vector3::new(0.01 * fz * (0.01 * k).sin(), -0.02 * fz, 0.1),
                };
                let q = UnitQuaternion::from_euler_angles(0.02 * (0.03 * k).sin(), 0.01, 0.4);
                let m = match ticks % 7 {
                    3 => Measurement::default(),
                    5 => Measurement {
                        sole_wrench: [Some(w), None],
                        world_q_pelvis: Some(Quaternion::new(f64::NAN, 0.0, 0.0, 0.0)),
                        ..Measurement::default()
                    },
                    _ => Measurement {
                        sole_wrench: [Some(w); 2],
                        contact: [Some(true), None],
                        world_q_pelvis: Some(*q.quaternion()),
                    },
                };
                g.measure(&m);
                g.step(&mut s);
                let r = g.stabiliser().report();
                moved += u64::from(r.zmp_valid && r.com_offset_m.x != 0.0);
                tilted += u64::from(r.tilt_applied);
                ticks += 1;
            }
            (ticks, moved, tilted)
        });
        assert_eq!(
            events, 0,
            "{events} allocation events over {ticks} stabiliser ticks"
        );
        assert!(
            moved > ticks / 2,
            "the stabiliser acted ({moved} of {ticks} ticks)"
        );
        // The swinging foot's reference is tilted (the default): in swing only.
        assert!(
            tilted > ticks / 5,
            "the measured tilt was applied ({tilted} of {ticks} ticks)"
        );
    }
}

#[test]
fn log_rows_allocate_nothing() {
    use sidestep::service::gait_log::{GaitLog, HEADER};
    let spec = load_scenario_named(&scenarios_dir(), "cross_legged").expect("scenario");
    let mut g = GaitGenerator::new(&spec).expect("generator");
    let mut s = GaitSample::default();
    g.step(&mut s);
    let mut log = GaitLog::new(std::io::sink()).expect("log");
    // 20 000 rows of ~150 bytes fill the 1 MiB buffer twice: the flushes too.
    let (events, ()) = count(|| {
        for _ in 0..20_000 {
            log.row(&s, g.stabiliser().report());
        }
    });
    assert_eq!(events, 0, "{events} allocation events over 20 000 log rows");
    assert!(log.finish().is_ok());
    // The row has as many fields as the header.
    let mut text = GaitLog::new(Vec::new()).expect("log");
    text.row(&s, g.stabiliser().report());
    let text = String::from_utf8(text.finish().expect("flushed")).expect("utf8");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], HEADER);
    assert_eq!(
        lines[1].split(',').count(),
        HEADER.split(',').count(),
        "{text}"
    );
    assert!(lines[1].starts_with("0,0.000,double,none,"), "{text}");
}
