/*
 * sidestep_hal.h - the C ABI of libsidestep_hal, for HALs written in C (C11) or C++.
 *
 * A HAL links libsidestep_hal (.so or .a, built by cargo from bindings/c/hal on the
 * controller's own iceoryx2 0.9.3) and talks to `sidestep control` over shared
 * memory with five calls and a close:
 *
 *   SidestepHal hal;
 *   sidestep_hal_open("sidestep", 12, &hal);            once, allocates
 *   every cycle:
 *     sidestep_hal_read_targets(hal, &targets, &is_new); newest targets, validated
 *     ... command the drives, read the encoders ...
 *     sidestep_hal_publish_sensors(hal, &snapshot, NULL); header stamped for you
 *     sidestep_hal_notify(hal);                          when the HAL owns the cycle
 *     sidestep_hal_read_telemetry(hal, &telemetry, &is_new);  optional, queued
 *   sidestep_hal_close(hal);
 *
 * Every call returns SIDESTEP_HAL_OK (0) or an error code below;
 * sidestep_hal_error_name() names it. No call panics, aborts or allocates after
 * open, except once per peer that connects later (iceoryx2 maps its memory on first
 * contact): open the HAL before the controller, or let the first cycles run before
 * entering real-time mode. A handle may be used from any thread; calls on one
 * handle are serialised by a lock (uncontended when one thread drives it). A
 * closed handle, or any value open did not return, is refused with
 * SIDESTEP_HAL_ERROR_INVALID_HANDLE: never undefined behaviour. Close every handle
 * before the process exits, or its iceoryx2 files stay until the next sidestep
 * process cleans up after a dead node.
 *
 * Services (see README "Talking to it from C, C++ or Python"): the HAL publishes
 * <prefix>/sensors, notifies <prefix>/sensors_ready (event id 0), subscribes to
 * <prefix>/joint_targets and to <prefix>/telemetry (taking one of its two
 * subscriber slots). One HAL per prefix: a second open on the same prefix fails
 * with SIDESTEP_HAL_ERROR_IPC_SETUP (the reason is printed on stderr).
 *
 * bindings/c/hal/tests/header.rs compiles a program against this header (C11 and
 * C++17, -Wall -Wextra -Werror -pedantic), links the library and compares every
 * code and name with the Rust side. Change both together.
 */
#ifndef SIDESTEP_HAL_H
#define SIDESTEP_HAL_H

#include <stdint.h>

#include "sidestep.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A HAL endpoint. SIDESTEP_HAL_INVALID_HANDLE is never returned by a successful
 * open; a failed open writes it. */
typedef uint64_t SidestepHal;
#define SIDESTEP_HAL_INVALID_HANDLE ((SidestepHal)0)

/* Endpoints open at once in one process. */
#define SIDESTEP_HAL_MAX_HANDLES 16

/* ---- return codes ------------------------------------------------------- */

#define SIDESTEP_HAL_OK 0
/* A required pointer argument was NULL. */
#define SIDESTEP_HAL_ERROR_NULL_POINTER 1
/* The handle was never returned by sidestep_hal_open, or was closed. */
#define SIDESTEP_HAL_ERROR_INVALID_HANDLE 2
/* The prefix is not UTF-8 or not a service prefix: 1..64 bytes of [A-Za-z0-9_-],
 * segments separated by single '/'. */
#define SIDESTEP_HAL_ERROR_INVALID_PREFIX 3
/* joint_count outside 1..SIDESTEP_MAX_JOINTS at open, or a snapshot or received
 * target whose joint_count differs from the one given at open. */
