//! World poses of the leg volumes and obstacle boxes at a recorded tick, for the
//! snapshots: world_T_link = world_T_pelvis (recorded) · pelvis_T_link (FK at the
//! recorded joint angles). Offline code: allocates freely.

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion};

use crate::config::schema::SegmentSection;
use crate::control::ControllerModel;
use crate::model::{forward_kinematics, joint_vector_from, KinematicsWorkspace};
use crate::scenario::TickRecord;

/// Core points (link frame, m) and radius of a segment's volume; `None` for an unknown kind.
fn volume_core(s: &SegmentSection) -> Option<(Vec<Point3<f64>>, f64)> {
    let p = |v: [f64; 3]| Point3::new(v[0], v[1], v[2]);
    match s.kind.as_str() {
        "capsule" => Some((vec![p(s.a_m?), p(s.b_m?)], s.radius_m)),
        "round_box" => {
            let (c, h) = (s.center_m?, s.half_extents_m?);
            let corners = (0..8)
                .map(|i| {
                    let sign = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
                    Point3::new(
                        c[0] + sign(1) * h[0],
                        c[1] + sign(2) * h[1],
                        c[2] + sign(4) * h[2],
                    )
                })
                .collect();
            Some((corners, s.radius_m))
        }
        _ => None,
    }
}

/// Pose of the pelvis in the world at a record.
pub(crate) fn world_t_pelvis(r: &TickRecord) -> Isometry3<f64> {
    let [w, x, y, z] = r.pelvis_quat;
    Isometry3::from_parts(
        Translation3::new(r.pelvis_m[0], r.pelvis_m[1], r.pelvis_m[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
    )
}

/// World-frame core points, radius and leg of every volume at record `r`.
pub(crate) fn world_volumes(
    model: &ControllerModel,
    segments: &[SegmentSection],
    ws: &mut KinematicsWorkspace,
    r: &TickRecord,
) -> Vec<(usize, Vec<Point3<f64>>, f64)> {
    forward_kinematics(&model.robot, ws, &joint_vector_from(&r.q_rad));
    let world_t_pelvis = world_t_pelvis(r);
    segments
        .iter()
        .filter_map(|s| {
            let link = model.robot.link_id(&s.link)?;
            let leg = model
                .segments
                .iter()
                .find(|g| g.name == s.name)
                .map(|g| g.leg)
                .or_else(|| model.robot.link_leg(link))
                .unwrap_or(0);
            let (core, radius_m) = volume_core(s)?;
            let world_t_link = world_t_pelvis * ws.pelvis_T_link(link);
            Some((
                leg,
                core.iter().map(|p| world_t_link * p).collect(),
                radius_m,
            ))
        })
        .collect()
}

/// The 8 corners of an obstacle box in the world (m).
pub(crate) fn box_corners(o: &crate::gait::ObstacleBox) -> Vec<Point3<f64>> {
    let (t, h) = (o.world_t_box(), o.half_extents_m());
    (0..8)
        .map(|i| {
            let sign = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
            t * Point3::new(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z)
        })
        .collect()
}
