"""ctypes mirror of the sidestep wire messages (src/msg in the Rust crate).

Each payload class carries its iceoryx2 type name (``type_name()``, as the
iceoryx2 Python bindings expect, and ``IOX2_TYPE_NAME``), so a peer built
against another layout is refused by iceoryx2 itself. Use the iceoryx2 Python
package of the same version as the controller (0.9.3).

``test_layout.py`` checks every size, offset, array shape, element type,
constant and fault bit here against the Rust layout (``sidestep layout --json``);
``tests/bindings_layout.rs`` runs it in CI.

Conventions: timestamps are CLOCK_MONOTONIC ns (``time.monotonic_ns()``).
"pelvis" is the Waist link frame (x forward, y left, z up), "world" the gait
world frame, quaternions are [w, x, y, z]. Joint arrays: left leg HipSag, HipLat,
HipYaw, KneeSag, AnkLat, AnkSag, then the right leg. Per-foot arrays are
[left, right]. ``_pad*`` fields are explicit padding (leave zero); there is no
implicit padding. docs/messages.md describes every field.
"""

import ctypes

# ---- constants --------------------------------------------------------------

FORMAT_VERSION = 1
MAX_JOINTS = 16
MAX_OBSTACLES = 16
MAX_PAIRS = 7 + 3 * MAX_OBSTACLES

# GaitReferenceV1.support
SUPPORT_DOUBLE = 0
SUPPORT_LEFT = 1
SUPPORT_RIGHT = 2

# legs, and the index of per-foot arrays
LEG_LEFT = 0
LEG_RIGHT = 1

# SensorSnapshotV2.foot_contact
CONTACT_NONE = 0
CONTACT_MADE = 1
CONTACT_UNKNOWN = 2

# solve_path: how the joint targets were produced
SOLVE_PATH_HOLD = 0
SOLVE_PATH_WARM = 1
SOLVE_PATH_CLARABEL = 2
SOLVE_PATH_RELAXED = 3

# solver_status (mirrors Clarabel's statuses)
SOLVER_STATUS_NOT_RUN = 0
SOLVER_STATUS_SOLVED = 1
SOLVER_STATUS_ALMOST_SOLVED = 2
SOLVER_STATUS_PRIMAL_INFEASIBLE = 3
SOLVER_STATUS_DUAL_INFEASIBLE = 4
SOLVER_STATUS_ALMOST_PRIMAL_INFEASIBLE = 5
SOLVER_STATUS_ALMOST_DUAL_INFEASIBLE = 6
SOLVER_STATUS_MAX_ITERATIONS = 7
SOLVER_STATUS_MAX_TIME = 8
SOLVER_STATUS_NUMERICAL_ERROR = 9
SOLVER_STATUS_INSUFFICIENT_PROGRESS = 10
SOLVER_STATUS_CALLBACK_TERMINATED = 11

# Prefixes of the integer constants above (used by the layout check).
CONSTANT_PREFIXES = ("FORMAT_VERSION", "MAX_", "SUPPORT_", "LEG_", "CONTACT_",
                     "SOLVE_PATH_", "SOLVER_STATUS_")

# fault_flags bits (sidestep::control::FaultFlags)
FAULT_FLAGS = {
    "STALE_SENSOR": 1 << 0,
    "NO_GAIT_REFERENCE": 1 << 1,
    "SENSOR_REJECTED": 1 << 2,
    "GAIT_REJECTED": 1 << 3,
    "OBSTACLES_REJECTED": 1 << 4,
    "QP_INFEASIBLE": 1 << 5,
    "QP_NUMERICAL_ERROR": 1 << 6,
    "QP_ITERATION_LIMIT": 1 << 7,
    "HOLD": 1 << 8,
    "NON_FINITE": 1 << 9,
    "JOINT_OUT_OF_LIMITS": 1 << 10,
    "DEADLINE_MISS": 1 << 11,
    "OBSTACLES_TRUNCATED": 1 << 12,
    "STALE_OBSTACLES": 1 << 13,
    "INSIDE_SECURITY_DISTANCE": 1 << 14,
    "QP_RELAXED": 1 << 15,
}


def fault_names(bits):
    """Names of the fault flags set in ``bits``, in bit order."""
    return [name for name, bit in FAULT_FLAGS.items() if bits & bit]


IDENTITY_QUATERNION = (1.0, 0.0, 0.0, 0.0)

_f64 = ctypes.c_double
_u8 = ctypes.c_uint8
_u16 = ctypes.c_uint16
_u32 = ctypes.c_uint32
_u64 = ctypes.c_uint64
_i64 = ctypes.c_int64


class _Payload(ctypes.Structure):
    """Base of the payload classes: type name for iceoryx2."""

    IOX2_TYPE_NAME = ""

    @classmethod
    def type_name(cls):
        """The iceoryx2 type name (e.g. ``sidestep::SensorSnapshotV2``)."""
        return cls.IOX2_TYPE_NAME


