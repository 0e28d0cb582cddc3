//! Tick fault flags: a `Copy` bit set, carried in every JointTargets and Telemetry
//! message. No heap data; a fault is a flag and a counter, never an `Err`.

/// Bit set of faults raised in one tick (or, on the wire, since the last sample).
#[repr(transparent)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct FaultFlags(pub u32);

impl FaultFlags {
    /// No valid sensor snapshot younger than `stale_after`: holding the last target.
    pub const STALE_SENSOR: Self = Self(1 << 0);
    /// No valid gait reference: holding the current pose.
    pub const NO_GAIT_REFERENCE: Self = Self(1 << 1);
    /// A sensor sample was rejected this tick (NaN/Inf, range, version, sequence).
    pub const SENSOR_REJECTED: Self = Self(1 << 2);
    /// A gait reference sample was rejected this tick.
    pub const GAIT_REJECTED: Self = Self(1 << 3);
    /// An obstacle sample was rejected this tick (the previous obstacles are kept
    /// while fresh).
    pub const OBSTACLES_REJECTED: Self = Self(1 << 4);
    /// The QP was infeasible: the relaxed solution (with QP_RELAXED) or a hold was
    /// published instead.
    pub const QP_INFEASIBLE: Self = Self(1 << 5);
    /// The solver reported a numerical error.
    pub const QP_NUMERICAL_ERROR: Self = Self(1 << 6);
    /// The solver hit its iteration limit.
    pub const QP_ITERATION_LIMIT: Self = Self(1 << 7);
    /// The published target holds position (q̇ = 0) instead of the QP solution.
    pub const HOLD: Self = Self(1 << 8);
    /// A non-finite value appeared in an input or an intermediate result.
    pub const NON_FINITE: Self = Self(1 << 9);
    /// A measured joint angle is outside its URDF limits.
    pub const JOINT_OUT_OF_LIMITS: Self = Self(1 << 10);
    /// The previous tick ended after its deadline.
    pub const DEADLINE_MISS: Self = Self(1 << 11);
    /// More obstacles arrived than the configured maximum; the nearest were kept.
    pub const OBSTACLES_TRUNCATED: Self = Self(1 << 12);
    /// Obstacle data is older than `stale_after`; obstacles were dropped.
    pub const STALE_OBSTACLES: Self = Self(1 << 13);
    /// A collision pair is closer than d_s (the damper pushes it apart).
    pub const INSIDE_SECURITY_DISTANCE: Self = Self(1 << 14);
    /// The QP was infeasible and the relaxed QP's solution was published (collision
    /// rows softened by penalised slacks, joint and velocity bounds hard); raised
    /// with QP_INFEASIBLE.
    pub const QP_RELAXED: Self = Self(1 << 15);

    /// No fault.
    pub const NONE: Self = Self(0);

    /// Every flag with its name, for printing and documentation.
    pub const NAMES: [(Self, &'static str); 16] = [
        (Self::STALE_SENSOR, "STALE_SENSOR"),
        (Self::NO_GAIT_REFERENCE, "NO_GAIT_REFERENCE"),
        (Self::SENSOR_REJECTED, "SENSOR_REJECTED"),
        (Self::GAIT_REJECTED, "GAIT_REJECTED"),
        (Self::OBSTACLES_REJECTED, "OBSTACLES_REJECTED"),
        (Self::QP_INFEASIBLE, "QP_INFEASIBLE"),
        (Self::QP_NUMERICAL_ERROR, "QP_NUMERICAL_ERROR"),
        (Self::QP_ITERATION_LIMIT, "QP_ITERATION_LIMIT"),
        (Self::HOLD, "HOLD"),
        (Self::NON_FINITE, "NON_FINITE"),
        (Self::JOINT_OUT_OF_LIMITS, "JOINT_OUT_OF_LIMITS"),
        (Self::DEADLINE_MISS, "DEADLINE_MISS"),
        (Self::OBSTACLES_TRUNCATED, "OBSTACLES_TRUNCATED"),
        (Self::STALE_OBSTACLES, "STALE_OBSTACLES"),
        (Self::INSIDE_SECURITY_DISTANCE, "INSIDE_SECURITY_DISTANCE"),
        (Self::QP_RELAXED, "QP_RELAXED"),
    ];

    /// True when every bit of `other` is set.
    #[must_use]
    pub const fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }

    /// True when any bit of `other` is set.
    #[must_use]
    pub const fn intersects(self, other: Self) -> bool {
        self.0 & other.0 != 0
    }

    /// True when no bit is set.
    #[must_use]
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Sets every bit of `other`.
    pub fn insert(&mut self, other: Self) {
        self.0 |= other.0;
    }

    /// Names of the set flags, for logs and the CLI (setup code: allocates).
    #[must_use]
    pub fn names(self) -> Vec<&'static str> {
        Self::NAMES
            .iter()
            .filter(|(flag, _)| self.contains(*flag))
            .map(|(_, name)| *name)
            .collect()
    }
}

impl core::ops::BitOr for FaultFlags {
    type Output = Self;
    fn bitor(self, rhs: Self) -> Self {
        Self(self.0 | rhs.0)
    }
}

impl core::ops::BitOrAssign for FaultFlags {
    fn bitor_assign(&mut self, rhs: Self) {
        self.0 |= rhs.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_are_distinct_bits() {
        let mut all = 0u32;
        for (flag, _) in FaultFlags::NAMES {
            assert_eq!(flag.0.count_ones(), 1);
            assert_eq!(all & flag.0, 0);
            all |= flag.0;
        }
    }

    #[test]
    fn names_lists_set_flags() {
        let f = FaultFlags::HOLD | FaultFlags::STALE_SENSOR;
        assert_eq!(f.names(), vec!["STALE_SENSOR", "HOLD"]);
        assert!(f.contains(FaultFlags::HOLD));
        assert!(!f.contains(FaultFlags::QP_INFEASIBLE));
    }
}
