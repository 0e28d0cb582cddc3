//! `SensorSnapshotV2`: what the HAL measured, published every tick on
//! `sidestep/sensors`: V1 (encoders, contact, IMU) with the two ankle F/T
//! wrenches, expressed at the soles, appended (every V1 field keeps its offset).

use iceoryx2::prelude::ZeroCopySend;

use super::bounds::{
    MAX_ACCELERATION_M_S2, MAX_ANGULAR_SPEED_RAD_S, MAX_FOOT_FORCE_N, MAX_FOOT_TORQUE_N_M,
};
use super::wire::wire_struct;
use super::{check, Contact, JointRanges, Leg, MessageHeader, MsgField, RejectReason};
use super::{IDENTITY_QUATERNION, MAX_JOINTS};

wire_struct! {
    /// Joint encoders, foot contact, pelvis IMU and ankle F/T from the HAL.
    #[type_name("sidestep::SensorSnapshotV2")]
    pub struct SensorSnapshotV2, 488 bytes {
        /// Common header; `source_timestamp_ns` is when the encoders were read.
        pub header: MessageHeader,
        /// Joints used in `q_rad` / `qdot_rad_s`; must equal the controller's robot's
        /// n (both legs; 12 for COMAN's).
        pub joint_count: u32,
        /// Contact state per foot `[left, right]`.
        #[codes = "CONTACT"]
        pub foot_contact: [u8; 2],
        /// 1 when the three IMU fields below hold a measurement; 0 when the HAL has
        /// none (they are then ignored).
        pub imu_valid: u8,
        /// Explicit padding, zero.
        pub _pad0: u8,
        /// Measured joint angles, in joint order; entries from `joint_count` on are
        /// ignored.
        #[unit = "rad"]
        #[frame = "joint"]
        pub q_rad: [f64; MAX_JOINTS],
        /// Measured joint velocities, in joint order.
        #[unit = "rad/s"]
        #[frame = "joint"]
        pub qdot_rad_s: [f64; MAX_JOINTS],
        /// IMU orientation of the pelvis in the world frame, `[w, x, y, z]`.
        #[frame = "world"]
        pub world_q_pelvis: [f64; 4],
        /// Gyroscope: angular velocity of the pelvis.
        #[unit = "rad/s"]
        #[frame = "pelvis axes"]
        pub pelvis_omega_rad_s: [f64; 3],
        /// Accelerometer specific force of the pelvis; includes gravity (+9.81 on z
        /// at rest).
        #[unit = "m/s²"]
        #[frame = "pelvis axes"]
        pub pelvis_acceleration_m_s2: [f64; 3],
        /// Per foot `[left, right]`: 1 when that foot's ankle F/T sensor gives the
        /// two wrench fields below; 0 when it has none (they are then ignored).
        pub sole_wrench_valid: [u8; 2],
        /// Explicit padding, zero.
        pub _pad1: [u8; 6],
        /// Per foot, the force the ground (and anything touching the foot) applies
        /// to the foot, measured by the ankle F/T sensor and expressed at the sole
        /// frame (`l_sole` / `r_sole`, 0.09 m below the ankle); standing still, z ≈
        /// +the weight the foot carries.
        #[unit = "N"]
        #[frame = "sole axes"]
        pub sole_force_n: [[f64; 3]; 2],
        /// Per foot, the moment of that wrench about the sole frame's origin (the
        /// sensor's moment moved by the lever arm from the sensor to the sole); the
        /// centre of pressure is at x = −τy/Fz, y = τx/Fz.
        #[unit = "N·m"]
        #[frame = "sole axes"]
        pub sole_torque_n_m: [[f64; 3]; 2],
    }
}

impl SensorSnapshotV2 {
    /// Checks version, timestamps, `joint_count == ranges.count()`, every used
    /// joint finite and inside `ranges`, the contact codes, — when `imu_valid` is
    /// 1 — a unit quaternion and plausible IMU rates, and — per foot whose
    /// `sole_wrench_valid` is 1 — a finite wrench within the sanity bounds.
    pub fn validate(&self, ranges: &JointRanges) -> Result<(), RejectReason> {
        self.header.validate()?;
        let n = ranges.check_count(self.joint_count)?;
        ranges.check_positions(MsgField::QRad, self.q_rad.get(..n).unwrap_or(&[]))?;
        ranges.check_speeds(MsgField::QdotRadS, self.qdot_rad_s.get(..n).unwrap_or(&[]))?;
        for (i, c) in self.foot_contact.iter().enumerate() {
            check::code(MsgField::FootContact, *c, i, |v| {
                Contact::from_u8(v).is_some()
            })?;
        }
        check::flag(MsgField::ImuValid, self.imu_valid)?;
        if self.imu_valid == 1 {
            check::unit_quaternion(MsgField::WorldQPelvis, &self.world_q_pelvis, 0)?;
            check::finite_abs_max(
                MsgField::PelvisOmegaRadS,
                &self.pelvis_omega_rad_s,
                MAX_ANGULAR_SPEED_RAD_S,
                0,
            )?;
            check::finite_abs_max(
                MsgField::PelvisAccelerationMS2,
                &self.pelvis_acceleration_m_s2,
                MAX_ACCELERATION_M_S2,
                0,
            )?;
        }
        for (foot, ((valid, force), torque)) in self
            .sole_wrench_valid
            .iter()
            .zip(&self.sole_force_n)
            .zip(&self.sole_torque_n_m)
            .enumerate()
        {
            check::code(MsgField::SoleWrenchValid, *valid, foot, |v| v <= 1)?;
            if *valid == 1 {
                check::finite_abs_max(MsgField::SoleForceN, force, MAX_FOOT_FORCE_N, 3 * foot)?;
                check::finite_abs_max(
                    MsgField::SoleTorqueNM,
                    torque,
                    MAX_FOOT_TORQUE_N_M,
                    3 * foot,
                )?;
            }
        }
        Ok(())
    }