# ---- nested structs ---------------------------------------------------------

class MessageHeader(ctypes.Structure):
    """Common header of every message (40 bytes)."""

    _fields_ = [
        ("format_version", _u32),        # FORMAT_VERSION
        ("_pad0", _u32),
        ("sequence", _u64),              # strictly increasing per publisher epoch
        ("publisher_epoch", _u64),       # new at every publisher process start
        ("source_timestamp_ns", _u64),   # when the data was taken
        ("publish_timestamp_ns", _u64),  # when it was published, >= source
    ]


class Obstacle(ctypes.Structure):
    """One box obstacle in the world frame (88 bytes)."""

    _fields_ = [
        ("id", _u32),
        ("_pad0", _u32),
        ("world_p_center_m", _f64 * 3),  # box centre, world (m)
        ("world_q", _f64 * 4),           # box orientation, world, [w x y z]
        ("half_extents_m", _f64 * 3),    # along the box's axes (m, >= 0)
    ]


class RejectCounters(ctypes.Structure):
    """Rejected samples of one input channel per reason, totals (48 bytes)."""

    _fields_ = [
        ("non_finite", _u64),
        ("out_of_range", _u64),
        ("wrong_version", _u64),
        ("sequence", _u64),      # not increasing, or a leap past service.max_sequence_jump
        ("stale", _u64),         # old on arrival, or the kept sample aged out
        ("implausible", _u64),   # encoder glitch
    ]


# ---- payloads ---------------------------------------------------------------

class SensorSnapshotV2(_Payload):
    """HAL -> controller, "sidestep/sensors", every tick (488 bytes)."""

    IOX2_TYPE_NAME = "sidestep::SensorSnapshotV2"
    _fields_ = [
        ("header", MessageHeader),               # source = encoder read time
        ("joint_count", _u32),                   # 12 for COMAN's legs
        ("foot_contact", _u8 * 2),               # CONTACT_*, [left, right]
        ("imu_valid", _u8),                      # 1: IMU fields hold a measurement
        ("_pad0", _u8),
        ("q_rad", _f64 * MAX_JOINTS),            # joint angles (rad)
        ("qdot_rad_s", _f64 * MAX_JOINTS),       # joint velocities (rad/s)
        ("world_q_pelvis", _f64 * 4),            # pelvis orientation in world, [w x y z]
        ("pelvis_omega_rad_s", _f64 * 3),        # gyro, pelvis axes (rad/s)
        ("pelvis_acceleration_m_s2", _f64 * 3),  # specific force, pelvis axes (m/s^2)
        ("sole_wrench_valid", _u8 * 2),          # 1: that foot's F/T wrench is measured
        ("_pad1", _u8 * 6),
        ("sole_force_n", (_f64 * 3) * 2),        # ankle F/T force at the sole, sole axes (N)
        ("sole_torque_n_m", (_f64 * 3) * 2),     # torque about the sole origin, sole axes (N m)
    ]


class GaitReferenceV1(_Payload):
    """Gait generator -> controller, "sidestep/gait_ref", every tick (440 bytes)."""

    IOX2_TYPE_NAME = "sidestep::GaitReferenceV1"
    _fields_ = [
        ("header", MessageHeader),
        ("step_index", _u32),
        ("support", _u8),                        # SUPPORT_*
        ("landing_modification_armed", _u8),     # 1: run landing modification this swing
        ("support_leg", _u8),                    # LEG_*: leg of world_*_support_sole
        ("_pad0", _u8),
        ("swing_progress", _f64),                # [0, 1], 0 in double support
        ("time_s", _f64),                        # gait time (s)
        ("pelvis_p_sole_m", (_f64 * 3) * 2),     # desired sole positions, pelvis (m)
        ("pelvis_q_sole", (_f64 * 4) * 2),       # desired sole orientations, pelvis
        ("pelvis_twist_sole", (_f64 * 6) * 2),   # v (m/s) then w (rad/s), pelvis axes
        ("w_e", _f64 * 12),                      # W_e: left [vx vy vz wx wy wz], right
        ("world_p_support_sole_m", _f64 * 3),    # support sole position, world (m)
        ("world_q_support_sole", _f64 * 4),      # support sole orientation, world
        ("world_landing_xy_m", _f64 * 2),        # planned landing x, y, world (m)
    ]


class ObstaclesV1(_Payload):
    """Perception -> controller, "sidestep/obstacles" (1456 bytes)."""

    IOX2_TYPE_NAME = "sidestep::ObstaclesV1"
    _fields_ = [
        ("header", MessageHeader),
        ("count", _u32),                         # used entries, <= MAX_OBSTACLES
        ("_pad0", _u32),
        ("obstacles", Obstacle * MAX_OBSTACLES),
    ]


