//! `ObstaclesV1`: boxes around the robot from perception, in the world frame,
//! published on `sidestep/obstacles` whenever they change.

use core::mem::offset_of;

use iceoryx2::prelude::ZeroCopySend;

use super::bounds::{MAX_OBSTACLE_HALF_EXTENT_M, MAX_WORLD_COORDINATE_M};
use super::{check, MessageHeader, MsgField, RejectReason, WireMessage};
use super::{IDENTITY_QUATERNION, MAX_OBSTACLES};

/// One box obstacle in the world frame (88 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
pub struct Obstacle {
    /// Perception's identifier, stable while the obstacle is tracked.
    pub id: u32,
    /// Explicit padding, zero.
    pub _pad0: u32,
    /// Centre of the box in the world frame (m).
    pub world_p_center_m: [f64; 3],
    /// Orientation of the box in the world frame, `[w, x, y, z]`.
    pub world_q: [f64; 4],
    /// Half extents along the box's own x, y, z axes (m, ≥ 0).
    pub half_extents_m: [f64; 3],
}

/// The current obstacle set (1456 bytes); entries from `count` on are ignored.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("sidestep::ObstaclesV1")]
pub struct ObstaclesV1 {
    /// Common header; `source_timestamp_ns` is when perception saw the scene.
    pub header: MessageHeader,
    /// Obstacles used, at most [`MAX_OBSTACLES`].
    pub count: u32,
    /// Explicit padding, zero.
    pub _pad0: u32,
    /// The obstacles; the first `count` are used.
    pub obstacles: [Obstacle; MAX_OBSTACLES],
}

const _: () = {
    assert!(core::mem::size_of::<Obstacle>() == 88);
    assert!(core::mem::align_of::<Obstacle>() == 8);
    assert!(offset_of!(Obstacle, world_p_center_m) == 8);
    assert!(offset_of!(Obstacle, world_q) == 32);
    assert!(offset_of!(Obstacle, half_extents_m) == 64);
    assert!(core::mem::size_of::<ObstaclesV1>() == 48 + 88 * MAX_OBSTACLES);
    assert!(core::mem::align_of::<ObstaclesV1>() == 8);
    assert!(offset_of!(ObstaclesV1, count) == 40);
    assert!(offset_of!(ObstaclesV1, obstacles) == 48);
};

impl Obstacle {
    /// All bytes zero.
    #[must_use]
    pub const fn zeroed() -> Self {
        Self {
            id: 0,
            _pad0: 0,
            world_p_center_m: [0.0; 3],
            world_q: [0.0; 4],
            half_extents_m: [0.0; 3],
        }
    }
}

impl Default for Obstacle {
    /// A point at the world origin with identity orientation.
    fn default() -> Self {
        Self {
            world_q: IDENTITY_QUATERNION,
            ..Self::zeroed()
        }
    }
}

impl ObstaclesV1 {
    /// All bytes zero.
    #[must_use]
    pub const fn zeroed() -> Self {
        Self {
            header: MessageHeader::zeroed(),
            count: 0,
            _pad0: 0,
            obstacles: [Obstacle::zeroed(); MAX_OBSTACLES],
        }
    }

    /// Checks version, timestamps, `count ≤ MAX_OBSTACLES`, and for every used
    /// obstacle: centre within the world bound, unit quaternion, half extents in
    /// `[0, MAX_OBSTACLE_HALF_EXTENT_M]`. Indices are `obstacle * 3 + axis`
    /// (`obstacle * 4` for the quaternion).
    pub fn validate(&self) -> Result<(), RejectReason> {
        self.header.validate()?;
        check::count(MsgField::ObstacleCount, self.count, MAX_OBSTACLES)?;
        for (i, o) in self.used().iter().enumerate() {
            check::finite_abs_max(
                MsgField::ObstacleCenter,
                &o.world_p_center_m,
                MAX_WORLD_COORDINATE_M,
                3 * i,
            )?;
            check::unit_quaternion(MsgField::ObstacleOrientation, &o.world_q, 4 * i)?;
            check::finite_within(
                MsgField::ObstacleHalfExtents,
                &o.half_extents_m,
                0.0,
                MAX_OBSTACLE_HALF_EXTENT_M,
                3 * i,
            )?;
        }
        Ok(())
    }

    /// The used obstacles: the first `count`, clamped to [`MAX_OBSTACLES`].
    #[must_use]
    pub fn used(&self) -> &[Obstacle] {
        let n = (self.count as usize).min(MAX_OBSTACLES);
        self.obstacles.get(..n).unwrap_or(&[])
    }
}

impl Default for ObstaclesV1 {
    /// Current version, no obstacles (every slot a default [`Obstacle`]).
    fn default() -> Self {
        Self {
            header: MessageHeader::default(),
            obstacles: [Obstacle::default(); MAX_OBSTACLES],
            ..Self::zeroed()
        }
    }
}

impl WireMessage for ObstaclesV1 {
    const TYPE_NAME: &'static str = "sidestep::ObstaclesV1";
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
    use proptest::prelude::*;

    fn with(count: u32) -> ObstaclesV1 {
        let mut o = ObstaclesV1 {
            count,
            ..ObstaclesV1::default()
        };
        for (i, b) in o.obstacles.iter_mut().enumerate() {
            b.id = i as u32;
            b.world_p_center_m = [0.3, -0.1 * i as f64, 0.09];
            b.half_extents_m = [0.01, 0.02, 0.09];
        }
        o
    }

    #[test]
    fn used_obstacles_are_checked_and_the_rest_ignored() {
        let mut o = with(2);
        assert_eq!(o.validate(), Ok(()));
        o.obstacles[2].world_q = [0.0; 4];
        assert_eq!(o.validate(), Ok(()));
        o.obstacles[1].half_extents_m[2] = -0.01;
        assert_eq!(
            o.validate(),
            Err(RejectReason::OutOfRange {
                field: MsgField::ObstacleHalfExtents,
                index: 5
            })
        );
        assert_eq!(o.used().len(), 2);
    }

    #[test]
    fn count_above_capacity_is_rejected() {
        let o = with(MAX_OBSTACLES as u32 + 1);
        assert_eq!(
            o.validate(),
            Err(RejectReason::BadCount {
                field: MsgField::ObstacleCount,
                found: 17
            })
        );
        assert_eq!(o.used().len(), MAX_OBSTACLES);
        assert_eq!(with(MAX_OBSTACLES as u32).validate(), Ok(()));
    }

    #[test]
    fn type_name_matches_the_derive() {
        // SAFETY: calling `type_name` has no precondition.
        let derived = unsafe { <ObstaclesV1 as ZeroCopySend>::type_name() };
        assert_eq!(derived, ObstaclesV1::TYPE_NAME);
    }

    proptest! {
        /// A NaN in obstacle k's centre is reported at k*3+axis, whatever k.
        #[test]
        fn nan_is_located(k in 0usize..MAX_OBSTACLES, axis in 0usize..3) {
            let mut o = with(MAX_OBSTACLES as u32);
            o.obstacles[k].world_p_center_m[axis] = f64::NAN;
            prop_assert_eq!(o.validate(), Err(RejectReason::NonFinite {
                field: MsgField::ObstacleCenter, index: (3 * k + axis) as u16 }));
        }
    }
}
