//! Joint ranges that incoming joint arrays are checked against. Built once at
//! start-up from the model's limits widened by a margin (a reading slightly outside
//! the URDF limits is a flag, not a corrupt sample); used allocation-free per tick.

use super::{MsgField, RejectReason, MAX_JOINTS};

/// Per-joint accepted position interval and speed bound, in the joint order of
/// `config/robots/coman.toml` (left leg, then right leg).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointRanges {
    count: usize,
    q_min_rad: [f64; MAX_JOINTS],
    q_max_rad: [f64; MAX_JOINTS],
    qdot_max_rad_s: [f64; MAX_JOINTS],
}

/// A joint range table that cannot be built (setup error).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JointRangesError {
    /// More joints than the messages carry.
    #[error("{count} joints, but messages carry at most {max}", max = MAX_JOINTS)]
    TooManyJoints {
        /// Joints given.
        count: usize,
    },
    /// The three slices differ in length.
    #[error("limit lists differ in length: q_min {q_min}, q_max {q_max}, qdot_max {qdot_max}")]
    LengthMismatch {
        /// Length of `q_min_rad`.
        q_min: usize,
        /// Length of `q_max_rad`.
        q_max: usize,
        /// Length of `qdot_max_rad_s`.
        qdot_max: usize,
    },
    /// A limit is NaN or infinite.
    #[error("joint {joint}: limit is not finite")]
    NotFinite {
        /// Joint index.
        joint: usize,
    },
    /// `q_min > q_max`.
    #[error("joint {joint}: lower limit {min_rad} rad above upper limit {max_rad} rad")]
    EmptyRange {
        /// Joint index.
        joint: usize,
        /// Lower limit (rad).
        min_rad: f64,
        /// Upper limit (rad).
        max_rad: f64,
    },
    /// A speed bound below zero.
    #[error("joint {joint}: speed bound {value_rad_s} rad/s is negative")]
    NegativeSpeed {
        /// Joint index.
        joint: usize,
        /// The bound (rad/s).
        value_rad_s: f64,
    },
    /// A margin that is negative or not finite.
    #[error("margin {value} is negative or not finite")]
    BadMargin {
        /// The margin.
        value: f64,
    },
}

impl JointRanges {
    /// Ranges for `q_min_rad.len()` joints: positions in `[q_min, q_max]` (rad),
    /// speeds `|q̇| ≤ qdot_max` (rad/s).
    pub fn new(
        q_min_rad: &[f64],
        q_max_rad: &[f64],
        qdot_max_rad_s: &[f64],
    ) -> Result<Self, JointRangesError> {
        let count = q_min_rad.len();
        if q_max_rad.len() != count || qdot_max_rad_s.len() != count {
            return Err(JointRangesError::LengthMismatch {
                q_min: count,
                q_max: q_max_rad.len(),
                qdot_max: qdot_max_rad_s.len(),
            });
        }
        if count > MAX_JOINTS {
            return Err(JointRangesError::TooManyJoints { count });
        }
        let mut ranges = Self {
            count,
            q_min_rad: [0.0; MAX_JOINTS],
            q_max_rad: [0.0; MAX_JOINTS],
            qdot_max_rad_s: [0.0; MAX_JOINTS],
        };
        let rows = q_min_rad.iter().zip(q_max_rad).zip(qdot_max_rad_s);
        let slots = ranges
            .q_min_rad
            .iter_mut()
            .zip(ranges.q_max_rad.iter_mut())
            .zip(ranges.qdot_max_rad_s.iter_mut());
        for (joint, (((&lo, &hi), &v), ((lo_slot, hi_slot), v_slot))) in rows.zip(slots).enumerate()
        {
            if !(lo.is_finite() && hi.is_finite() && v.is_finite()) {
                return Err(JointRangesError::NotFinite { joint });
            }
            if lo > hi {
                return Err(JointRangesError::EmptyRange {
                    joint,
                    min_rad: lo,
                    max_rad: hi,
                });
            }
            if v < 0.0 {
                return Err(JointRangesError::NegativeSpeed {
                    joint,
                    value_rad_s: v,
                });
            }
            (*lo_slot, *hi_slot, *v_slot) = (lo, hi, v);
        }
        Ok(ranges)
    }

    /// The same ranges widened by `q_margin_rad` on both sides of every position
    /// interval and by `qdot_margin_rad_s` on every speed bound.
    pub fn widened(
        mut self,
        q_margin_rad: f64,
        qdot_margin_rad_s: f64,
    ) -> Result<Self, JointRangesError> {
        for m in [q_margin_rad, qdot_margin_rad_s] {
            if !(m.is_finite() && m >= 0.0) {
                return Err(JointRangesError::BadMargin { value: m });
            }
        }
        self.q_min_rad.iter_mut().for_each(|v| *v -= q_margin_rad);
        self.q_max_rad.iter_mut().for_each(|v| *v += q_margin_rad);
        self.qdot_max_rad_s
            .iter_mut()
            .for_each(|v| *v += qdot_margin_rad_s);
        Ok(self)
    }

    /// Number of joints.
    #[must_use]
    pub const fn count(&self) -> usize {
        self.count
    }

    /// Lower position bounds (rad), `count()` long.
    #[must_use]
    pub fn q_min_rad(&self) -> &[f64] {
        self.q_min_rad.get(..self.count).unwrap_or(&[])
    }