#define SIDESTEP_HAL_ERROR_JOINT_COUNT 4
/* SIDESTEP_HAL_MAX_HANDLES endpoints are open. */
#define SIDESTEP_HAL_ERROR_TOO_MANY_HANDLES 5
/* iceoryx2 refused the node, a service or a port (reason on stderr). */
#define SIDESTEP_HAL_ERROR_IPC_SETUP 6
/* The snapshot could not be loaned or sent. */
#define SIDESTEP_HAL_ERROR_PUBLISH 7
/* The notification could not be sent. */
#define SIDESTEP_HAL_ERROR_NOTIFY 8
/* Receiving failed. */
#define SIDESTEP_HAL_ERROR_RECEIVE 9
/* A received sample broke the wire contract (version, timestamps, a non-finite
 * value, an unknown code, sequence not increasing): dropped, buffer untouched. */
#define SIDESTEP_HAL_ERROR_SAMPLE_REJECTED 10
/* The snapshot's header.source_timestamp_ns lies in the future of CLOCK_MONOTONIC. */
#define SIDESTEP_HAL_ERROR_TIMESTAMP 11
/* An internal error (a caught panic) broke this handle: close it. */
#define SIDESTEP_HAL_ERROR_INTERNAL 12

/* ---- calls ---------------------------------------------------------------- */

/* Opens an endpoint on `prefix` for `joint_count` joints (12 for COMAN's legs) and
 * writes its handle to *handle. Creates or opens the services with the
 * controller's settings, after cleaning up the leftovers of dead processes.
 * Allocates; call before the real-time loop. */
int sidestep_hal_open(const char *prefix, uint32_t joint_count, SidestepHal *handle);

/* Publishes *snapshot on <prefix>/sensors. The caller fills the data (joint_count
 * must equal the open's; q within the URDF limits, unit quaternion when imu_valid,
 * see docs/messages.md); the library fills the header: format version, this
 * open's publisher epoch, the next sequence (1, 2, ...), the publish timestamp,
 * and the source timestamp unless header.source_timestamp_ns is set (when the
 * encoders were read, CLOCK_MONOTONIC ns; 0 means now). Other header fields are
 * ignored. Writes the sequence to *sequence unless it is NULL. */
int sidestep_hal_publish_sensors(SidestepHal handle, const SidestepSensorSnapshotV2 *snapshot,
                                 uint64_t *sequence);

/* Notifies <prefix>/sensors_ready (event id 0) that a snapshot was published: the
 * HAL-triggered loop (`sidestep control --trigger sensor`). Nobody listening is
 * not an error. */
int sidestep_hal_notify(SidestepHal handle);

/* Copies the newest joint targets into *targets and sets *is_new to 1 when a new
 * valid sample arrived since the last call; otherwise *is_new is 0 and *targets is
 * untouched. A target for another joint count (SIDESTEP_HAL_ERROR_JOINT_COUNT) or
 * breaking the wire contract (SIDESTEP_HAL_ERROR_SAMPLE_REJECTED) is dropped the
 * same way: keep commanding the last good one. Check targets->fault_flags
 * (SIDESTEP_FAULT_HOLD, ...) and targets->input_sensor_sequence (the snapshot they
 * were computed from). */
int sidestep_hal_read_targets(SidestepHal handle, SidestepJointTargetsV1 *targets, int *is_new);

/* Copies the oldest unread telemetry sample (one per controller tick, queued up to
 * 1024 deep) into *telemetry and sets *is_new to 1; 0 and *telemetry untouched when
 * none is waiting (or the sample was dropped: SIDESTEP_HAL_ERROR_SAMPLE_REJECTED).
 * Call until *is_new is 0 to see every tick. */
int sidestep_hal_read_telemetry(SidestepHal handle, SidestepTelemetryV2 *telemetry,
                                int *is_new);

/* Closes the endpoint and removes its iceoryx2 resources. The handle is invalid
 * afterwards. */
int sidestep_hal_close(SidestepHal handle);

/* The name of a return code, e.g. "SIDESTEP_HAL_ERROR_JOINT_COUNT", or
 * "SIDESTEP_HAL_UNKNOWN_STATUS". A static string, never NULL. */
const char *sidestep_hal_error_name(int code);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* SIDESTEP_HAL_H */
