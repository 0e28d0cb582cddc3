//! Chain discovery (setup only): walk the URDF from a sole frame up to the base link and
//! check that the revolute joints met are exactly the leg's listed joints, in order.

use std::collections::HashMap;

use nalgebra::Isometry3;
use urdf_rs::{Joint, JointType, Robot};

use super::{ModelError, MAX_LEG_JOINTS, MIN_LEG_JOINTS};

/// One leg as the config names it: joints proximal → distal and the sole frame (a URDF
/// link, usually fixed to the foot, plus an optional fixed offset).
#[derive(Clone, Debug, PartialEq)]
pub struct LegSpec {
    /// Leg name used in messages ("left", "right").
    pub name: String,
    /// The leg's revolute joints, base → sole ([`MIN_LEG_JOINTS`]..=[`MAX_LEG_JOINTS`]).
    pub joints: Vec<String>,
    /// URDF link at the end of the chain; the sole is this link's frame moved by
    /// `sole_offset`.
    pub sole_frame: String,
    /// The sole in the `sole_frame` link's frame (identity when the URDF has a sole
    /// link; the Unitree G1's has none, its sole is below the ankle-roll link).
    pub sole_offset: Isometry3<f64>,
}

impl LegSpec {
    /// A leg whose sole is the URDF link `sole_frame` itself.
    pub fn new(name: &str, joints: &[&str], sole_frame: &str) -> Self {
        Self {
            name: name.to_owned(),
            joints: joints.iter().map(|j| (*j).to_owned()).collect(),
            sole_frame: sole_frame.to_owned(),
            sole_offset: Isometry3::identity(),
        }
    }

    /// Whether the sole differs from its URDF link (a model link of its own then).
    pub fn has_sole_offset(&self) -> bool {
        self.sole_offset != Isometry3::identity()
    }

    /// Name of the model link that carries the sole: `sole_frame`, or
    /// `<sole_frame>+sole_offset` when there is an offset (never a URDF name).
    pub fn sole_link_name(&self) -> String {
        if self.has_sole_offset() {
            format!("{}+sole_offset", self.sole_frame)
        } else {
            self.sole_frame.clone()
        }
    }
}

/// One leg's checked path, base → sole: every joint met, fixed ones included; its
/// revolute joints are the leg's listed joints, in order.
pub(super) struct LegPath<'a> {
    /// Joints from the base's child down to the sole frame's parent joint.
    pub(super) joints: Vec<&'a Joint>,
}

/// URDF joints indexed by the name of their child link.
pub(super) fn joints_by_child(robot: &Robot) -> HashMap<&str, Vec<&Joint>> {
    let mut map: HashMap<&str, Vec<&Joint>> = HashMap::new();
    for joint in &robot.joints {
        map.entry(joint.child.link.as_str())
            .or_default()
            .push(joint);
    }
    map
}

fn kind_name(kind: &JointType) -> String {
    format!("{kind:?}").to_lowercase()
}

