//! The processes around the tick: the real-time control service, the gait
//! publisher and the fake HAL (the demo that starts them all is `crate::demo`).
//! They do the I/O (iceoryx2 through `ipc`, scheduling through `rt`) that the pure
//! tick never does.

pub mod alloc_counter;
pub mod control;
pub mod convert;
pub mod error;
pub mod fake_hw;
pub mod gait_lockstep;
pub mod gait_log;
pub mod gait_node;
pub mod gait_sensors;
pub mod input;
pub mod pacing;
pub mod python_env;
pub mod soak;

/// Largest sequence leap the service's own receivers (fake-hw's targets, the gait
/// node's landing updates) accept within a publisher epoch; the controller's is
/// `service.max_sequence_jump`.
pub const MAX_SEQUENCE_JUMP: u64 = 1000;

/// The joint ranges a wire sample may carry: the URDF limits widened by
/// `service.joint_range_margin_rad`, velocities up to 10× the velocity limit (a
/// measured velocity may overshoot the command; a real fault is far beyond).
pub fn accepted_joint_ranges(
    model: &crate::control::ControllerModel,
) -> Result<crate::msg::JointRanges, crate::msg::JointRangesError> {
    let robot = &model.robot;
    // The robot's n joints: a sample must carry exactly these (`joint_count` = n).
    let n = robot.n_joints();
    let used = |v: &crate::model::JointVector| v.as_slice().get(..n).unwrap_or(&[]).to_vec();
    crate::msg::JointRanges::new(
        &used(robot.lower_limits_rad()),
        &used(robot.upper_limits_rad()),
        &used(&model.velocity_limit_rad_s),
    )
    .and_then(|r| {
        r.widened(
            model.joint_range_margin_rad,
            10.0 * model.velocity_limit_rad_s.max(),
        )
    })
}
