//! Pair-distance benches: the 7 COMAN self-collision pairs at the walking stance, then
//! 7 + 3k pairs with k obstacles (swing foot, calf and thigh against each), k = 0…16.
//!
//! Volumes are the literals of `config/robots/coman.toml`. The legs are placed by a planar
//! forward kinematics of the stance (HipSag, KneeSag, AnkSag) = (−25°, 50°, −25°) with the
//! URDF offsets (hip 0.023 + 0.0496 m from the pelvis in y, thigh 0.1024 + 0.1234 m, shank
//! 0.201 m); the left leg swings, the right supports, and obstacles are bars in the right
//! sole frame. Poses are fixed and built outside the timed closures.
//! Register with `[[bench]] name = "distances" harness = false`.

#![allow(non_snake_case)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use sidestep::collision::{pair_geometry_to, CollisionVolume, PairGeometry, VolumeShape};

const STANCE_HIP_SAG_RAD: f64 = -0.4363323;
const STANCE_KNEE_SAG_RAD: f64 = 0.8726646;
const STANCE_ANK_SAG_RAD: f64 = -0.4363323;
const OBSTACLE_COUNTS: [usize; 6] = [0, 1, 2, 4, 8, 16];
/// The paper's obstacle: a 0.02 × 0.04 × 0.18 m box.
const BAR_HALF_EXTENTS_M: [f64; 3] = [0.01, 0.02, 0.09];

/// Link frames of one leg in the pelvis frame: (thigh = *ThighLowLeg, calf = *LowLeg, foot = *Foot).
struct LegPoses {
    pelvis_T_thigh: Isometry3<f64>,
    pelvis_T_calf: Isometry3<f64>,
    pelvis_T_foot: Isometry3<f64>,
}

fn pitch(angle_rad: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), angle_rad),
    )
}

/// Stance pose of one leg; `side` is +1 for the left leg, −1 for the right.
fn leg_poses(side: f64) -> LegPoses {
    let pelvis_T_thigh = Isometry3::translation(0.0, side * 0.023, 0.0)
        * pitch(STANCE_HIP_SAG_RAD)
        * Isometry3::translation(0.0, side * 0.0496, -0.1024);
    let pelvis_T_calf =
        pelvis_T_thigh * Isometry3::translation(0.0, 0.0, -0.1234) * pitch(STANCE_KNEE_SAG_RAD);
    let pelvis_T_foot =
        pelvis_T_calf * Isometry3::translation(0.0, 0.0, -0.201) * pitch(STANCE_ANK_SAG_RAD);
    LegPoses {
        pelvis_T_thigh,
        pelvis_T_calf,
        pelvis_T_foot,
    }
}

/// The four segments of one leg (the same literals for both legs: y = 0 in the link frames).
struct LegVolumes {
    thigh: CollisionVolume,
    calf: CollisionVolume,
    ankle: CollisionVolume,
    foot: CollisionVolume,
}

fn capsule(a_m: [f64; 3], b_m: [f64; 3], radius_m: f64) -> CollisionVolume {
    CollisionVolume::new(&VolumeShape::Capsule {
        a_m: Point3::from(a_m),
        b_m: Point3::from(b_m),
        radius_m,
    })
    .expect("config volume")
}

fn leg_volumes() -> LegVolumes {
    LegVolumes {
        thigh: capsule([0.0, 0.0, 0.1024], [0.0, 0.0, -0.1234], 0.045),
        calf: capsule([0.0, 0.0, 0.0], [0.0, 0.0, -0.201], 0.040),
        ankle: capsule([0.0, 0.0, 0.0], [0.0, 0.0, -0.045], 0.030),
        foot: CollisionVolume::new(&VolumeShape::RoundBox {
            center_m: Point3::new(0.01, 0.0, -0.07),
            half_extents_m: Vector3::new(0.05, 0.025, 0.0),
            radius_m: 0.020,
        })
        .expect("config volume"),
    }
}

/// One pair to query: two volumes and the poses of their owning frames.
struct Pair<'a> {
    v1: &'a CollisionVolume,
    pelvis_T_1: Isometry3<f64>,
    v2: &'a CollisionVolume,
    pelvis_T_2: Isometry3<f64>,
}

struct Scene {
    left: LegVolumes,
    right: LegVolumes,
    left_poses: LegPoses,
    right_poses: LegPoses,
    pelvis_T_support_sole: Isometry3<f64>,
    obstacles: Vec<CollisionVolume>,
}