/// Checks one leg spec against the URDF and returns its path, base → sole.
pub(super) fn discover_leg<'a>(
    robot: &'a Robot,
    by_child: &HashMap<&str, Vec<&'a Joint>>,
    base_link: &str,
    leg: &LegSpec,
) -> Result<LegPath<'a>, ModelError> {
    let leg_name = || leg.name.clone();
    if !(MIN_LEG_JOINTS..=MAX_LEG_JOINTS).contains(&leg.joints.len()) {
        return Err(ModelError::WrongJointCount {
            leg: leg_name(),
            found: leg.joints.len(),
            min: MIN_LEG_JOINTS,
            max: MAX_LEG_JOINTS,
        });
    }
    // Every listed joint exists and is revolute, before looking at the chain, so a typo
    // is reported as such rather than as "not on the chain".
    for name in &leg.joints {
        let joint = robot
            .joints
            .iter()
            .find(|j| &j.name == name)
            .ok_or_else(|| ModelError::JointNotFound {
                leg: leg_name(),
                joint: name.clone(),
            })?;
        if joint.joint_type != JointType::Revolute {
            return Err(ModelError::NotRevolute {
                leg: leg_name(),
                joint: name.clone(),
                kind: kind_name(&joint.joint_type),
            });
        }
    }
    if !robot.links.iter().any(|l| l.name == leg.sole_frame) {
        return Err(ModelError::SoleFrameMissing {
            leg: leg_name(),
            sole: leg.sole_frame.clone(),
        });
    }

    let joints = walk_up(by_child, base_link, leg)?;
    let mut revolute: Vec<String> = Vec::with_capacity(leg.joints.len());
    for joint in &joints {
        match joint.joint_type {
            JointType::Fixed => {}
            JointType::Revolute => revolute.push(joint.name.clone()),
            ref other => {
                return Err(ModelError::NotRevolute {
                    leg: leg_name(),
                    joint: joint.name.clone(),
                    kind: kind_name(other),
                })
            }
        }
    }
    if let Some(missing) = leg.joints.iter().find(|name| !revolute.contains(name)) {
        return Err(ModelError::JointNotOnChain {
            leg: leg_name(),
            joint: missing.clone(),
            base: base_link.to_owned(),
            sole: leg.sole_frame.clone(),
            chain: revolute,
        });
    }
    if let Some(extra) = revolute.iter().find(|name| !leg.joints.contains(name)) {
        return Err(ModelError::UnlistedJoint {
            leg: leg_name(),
            joint: extra.clone(),
            chain: revolute.clone(),
        });
    }
    if revolute != leg.joints {
        return Err(ModelError::WrongOrder {
            leg: leg_name(),
            base: base_link.to_owned(),
            sole: leg.sole_frame.clone(),
            listed: leg.joints.clone(),
            chain: revolute,
        });
    }
    for joint in &joints {
        check_joint_numbers(leg, joint)?;
    }
    Ok(LegPath { joints })
}

/// Joints from the sole frame up to the base, returned base → sole.
fn walk_up<'a>(
    by_child: &HashMap<&str, Vec<&'a Joint>>,
    base_link: &str,
    leg: &LegSpec,
) -> Result<Vec<&'a Joint>, ModelError> {
    let mut joints: Vec<&'a Joint> = Vec::new();
    let mut seen: Vec<&str> = Vec::new();
    let mut link: &str = &leg.sole_frame;
    while link != base_link {
        if seen.contains(&link) {
            return Err(ModelError::Cycle {
                leg: leg.name.clone(),
                sole: leg.sole_frame.clone(),
                link: link.to_owned(),
            });
        }
        seen.push(link);
        let parents = by_child.get(link).map(Vec::as_slice).unwrap_or(&[]);
        let joint = match parents {
            [] => {
                return Err(ModelError::ChainDoesNotReachBase {
                    leg: leg.name.clone(),
                    sole: leg.sole_frame.clone(),
                    base: base_link.to_owned(),
                    stopped_at: link.to_owned(),
                })
            }
            [joint] => *joint,
            many => {
                return Err(ModelError::MultipleParents {
                    leg: leg.name.clone(),
                    link: link.to_owned(),
                    joints: many.iter().map(|j| j.name.clone()).collect(),
                })
            }
        };
        joints.push(joint);
        link = &joint.parent.link;
    }
    joints.reverse();
    Ok(joints)
}

/// Finite origin for every chain joint; unit-normalisable axis and sane limits for the
/// revolute ones.
fn check_joint_numbers(leg: &LegSpec, joint: &Joint) -> Result<(), ModelError> {
    let origin = joint.origin.xyz.0.iter().chain(joint.origin.rpy.0.iter());
    if !origin.into_iter().all(|v| v.is_finite()) {
        return Err(ModelError::NonFiniteOrigin {
            leg: leg.name.clone(),
            joint: joint.name.clone(),
        });
    }
    if joint.joint_type != JointType::Revolute {
        return Ok(());
    }
    let axis = joint.axis.xyz.0;
    let norm = axis.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 1e-9) {
        return Err(ModelError::ZeroAxis {
            leg: leg.name.clone(),
            joint: joint.name.clone(),
            axis,
        });
    }
    let limit = &joint.limit;
    let limits_ok = limit.lower.is_finite()
        && limit.upper.is_finite()
        && limit.lower <= limit.upper
        && limit.velocity.is_finite()
        && limit.velocity > 0.0;
    if !limits_ok {
        return Err(ModelError::InvalidLimits {
            leg: leg.name.clone(),
            joint: joint.name.clone(),
            lower_rad: limit.lower,
            upper_rad: limit.upper,
            velocity_rad_s: limit.velocity,
        });
    }
    Ok(())
}
