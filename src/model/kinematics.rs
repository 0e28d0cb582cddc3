//! Hot path: forward kinematics of every chain link, sole Jacobians and point Jacobians,
//! all in the pelvis frame. Nothing here allocates or panics; ids and leg indices out of
//! range give identity poses and zero Jacobians.

#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};

use super::{JointVector, LinkId, PointJacobian, RobotModel, SoleJacobian, MAX_JOINTS};

/// Every mutable kinematics buffer, sized once from a [`RobotModel`] in [`Self::new`].
///
/// After [`forward_kinematics`] it holds the pose of every chain link and the position
/// and direction of every joint axis in the pelvis frame; after [`sole_jacobians`] the
/// two sole Jacobians.
#[derive(Clone, Debug)]
pub struct KinematicsWorkspace {
    /// `pelvis_T_link[i]`: pose of chain link `i` in the pelvis frame (m, unit quaternion).
    pelvis_T_link: Vec<Isometry3<f64>>,
    /// Joint axis directions (unit) in pelvis axes, joint-vector order.
    axis_pelvis: [Vector3<f64>; MAX_JOINTS],
    /// A point of each joint axis (the joint frame origin) in the pelvis frame (m).
    origin_pelvis: [Point3<f64>; MAX_JOINTS],
    sole_jacobian: [SoleJacobian; 2],
    sole_links: [LinkId; 2],
    /// Each leg's joints in the joint vector (the model's).
    leg_joints: [std::ops::Range<usize>; 2],
    /// Returned for ids out of range.
    identity: Isometry3<f64>,
    /// Returned for leg indices out of range.
    zero_jacobian: SoleJacobian,
}

impl KinematicsWorkspace {
    /// Buffers for `model`, all poses at identity and Jacobians zero until the first
    /// [`forward_kinematics`] / [`sole_jacobians`].
    pub fn new(model: &RobotModel) -> Self {
        Self {
            pelvis_T_link: vec![Isometry3::identity(); model.links.len()],
            axis_pelvis: [Vector3::zeros(); MAX_JOINTS],
            origin_pelvis: [Point3::origin(); MAX_JOINTS],
            sole_jacobian: [SoleJacobian::zeros(); 2],
            sole_links: model.sole_links,
            leg_joints: [model.leg_joints(0), model.leg_joints(1)],
            identity: Isometry3::identity(),
            zero_jacobian: SoleJacobian::zeros(),
        }
    }

    /// Pose of a chain link in the pelvis frame; identity for an id out of range.
    pub fn pelvis_T_link(&self, id: LinkId) -> &Isometry3<f64> {
        self.pelvis_T_link
            .get(usize::from(id.0))
            .unwrap_or(&self.identity)
    }

    /// Pose of `leg`'s sole frame in the pelvis frame; identity for a leg other than 0, 1.
    pub fn pelvis_T_sole(&self, leg: usize) -> &Isometry3<f64> {
        match self.sole_links.get(leg) {
            Some(&id) => self.pelvis_T_link(id),
            None => &self.identity,
        }
    }

    /// Sole Jacobian of `leg` (valid after [`sole_jacobians`]); zero for a leg other
    /// than 0, 1.
    pub fn sole_jacobian(&self, leg: usize) -> &SoleJacobian {
        self.sole_jacobian.get(leg).unwrap_or(&self.zero_jacobian)
    }

    /// Indices of `leg`'s joints in the joint vector (the model's); empty for a leg
    /// other than 0, 1.
    pub fn leg_joint_range(&self, leg: usize) -> std::ops::Range<usize> {
        self.leg_joints.get(leg).cloned().unwrap_or(0..0)
    }

    /// Origin of joint `joint`'s frame (a point on its axis) in the pelvis frame (m);
    /// the pelvis origin for an index out of range.
    pub fn joint_origin_pelvis(&self, joint: usize) -> Point3<f64> {
        self.origin_pelvis
            .get(joint)
            .copied()
            .unwrap_or_else(Point3::origin)
    }
}

