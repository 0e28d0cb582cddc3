/*
 * sidestep.h - wire messages of the sidestep controller, for C (C11) and C++.
 *
 * Hand-written mirror of the Rust module src/msg; tests/bindings_layout.rs compiles a
 * program against this header (cc -std=c11 and c++ -std=c++17, -Wall -Wextra
 * -Werror) and compares every sizeof/offsetof, array shape and element type with
 * the Rust layout (`sidestep layout --json`). Change both together, and bump the
 * V<n> type names and SIDESTEP_FORMAT_VERSION with any layout change.
 *
 * Use with iceoryx2's C/C++ bindings (same version as the controller, 0.9.3):
 * publish-subscribe services "sidestep/sensors", "sidestep/gait_ref",
 * "sidestep/obstacles" (inputs) and "sidestep/joint_targets", "sidestep/landing",
 * "sidestep/telemetry" (outputs), with the type names below (C++: the struct's
 * IOX2_TYPE_NAME member) so iceoryx2 refuses a peer with another layout.
 *
 * Conventions: timestamps are CLOCK_MONOTONIC ns. "pelvis" = the Waist link frame
 * (x forward, y left, z up); "world" = the gait world frame; quaternions are
 * [w, x, y, z]. Joint arrays: left leg HipSag, HipLat, HipYaw, KneeSag, AnkLat,
 * AnkSag, then the right leg in the same order. Per-foot arrays: [left, right].
 * Fields named _pad* are explicit padding: write zero. There is no implicit
 * padding anywhere. See docs/messages.md for every field's unit and meaning.
 */
