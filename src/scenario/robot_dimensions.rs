//! A controller model's body dimensions for the scenario scaling rule
//! (`gait::scaling`), and the scenario as that robot walks it. Setup code only.

// `a_T_b` names a transform taking b-frame coordinates to a-frame.
#![allow(non_snake_case)]

use crate::collision::VolumeShape;
use crate::control::ControllerModel;
use crate::gait::scaling::{scale_scenario, BodyDimensions};
use crate::gait::{validate, FootRectangle, ScenarioSpec};
use crate::model::{forward_kinematics, JointVector, KinematicsWorkspace};

/// The robot's legs, stance and foot, measured on its kinematic model.
pub fn body_dimensions(model: &ControllerModel) -> Result<BodyDimensions, String> {
    let robot = &model.robot;
    let mut ws = KinematicsWorkspace::new(robot);
    forward_kinematics(robot, &mut ws, &JointVector::zeros());
    let straight_m = [0, 1].map(|leg| {
        let hip = ws.joint_origin_pelvis(robot.leg_joints(leg).start);
        hip.z - ws.pelvis_T_sole(leg).translation.vector.z
    });
    forward_kinematics(robot, &mut ws, &model.stance_rad);
    let soles = [0, 1].map(|leg| ws.pelvis_T_sole(leg).translation.vector);
    let foot = foot_rectangle(model, &ws)?;
    Ok(BodyDimensions {
        leg_length_m: 0.5 * (straight_m[0] + straight_m[1]),
        stance_spacing_m: (soles[0].y - soles[1].y).abs(),
        stance_pelvis_height_m: -0.5 * (soles[0].z + soles[1].z),
        foot,
    })
}

/// The right foot's round box in its sole frame at the stance: the sole rectangle.
fn foot_rectangle(
    model: &ControllerModel,
    ws: &KinematicsWorkspace,
) -> Result<FootRectangle, String> {
    let leg = 1;
    let segment = model
        .segments
        .get(model.segment_index[leg][model.foot_part])
        .ok_or("no right foot segment")?;
    let VolumeShape::RoundBox {
        center_m,
        half_extents_m,
        radius_m,
    } = segment.volume.shape()
    else {
        return Err(format!(
            "segment {} is not a round box: no sole rectangle to scale the scenarios to",
            segment.name
        ));
    };
    let sole_T_link = ws.pelvis_T_sole(leg).inverse() * ws.pelvis_T_link(segment.link);
    let c = sole_T_link * center_m;
    let (hx, hy, hz) = (half_extents_m.x, half_extents_m.y, half_extents_m.z);
    Ok(FootRectangle {
        x_min_m: c.x - hx - radius_m,
        x_max_m: c.x + hx + radius_m,
        half_width_m: hy + radius_m,
        height_m: 2.0 * (hz + radius_m),
    })
}

/// `spec` (written for COMAN) as `model`'s robot walks it: as written for COMAN,
/// else carried over by the scaling rule and validated again.
pub fn scenario_for_robot(
    spec: &ScenarioSpec,
    model: &ControllerModel,
) -> Result<ScenarioSpec, String> {
    let dims = body_dimensions(model)?;
    if dims.is_coman() {
        return Ok(spec.clone());
    }
    let scaled = scale_scenario(spec, &BodyDimensions::COMAN, &dims);
    let problems = validate(&scaled);
    if problems.is_empty() {
        Ok(scaled)
    } else {
        let list: Vec<String> = problems
            .iter()
            .map(|p| format!("{}: {}", p.key, p.reason))
            .collect();
        Err(format!(
            "scenario {} scaled to this robot is refused: {}",
            spec.name,
            list.join("; ")
        ))
    }
}
