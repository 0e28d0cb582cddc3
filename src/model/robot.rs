//! The frozen kinematic model: chain links (base first, then each leg base → sole),
//! joint axes, joint limits. Built once from the URDF; read-only afterwards.

use std::path::Path;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use super::chain::{discover_leg, joints_by_child, LegSpec};
use std::ops::Range;

use super::{JointVector, LinkId, ModelError};

/// The revolute joint between a chain link and its parent.
#[derive(Clone, Debug)]
pub(super) struct ChainJoint {
    /// Index in the joint vector (0..n).
    pub(super) index: usize,
    /// Unit axis in the joint frame (= child link frame).
    pub(super) axis: Unit<Vector3<f64>>,
}

/// A link of a leg chain (or the base), with the joint that carries it.
#[derive(Clone, Debug)]
pub(super) struct ChainLink {
    pub(super) name: String,
    /// Index of the parent chain link; always smaller than this link's (0 for the base).
    pub(super) parent: usize,
    /// Joint origin: the joint frame in the parent link frame.
    pub(super) parent_T_joint: Isometry3<f64>,
    /// `None` for a fixed joint (and the base).
    pub(super) joint: Option<ChainJoint>,
    /// 0 left, 1 right; `None` for the base and links shared by both chains.
    pub(super) leg: Option<usize>,
    /// How many of the leg's joints (the first ones, proximal → distal) move this link.
    pub(super) joints_above: usize,
}

/// Where each leg's joints sit in the joint vector: `first[leg]..first[leg] + count[leg]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct LegLayout {
    pub(super) first: [usize; 2],
    pub(super) count: [usize; 2],
}

/// Two leg chains from the base link (the pelvis), frozen after construction.
#[derive(Clone, Debug)]
pub struct RobotModel {
    pub(super) links: Vec<ChainLink>,
    pub(super) sole_links: [LinkId; 2],
    pub(super) layout: LegLayout,
    joint_names: Vec<String>,
    leg_names: [String; 2],
    lower_rad: JointVector,
    upper_rad: JointVector,
    velocity_rad_s: JointVector,
}