    /// Upper position bounds (rad), `count()` long.
    #[must_use]
    pub fn q_max_rad(&self) -> &[f64] {
        self.q_max_rad.get(..self.count).unwrap_or(&[])
    }

    /// Speed bounds (rad/s), `count()` long.
    #[must_use]
    pub fn qdot_max_rad_s(&self) -> &[f64] {
        self.qdot_max_rad_s.get(..self.count).unwrap_or(&[])
    }

    /// Every position finite and inside its interval. `q_rad` is `count()` long.
    pub(crate) fn check_positions(
        &self,
        field: MsgField,
        q_rad: &[f64],
    ) -> Result<(), RejectReason> {
        super::check::finite(field, q_rad, 0)?;
        let bounds = self.q_min_rad().iter().zip(self.q_max_rad());
        let outside = q_rad
            .iter()
            .zip(bounds)
            .position(|(q, (lo, hi))| q < lo || q > hi);
        super::check::out_of_range_at(field, outside, 0)
    }

    /// Every speed finite and within its bound. `qdot_rad_s` is `count()` long.
    pub(crate) fn check_speeds(
        &self,
        field: MsgField,
        qdot_rad_s: &[f64],
    ) -> Result<(), RejectReason> {
        super::check::finite(field, qdot_rad_s, 0)?;
        let too_fast = qdot_rad_s
            .iter()
            .zip(self.qdot_max_rad_s())
            .position(|(v, max)| v.abs() > *max);
        super::check::out_of_range_at(field, too_fast, 0)
    }

    /// The joint-count check shared by the joint messages: `count` within capacity
    /// and equal to `count()`; returns it as `usize`.
    pub(crate) fn check_count(&self, count: u32) -> Result<usize, RejectReason> {
        let n = super::check::count(MsgField::JointCount, count, MAX_JOINTS)?;
        if n == self.count {
            Ok(n)
        } else {
            Err(RejectReason::BadCount {
                field: MsgField::JointCount,
                found: count,
            })
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// `validate`'s answer for a NaN or ±Inf at `index` of `field`.
    pub(crate) fn non_finite(field: MsgField, index: u16) -> Result<(), RejectReason> {
        Err(RejectReason::NonFinite { field, index })
    }

    /// `validate`'s answer for a value out of range at `index` of `field`.
    pub(crate) fn out_of_range(field: MsgField, index: u16) -> Result<(), RejectReason> {
        Err(RejectReason::OutOfRange { field, index })
    }

    /// COMAN's 12 leg joints with simple symmetric test ranges.
    pub(crate) fn coman_like() -> JointRanges {
        let lo = [-1.0; 12];
        let hi = [1.5; 12];
        let v = [4.0; 12];
        JointRanges::new(&lo, &hi, &v).unwrap()
    }

    #[test]
    fn setup_errors_are_reported() {
        assert!(matches!(
            JointRanges::new(&[0.0; 17], &[0.0; 17], &[0.0; 17]),
            Err(JointRangesError::TooManyJoints { count: 17 })
        ));
        assert!(matches!(
            JointRanges::new(&[0.0; 2], &[0.0; 3], &[0.0; 2]),
            Err(JointRangesError::LengthMismatch { .. })
        ));
        assert!(matches!(
            JointRanges::new(&[0.0, 1.0], &[1.0, 0.5], &[1.0, 1.0]),
            Err(JointRangesError::EmptyRange { joint: 1, .. })
        ));
        assert!(matches!(
            JointRanges::new(&[f64::NAN], &[0.0], &[0.0]),
            Err(JointRangesError::NotFinite { joint: 0 })
        ));
        assert!(matches!(
            JointRanges::new(&[0.0], &[0.0], &[-1.0]),
            Err(JointRangesError::NegativeSpeed { joint: 0, .. })
        ));
        assert!(coman_like().widened(-0.1, 0.0).is_err());
    }

    #[test]
    fn widening_moves_every_bound_out() {
        let r = coman_like().widened(0.1, 0.5).unwrap();
        assert_eq!(r.count(), 12);
        assert!(r.q_min_rad().iter().all(|v| (*v + 1.1).abs() < 1e-12));
        assert!(r.q_max_rad().iter().all(|v| (*v - 1.6).abs() < 1e-12));
        assert!(r.qdot_max_rad_s().iter().all(|v| (*v - 4.5).abs() < 1e-12));
    }

    #[test]
    fn positions_and_speeds_report_the_joint() {
        let r = coman_like();
        let mut q = [0.0; 12];
        assert_eq!(r.check_positions(MsgField::QRad, &q), Ok(()));
        q[7] = 1.6;
        assert_eq!(
            r.check_positions(MsgField::QRad, &q),
            Err(RejectReason::OutOfRange {
                field: MsgField::QRad,
                index: 7
            })
        );
        let mut v = [0.0; 12];
        v[2] = -4.01;
        assert_eq!(
            r.check_speeds(MsgField::QdotRadS, &v),
            Err(RejectReason::OutOfRange {
                field: MsgField::QdotRadS,
                index: 2
            })
        );
        assert!(r.check_count(12).is_ok());
        assert!(r.check_count(11).is_err());
    }
}
