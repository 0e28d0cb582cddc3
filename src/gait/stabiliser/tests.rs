//! The stabiliser: measured ZMP of known wrenches, the admittance's response, sign,
//! bounds and decay, the measured tilt, and the defaults (mass from the URDF).

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector2, Vector3};
use proptest::prelude::*;

use super::*;
use crate::gait::stabiliser_spec::COMAN_MASS_KG;

const DT: f64 = 0.005;
const ZC: f64 = 0.517;

fn wrench(fz: f64, cop_x: f64, cop_y: f64) -> SoleWrench {
    // CoP (x, y) = (−τy/fz, τx/fz)
    SoleWrench {
        force_n: Vector3::new(0.0, 0.0, fz),
        torque_n_m: Vector3::new(cop_y * fz, -cop_x * fz, 0.0),
    }
}

fn pose(x: f64, y: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
    )
}

/// A sample with level pelvis at the origin, feet at ±0.0726 m, ZMP ref at 0.
fn sample() -> GaitSample {
    let mut s = GaitSample {
        world_T_pelvis: Isometry3::translation(0.0, 0.0, 0.477),
        world_T_sole_des: [pose(0.0, 0.0726, 0.0), pose(0.0, -0.0726, 0.0)],
        ..GaitSample::default()
    };
    write_relative_frames(&mut s);
    s
}

fn standing(zmp_x: f64) -> Measurement {
    let half = 0.5 * COMAN_MASS_KG * 9.81;
    Measurement {
        sole_wrench: [
            Some(wrench(half, zmp_x, 0.0)),
            Some(wrench(half, zmp_x, 0.0)),
        ],
        contact: [Some(true); 2],
        world_q_pelvis: None,
    }
}

fn stabiliser(spec: &StabiliserSpec) -> Stabiliser {
    Stabiliser::new(spec, DT, ZC)
}

#[test]
fn cop_of_one_foot_and_threshold() {
    let w = wrench(100.0, 0.02, -0.01);
    let cop = w.cop_in_sole_m(10.0).expect("loaded");
    assert!((cop - Vector2::new(0.02, -0.01)).norm() < 1e-12);
    assert_eq!(wrench(5.0, 0.02, 0.0).cop_in_sole_m(10.0), None);
    let mut bad = w;
    bad.torque_n_m.x = f64::NAN;
    assert_eq!(bad.cop_in_sole_m(10.0), None);
}

#[test]
fn zmp_of_one_loaded_foot_is_its_cop_in_the_world() {
    // Right foot turned 90° left: its sole x is world y.
    let poses = [
        pose(0.0, 0.1, 0.0),
        pose(0.3, -0.1, std::f64::consts::FRAC_PI_2),
    ];
    let w = [Some(wrench(2.0, 0.0, 0.0)), Some(wrench(300.0, 0.03, 0.01))];
    let (p, total) = measured_zmp_world(&w, &[false, true], &poses, 10.0).expect("one foot");
    // world = (0.3, −0.1) + Rz(90°) (0.03, 0.01) = (0.3 − 0.01, −0.1 + 0.03)
    assert!((p - Vector2::new(0.29, -0.07)).norm() < 1e-12, "{p}");
    assert_eq!(total, 300.0);
    // The unloaded left foot's 2 N is below the threshold either way.
    let (q, _) = measured_zmp_world(&w, &[true, true], &poses, 10.0).expect("one foot");
    assert!((q - p).norm() < 1e-12);
}

#[test]
fn zmp_of_two_loaded_feet_is_the_force_weighted_mean() {
    let poses = [pose(0.0, 0.1, 0.0), pose(0.0, -0.1, 0.0)];
    let w = [
        Some(wrench(100.0, 0.01, 0.0)),
        Some(wrench(300.0, -0.01, 0.02)),
    ];
    let (p, total) = measured_zmp_world(&w, &[true, true], &poses, 10.0).expect("two feet");
    let expected: Vector2<f64> =
        (100.0 * Vector2::new(0.01, 0.1) + 300.0 * Vector2::new(-0.01, -0.08)) / 400.0;
    assert!((p - expected).norm() < 1e-12, "{p} vs {expected}");
    assert_eq!(total, 400.0);
    assert!(measured_zmp_world(&w, &[false, false], &poses, 10.0).is_none());
    let light = [Some(wrench(5.0, 0.0, 0.0)), Some(wrench(8.0, 0.0, 0.0))];
    assert!(measured_zmp_world(&light, &[true, true], &poses, 10.0).is_none());
}