fn origin_isometry(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = pose.xyz.0;
    let [roll, pitch, yaw] = pose.rpy.0;
    // URDF rpy is fixed-axis X, then Y, then Z: R = Rz(yaw) Ry(pitch) Rx(roll), which is
    // nalgebra's `from_euler_angles` (checked by a test).
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

impl RobotModel {
    /// Builds the model from a parsed URDF: `base_link` is the pelvis; `legs[0]` is the
    /// left leg (joints 0..n_L), `legs[1]` the right (n_L..n). Limits come from the URDF.
    pub fn from_urdf(
        robot: &urdf_rs::Robot,
        base_link: &str,
        legs: &[LegSpec; 2],
    ) -> Result<Self, ModelError> {
        if !robot.links.iter().any(|l| l.name == base_link) {
            return Err(ModelError::BaseLinkMissing {
                base: base_link.to_owned(),
            });
        }
        let mut first_leg_of: Vec<(&str, &str)> = Vec::new();
        for leg in legs {
            for joint in &leg.joints {
                if let Some((_, other)) = first_leg_of.iter().find(|(j, _)| j == joint) {
                    return Err(ModelError::DuplicateJoint {
                        leg: leg.name.clone(),
                        joint: joint.clone(),
                        other_leg: (*other).to_owned(),
                    });
                }
                first_leg_of.push((joint, &leg.name));
            }
        }

        let by_child = joints_by_child(robot);
        let mut links = vec![ChainLink {
            name: base_link.to_owned(),
            parent: 0,
            parent_T_joint: Isometry3::identity(),
            joint: None,
            leg: None,
            joints_above: 0,
        }];
        let mut lower_rad = JointVector::zeros();
        let mut upper_rad = JointVector::zeros();
        let mut velocity_rad_s = JointVector::zeros();
        let mut sole_index = [0usize; 2];
        let mut layout = LegLayout {
            first: [0; 2],
            count: [0; 2],
        };
        for (leg_index, leg) in legs.iter().enumerate() {
            // Checked by `discover_leg` below: 5..=8 joints per leg, so both fit the
            // vector's capacity.
            layout.first[leg_index] = if leg_index == 0 { 0 } else { layout.count[0] };
            layout.count[leg_index] = leg.joints.len();
            let path = discover_leg(robot, &by_child, base_link, leg)?;
            let mut parent = 0usize;
            let mut joints_above = 0usize;
            for joint in path.joints {
                let child = joint.child.link.as_str();
                if let Some(shared) = links.iter().position(|l| l.name == child) {
                    // Reached by both chains, so no listed joint moves it (a shared
                    // revolute joint would be a duplicate): it is part of the base.
                    if let Some(link) = links.get_mut(shared) {
                        link.leg = None;
                    }
                    parent = shared;
                    continue;
                }
                let chain_joint = if joint.joint_type == urdf_rs::JointType::Revolute {
                    let index = layout.first[leg_index] + joints_above;
                    lower_rad[index] = joint.limit.lower;
                    upper_rad[index] = joint.limit.upper;
                    velocity_rad_s[index] = joint.limit.velocity;
                    joints_above += 1;
                    let axis = Vector3::from(joint.axis.xyz.0);
                    Some(ChainJoint {
                        index,
                        axis: Unit::new_normalize(axis),
                    })
                } else {
                    None
                };
                links.push(ChainLink {
                    name: child.to_owned(),
                    parent,
                    parent_T_joint: origin_isometry(&joint.origin),
                    joint: chain_joint,
                    leg: Some(leg_index),
                    joints_above,
                });
                parent = links.len() - 1;
            }
            if leg.has_sole_offset() {
                // The sole as a fixed child of its URDF link: the kinematics treats it as
                // any fixed joint, so poses and Jacobians need nothing else.
                links.push(ChainLink {
                    name: leg.sole_link_name(),
                    parent,
                    parent_T_joint: leg.sole_offset,
                    joint: None,
                    leg: Some(leg_index),
                    joints_above,
                });
                parent = links.len() - 1;
            }
            sole_index[leg_index] = parent;
        }
        if u16::try_from(links.len()).is_err() {
            return Err(ModelError::TooManyLinks { count: links.len() });
        }
        // Indices are < links.len() <= u16::MAX, checked just above.
        let sole_links = sole_index.map(|i| LinkId(i as u16));
        let joint_names = legs.iter().flat_map(|leg| leg.joints.clone()).collect();
        Ok(Self {
            links,
            sole_links,
            layout,
            joint_names,
            leg_names: [legs[0].name.clone(), legs[1].name.clone()],
            lower_rad,
            upper_rad,
            velocity_rad_s,
        })
    }

    /// Reads and parses `path`, then [`RobotModel::from_urdf`].
    pub fn from_urdf_file(
        path: &Path,
        base_link: &str,
        legs: &[LegSpec; 2],
    ) -> Result<Self, ModelError> {
        let robot = urdf_rs::read_file(path).map_err(|source| ModelError::UrdfRead {
            path: path.to_owned(),
            source,
        })?;
        Self::from_urdf(&robot, base_link, legs)
    }

    /// Joint names in joint-vector order (left leg, then right), n of them.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Number of joints n of both legs (the QP's dimension); a [`JointVector`] holds
    /// them at 0..n.
    pub fn n_joints(&self) -> usize {
        self.layout.count[0] + self.layout.count[1]
    }

    /// Indices of `leg`'s joints in the joint vector, proximal → distal; empty for a
    /// leg other than 0 or 1.
    pub fn leg_joints(&self, leg: usize) -> Range<usize> {
        match (self.layout.first.get(leg), self.layout.count.get(leg)) {
            (Some(&first), Some(&count)) => first..first + count,
            _ => 0..0,
        }
    }

    /// Lower position limits (rad), from the URDF.
    pub fn lower_limits_rad(&self) -> &JointVector {
        &self.lower_rad
    }

    /// Upper position limits (rad), from the URDF.
    pub fn upper_limits_rad(&self) -> &JointVector {
        &self.upper_rad
    }

    /// Velocity limits (rad/s), from the URDF (COMAN's 4 rad/s are upstream placeholders).
    pub fn velocity_limits_rad_s(&self) -> &JointVector {
        &self.velocity_rad_s
    }

    /// Leg name as given in its [`LegSpec`]; `""` for a leg index other than 0 or 1.
    pub fn leg_name(&self, leg: usize) -> &str {
        self.leg_names.get(leg).map_or("", String::as_str)
    }

    /// Id of a chain link by URDF name: the base link, or any link on a path from the base
    /// to a sole, fixed children on that path included (e.g. `RFoot`, `r_sole`). Links
    /// hanging off the path (`r_toe`, the arms) are not in the model.
    pub fn link_id(&self, name: &str) -> Option<LinkId> {
        let index = self.links.iter().position(|l| l.name == name)?;
        u16::try_from(index).ok().map(LinkId)
    }

    /// URDF name of a link; `""` for an id out of range.
    pub fn link_name(&self, id: LinkId) -> &str {
        self.links
            .get(usize::from(id.0))
            .map_or("", |l| l.name.as_str())
    }

    /// Leg of a link (0 left, 1 right); `None` for the base (and links rigidly attached
    /// to it on both chains) and for ids out of range.
    pub fn link_leg(&self, id: LinkId) -> Option<usize> {
        self.links.get(usize::from(id.0)).and_then(|l| l.leg)
    }

    /// The sole frame's link of `leg`; the base link for a leg index other than 0 or 1.
    pub fn sole_link(&self, leg: usize) -> LinkId {
        self.sole_links.get(leg).copied().unwrap_or(LinkId(0))
    }

    /// Unit axis of joint `index` (joint-vector order) in its joint frame, as the URDF
    /// gives it; `None` for an index out of range.
    pub fn joint_axis(&self, index: usize) -> Option<Vector3<f64>> {
        self.links
            .iter()
            .filter_map(|l| l.joint.as_ref())
            .find(|j| j.index == index)
            .map(|j| j.axis.into_inner())
    }

    /// The fixed transform of a link in its parent chain link's frame (the URDF joint
    /// origin, or the sole offset); identity for the base and ids out of range.
    pub fn parent_T_link(&self, id: LinkId) -> Isometry3<f64> {
        self.links
            .get(usize::from(id.0))
            .map_or_else(Isometry3::identity, |l| l.parent_T_joint)
    }

    /// Number of chain links (ids 0..n are valid; 0 is the base).
    pub fn link_count(&self) -> usize {
        self.links.len()
    }
}
