//! `JointTargetsV1`: the controller's output for the HAL, published every tick
//! on `sidestep/joint_targets`.

use core::mem::offset_of;

use iceoryx2::prelude::ZeroCopySend;

use super::{check, JointRanges, MessageHeader, MsgField, RejectReason, WireMessage};
use super::{SolvePath, SolverStatus, MAX_JOINTS};
use crate::control::FaultFlags;

/// Joint position and velocity targets with the tick's faults (328 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("sidestep::JointTargetsV1")]
pub struct JointTargetsV1 {
    /// Common header; `source_timestamp_ns` is the tick's wake-up time.
    pub header: MessageHeader,
    /// Joints used in the target arrays (12 for COMAN's legs).
    pub joint_count: u32,
    /// [`FaultFlags`] bits raised this tick.
    pub fault_flags: u32,
    /// How the targets were produced, a [`SolvePath`] code.
    pub solve_path: u8,
    /// Outcome of the QP solve, a [`SolverStatus`] code.
    pub solver_status: u8,
    /// Explicit padding, zero.
    pub _pad0: [u8; 6],
    /// Controller tick counter (0 at the first tick).
    pub tick: u64,
    /// `header.sequence` of the sensor snapshot these targets were computed from.
    pub input_sensor_sequence: u64,
    /// Joint angle targets q* = q + q̇*Δt (rad), joint order of `config/coman.toml`.
    pub q_target_rad: [f64; MAX_JOINTS],
    /// Joint velocity targets q̇* (rad/s), same order.
    pub qdot_target_rad_s: [f64; MAX_JOINTS],
}

const _: () = {
    assert!(core::mem::size_of::<JointTargetsV1>() == 328);
    assert!(core::mem::align_of::<JointTargetsV1>() == 8);
    assert!(offset_of!(JointTargetsV1, joint_count) == 40);
    assert!(offset_of!(JointTargetsV1, fault_flags) == 44);
    assert!(offset_of!(JointTargetsV1, solve_path) == 48);
    assert!(offset_of!(JointTargetsV1, solver_status) == 49);
    assert!(offset_of!(JointTargetsV1, tick) == 56);
    assert!(offset_of!(JointTargetsV1, input_sensor_sequence) == 64);
    assert!(offset_of!(JointTargetsV1, q_target_rad) == 72);
    assert!(offset_of!(JointTargetsV1, qdot_target_rad_s) == 200);
};

impl JointTargetsV1 {
    /// All bytes zero.
    #[must_use]
    pub const fn zeroed() -> Self {
        Self {
            header: MessageHeader::zeroed(),
            joint_count: 0,
            fault_flags: 0,
            solve_path: 0,
            solver_status: 0,
            _pad0: [0; 6],
            tick: 0,
            input_sensor_sequence: 0,
            q_target_rad: [0.0; MAX_JOINTS],
            qdot_target_rad_s: [0.0; MAX_JOINTS],
        }
    }

    /// Checks version, timestamps, `joint_count == ranges.count()`, every used
    /// target finite and inside `ranges`, and the path and status codes. Unknown
    /// fault bits are accepted (a newer controller may add flags).
    pub fn validate(&self, ranges: &JointRanges) -> Result<(), RejectReason> {
        self.header.validate()?;
        let n = ranges.check_count(self.joint_count)?;
        ranges.check_positions(
            MsgField::QTargetRad,
            self.q_target_rad.get(..n).unwrap_or(&[]),
        )?;
        ranges.check_speeds(
            MsgField::QdotTargetRadS,
            self.qdot_target_rad_s.get(..n).unwrap_or(&[]),
        )?;
        check::code(MsgField::SolvePath, self.solve_path, 0, |v| {
            SolvePath::from_u8(v).is_some()
        })?;
        check::code(MsgField::SolverStatus, self.solver_status, 0, |v| {
            SolverStatus::from_u8(v).is_some()
        })
    }

    /// The fault bits as [`FaultFlags`].
    #[must_use]
    pub const fn faults(&self) -> FaultFlags {
        FaultFlags(self.fault_flags)
    }

    /// The used angle targets (rad): the first `joint_count`, clamped to
    /// [`MAX_JOINTS`].
    #[must_use]
    pub fn q_target_rad_used(&self) -> &[f64] {
        let n = (self.joint_count as usize).min(MAX_JOINTS);
        self.q_target_rad.get(..n).unwrap_or(&[])
    }

    /// The used velocity targets (rad/s), as [`Self::q_target_rad_used`].
    #[must_use]
    pub fn qdot_target_rad_s_used(&self) -> &[f64] {
        let n = (self.joint_count as usize).min(MAX_JOINTS);
        self.qdot_target_rad_s.get(..n).unwrap_or(&[])
    }
}

impl Default for JointTargetsV1 {
    /// Current version, no joints, path HOLD, status NOT_RUN.
    fn default() -> Self {
        Self {
            header: MessageHeader::default(),
            ..Self::zeroed()
        }
    }
}

impl WireMessage for JointTargetsV1 {
    const TYPE_NAME: &'static str = "sidestep::JointTargetsV1";
    fn header(&self) -> &MessageHeader {
        &self.header
    }
    fn header_mut(&mut self) -> &mut MessageHeader {
        &mut self.header
    }
}

#[cfg(test)]
mod tests {
    use super::super::limits::tests::coman_like;
    use super::*;

    fn valid() -> JointTargetsV1 {
        JointTargetsV1 {
            joint_count: 12,
            fault_flags: (FaultFlags::HOLD | FaultFlags::STALE_SENSOR).0,
            solve_path: SolvePath::Warm.as_u8(),
            solver_status: SolverStatus::Solved.as_u8(),
            ..JointTargetsV1::default()
        }
    }

    #[test]
    fn valid_targets_pass_and_codes_are_checked() {
        let mut t = valid();
        assert_eq!(t.validate(&coman_like()), Ok(()));
        assert!(t.faults().contains(FaultFlags::HOLD));
        t.solver_status = SolverStatus::ALL.len() as u8;
        assert_eq!(
            t.validate(&coman_like()),
            Err(RejectReason::OutOfRange {
                field: MsgField::SolverStatus,
                index: 0
            })
        );
        let mut t = valid();
        t.solve_path = 200;
        assert!(t.validate(&coman_like()).is_err());
    }

    #[test]
    fn target_outside_ranges_is_rejected() {
        let mut t = valid();
        t.q_target_rad[11] = -1.2;
        assert_eq!(
            t.validate(&coman_like()),
            Err(RejectReason::OutOfRange {
                field: MsgField::QTargetRad,
                index: 11
            })
        );
    }

    #[test]
    fn type_name_matches_the_derive() {
        // SAFETY: calling `type_name` has no precondition.
        let derived = unsafe { <JointTargetsV1 as ZeroCopySend>::type_name() };
        assert_eq!(derived, JointTargetsV1::TYPE_NAME);
    }
}