#[test]
fn below_the_total_force_threshold_the_zmp_is_invalid() {
    let mut st = stabiliser(&StabiliserSpec::default());
    let mut s = sample();
    // 20 % of 314 N is 63 N: 2 × 25 N is below.
    let m = Measurement {
        sole_wrench: [Some(wrench(25.0, 0.0, 0.0)), Some(wrench(25.0, 0.0, 0.0))],
        contact: [Some(true); 2],
        world_q_pelvis: None,
    };
    st.step(&m, &mut s);
    assert!(!st.report().zmp_valid);
    assert!(st.report().zmp_measured_world_m.x.is_nan());
    assert_eq!(st.report().normal_force_n, 50.0);
    st.step(&standing(0.0), &mut sample());
    assert!(st.report().zmp_valid);
    assert_eq!(st.report().support_measured, Some(Support::Double));
}

#[test]
fn measured_support_has_hysteresis_and_obeys_the_contact_flag() {
    let mut feet = LoadedFeet::default();
    let contact = [Some(true), Some(true)];
    feet.update(&contact, &[Some(50.0), Some(30.0)], 40.0, 20.0);
    assert_eq!(feet.loaded, [true, false]);
    // 30 N is inside the band: both keep their state.
    feet.update(&contact, &[Some(30.0), Some(30.0)], 40.0, 20.0);
    assert_eq!(feet.loaded, [true, false]);
    feet.update(&contact, &[Some(10.0), Some(45.0)], 40.0, 20.0);
    assert_eq!(feet.loaded, [false, true]);
    feet.update(
        &[Some(true), Some(false)],
        &[Some(100.0), Some(100.0)],
        40.0,
        20.0,
    );
    assert_eq!(feet.loaded, [true, false]);
    feet.update(&[Some(true), None], &[None, Some(f64::NAN)], 40.0, 20.0);
    assert_eq!(feet.loaded, [true, false]);
}

/// Steps `n` ticks under a constant measured ZMP `ahead_m` ahead of the reference.
fn run_constant(st: &mut Stabiliser, ahead_m: f64, n: usize) -> Vec<Vector3<f64>> {
    (0..n)
        .map(|_| {
            let mut s = sample();
            st.step(&standing(ahead_m), &mut s);
            st.report().com_offset_m
        })
        .collect()
}

#[test]
fn step_response_settles_to_f_over_k_within_the_limits() {
    let spec = StabiliserSpec::default();
    let mut st = stabiliser(&spec);
    let ahead = 0.02;
    let offsets = run_constant(&mut st, ahead, 1000);
    let f = spec.mass_kg * 9.81 * ahead / ZC;
    let expected = f / spec.stiffness_n_m;
    let last = offsets.last().expect("ran").x;
    assert!((last - expected).abs() < 1e-4, "{last} vs {expected}");
    // ζ = 1: no overshoot worth the name, and every offset inside the limit.
    assert!(offsets
        .iter()
        .all(|o| o.x <= expected * 1.02 && o.x.abs() <= spec.max_offset_m));
    assert!(offsets.iter().all(|o| o.y == 0.0 && o.z == 0.0));
    // A large error saturates at the limit, not beyond.
    let mut st = stabiliser(&spec);
    let offsets = run_constant(&mut st, 0.5, 1000);
    assert!(offsets.iter().all(|o| o.x.abs() <= spec.max_offset_m));
    assert_eq!(offsets.last().expect("ran").x, spec.max_offset_m);
}

