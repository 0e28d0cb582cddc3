//! Tests of the model against the real COMAN URDF (`config/coman.urdf`) and the leg list
//! of `config/robots/coman.toml`: geometry by hand, Jacobians against central finite
//! differences, and every setup error.
//! Test code only: the module is declared `#[cfg(test)]` in its parent.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::path::PathBuf;
use std::sync::OnceLock;

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use proptest::prelude::*;

use super::*;

/// COMAN's legs: six joints each, twelve in all.
const LEG_JOINTS: usize = 6;
const N_JOINTS: usize = 2 * LEG_JOINTS;

fn config_path(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("config")
        .join(file)
}

/// The two legs as `config/robots/coman.toml` lists them.
pub(super) fn coman_legs() -> [LegSpec; 2] {
    let text = std::fs::read_to_string(config_path("robots/coman.toml")).unwrap();
    let value: toml::Value = toml::from_str(&text).unwrap();
    let legs = value["robot"]["legs"].as_array().unwrap();
    let spec = |leg: &toml::Value| LegSpec {
        name: leg["name"].as_str().unwrap().to_owned(),
        joints: leg["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j.as_str().unwrap().to_owned())
            .collect(),
        sole_frame: leg["sole_frame"].as_str().unwrap().to_owned(),
        sole_offset: nalgebra::Isometry3::identity(),
    };
    [spec(&legs[0]), spec(&legs[1])]
}

pub(super) fn coman_urdf() -> urdf_rs::Robot {
    urdf_rs::read_file(config_path("coman.urdf")).unwrap()
}

/// Index of the joint called `name` in `robot` (the test URDFs have it).
pub(super) fn joint_index(robot: &urdf_rs::Robot, name: &str) -> usize {
    robot.joints.iter().position(|j| j.name == name).unwrap()
}

/// The joint called `name` in `robot`, to edit.
pub(super) fn joint_mut<'a>(robot: &'a mut urdf_rs::Robot, name: &str) -> &'a mut urdf_rs::Joint {
    let i = joint_index(robot, name);
    &mut robot.joints[i]
}

fn coman() -> &'static RobotModel {
    static MODEL: OnceLock<RobotModel> = OnceLock::new();
    MODEL.get_or_init(|| {
        RobotModel::from_urdf_file(&config_path("coman.urdf"), "Waist", &coman_legs()).unwrap()
    })
}

/// Joint positions from fractions in [0, 1] of each joint's range (zero past the
/// fractions given).
fn q_within_limits(model: &RobotModel, fractions: &[f64]) -> JointVector {
    let (lo, hi) = (model.lower_limits_rad(), model.upper_limits_rad());
    JointVector::from_fn(|i, _| match fractions.get(i) {
        Some(f) => lo[i] + f * (hi[i] - lo[i]),
        None => 0.0,
    })
}

fn pose_at(model: &RobotModel, q: &JointVector, link: LinkId) -> Isometry3<f64> {
    let mut ws = KinematicsWorkspace::new(model);
    forward_kinematics(model, &mut ws, q);
    *ws.pelvis_T_link(link)
}

/// Central difference step (rad): truncation ~h², rounding ~1e-16/h, both ≪ 1e-6.
const H: f64 = 1e-5;

/// `q` moved by ±H along joint `j`, for a central difference: (q + H·e_j, q − H·e_j).
fn nudged(q: &JointVector, j: usize) -> (JointVector, JointVector) {
    let mut dq = JointVector::zeros();
    dq[j] = H;
    (q + dq, q - dq)
}

/// A workspace holding the poses and the sole Jacobians at `q`.
fn sole_jacobians_at(model: &RobotModel, q: &JointVector) -> KinematicsWorkspace {
    let mut ws = KinematicsWorkspace::new(model);
    forward_kinematics(model, &mut ws, q);
    sole_jacobians(model, &mut ws);
    ws
}