#ifndef SIDESTEP_H
#define SIDESTEP_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
#define SIDESTEP_STATIC_ASSERT(cond, msg) static_assert(cond, msg)
#define SIDESTEP_ALIGNOF(t) alignof(t)
extern "C" {
#else
#define SIDESTEP_STATIC_ASSERT(cond, msg) _Static_assert(cond, msg)
#define SIDESTEP_ALIGNOF(t) _Alignof(t)
#endif

/* ---- constants ---------------------------------------------------------- */

#define SIDESTEP_FORMAT_VERSION 1u
#define SIDESTEP_MAX_JOINTS 16
#define SIDESTEP_MAX_OBSTACLES 16
#define SIDESTEP_MAX_PAIRS (7 + 3 * SIDESTEP_MAX_OBSTACLES)

/* iceoryx2 type names */
#define SIDESTEP_SENSOR_SNAPSHOT_V2_TYPE_NAME "sidestep::SensorSnapshotV2"
#define SIDESTEP_GAIT_REFERENCE_V1_TYPE_NAME "sidestep::GaitReferenceV1"
#define SIDESTEP_OBSTACLES_V1_TYPE_NAME "sidestep::ObstaclesV1"
#define SIDESTEP_JOINT_TARGETS_V1_TYPE_NAME "sidestep::JointTargetsV1"
#define SIDESTEP_LANDING_UPDATE_V1_TYPE_NAME "sidestep::LandingUpdateV1"
#define SIDESTEP_TELEMETRY_V2_TYPE_NAME "sidestep::TelemetryV2"

/* GaitReferenceV1.support */
#define SIDESTEP_SUPPORT_DOUBLE 0u
#define SIDESTEP_SUPPORT_LEFT 1u
#define SIDESTEP_SUPPORT_RIGHT 2u

/* legs, and the index of per-foot arrays */
#define SIDESTEP_LEG_LEFT 0u
#define SIDESTEP_LEG_RIGHT 1u

/* SensorSnapshotV2.foot_contact */
#define SIDESTEP_CONTACT_NONE 0u
#define SIDESTEP_CONTACT_MADE 1u
#define SIDESTEP_CONTACT_UNKNOWN 2u

/* solve_path: how the joint targets were produced */
#define SIDESTEP_SOLVE_PATH_HOLD 0u     /* no QP solution used: qdot = 0 */
#define SIDESTEP_SOLVE_PATH_WARM 1u     /* previous active set, KKT-certified */
#define SIDESTEP_SOLVE_PATH_CLARABEL 2u /* full Clarabel solve */
#define SIDESTEP_SOLVE_PATH_RELAXED 3u  /* relaxed fallback solve */

/* solver_status (mirrors Clarabel's statuses) */
#define SIDESTEP_SOLVER_STATUS_NOT_RUN 0u
#define SIDESTEP_SOLVER_STATUS_SOLVED 1u
#define SIDESTEP_SOLVER_STATUS_ALMOST_SOLVED 2u
#define SIDESTEP_SOLVER_STATUS_PRIMAL_INFEASIBLE 3u
#define SIDESTEP_SOLVER_STATUS_DUAL_INFEASIBLE 4u
#define SIDESTEP_SOLVER_STATUS_ALMOST_PRIMAL_INFEASIBLE 5u
#define SIDESTEP_SOLVER_STATUS_ALMOST_DUAL_INFEASIBLE 6u
#define SIDESTEP_SOLVER_STATUS_MAX_ITERATIONS 7u
#define SIDESTEP_SOLVER_STATUS_MAX_TIME 8u
#define SIDESTEP_SOLVER_STATUS_NUMERICAL_ERROR 9u
#define SIDESTEP_SOLVER_STATUS_INSUFFICIENT_PROGRESS 10u
#define SIDESTEP_SOLVER_STATUS_CALLBACK_TERMINATED 11u

/* fault_flags bits (sidestep::control::FaultFlags) */
#define SIDESTEP_FAULT_STALE_SENSOR (1u << 0)
#define SIDESTEP_FAULT_NO_GAIT_REFERENCE (1u << 1)
#define SIDESTEP_FAULT_SENSOR_REJECTED (1u << 2)
#define SIDESTEP_FAULT_GAIT_REJECTED (1u << 3)
#define SIDESTEP_FAULT_OBSTACLES_REJECTED (1u << 4)
#define SIDESTEP_FAULT_QP_INFEASIBLE (1u << 5)
#define SIDESTEP_FAULT_QP_NUMERICAL_ERROR (1u << 6)
#define SIDESTEP_FAULT_QP_ITERATION_LIMIT (1u << 7)
#define SIDESTEP_FAULT_HOLD (1u << 8)
#define SIDESTEP_FAULT_NON_FINITE (1u << 9)
#define SIDESTEP_FAULT_JOINT_OUT_OF_LIMITS (1u << 10)
#define SIDESTEP_FAULT_DEADLINE_MISS (1u << 11)
#define SIDESTEP_FAULT_OBSTACLES_TRUNCATED (1u << 12)
#define SIDESTEP_FAULT_STALE_OBSTACLES (1u << 13)
#define SIDESTEP_FAULT_INSIDE_SECURITY_DISTANCE (1u << 14)
#define SIDESTEP_FAULT_QP_RELAXED (1u << 15)
#define SIDESTEP_FAULT_COUNT 16

/* ---- nested structs ------------------------------------------------------ */

/* Common header of every message (40 bytes). */
typedef struct SidestepMessageHeader {
    uint32_t format_version;       /* SIDESTEP_FORMAT_VERSION */
    uint32_t _pad0;
    uint64_t sequence;             /* strictly increasing per publisher epoch */
    uint64_t publisher_epoch;      /* new at every publisher process start */
    uint64_t source_timestamp_ns;  /* when the data was taken */
    uint64_t publish_timestamp_ns; /* when it was published, >= source */
} SidestepMessageHeader;

/* One box obstacle in the world frame (88 bytes). */
typedef struct SidestepObstacle {
    uint32_t id;                 /* perception's identifier */
    uint32_t _pad0;
    double world_p_center_m[3];  /* box centre, world (m) */
    double world_q[4];           /* box orientation, world, [w x y z] */
    double half_extents_m[3];    /* along the box's axes (m, >= 0) */
} SidestepObstacle;

/* Rejected samples of one input channel per reason, totals (48 bytes). */
typedef struct SidestepRejectCounters {
    uint64_t non_finite;
    uint64_t out_of_range;
    uint64_t wrong_version;
    uint64_t sequence;       /* not increasing, or a leap past service.max_sequence_jump */
    uint64_t stale;          /* old on arrival, or the kept sample aged out */
    uint64_t implausible;    /* encoder glitch: joints moved faster than the limits allow */
} SidestepRejectCounters;

/* ---- payloads ------------------------------------------------------------ */

/* HAL -> controller, "sidestep/sensors", every tick (488 bytes). */
typedef struct SidestepSensorSnapshotV2 {
#ifdef __cplusplus
    static constexpr const char *IOX2_TYPE_NAME = SIDESTEP_SENSOR_SNAPSHOT_V2_TYPE_NAME;
#endif
    SidestepMessageHeader header;               /* source = encoder read time */
    uint32_t joint_count;                       /* 12 for COMAN's legs */
    uint8_t foot_contact[2];                    /* SIDESTEP_CONTACT_*, [left, right] */
    uint8_t imu_valid;                          /* 1: IMU fields hold a measurement */
    uint8_t _pad0;
    double q_rad[SIDESTEP_MAX_JOINTS];          /* joint angles (rad) */
    double qdot_rad_s[SIDESTEP_MAX_JOINTS];     /* joint velocities (rad/s) */
    double world_q_pelvis[4];                   /* pelvis orientation in world, [w x y z] */
    double pelvis_omega_rad_s[3];               /* gyro, pelvis axes (rad/s) */
    double pelvis_acceleration_m_s2[3];         /* specific force, pelvis axes (m/s^2) */
    uint8_t sole_wrench_valid[2];               /* 1: that foot's F/T wrench holds a measurement */
    uint8_t _pad1[6];
    double sole_force_n[2][3];                  /* ankle F/T force at the sole, sole axes (N) */
    double sole_torque_n_m[2][3];               /* ankle F/T torque about the sole origin, sole axes (N m) */
} SidestepSensorSnapshotV2;

/* Gait generator -> controller, "sidestep/gait_ref", every tick (440 bytes). */
typedef struct SidestepGaitReferenceV1 {
#ifdef __cplusplus
    static constexpr const char *IOX2_TYPE_NAME = SIDESTEP_GAIT_REFERENCE_V1_TYPE_NAME;
#endif
    SidestepMessageHeader header;          /* source = time the reference is for */
    uint32_t step_index;                   /* current footstep in the plan */
    uint8_t support;                       /* SIDESTEP_SUPPORT_* */
    uint8_t landing_modification_armed;    /* 1: run landing modification this swing */
    uint8_t support_leg;                   /* SIDESTEP_LEG_*: leg of world_*_support_sole */
    uint8_t _pad0;
    double swing_progress;                 /* [0, 1], 0 in double support */
    double time_s;                         /* gait time (s) */
    double pelvis_p_sole_m[2][3];          /* desired sole positions, pelvis (m) */
    double pelvis_q_sole[2][4];            /* desired sole orientations, pelvis, [w x y z] */
    double pelvis_twist_sole[2][6];        /* desired sole twists, pelvis axes: v (m/s), w (rad/s) */
    double w_e[12];                        /* W_e diagonal: left [vx vy vz wx wy wz], then right */
    double world_p_support_sole_m[3];      /* support sole position, world (m) */
    double world_q_support_sole[4];        /* support sole orientation, world, [w x y z] */
    double world_landing_xy_m[2];          /* planned swing landing x, y, world (m) */
} SidestepGaitReferenceV1;

/* Perception -> controller, "sidestep/obstacles" (1456 bytes). */
typedef struct SidestepObstaclesV1 {
#ifdef __cplusplus
    static constexpr const char *IOX2_TYPE_NAME = SIDESTEP_OBSTACLES_V1_TYPE_NAME;
#endif
    SidestepMessageHeader header;                     /* source = when the scene was seen */
    uint32_t count;                                   /* used entries, <= SIDESTEP_MAX_OBSTACLES */
    uint32_t _pad0;
    SidestepObstacle obstacles[SIDESTEP_MAX_OBSTACLES];
} SidestepObstaclesV1;

/* Controller -> HAL, "sidestep/joint_targets", every tick (328 bytes). */
typedef struct SidestepJointTargetsV1 {
#ifdef __cplusplus
    static constexpr const char *IOX2_TYPE_NAME = SIDESTEP_JOINT_TARGETS_V1_TYPE_NAME;
#endif
    SidestepMessageHeader header;                  /* source = tick wake-up time */
    uint32_t joint_count;                          /* 12 for COMAN's legs */
    uint32_t fault_flags;                          /* SIDESTEP_FAULT_* bits */
    uint8_t solve_path;                            /* SIDESTEP_SOLVE_PATH_* */
    uint8_t solver_status;                         /* SIDESTEP_SOLVER_STATUS_* */
    uint8_t _pad0[6];
    uint64_t tick;                                 /* controller tick counter */
    uint64_t input_sensor_sequence;                /* header.sequence of the snapshot used */
    double q_target_rad[SIDESTEP_MAX_JOINTS];      /* joint angle targets (rad) */
    double qdot_target_rad_s[SIDESTEP_MAX_JOINTS]; /* joint velocity targets (rad/s) */
} SidestepJointTargetsV1;

/* Controller -> gait generator, "sidestep/landing", during swings (72 bytes). */
typedef struct SidestepLandingUpdateV1 {
#ifdef __cplusplus
    static constexpr const char *IOX2_TYPE_NAME = SIDESTEP_LANDING_UPDATE_V1_TYPE_NAME;
#endif
    SidestepMessageHeader header;  /* source = tick wake-up time */
    uint32_t step_index;           /* the swing this shift belongs to */
    uint8_t swing_leg;             /* SIDESTEP_LEG_* */
    uint8_t active;                /* 1 while landing modification runs */
    uint8_t _pad0[2];
    double world_shift_xy_m[2];    /* D_k - D_0, world x, y (m) */
    uint64_t tick;                 /* controller tick counter */
} SidestepLandingUpdateV1;

/* Controller -> monitor, "sidestep/telemetry", every tick (856 bytes). */
typedef struct SidestepTelemetryV2 {
#ifdef __cplusplus
    static constexpr const char *IOX2_TYPE_NAME = SIDESTEP_TELEMETRY_V2_TYPE_NAME;
#endif
    SidestepMessageHeader header;                /* source = tick wake-up time */
    uint64_t tick;
    uint64_t period_ns;
    int64_t wake_latency_ns;                     /* wake-up minus scheduled release */
    uint64_t compute_ns;                         /* wake-up to end of computation */
    int64_t end_to_deadline_ns;                  /* < 0: deadline missed */
    int64_t sensor_age_ns;                       /* of the last accepted sample; INT64_MAX: none yet */
    int64_t gait_age_ns;
    int64_t obstacles_age_ns;
    uint64_t deadline_misses;                    /* total */
    uint64_t missed_cycles;                      /* total */
    uint32_t fault_flags;                        /* SIDESTEP_FAULT_* bits */
    uint8_t solver_status;                       /* SIDESTEP_SOLVER_STATUS_* */
    uint8_t solve_path;                          /* SIDESTEP_SOLVE_PATH_* */
    uint16_t solver_iterations;
    uint32_t pair_count;                         /* pair slots: 7 + 3 * max_obstacles */
    uint32_t obstacle_count;                     /* obstacle slots in use */
    double min_distance_m;                       /* over evaluated pairs; +inf when none */
    double pair_distance_m[SIDESTEP_MAX_PAIRS];  /* m, < 0 when overlapping, +inf when absent */
    uint64_t active_collision_rows;              /* bit i: pair i's row active */
    uint64_t present_collision_rows;             /* bit i: pair i evaluated this tick */
    uint16_t active_lower_bounds;                /* bit j: joint j at its lower qdot bound */
    uint16_t active_upper_bounds;                /* bit j: joint j at its upper qdot bound */
    uint32_t snapshot_to_target_ns;              /* target publish - snapshot source (ns), 0: no target */
    uint32_t receive_ns;                         /* loop stages (ns) */
    uint32_t supervise_ns;
    uint32_t assemble_ns;
    uint32_t solve_ns;
    uint32_t publish_ns;
    uint32_t _pad1;
    uint64_t sensor_source_timestamp_ns;         /* of the snapshot the targets answer */
    uint64_t targets_publish_timestamp_ns;       /* 0: no target this tick */
    SidestepRejectCounters sensor_rejects;
    SidestepRejectCounters gait_rejects;
    SidestepRejectCounters obstacle_rejects;
    uint64_t hold_ticks;                         /* totals */
    uint64_t qp_failures;
    uint64_t relaxed_ticks;
    uint64_t clarabel_ticks;
    uint64_t warm_ticks;
    uint64_t targets_published;
    uint64_t allocations_other_ticks;            /* heap allocations in the loop */
    uint64_t allocations_clarabel_ticks;
} SidestepTelemetryV2;

/* The sizes the Rust side asserts; the binding test checks every offset too. */
SIDESTEP_STATIC_ASSERT(sizeof(SidestepMessageHeader) == 40, "SidestepMessageHeader size");
SIDESTEP_STATIC_ASSERT(sizeof(SidestepObstacle) == 88, "SidestepObstacle size");
SIDESTEP_STATIC_ASSERT(sizeof(SidestepRejectCounters) == 48, "SidestepRejectCounters size");
SIDESTEP_STATIC_ASSERT(sizeof(SidestepSensorSnapshotV2) == 488, "SidestepSensorSnapshotV2 size");
SIDESTEP_STATIC_ASSERT(sizeof(SidestepGaitReferenceV1) == 440, "SidestepGaitReferenceV1 size");
SIDESTEP_STATIC_ASSERT(sizeof(SidestepObstaclesV1) == 1456, "SidestepObstaclesV1 size");
SIDESTEP_STATIC_ASSERT(sizeof(SidestepJointTargetsV1) == 328, "SidestepJointTargetsV1 size");
SIDESTEP_STATIC_ASSERT(sizeof(SidestepLandingUpdateV1) == 72, "SidestepLandingUpdateV1 size");
SIDESTEP_STATIC_ASSERT(sizeof(SidestepTelemetryV2) == 856, "SidestepTelemetryV2 size");
SIDESTEP_STATIC_ASSERT(SIDESTEP_ALIGNOF(SidestepTelemetryV2) == 8, "SidestepTelemetryV2 alignment");

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* SIDESTEP_H */
