//! `JointTargetsV1`: the controller's output for the HAL, published every tick
//! on `sidestep/joint_targets`.

use iceoryx2::prelude::ZeroCopySend;

use super::wire::wire_struct;
use super::{check, JointRanges, MessageHeader, MsgField, RejectReason};
use super::{SolvePath, SolverStatus, MAX_JOINTS};
use crate::control::FaultFlags;

wire_struct! {
    /// Joint position and velocity targets with the tick's faults.
    #[derive(Default)]
    #[type_name("sidestep::JointTargetsV1")]
    pub struct JointTargetsV1, 328 bytes {
        /// Common header; `source_timestamp_ns` is the controller tick's wake-up
        /// time.
        pub header: MessageHeader,
        /// Joints used in the target arrays: the controller's robot's n (12 for
        /// COMAN's legs).
        pub joint_count: u32,
        /// Fault bits raised this tick ([`FaultFlags`], `SIDESTEP_FAULT_*`, see
        /// "Fault flags").
        pub fault_flags: u32,
        /// How the targets were produced.
        #[codes = "SOLVE_PATH"]
        pub solve_path: u8,
        /// Outcome of the QP solve.
        #[codes = "SOLVER_STATUS"]
        pub solver_status: u8,
        /// Explicit padding, zero.
        pub _pad0: [u8; 6],
        /// Controller tick counter (0 at the first tick).
        pub tick: u64,
        /// `header.sequence` of the sensor snapshot these targets were computed
        /// from.
        pub input_sensor_sequence: u64,
        /// Joint angle targets q* = q + q̇*·Δt, in joint order.
        #[unit = "rad"]
        #[frame = "joint"]
        pub q_target_rad: [f64; MAX_JOINTS],
        /// Joint velocity targets q̇* (the QP solution), in joint order.
        #[unit = "rad/s"]
        #[frame = "joint"]
        pub qdot_target_rad_s: [f64; MAX_JOINTS],
    }
}

impl JointTargetsV1 {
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
}