fn stance(model: &RobotModel) -> JointVector {
    let mut q = JointVector::zeros();
    for leg in 0..2 {
        q[leg * LEG_JOINTS] = (-25.0f64).to_radians();
        q[leg * LEG_JOINTS + 3] = 50.0f64.to_radians();
        q[leg * LEG_JOINTS + 5] = (-25.0f64).to_radians();
    }
    assert!(model.joint_names()[3].contains("KneeSag"));
    q
}

#[test]
fn urdf_rpy_matches_from_euler_angles() {
    let (r, p, y) = (0.3, -0.7, 1.1);
    let expected = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), y)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), p)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), r);
    assert!(UnitQuaternion::from_euler_angles(r, p, y).angle_to(&expected) < 1e-12);
}

#[test]
fn soles_at_zero_are_below_the_hips() {
    // By hand from the URDF: hip y offsets 0.023 + 0.0496 = 0.0726, z from the joint
    // origins 0.1024 + 0.1234 + 0.201 down to the ankle, then 0.09 to the sole.
    let model = coman();
    let mut ws = KinematicsWorkspace::new(model);
    forward_kinematics(model, &mut ws, &JointVector::zeros());
    for (leg, side) in [(0, 1.0), (1, -1.0)] {
        let sole = ws.pelvis_T_sole(leg);
        let expected = Vector3::new(
            0.0,
            side * (0.023 + 0.0496),
            -(0.1024 + 0.1234 + 0.201 + 0.09),
        );
        assert!(
            (sole.translation.vector - expected).norm() < 1e-12,
            "{leg}: {sole}"
        );
        assert!(sole.rotation.angle() < 1e-12);
        assert!((expected.z + 0.5168).abs() < 1e-12);
    }
}

#[test]
fn stance_soles_are_level_about_0_477_below_the_pelvis() {
    let model = coman();
    let mut ws = KinematicsWorkspace::new(model);
    forward_kinematics(model, &mut ws, &stance(model));
    let (thigh_m, shank_m, ankle_to_sole_m) = (0.1024 + 0.1234, 0.201, 0.09);
    let c = 25.0f64.to_radians().cos();
    let s = 25.0f64.to_radians().sin();
    for (leg, side) in [(0, 1.0), (1, -1.0)] {
        let sole = ws.pelvis_T_sole(leg);
        assert!(sole.rotation.angle() < 1e-12, "sole {leg} not level");
        let p = sole.translation.vector;
        assert!((p.z + (thigh_m + shank_m) * c + ankle_to_sole_m).abs() < 1e-12);
        assert!((p.x - (thigh_m - shank_m) * s).abs() < 1e-12);
        assert!((p.y - side * 0.0726).abs() < 1e-12);
        assert!((p.z + 0.477).abs() < 1e-3, "pelvis height {}", -p.z);
    }
}

#[test]
fn limits_and_names_come_from_the_urdf() {
    let model = coman();
    let robot = coman_urdf();
    let legs = coman_legs();
    for (i, name) in model.joint_names().iter().enumerate() {
        assert_eq!(name, &legs[i / LEG_JOINTS].joints[i % LEG_JOINTS]);
        let joint = robot.joints.iter().find(|j| &j.name == name).unwrap();
        assert_eq!(model.lower_limits_rad()[i], joint.limit.lower);
        assert_eq!(model.upper_limits_rad()[i], joint.limit.upper);
        assert_eq!(model.velocity_limits_rad_s()[i], joint.limit.velocity);
    }
    assert_eq!(model.leg_name(0), "left");
    assert_eq!(model.leg_name(1), "right");
    assert_eq!(model.leg_name(2), "");
}

