//! Setup errors of the kinematic model: each names the leg, joint or link and the reason.

use std::path::PathBuf;

/// Why a [`RobotModel`](super::RobotModel) could not be built from a URDF and leg list.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The URDF file could not be read or parsed.
    #[error("cannot read URDF `{path}`: {source}")]
    UrdfRead {
        /// File that was read.
        path: PathBuf,
        /// Parser or I/O error from urdf-rs.
        #[source]
        source: urdf_rs::UrdfError,
    },
    /// The base link is not a link of the URDF.
    #[error("base link `{base}` is not a link of the URDF")]
    BaseLinkMissing {
        /// Requested base link.
        base: String,
    },
    /// A leg lists fewer than [`MIN_LEG_JOINTS`](super::MIN_LEG_JOINTS) or more than
    /// [`MAX_LEG_JOINTS`](super::MAX_LEG_JOINTS) joints.
    #[error("{leg} leg: lists {found} joints, a leg needs {min} to {max}")]
    WrongJointCount {
        /// Leg name.
        leg: String,
        /// Joints listed.
        found: usize,
        /// Fewest joints allowed.
        min: usize,
        /// Most joints allowed.
        max: usize,
    },
    /// The sole frame is not a link of the URDF.
    #[error("{leg} leg: sole frame `{sole}` is not a link of the URDF")]
    SoleFrameMissing {
        /// Leg name.
        leg: String,
        /// Requested sole frame.
        sole: String,
    },
    /// A listed joint does not exist in the URDF.
    #[error("{leg} leg: joint `{joint}` is not in the URDF")]
    JointNotFound {
        /// Leg name.
        leg: String,
        /// Listed joint name.
        joint: String,
    },
    /// A joint is listed twice (in the same leg or in both).
    #[error("{leg} leg: joint `{joint}` is listed twice (also in the {other_leg} leg)")]
    DuplicateJoint {
        /// Leg where the second occurrence was found.
        leg: String,
        /// Joint name.
        joint: String,
        /// Leg of the first occurrence.
        other_leg: String,
    },
    /// A listed joint, or a movable joint on the chain, is not `revolute`.
    #[error(
        "{leg} leg: joint `{joint}` is of type {kind}; only revolute joints can be on a leg chain"
    )]
    NotRevolute {
        /// Leg name.
        leg: String,
        /// Joint name.
        joint: String,
        /// URDF joint type found.
        kind: String,
    },
    /// A revolute joint axis has zero (or non-finite) length.
    #[error("{leg} leg: joint `{joint}` has axis {axis:?}, which cannot be normalised")]
    ZeroAxis {
        /// Leg name.
        leg: String,
        /// Joint name.
        joint: String,
        /// Axis as written in the URDF.
        axis: [f64; 3],
    },
    /// Position or velocity limits are missing, non-finite or inverted.
    #[error(
        "{leg} leg: joint `{joint}` has limits lower {lower_rad} rad, upper {upper_rad} rad, \
         velocity {velocity_rad_s} rad/s; need finite lower <= upper and velocity > 0"
    )]
    InvalidLimits {
        /// Leg name.
        leg: String,
        /// Joint name.
        joint: String,
        /// Lower position limit (rad).
        lower_rad: f64,
        /// Upper position limit (rad).
        upper_rad: f64,
        /// Velocity limit (rad/s).
        velocity_rad_s: f64,
    },
    /// A joint on the chain has a non-finite origin (xyz or rpy).
    #[error("{leg} leg: joint `{joint}` has a non-finite origin")]
    NonFiniteOrigin {
        /// Leg name.
        leg: String,
        /// Joint name.
        joint: String,
    },
    /// Walking up from the sole ended at a root link that is not the base.
    #[error(
        "{leg} leg: walking up from sole `{sole}` stopped at `{stopped_at}`, which has no parent \
         joint, without reaching base `{base}`"
    )]
    ChainDoesNotReachBase {
        /// Leg name.
        leg: String,
        /// Sole frame.
        sole: String,
        /// Base link.
        base: String,
        /// Root link where the walk stopped.
        stopped_at: String,
    },
    /// A link on the chain is the child of more than one joint.
    #[error("{leg} leg: link `{link}` is the child of several joints {joints:?}")]
    MultipleParents {
        /// Leg name.
        leg: String,
        /// Link name.
        link: String,
        /// Its parent joints.
        joints: Vec<String>,
    },
    /// Walking up from the sole met a link twice.
    #[error("{leg} leg: link `{link}` is met twice walking up from `{sole}` (cycle in the URDF)")]
    Cycle {
        /// Leg name.
        leg: String,
        /// Sole frame.
        sole: String,
        /// Link met twice.
        link: String,
    },
    /// A listed joint is in the URDF but not between the base and the sole.
    #[error(
        "{leg} leg: joint `{joint}` is not on the chain from `{base}` to `{sole}` \
         (revolute joints met: {chain:?})"
    )]
    JointNotOnChain {
        /// Leg name.
        leg: String,
        /// Listed joint.
        joint: String,
        /// Base link.
        base: String,
        /// Sole frame.
        sole: String,
        /// Revolute joints on the chain, base → sole.
        chain: Vec<String>,
    },
    /// The chain has a revolute joint that the leg does not list.
    #[error(
        "{leg} leg: revolute joint `{joint}` is on the chain but not listed (chain: {chain:?})"
    )]
    UnlistedJoint {
        /// Leg name.
        leg: String,
        /// Joint met on the chain.
        joint: String,
        /// Revolute joints on the chain, base → sole.
        chain: Vec<String>,
    },
    /// The listed joints are the chain's, in another order.
    #[error(
        "{leg} leg: joints listed as {listed:?}, but the chain from `{base}` to `{sole}` meets \
         them as {chain:?} (base → sole)"
    )]
    WrongOrder {
        /// Leg name.
        leg: String,
        /// Base link.
        base: String,
        /// Sole frame.
        sole: String,
        /// Order given in the leg spec.
        listed: Vec<String>,
        /// Order on the chain, base → sole.
        chain: Vec<String>,
    },
    /// More chain links than a [`LinkId`](super::LinkId) can address.
    #[error("the chains have {count} links, more than a LinkId can address")]
    TooManyLinks {
        /// Number of chain links.
        count: usize,
    },
}