    /// Contact state of one foot; `None` for an unknown code.
    #[must_use]
    pub fn contact(&self, leg: Leg) -> Option<Contact> {
        self.foot_contact
            .get(leg.index())
            .and_then(|c| Contact::from_u8(*c))
    }
}

impl Default for SensorSnapshotV2 {
    /// Current version, no joints, no contact, no IMU (identity orientation).
    fn default() -> Self {
        Self {
            header: MessageHeader::default(),
            world_q_pelvis: IDENTITY_QUATERNION,
            ..Self::zeroed()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::limits::tests::{coman_like, non_finite, out_of_range};
    use super::*;
    use proptest::prelude::*;

    fn valid() -> SensorSnapshotV2 {
        let mut s = SensorSnapshotV2 {
            header: MessageHeader::new(3, 11, 1_000, 1_500),
            joint_count: 12,
            foot_contact: [Contact::Made.as_u8(), Contact::None.as_u8()],
            imu_valid: 1,
            pelvis_acceleration_m_s2: [0.0, 0.0, 9.81],
            ..SensorSnapshotV2::default()
        };
        s.q_rad[3] = 0.87;
        s.qdot_rad_s[5] = -0.5;
        s
    }

    #[test]
    fn valid_sample_passes_and_unused_entries_are_ignored() {
        let mut s = valid();
        assert_eq!(s.validate(&coman_like()), Ok(()));
        s.q_rad[12] = f64::NAN;
        s.qdot_rad_s[15] = f64::INFINITY;
        assert_eq!(s.validate(&coman_like()), Ok(()));
    }

    #[test]
    fn imu_fields_are_ignored_when_not_valid() {
        let mut s = valid();
        s.world_q_pelvis = [f64::NAN; 4];
        assert_eq!(
            s.validate(&coman_like()),
            non_finite(MsgField::WorldQPelvis, 0)
        );
        s.imu_valid = 0;
        assert_eq!(s.validate(&coman_like()), Ok(()));
        s.imu_valid = 2;
        assert!(s.validate(&coman_like()).is_err());
    }

    #[test]
    fn wrenches_are_checked_only_where_valid() {
        let mut s = valid();
        s.sole_force_n[1] = [f64::NAN, 1e9, 0.0];
        s.sole_torque_n_m[1] = [f64::INFINITY; 3];
        assert_eq!(s.validate(&coman_like()), Ok(()));
        s.sole_wrench_valid = [1, 0];
        s.sole_force_n[0] = [0.0, 0.0, 160.0];
        s.sole_torque_n_m[0] = [1.0, -2.0, 0.1];
        assert_eq!(s.validate(&coman_like()), Ok(()));
        s.sole_wrench_valid[1] = 1;
        assert_eq!(
            s.validate(&coman_like()),
            non_finite(MsgField::SoleForceN, 3)
        );
        s.sole_force_n[1] = [0.0, 2e4, 0.0];
        assert_eq!(
            s.validate(&coman_like()),
            out_of_range(MsgField::SoleForceN, 4)
        );
        s.sole_force_n[1] = [0.0; 3];
        s.sole_torque_n_m[1] = [0.0, 0.0, -2e3];
        assert_eq!(
            s.validate(&coman_like()),
            out_of_range(MsgField::SoleTorqueNM, 5)
        );
        s.sole_torque_n_m[1] = [0.0; 3];
        s.sole_wrench_valid[0] = 2;
        assert_eq!(
            s.validate(&coman_like()),
            out_of_range(MsgField::SoleWrenchValid, 0)
        );
    }

    #[test]
    fn codes_and_counts_are_checked() {
        let mut s = valid();
        s.foot_contact[1] = 3;
        assert_eq!(
            s.validate(&coman_like()),
            out_of_range(MsgField::FootContact, 1)
        );
        let mut s = valid();
        s.joint_count = 17;
        assert_eq!(
            s.validate(&coman_like()),
            Err(RejectReason::BadCount {
                field: MsgField::JointCount,
                found: 17
            })
        );
    }

    proptest! {
        /// One bad joint value is reported with its field and index.
        #[test]
        fn one_bad_joint_is_located(j in 0usize..12, velocity in any::<bool>(), bad in prop_oneof![
            Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY), Just(2.0), Just(-7.5)]) {
            let mut s = valid();
            let (field, slot) = if velocity {
                (MsgField::QdotRadS, &mut s.qdot_rad_s[j])
            } else {
                (MsgField::QRad, &mut s.q_rad[j])
            };
            *slot = if velocity && bad.is_finite() { bad * 3.0 } else { bad };
            let index = j as u16;
            let expected = if bad.is_finite() {
                RejectReason::OutOfRange { field, index }
            } else {
                RejectReason::NonFinite { field, index }
            };
            prop_assert_eq!(s.validate(&coman_like()), Err(expected));
        }
    }
}