#[test]
fn link_ids_round_trip_and_out_of_range_ids_are_harmless() {
    let model = coman();
    let base = model.link_id("Waist").unwrap();
    assert_eq!(model.link_leg(base), None);
    for (name, leg) in [
        ("LThighLowLeg", 0),
        ("LFoot", 0),
        ("l_sole", 0),
        ("RFoot", 1),
        ("r_sole", 1),
    ] {
        let id = model.link_id(name).unwrap();
        assert_eq!(model.link_name(id), name);
        assert_eq!(model.link_leg(id), Some(leg));
    }
    assert_eq!(model.sole_link(0), model.link_id("l_sole").unwrap());
    assert_eq!(model.sole_link(1), model.link_id("r_sole").unwrap());
    assert_eq!(model.sole_link(7), base);
    assert_eq!(model.link_id("r_toe"), None);
    assert_eq!(model.link_id("nope"), None);

    let ws = sole_jacobians_at(model, &stance(model));
    let bad = LinkId(u16::MAX);
    assert_eq!(model.link_name(bad), "");
    assert_eq!(model.link_leg(bad), None);
    assert_eq!(*ws.pelvis_T_link(bad), Isometry3::identity());
    assert_eq!(*ws.pelvis_T_sole(2), Isometry3::identity());
    assert_eq!(*ws.sole_jacobian(2), SoleJacobian::zeros());
    let mut jac = PointJacobian::repeat(1.0);
    point_jacobian_to(model, &ws, bad, &Point3::origin(), &mut jac);
    assert_eq!(jac, PointJacobian::zeros());
    jac.fill(1.0);
    point_jacobian_to(model, &ws, base, &Point3::new(0.1, 0.2, 0.3), &mut jac);
    assert_eq!(jac, PointJacobian::zeros());
}

#[test]
fn non_finite_q_gives_non_finite_poses_without_panic() {
    let model = coman();
    let mut ws = KinematicsWorkspace::new(model);
    let mut q = stance(model);
    q[3] = f64::NAN;
    q[9] = f64::INFINITY;
    forward_kinematics(model, &mut ws, &q);
    sole_jacobians(model, &mut ws);
    assert!(ws.pelvis_T_sole(0).translation.vector.x.is_nan());
    let mut g = JointVector::repeat(1.0);
    manipulability_gradient_to(model, &mut ws, &q, &mut g);
    assert_eq!(g, JointVector::zeros());
}

#[test]
fn a_base_above_the_pelvis_keeps_the_pelvis_as_a_shared_fixed_link() {
    let mut robot = coman_urdf();
    let base_joint = joint_mut(&mut robot, "base_joint");
    base_joint.origin.xyz.0 = [0.1, -0.2, 0.3];
    base_joint.origin.rpy.0 = [0.2, -0.1, 0.4];
    let base_T_waist = Isometry3::from_parts(
        Vector3::new(0.1, -0.2, 0.3).into(),
        UnitQuaternion::from_euler_angles(0.2, -0.1, 0.4),
    );
    let model = RobotModel::from_urdf(&robot, "base_link", &coman_legs()).unwrap();
    assert_eq!(model.link_leg(model.link_id("Waist").unwrap()), None);
    let q = stance(coman());
    for leg in 0..2 {
        let sole = pose_at(&model, &q, model.sole_link(leg));
        let expected = base_T_waist * pose_at(coman(), &q, coman().sole_link(leg));
        assert!((sole.translation.vector - expected.translation.vector).norm() < 1e-12);
        assert!(sole.rotation.angle_to(&expected.rotation) < 1e-12);
    }
}