#[test]
fn a_zmp_ahead_of_its_reference_accelerates_the_com_forward() {
    let mut st = stabiliser(&StabiliserSpec::default());
    let offsets = run_constant(&mut st, 0.02, 3);
    assert!(
        offsets[0].x > 0.0 && offsets[1].x > offsets[0].x,
        "{offsets:?}"
    );
    // The pelvis moves with it: the feet are further back in the pelvis frame.
    let (planned, mut moved) = (sample(), sample());
    let mut st = stabiliser(&StabiliserSpec::default());
    for _ in 0..20 {
        moved = planned;
        st.step(&standing(0.02), &mut moved);
    }
    let dx = st.report().com_offset_m.x;
    assert!(dx > 0.0);
    assert!((moved.world_T_pelvis.translation.x - dx).abs() < 1e-15);
    for leg in 0..2 {
        let d = moved.pelvis_T_sole_des[leg].translation.vector
            - planned.pelvis_T_sole_des[leg].translation.vector;
        assert!((d - Vector3::new(-dx, 0.0, 0.0)).norm() < 1e-12, "{d}");
    }
    // In y too: a ZMP to the right of its reference moves the CoM right.
    let mut st = stabiliser(&StabiliserSpec::default());
    let mut m = standing(0.0);
    m.sole_wrench = [
        Some(wrench(157.0, 0.0, -0.02)),
        Some(wrench(157.0, 0.0, -0.02)),
    ];
    st.step(&m, &mut sample());
    assert!(st.report().com_offset_m.y < 0.0);
}

#[test]
fn disabled_the_offset_stays_zero_and_the_sample_is_untouched() {
    let spec = StabiliserSpec {
        enabled: false,
        ..StabiliserSpec::default()
    };
    let mut st = stabiliser(&spec);
    let mut m = standing(0.05);
    m.world_q_pelvis = Some(*UnitQuaternion::from_euler_angles(0.1, 0.0, 0.0).quaternion());
    for _ in 0..50 {
        let mut s = sample();
        st.step(&m, &mut s);
        assert_eq!(s, sample());
        assert_eq!(st.report().com_offset_m, Vector3::zeros());
    }
    // Still reported.
    assert!(st.report().zmp_valid && (st.report().pelvis_roll_measured_rad - 0.1).abs() < 1e-12);
    assert!(!st.report().tilt_applied);
}

#[test]
fn without_a_valid_measurement_the_offset_decays_to_zero() {
    let mut st = stabiliser(&StabiliserSpec::default());
    run_constant(&mut st, 0.03, 300);
    let held = st.report().com_offset_m.x;
    assert!(held > 0.005);
    let mut nan = standing(0.0);
    nan.sole_wrench[0] = Some(SoleWrench {
        force_n: Vector3::new(0.0, 0.0, f64::NAN),
        torque_n_m: Vector3::zeros(),
    });
    let mut previous = held;
    for i in 0..1000 {
        let m = match i % 3 {
            0 => Measurement::default(),
            1 => nan,
            _ => Measurement {
                sole_wrench: [None, Some(wrench(300.0, 0.1, 0.0))],
                ..Measurement::default()
            },
        };
        let mut s = sample();
        st.step(&m, &mut s);
        assert!(!st.report().zmp_valid, "tick {i}");
        let x = st.report().com_offset_m.x;
        assert!(x <= previous + 1e-12 && x >= -1e-6, "tick {i}: {x}");
        previous = x;
    }
    assert!(previous.abs() < 1e-5, "{previous}");
}

#[test]
fn vertical_compliance_lowers_the_pelvis_on_overload_only() {
    let spec = StabiliserSpec {
        vertical: true,
        ..StabiliserSpec::default()
    };
    let mut st = stabiliser(&spec);
    let mut over = standing(0.0);
    over.sole_wrench[1] = Some(wrench(500.0, 0.0, 0.0));
    let mut s = sample();
    for _ in 0..400 {
        s = sample();
        st.step(&over, &mut s);
    }
    let z = st.report().com_offset_m.z;
    assert!(z < 0.0 && z >= -spec.max_vertical_offset_m, "{z}");
    assert!((s.world_T_pelvis.translation.z - (0.477 + z)).abs() < 1e-12);
    // The foot rises in the pelvis frame: the legs shorten.
    assert!(s.pelvis_T_sole_des[0].translation.z > sample().pelvis_T_sole_des[0].translation.z);
    let mut st = stabiliser(&spec);
    for _ in 0..100 {
        st.step(&standing(0.0), &mut sample());
    }
    assert_eq!(st.report().com_offset_m.z, 0.0);
}