class JointTargetsV1(_Payload):
    """Controller -> HAL, "sidestep/joint_targets", every tick (328 bytes)."""

    IOX2_TYPE_NAME = "sidestep::JointTargetsV1"
    _fields_ = [
        ("header", MessageHeader),
        ("joint_count", _u32),
        ("fault_flags", _u32),                   # FAULT_FLAGS bits
        ("solve_path", _u8),                     # SOLVE_PATH_*
        ("solver_status", _u8),                  # SOLVER_STATUS_*
        ("_pad0", _u8 * 6),
        ("tick", _u64),
        ("input_sensor_sequence", _u64),         # header.sequence of the snapshot used
        ("q_target_rad", _f64 * MAX_JOINTS),     # joint angle targets (rad)
        ("qdot_target_rad_s", _f64 * MAX_JOINTS),  # joint velocity targets (rad/s)
    ]


class LandingUpdateV1(_Payload):
    """Controller -> gait generator, "sidestep/landing", during swings (72 bytes)."""

    IOX2_TYPE_NAME = "sidestep::LandingUpdateV1"
    _fields_ = [
        ("header", MessageHeader),
        ("step_index", _u32),
        ("swing_leg", _u8),                      # LEG_*
        ("active", _u8),                         # 1 while landing modification runs
        ("_pad0", _u8 * 2),
        ("world_shift_xy_m", _f64 * 2),          # D_k - D_0, world x, y (m)
        ("tick", _u64),
    ]


class TelemetryV2(_Payload):
    """Controller -> monitor, "sidestep/telemetry", every tick (856 bytes)."""

    IOX2_TYPE_NAME = "sidestep::TelemetryV2"
    _fields_ = [
        ("header", MessageHeader),
        ("tick", _u64),
        ("period_ns", _u64),
        ("wake_latency_ns", _i64),               # wake-up minus scheduled release
        ("compute_ns", _u64),
        ("end_to_deadline_ns", _i64),            # < 0: deadline missed
        ("sensor_age_ns", _i64),                 # of the last accepted sample; 2**63 - 1: none yet
        ("gait_age_ns", _i64),
        ("obstacles_age_ns", _i64),
        ("deadline_misses", _u64),
        ("missed_cycles", _u64),
        ("fault_flags", _u32),
        ("solver_status", _u8),
        ("solve_path", _u8),
        ("solver_iterations", _u16),
        ("pair_count", _u32),                    # pair slots: 7 + 3 * max_obstacles
        ("obstacle_count", _u32),                # obstacle slots in use
        ("min_distance_m", _f64),                # over evaluated pairs; +inf when none
        ("pair_distance_m", _f64 * MAX_PAIRS),   # m, < 0 when overlapping, +inf when absent
        ("active_collision_rows", _u64),         # bit i: pair i's row active
        ("present_collision_rows", _u64),        # bit i: pair i evaluated this tick
        ("active_lower_bounds", _u16),           # bit j: joint j at its lower qdot bound
        ("active_upper_bounds", _u16),
        ("snapshot_to_target_ns", _u32),         # target publish - snapshot source (ns); 0: none
        ("receive_ns", _u32),                    # loop stages (ns)
        ("supervise_ns", _u32),
        ("assemble_ns", _u32),
        ("solve_ns", _u32),
        ("publish_ns", _u32),
        ("_pad1", _u32),
        ("sensor_source_timestamp_ns", _u64),    # of the snapshot the targets answer
        ("targets_publish_timestamp_ns", _u64),  # 0: no target this tick
        ("sensor_rejects", RejectCounters),
        ("gait_rejects", RejectCounters),
        ("obstacle_rejects", RejectCounters),
        ("hold_ticks", _u64),
        ("qp_failures", _u64),
        ("relaxed_ticks", _u64),
        ("clarabel_ticks", _u64),
        ("warm_ticks", _u64),
        ("targets_published", _u64),
        ("allocations_other_ticks", _u64),
        ("allocations_clarabel_ticks", _u64),
    ]


# Every wire type, nested structs first (the order of the Rust layout).
ALL_TYPES = (MessageHeader, Obstacle, RejectCounters, SensorSnapshotV2,
             GaitReferenceV1, ObstaclesV1, JointTargetsV1, LandingUpdateV1,
             TelemetryV2)


def make_header(sequence, publisher_epoch, source_timestamp_ns, publish_timestamp_ns):
    """A header of the current format version."""
    return MessageHeader(format_version=FORMAT_VERSION, sequence=sequence,
                         publisher_epoch=publisher_epoch,
                         source_timestamp_ns=source_timestamp_ns,
                         publish_timestamp_ns=publish_timestamp_ns)