proptest! {
    #[test]
    fn sole_jacobians_match_central_differences(fractions in proptest::array::uniform12(0.0f64..1.0)) {
        let model = coman();
        let q = q_within_limits(model, &fractions);
        let ws = sole_jacobians_at(model, &q);
        for leg in 0..2 {
            let sole = model.sole_link(leg);
            for j in 0..N_JOINTS {
                let (q_plus, q_minus) = nudged(&q, j);
                let plus = pose_at(model, &q_plus, sole);
                let minus = pose_at(model, &q_minus, sole);
                let linear = (plus.translation.vector - minus.translation.vector) / (2.0 * H);
                let angular = (plus.rotation * minus.rotation.inverse()).scaled_axis() / (2.0 * H);
                let column = ws.sole_jacobian(leg).column(j);
                let err_linear = (column.fixed_rows::<3>(0) - linear).amax();
                let err_angular = (column.fixed_rows::<3>(3) - angular).amax();
                prop_assert!(err_linear <= 1e-6, "leg {leg} joint {j}: linear error {err_linear}");
                prop_assert!(err_angular <= 1e-6, "leg {leg} joint {j}: angular error {err_angular}");
            }
        }
    }

    #[test]
    fn point_jacobian_matches_central_differences(
        fractions in proptest::array::uniform12(0.0f64..1.0),
        link_pick in 0usize..64,
        offset in proptest::array::uniform3(-0.2f64..0.2),
    ) {
        let model = coman();
        let q = q_within_limits(model, &fractions);
        let link = LinkId((link_pick % model.link_count()) as u16);
        let p_link = Point3::from(offset);
        let mut ws = KinematicsWorkspace::new(model);
        forward_kinematics(model, &mut ws, &q);
        let p_pelvis = ws.pelvis_T_link(link) * p_link;
        let mut jacobian = PointJacobian::zeros();
        point_jacobian_to(model, &ws, link, &p_pelvis, &mut jacobian);
        for j in 0..N_JOINTS {
            let (q_plus, q_minus) = nudged(&q, j);
            let plus = pose_at(model, &q_plus, link) * p_link;
            let minus = pose_at(model, &q_minus, link) * p_link;
            let fd = (plus - minus) / (2.0 * H);
            let err = (jacobian.column(j) - fd).amax();
            prop_assert!(err <= 1e-6, "link {} joint {j}: error {err}", model.link_name(link));
        }
    }

    #[test]
    fn sole_point_jacobian_is_the_linear_part_of_the_sole_jacobian(
        fractions in proptest::array::uniform12(0.0f64..1.0),
    ) {
        let model = coman();
        let q = q_within_limits(model, &fractions);
        let ws = sole_jacobians_at(model, &q);
        for leg in 0..2 {
            let p = Point3::from(ws.pelvis_T_sole(leg).translation.vector);
            let mut jacobian = PointJacobian::zeros();
            point_jacobian_to(model, &ws, model.sole_link(leg), &p, &mut jacobian);
            let err = (jacobian - ws.sole_jacobian(leg).fixed_rows::<3>(0)).amax();
            prop_assert!(err <= 1e-14, "leg {leg}: {err}");
        }
    }

    #[test]
    fn manipulability_gradient_matches_central_differences(
        fractions in proptest::array::uniform12(0.0f64..1.0),
    ) {
        let model = coman();
        let q = q_within_limits(model, &fractions);
        let mut ws = KinematicsWorkspace::new(model);
        let f_at = |ws: &mut KinematicsWorkspace, q: &JointVector| {
            forward_kinematics(model, ws, q);
            sole_jacobians(model, ws);
            manipulability(ws)
        };
        let mut gradient = JointVector::zeros();
        manipulability_gradient_to(model, &mut ws, &q, &mut gradient);
        // The gradient leaves ws at q.
        let f = manipulability(&ws);
        prop_assert_eq!(f, f_at(&mut KinematicsWorkspace::new(model), &q));
        let mut fd = JointVector::zeros();
        for j in 0..N_JOINTS {
            let (q_plus, q_minus) = nudged(&q, j);
            fd[j] = (f_at(&mut ws, &q_plus) - f_at(&mut ws, &q_minus)) / (2.0 * H);
        }
        // |det| has a kink where a leg passes a singularity; FD across it means nothing.
        let near_kink = (0..2).any(|leg| {
            let block = |ws: &KinematicsWorkspace| {
                ws.sole_jacobian(leg).fixed_view::<6, 6>(0, leg * LEG_JOINTS).determinant()
            };
            let d0 = block(&ws);
            (0..N_JOINTS).any(|j| {
                let (q_plus, q_minus) = nudged(&q, j);
                f_at(&mut ws, &q_plus);
                let plus = block(&ws);
                f_at(&mut ws, &q_minus);
                let minus = block(&ws);
                plus.signum() != d0.signum() || minus.signum() != d0.signum()
            })
        });
        prop_assume!(!near_kink);
        let err = (gradient - fd).amax();
        let scale = fd.amax().max(1e-3);
        prop_assert!(err <= 1e-6 * scale, "f {f}: gradient {gradient} vs fd {fd}: error {err}");
    }
}