impl Scene {
    fn new(max_obstacles: usize) -> Self {
        let right_poses = leg_poses(-1.0);
        let pelvis_T_support_sole =
            right_poses.pelvis_T_foot * Isometry3::translation(0.0, 0.0, -0.09);
        let half = Vector3::from(BAR_HALF_EXTENTS_M);
        // Bars standing on the floor ahead of the swing foot and beside it, from 1 cm
        // (within the influence distance) outwards, slightly yawed.
        let obstacles = (0..max_obstacles)
            .map(|j| {
                let x_m = 0.10 + 0.03 * (j % 6) as f64;
                let y_m = 0.1452 + 0.04 * ((j / 6) as f64 - 1.0);
                let frame_T_box = Isometry3::from_parts(
                    Translation3::new(x_m, y_m, BAR_HALF_EXTENTS_M[2]),
                    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.1 * j as f64),
                );
                CollisionVolume::new(&VolumeShape::OrientedBox {
                    frame_T_box,
                    half_extents_m: half,
                })
                .expect("obstacle volume")
            })
            .collect();
        Self {
            left: leg_volumes(),
            right: leg_volumes(),
            left_poses: leg_poses(1.0),
            right_poses,
            pelvis_T_support_sole,
            obstacles,
        }
    }

    /// The paper's 7 self-collision pairs, then swing foot, calf and thigh against each of
    /// the first `obstacle_count` obstacles.
    fn pairs(&self, obstacle_count: usize) -> Vec<Pair<'_>> {
        let (l, r) = (&self.left, &self.right);
        let (lp, rp) = (&self.left_poses, &self.right_poses);
        let pair = |v1, pelvis_T_1: &Isometry3<f64>, v2, pelvis_T_2: &Isometry3<f64>| Pair {
            v1,
            pelvis_T_1: *pelvis_T_1,
            v2,
            pelvis_T_2: *pelvis_T_2,
        };
        let mut pairs = vec![
            pair(&l.thigh, &lp.pelvis_T_thigh, &r.thigh, &rp.pelvis_T_thigh),
            pair(&l.calf, &lp.pelvis_T_calf, &r.calf, &rp.pelvis_T_calf),
            pair(&l.calf, &lp.pelvis_T_calf, &r.foot, &rp.pelvis_T_foot),
            pair(&r.calf, &rp.pelvis_T_calf, &l.foot, &lp.pelvis_T_foot),
            pair(&l.ankle, &lp.pelvis_T_foot, &r.foot, &rp.pelvis_T_foot),
            pair(&r.ankle, &rp.pelvis_T_foot, &l.foot, &lp.pelvis_T_foot),
            pair(&l.foot, &lp.pelvis_T_foot, &r.foot, &rp.pelvis_T_foot),
        ];
        for obstacle in self.obstacles.iter().take(obstacle_count) {
            let sole = &self.pelvis_T_support_sole;
            pairs.push(pair(&l.foot, &lp.pelvis_T_foot, obstacle, sole));
            pairs.push(pair(&l.calf, &lp.pelvis_T_calf, obstacle, sole));
            pairs.push(pair(&l.thigh, &lp.pelvis_T_thigh, obstacle, sole));
        }
        pairs
    }
}

fn query_all(pairs: &[Pair<'_>], out: &mut [PairGeometry]) -> usize {
    let mut degenerate = 0;
    for (pair, geometry) in pairs.iter().zip(out.iter_mut()) {
        degenerate += usize::from(pair_geometry_to(
            pair.v1,
            &pair.pelvis_T_1,
            pair.v2,
            &pair.pelvis_T_2,
            geometry,
        ));
    }
    degenerate
}

fn bench_pair_kinds(c: &mut Criterion) {
    let scene = Scene::new(1);
    let pairs = scene.pairs(1);
    let mut group = c.benchmark_group("pair_kind");
    let named = [
        ("capsule_capsule", 0),
        ("capsule_round_box", 2),
        ("round_box_round_box", 6),
        ("round_box_oriented_box", 7),
        ("capsule_oriented_box", 8),
    ];
    for (name, index) in named {
        let pair = &pairs[index];
        let mut out = PairGeometry::default();
        group.bench_function(name, |b| {
            b.iter(|| {
                pair_geometry_to(
                    black_box(pair.v1),
                    black_box(&pair.pelvis_T_1),
                    black_box(pair.v2),
                    black_box(&pair.pelvis_T_2),
                    &mut out,
                )
            })
        });
    }
    // Overlapping cores: the separating-axis path plus the backed-off witness query.
    let foot = &scene.left.foot;
    let inside = scene.right_poses.pelvis_T_foot * Isometry3::translation(0.01, 0.005, -0.07);
    let bar = CollisionVolume::new(&VolumeShape::OrientedBox {
        frame_T_box: Isometry3::identity(),
        half_extents_m: Vector3::from(BAR_HALF_EXTENTS_M),
    })
    .expect("obstacle volume");
    let mut out = PairGeometry::default();
    group.bench_function("round_box_oriented_box_cores_overlap", |b| {
        b.iter(|| {
            pair_geometry_to(
                black_box(foot),
                black_box(&scene.right_poses.pelvis_T_foot),
                black_box(&bar),
                black_box(&inside),
                &mut out,
            )
        })
    });
    group.finish();
}

fn bench_pair_counts(c: &mut Criterion) {
    let max_obstacles = OBSTACLE_COUNTS.iter().copied().max().unwrap_or(0);
    let scene = Scene::new(max_obstacles);
    let mut group = c.benchmark_group("pairs_7_plus_3k");
    for k in OBSTACLE_COUNTS {
        let pairs = scene.pairs(k);
        let mut out = vec![PairGeometry::default(); pairs.len()];
        group.throughput(Throughput::Elements(pairs.len() as u64));
        group.bench_with_input(BenchmarkId::from_parameter(k), &pairs, |b, pairs| {
            b.iter(|| query_all(black_box(pairs), &mut out))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_pair_kinds, bench_pair_counts);
criterion_main!(benches);