/// Poses of every chain link and joint axis in the pelvis frame at joint positions `q`
/// (rad). Non-finite `q` gives non-finite poses, never a panic.
pub fn forward_kinematics(model: &RobotModel, ws: &mut KinematicsWorkspace, q: &JointVector) {
    if let Some(base) = ws.pelvis_T_link.first_mut() {
        *base = Isometry3::identity();
    }
    // Parents come before children (construction order), so one pass suffices.
    for (i, link) in model.links.iter().enumerate().skip(1) {
        let pelvis_T_parent = ws
            .pelvis_T_link
            .get(link.parent)
            .copied()
            .unwrap_or(ws.identity);
        let mut pelvis_T_child = pelvis_T_parent * link.parent_T_joint;
        if let Some(joint) = &link.joint {
            if let (Some(axis), Some(origin)) = (
                ws.axis_pelvis.get_mut(joint.index),
                ws.origin_pelvis.get_mut(joint.index),
            ) {
                *axis = pelvis_T_child.rotation * joint.axis.into_inner();
                *origin = Point3::from(pelvis_T_child.translation.vector);
            }
            let angle_rad = q.get(joint.index).copied().unwrap_or(0.0);
            let joint_rotation = UnitQuaternion::from_axis_angle(&joint.axis, angle_rad);
            // Rotating about the joint frame's own origin leaves the translation as is.
            pelvis_T_child.rotation *= joint_rotation;
        }
        if let Some(slot) = ws.pelvis_T_link.get_mut(i) {
            *slot = pelvis_T_child;
        }
    }
}

/// Fills `out` with the linear Jacobian of the point `p_pelvis` (pelvis frame, m) rigidly
/// attached to `link`, at the configuration of the last [`forward_kinematics`]:
/// column j is `z_j × (p − o_j)` for the joints that move `link`, zero otherwise.
/// A base link or an id out of range gives zeros.
pub fn point_jacobian_to(
    model: &RobotModel,
    ws: &KinematicsWorkspace,
    link: LinkId,
    p_pelvis: &Point3<f64>,
    out: &mut PointJacobian,
) {
    // A slice fill is one memset; nalgebra's `fill` walks the entries one by one.
    out.as_mut_slice().fill(0.0);
    let Some(chain_link) = model.links.get(usize::from(link.0)) else {
        return;
    };
    let Some(leg) = chain_link.leg else {
        return;
    };
    let Some(range) = ws.leg_joints.get(leg) else {
        return;
    };
    let joints = ws.axis_pelvis.iter().zip(&ws.origin_pelvis).enumerate();
    // j < MAX_JOINTS: it enumerates the capacity-sized axis arrays.
    for (j, (axis, origin)) in joints
        .skip(range.start)
        .take(chain_link.joints_above.min(range.len()))
    {
        out.set_column(j, &axis.cross(&(p_pelvis - origin)));
    }
}

/// Both 6 × capacity sole Jacobians (linear velocity of the sole frame origin, then angular
/// velocity, pelvis axes; zero columns for the other leg). Needs [`forward_kinematics`].
pub fn sole_jacobians(model: &RobotModel, ws: &mut KinematicsWorkspace) {
    for leg in 0..2 {
        let p_sole = match model.sole_links.get(leg) {
            Some(&id) => Point3::from(ws.pelvis_T_link(id).translation.vector),
            None => Point3::origin(),
        };
        let (axes, origins) = (&ws.axis_pelvis, &ws.origin_pelvis);
        let (Some(jacobian), Some(range)) = (ws.sole_jacobian.get_mut(leg), ws.leg_joints.get(leg))
        else {
            continue;
        };
        jacobian.as_mut_slice().fill(0.0);
        for (j, (axis, origin)) in axes
            .iter()
            .zip(origins)
            .enumerate()
            .skip(range.start)
            .take(range.len())
        {
            let linear = axis.cross(&(p_sole - origin));
            jacobian.fixed_view_mut::<3, 1>(0, j).copy_from(&linear);
            jacobian.fixed_view_mut::<3, 1>(3, j).copy_from(axis);
        }
    }
}