#[test]
fn manipulability_vanishes_with_straight_legs_and_grows_with_bent_knees() {
    let model = coman();
    let mut ws = sole_jacobians_at(model, &JointVector::zeros());
    assert!(manipulability(&ws).abs() < 1e-12);
    let mut gradient = JointVector::zeros();
    manipulability_gradient_to(model, &mut ws, &stance(model), &mut gradient);
    assert!(manipulability(&ws) > 1e-3);
    // At the stance, bending the knees further raises f (both legs alike).
    for leg in 0..2 {
        assert!(gradient[leg * LEG_JOINTS + 3] > 0.0, "{gradient}");
    }
}

/// Setup errors of the leg chains (`chain.rs`), found while building a `RobotModel`.
mod chain_errors {

    use super::{coman_legs, coman_urdf, joint_index, joint_mut};
    use crate::model::{LegSpec, ModelError, RobotModel};

    fn build(robot: &urdf_rs::Robot, base: &str, legs: &[LegSpec; 2]) -> ModelError {
        RobotModel::from_urdf(robot, base, legs).unwrap_err()
    }

    /// The error for COMAN's leg lists after `edit`, on `robot` below the waist.
    fn build_with_legs(robot: &urdf_rs::Robot, edit: impl FnOnce(&mut [LegSpec; 2])) -> ModelError {
        let mut legs = coman_legs();
        edit(&mut legs);
        build(robot, "Waist", &legs)
    }

    #[test]
    fn wrong_joint_name_is_reported_with_its_leg() {
        let mut legs = coman_legs();
        legs[1].joints[3] = "RKneeSagg".to_owned();
        let err = build(&coman_urdf(), "Waist", &legs);
        assert!(
            matches!(&err, ModelError::JointNotFound { leg, joint } if leg == "right" && joint == "RKneeSagg"),
            "{err}"
        );
    }

    #[test]
    fn misordered_joints_are_reported_with_both_orders() {
        let mut legs = coman_legs();
        legs[0].joints.swap(0, 1);
        let err = build(&coman_urdf(), "Waist", &legs);
        match &err {
            ModelError::WrongOrder {
                leg, listed, chain, ..
            } => {
                assert_eq!(leg, "left");
                assert_eq!(listed, &legs[0].joints);
                assert_eq!(chain, &coman_legs()[0].joints);
            }
            other => panic!("expected WrongOrder, got {other}"),
        }
    }

    #[test]
    fn misordered_urdf_chain_is_reported() {
        // Swap the hip pitch and roll joints' places in the tree: the listed order is then
        // the reverse of the chain's.
        let mut robot = coman_urdf();
        let sag = joint_index(&robot, "LHipSag");
        let lat = joint_index(&robot, "LHipLat");
        let (sag_name, lat_name) = (
            robot.joints[sag].name.clone(),
            robot.joints[lat].name.clone(),
        );
        robot.joints[sag].name = lat_name;
        robot.joints[lat].name = sag_name;
        let err = build(&robot, "Waist", &coman_legs());
        assert!(
            matches!(&err, ModelError::WrongOrder { leg, .. } if leg == "left"),
            "{err}"
        );
    }

