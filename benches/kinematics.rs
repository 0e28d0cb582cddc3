//! Kinematics stage benches: forward kinematics + both sole Jacobians, a point Jacobian,
//! and the manipulability gradient (eq 16), on the real COMAN URDF.
//!
//! Inputs are 64 seeded joint vectors within the URDF limits, generated outside the
//! timed closures and cycled through.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Point3;
use sidestep::model::*;

fn config_path(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("config")
        .join(file)
}

/// The legs as `config/robots/coman.toml` lists them.
fn coman_legs() -> [LegSpec; 2] {
    let text = std::fs::read_to_string(config_path("robots/coman.toml")).expect("read coman.toml");
    let value: toml::Value = toml::from_str(&text).expect("parse coman.toml");
    let legs = value["robot"]["legs"].as_array().expect("[[robot.legs]]");
    let spec = |leg: &toml::Value| LegSpec {
        name: leg["name"].as_str().expect("name").to_owned(),
        joints: leg["joints"]
            .as_array()
            .expect("joints")
            .iter()
            .map(|j| j.as_str().expect("joint name").to_owned())
            .collect(),
        sole_frame: leg["sole_frame"].as_str().expect("sole_frame").to_owned(),
        sole_offset: nalgebra::Isometry3::identity(),
    };
    [spec(&legs[0]), spec(&legs[1])]
}

/// Seeded joint vectors within the limits (xorshift64*, no extra dependency).
fn seeded_configurations(model: &RobotModel, count: usize) -> Vec<JointVector> {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut uniform = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    let (lo, hi) = (model.lower_limits_rad(), model.upper_limits_rad());
    (0..count)
        .map(|_| JointVector::from_fn(|i, _| lo[i] + uniform() * (hi[i] - lo[i])))
        .collect()
}

fn kinematics(c: &mut Criterion) {
    let model = RobotModel::from_urdf_file(&config_path("coman.urdf"), "Waist", &coman_legs())
        .expect("COMAN model");
    let configurations = seeded_configurations(&model, 64);
    let mut ws = KinematicsWorkspace::new(&model);
    let calf = model.link_id("RLowLeg").expect("RLowLeg");

    let mut group = c.benchmark_group("kinematics");
    let mut i = 0usize;
    group.bench_function("fk_and_sole_jacobians", |b| {
        b.iter(|| {
            i = (i + 1) % configurations.len();
            forward_kinematics(&model, &mut ws, black_box(&configurations[i]));
            sole_jacobians(&model, &mut ws);
            black_box(ws.sole_jacobian(1)[(0, 6)])
        })
    });

    let mut jacobian = PointJacobian::zeros();
    let p_pelvis = Point3::new(0.02, -0.09, -0.3);
    group.bench_function("point_jacobian", |b| {
        b.iter(|| {
            point_jacobian_to(&model, &ws, calf, black_box(&p_pelvis), &mut jacobian);
            black_box(jacobian[(0, 6)])
        })
    });

    let mut gradient = JointVector::zeros();
    group.bench_function("manipulability_gradient", |b| {
        b.iter(|| {
            i = (i + 1) % configurations.len();
            manipulability_gradient_to(
                &model,
                &mut ws,
                black_box(&configurations[i]),
                &mut gradient,
            );
            black_box(gradient[0])
        })
    });
    group.finish();
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
