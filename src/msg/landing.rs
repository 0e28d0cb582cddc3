//! `LandingUpdateV1`: the landing modification (eq 31) for the gait generator,
//! published on `sidestep/landing` every tick while a swing lasts.

use core::mem::offset_of;

use iceoryx2::prelude::ZeroCopySend;

use super::bounds::MAX_LANDING_SHIFT_M;
use super::{check, Leg, MessageHeader, MsgField, RejectReason, WireMessage};

/// Horizontal shift of the current swing's landing point (72 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("sidestep::LandingUpdateV1")]
pub struct LandingUpdateV1 {
    /// Common header; `source_timestamp_ns` is the tick's wake-up time.
    pub header: MessageHeader,
    /// `GaitReferenceV1::step_index` of the swing this shift belongs to.
    pub step_index: u32,
    /// The swinging leg, a [`Leg`] code.
    pub swing_leg: u8,
    /// 1 while landing modification runs in this swing; 0 when it is off (the
    /// shift is then zero).
    pub active: u8,
    /// Explicit padding, zero.
    pub _pad0: [u8; 2],
    /// D_k − D_0 in the world frame, x and y (m): move this landing and every
    /// later footstep by it.
    pub world_shift_xy_m: [f64; 2],
    /// Controller tick counter.
    pub tick: u64,
}

const _: () = {
    assert!(core::mem::size_of::<LandingUpdateV1>() == 72);
    assert!(core::mem::align_of::<LandingUpdateV1>() == 8);
    assert!(offset_of!(LandingUpdateV1, step_index) == 40);
    assert!(offset_of!(LandingUpdateV1, swing_leg) == 44);
    assert!(offset_of!(LandingUpdateV1, active) == 45);
    assert!(offset_of!(LandingUpdateV1, world_shift_xy_m) == 48);
    assert!(offset_of!(LandingUpdateV1, tick) == 64);
};

impl LandingUpdateV1 {
    /// All bytes zero.
    #[must_use]
    pub const fn zeroed() -> Self {
        Self {
            header: MessageHeader::zeroed(),
            step_index: 0,
            swing_leg: 0,
            active: 0,
            _pad0: [0; 2],
            world_shift_xy_m: [0.0; 2],
            tick: 0,
        }
    }

    /// Checks version, timestamps, the leg code, `active` ∈ {0, 1} and the shift
    /// finite within [`MAX_LANDING_SHIFT_M`] per axis.
    pub fn validate(&self) -> Result<(), RejectReason> {
        self.header.validate()?;
        check::code(MsgField::SwingLeg, self.swing_leg, 0, |v| {
            Leg::from_u8(v).is_some()
        })?;
        check::flag(MsgField::Active, self.active)?;
        check::finite_abs_max(
            MsgField::WorldShiftXyM,
            &self.world_shift_xy_m,
            MAX_LANDING_SHIFT_M,
            0,
        )
    }
}

impl Default for LandingUpdateV1 {
    /// Current version, inactive, zero shift.
    fn default() -> Self {
        Self {
            header: MessageHeader::default(),
            ..Self::zeroed()
        }
    }
}

impl WireMessage for LandingUpdateV1 {
    const TYPE_NAME: &'static str = "sidestep::LandingUpdateV1";
    fn header(&self) -> &MessageHeader {
        &self.header
    }
    fn header_mut(&mut self) -> &mut MessageHeader {
        &mut self.header
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_and_shift_are_checked() {
        let mut l = LandingUpdateV1 {
            swing_leg: Leg::Right.as_u8(),
            active: 1,
            world_shift_xy_m: [-0.03, 0.001],
            ..LandingUpdateV1::default()
        };
        assert_eq!(l.validate(), Ok(()));
        l.world_shift_xy_m[1] = 1.5;
        assert_eq!(
            l.validate(),
            Err(RejectReason::OutOfRange {
                field: MsgField::WorldShiftXyM,
                index: 1
            })
        );
        l.world_shift_xy_m[1] = 0.0;
        l.active = 2;
        assert!(l.validate().is_err());
        l.active = 0;
        l.swing_leg = 2;
        assert!(l.validate().is_err());
    }

    #[test]
    fn type_name_matches_the_derive() {
        // SAFETY: calling `type_name` has no precondition.
        let derived = unsafe { <LandingUpdateV1 as ZeroCopySend>::type_name() };
        assert_eq!(derived, LandingUpdateV1::TYPE_NAME);
    }
}