    #[test]
    fn other_setup_errors_name_the_culprit() {
        let robot = coman_urdf();
        let legs = coman_legs();

        let err = build_with_legs(&robot, |l| l[0].sole_frame = "l_sool".to_owned());
        assert!(
            matches!(&err, ModelError::SoleFrameMissing { sole, .. } if sole == "l_sool"),
            "{err}"
        );

        let err = build_with_legs(&robot, |l| l[0].joints[0] = "WaistLat".to_owned());
        assert!(
            matches!(&err, ModelError::JointNotOnChain { joint, .. } if joint == "WaistLat"),
            "{err}"
        );

        let err = build_with_legs(&robot, |l| l[0].joints[5] = "l_sole_joint".to_owned());
        assert!(
            matches!(&err, ModelError::NotRevolute { joint, kind, .. } if joint == "l_sole_joint" && kind == "fixed"),
            "{err}"
        );

        let err = build_with_legs(&robot, |l| l[1].joints[0] = "LHipSag".to_owned());
        assert!(
            matches!(&err, ModelError::DuplicateJoint { leg, joint, other_leg } if leg == "right" && joint == "LHipSag" && other_leg == "left"),
            "{err}"
        );

        // Fewer than 5 or more than 8 joints: refused before the chain is walked.
        let err = build_with_legs(&robot, |l| l[1].joints.truncate(4));
        assert!(
            matches!(
                &err,
                ModelError::WrongJointCount {
                    found: 4,
                    min: 5,
                    max: 8,
                    ..
                }
            ),
            "{err}"
        );
        let err = build_with_legs(&robot, |l| {
            l[1].joints.extend(["X1", "X2", "X3"].map(String::from));
        });
        assert!(
            matches!(&err, ModelError::WrongJointCount { found: 9, .. }),
            "{err}"
        );
        // Five listed of a six-joint chain: the sixth is on the chain but not listed.
        let err = build_with_legs(&robot, |l| {
            l[1].joints.pop();
        });
        assert!(matches!(&err, ModelError::UnlistedJoint { .. }), "{err}");

        // A joint of the other chain (moved out of the right leg's list to avoid a duplicate).
        let err = build_with_legs(&robot, |l| {
            l[1].joints.remove(2);
            l[1].joints.push("LAnkSag".to_owned());
            l[0].joints[5] = "RHipYaw".to_owned();
        });
        assert!(
            matches!(&err, ModelError::JointNotOnChain { leg, .. } if leg == "left"),
            "{err}"
        );

        let mut r = robot.clone();
        joint_mut(&mut r, "l_sole_joint").joint_type = urdf_rs::JointType::Revolute;
        let err = build(&r, "Waist", &legs);
        assert!(
            matches!(&err, ModelError::UnlistedJoint { joint, .. } if joint == "l_sole_joint"),
            "{err}"
        );

        // The torso is not above the legs: the walk reaches the world root instead.
        let err = build(&robot, "DWYTorso", &legs);
        assert!(
            matches!(&err, ModelError::ChainDoesNotReachBase { stopped_at, .. } if stopped_at == "world"),
            "{err}"
        );

        let err = build(&robot, "Pelvis", &legs);
        assert!(matches!(&err, ModelError::BaseLinkMissing { .. }), "{err}");

        let mut r = robot.clone();
        joint_mut(&mut r, "LKneeSag").axis.xyz.0 = [0.0; 3];
        let err = build(&r, "Waist", &legs);
        assert!(
            matches!(&err, ModelError::ZeroAxis { joint, .. } if joint == "LKneeSag"),
            "{err}"
        );

        let mut r = robot.clone();
        joint_mut(&mut r, "RAnkLat").limit.lower = 1.0;
        let err = build(&r, "Waist", &legs);
        assert!(
            matches!(&err, ModelError::InvalidLimits { leg, joint, .. } if leg == "right" && joint == "RAnkLat"),
            "{err}"
        );

        let mut r = robot.clone();
        joint_mut(&mut r, "r_sole_joint").origin.xyz.0[2] = f64::NAN;
        let err = build(&r, "Waist", &legs);
        assert!(
            matches!(&err, ModelError::NonFiniteOrigin { joint, .. } if joint == "r_sole_joint"),
            "{err}"
        );

        let err =
            RobotModel::from_urdf_file(std::path::Path::new("/nonexistent.urdf"), "Waist", &legs)
                .unwrap_err();
        assert!(matches!(&err, ModelError::UrdfRead { .. }), "{err}");
    }

    #[test]
    fn axes_are_normalised() {
        let mut robot = coman_urdf();
        joint_mut(&mut robot, "LKneeSag").axis.xyz.0 = [0.0, 5.0, 0.0];
        let scaled = RobotModel::from_urdf(&robot, "Waist", &coman_legs()).unwrap();
        let knee = scaled
            .links
            .iter()
            .find_map(|l| l.joint.as_ref().filter(|j| j.index == 3))
            .unwrap();
        assert!((knee.axis.norm() - 1.0).abs() < 1e-15);
    }
}