/// A planned sample with heading `yaw` and the stabiliser's step on an IMU that
/// reads `roll`, `pitch` (and a yaw it must ignore).
fn tilted(
    spec: &StabiliserSpec,
    swing_leg: Option<usize>,
    q: Quaternion<f64>,
) -> (GaitSample, GaitSample, StabiliserReport) {
    let mut st = stabiliser(spec);
    let mut planned = sample();
    planned.swing_leg = swing_leg;
    planned.world_T_pelvis.rotation = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.3);
    write_relative_frames(&mut planned);
    // Standing with the ZMP on its reference: no CoM offset, the tilt alone.
    let m = Measurement {
        world_q_pelvis: Some(q),
        ..standing(0.0)
    };
    let mut s = planned;
    st.step(&m, &mut s);
    (planned, s, *st.report())
}

/// `s`'s reference of `leg` is `planned`'s world sole seen from a pelvis turned by
/// roll, pitch and the planned yaw 0.3.
fn seen_tilted(planned: &GaitSample, s: &GaitSample, leg: usize, roll: f64, pitch: f64) -> bool {
    let r = UnitQuaternion::from_euler_angles(roll, pitch, 0.3);
    let world = planned.world_T_sole_des[leg];
    let rel = world.translation.vector - planned.world_T_pelvis.translation.vector;
    let expected = r.inverse_transform_vector(&rel);
    let rot = r.inverse() * world.rotation;
    (s.pelvis_T_sole_des[leg].translation.vector - expected).norm() < 1e-12
        && s.pelvis_T_sole_des[leg].rotation.angle_to(&rot) < 1e-12
}

#[test]
fn measured_tilt_rotates_the_pelvis_frame_references() {
    let (roll, pitch) = (0.05, -0.08);
    let q = *UnitQuaternion::from_euler_angles(roll, pitch, 1.0).quaternion();
    let both = StabiliserSpec {
        measured_tilt_swing_only: false,
        ..StabiliserSpec::default()
    };
    let (planned, s, report) = tilted(&both, None, q);
    assert!(report.tilt_applied);
    assert!((report.pelvis_roll_measured_rad - roll).abs() < 1e-12);
    assert!((report.pelvis_pitch_measured_rad - pitch).abs() < 1e-12);
    for leg in 0..2 {
        assert!(seen_tilted(&planned, &s, leg, roll, pitch), "leg {leg}");
        // The sole stays where it is in the world: pelvis ∘ relative = world.
        let back = s.world_T_pelvis * s.pelvis_T_sole_des[leg];
        let world = planned.world_T_sole_des[leg];
        assert!((back.translation.vector - world.translation.vector).norm() < 1e-12);
        assert!(back.rotation.angle_to(&world.rotation) < 1e-12);
    }
    // Default: the swinging foot alone; the support foot keeps the planned frame.
    let (planned, s, report) = tilted(&StabiliserSpec::default(), Some(1), q);
    assert!(report.tilt_applied);
    assert!(seen_tilted(&planned, &s, 1, roll, pitch));
    assert_eq!(s.pelvis_T_sole_des[0], planned.pelvis_T_sole_des[0]);
    assert_eq!(s.world_T_pelvis, planned.world_T_pelvis);
    let (planned, s, report) = tilted(&StabiliserSpec::default(), None, q);
    assert!(!report.tilt_applied);
    assert_eq!(s.pelvis_T_sole_des, planned.pelvis_T_sole_des);
    // Switched off, or an IMU quaternion that is not unit: the planned frame.
    let off = StabiliserSpec {
        use_measured_tilt: false,
        ..both.clone()
    };
    let (planned, s, report) = tilted(&off, Some(1), q);
    assert!(!report.tilt_applied && (report.pelvis_roll_measured_rad - roll).abs() < 1e-12);
    assert_eq!(s.pelvis_T_sole_des, planned.pelvis_T_sole_des);
    // Without the wrenches (a HAL with no F/T): the plan.
    let mut st = stabiliser(&both);
    let mut s = planned;
    st.step(
        &Measurement {
            world_q_pelvis: Some(q),
            ..Measurement::default()
        },
        &mut s,
    );
    assert!(
        !st.report().tilt_applied && (st.report().pelvis_roll_measured_rad - roll).abs() < 1e-12
    );
    assert_eq!(s, planned);
    let (planned, s, report) = tilted(&both, Some(1), Quaternion::new(1.0, 0.2, 0.0, 0.0));
    assert!(!report.tilt_applied && report.pelvis_roll_measured_rad.is_nan());
    for leg in 0..2 {
        let d = s.pelvis_T_sole_des[leg].translation.vector
            - planned.pelvis_T_sole_des[leg].translation.vector;
        assert!(d.norm() < 1e-15);
    }
}

#[test]
fn default_mass_is_the_urdf_total() {
    let urdf = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/coman.urdf"),
    )
    .expect("urdf");
    let robot = urdf_rs::read_from_string(&urdf).expect("parse");
    let total: f64 = robot.links.iter().map(|l| l.inertial.mass.value).sum();
    assert!((total - COMAN_MASS_KG).abs() < 1e-3, "{total}");
    assert_eq!(StabiliserSpec::default().mass_kg, COMAN_MASS_KG);
}

fn any_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -2000.0..2000.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
    ]
}

fn any_wrench() -> impl Strategy<Value = Option<SoleWrench>> {
    proptest::option::of(
        proptest::array::uniform6(any_value()).prop_map(|v| SoleWrench {
            force_n: Vector3::new(v[0], v[1], v[2]),
            torque_n_m: Vector3::new(v[3], v[4], v[5]),
        }),
    )
}

proptest! {
    /// Whatever the sensors say, the offset and its rate stay inside the limits and
    /// finite, and the sample stays finite.
    #[test]
    fn offsets_stay_bounded(
        ticks in proptest::collection::vec((any_wrench(), any_wrench(), any::<u8>(),
            proptest::array::uniform4(any_value())), 1..200),
        vertical in any::<bool>(),
    ) {
        let spec = StabiliserSpec { vertical, ..StabiliserSpec::default() };
        let mut st = stabiliser(&spec);
        for (l, r, c, q) in ticks {
            let m = Measurement {
                sole_wrench: [l, r],
                contact: [c & 1 != 0, c & 2 != 0].map(|b| (c & 4 != 0).then_some(b)),
                world_q_pelvis: Some(Quaternion::new(q[0], q[1], q[2], q[3])),
            };
            let mut s = sample();
            st.step(&m, &mut s);
            let o = st.report().com_offset_m;
            prop_assert!(o.x.abs() <= spec.max_offset_m && o.y.abs() <= spec.max_offset_m);
            prop_assert!(o.z <= 0.0 && o.z >= -spec.max_vertical_offset_m);
            prop_assert!(s.pelvis_T_sole_des.iter().all(|p| p.translation.vector.iter().all(|v| v.is_finite())));
            prop_assert!(s.pelvis_twist_sole_des.iter().all(|t| t.iter().all(|v| v.is_finite())));
        }
    }
}

/// Whole cross-legged runs of the generator: measured, the stabiliser moves the
/// pelvis and leaves the world soles as planned; switched off, or never measured,
/// every sample is the plan.
#[test]
fn in_the_generator_only_the_pelvis_frame_references_move() {
    use crate::gait::{load_scenario_named, scenarios_dir, GaitGenerator};
    let spec = load_scenario_named(&scenarios_dir(), "cross_legged").expect("scenario");
    let run = |enabled: bool, measured: bool| {
        let mut spec = spec.clone();
        spec.stabiliser.enabled = enabled;
        let mut g = GaitGenerator::new(&spec).expect("generator");
        let mut s = GaitSample::default();
        let mut out = Vec::new();
        while !g.finished() {
            if measured {
                // Both feet loaded, the CoP 15 mm ahead of each sole's origin.
                g.measure(&standing(0.015));
            }
            g.step(&mut s);
            out.push((s, *g.stabiliser().report()));
        }
        out
    };
    let plan = run(true, false);
    let off = run(false, true);
    let on = run(true, true);
    assert!(plan.iter().zip(&off).all(|(a, b)| a.0 == b.0));
    assert!(plan.iter().all(|(_, r)| r.com_offset_m == Vector3::zeros()));
    let mut moved = 0;
    for ((p, _), (s, r)) in plan.iter().zip(&on) {
        assert_eq!(p.world_T_sole_des, s.world_T_sole_des);
        let d = s.world_T_pelvis.translation.vector - p.world_T_pelvis.translation.vector;
        assert!((d - r.com_offset_m).norm() < 1e-12);
        moved += usize::from(r.com_offset_m.norm() > 1e-3);
    }
    assert!(moved > on.len() / 2, "{moved} of {}", on.len());
}
