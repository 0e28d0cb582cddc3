//! Shared by the library's tests: unique prefixes, valid snapshots, the calls
//! wrapped for Rust, and a stand-in controller (the controller's side of every
//! channel the HAL uses, made with `sidestep::ipc`).

#![allow(dead_code)] // each test binary uses its own part

pub mod link;

use std::ffi::CString;
use std::sync::atomic::{AtomicU32, Ordering};

use sidestep::ipc::{self, EventListener, IpcNode, LatestPublisher, LatestSubscriber};
use sidestep::msg::{
    JointTargetsV1, MessageHeader, SensorSnapshotV2, TelemetryV2, IDENTITY_QUATERNION,
};
use sidestep_hal::*;

pub const OK: i32 = Status::Ok.code();

/// A prefix no other test (or test process) uses.
pub fn unique_prefix(tag: &str) -> String {
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    format!(
        "sidestep_hal_{tag}_{}_{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    )
}

/// `sidestep_hal_open` for Rust: (code, handle).
pub fn open(prefix: &str, joint_count: u32) -> (i32, SidestepHal) {
    let c = CString::new(prefix).unwrap();
    let mut handle = 12345;
    // SAFETY: valid C string and writable handle.
    let rc = unsafe { sidestep_hal_open(c.as_ptr(), joint_count, &mut handle) };
    (rc, handle)
}

/// Opens and asserts success.
pub fn open_ok(prefix: &str, joint_count: u32) -> SidestepHal {
    let (rc, handle) = open(prefix, joint_count);
    assert_eq!(rc, OK, "{}", name(rc));
    assert_ne!(handle, SIDESTEP_HAL_INVALID_HANDLE);
    handle
}

/// The name of a code.
pub fn name(code: i32) -> String {
    // SAFETY: the library returns a static NUL-terminated string.
    unsafe { std::ffi::CStr::from_ptr(sidestep_hal_error_name(code)) }
        .to_str()
        .unwrap()
        .to_owned()
}

/// A snapshot a controller would accept (the stance, level IMU).
pub fn snapshot(joint_count: u32) -> SensorSnapshotV2 {
    let mut s = SensorSnapshotV2::zeroed();
    s.joint_count = joint_count;
    s.foot_contact = [2, 2];
    s.imu_valid = 1;
    s.world_q_pelvis = IDENTITY_QUATERNION;
    s.pelvis_acceleration_m_s2 = [0.0, 0.0, 9.81];
    for (i, q) in s.q_rad.iter_mut().take(joint_count as usize).enumerate() {
        *q = [-0.436, 0.0, 0.0, 0.873, 0.0, -0.436][i % 6];
    }
    s
}

pub fn publish(handle: SidestepHal, s: &SensorSnapshotV2) -> (i32, u64) {
    let mut sequence = 0;
    // SAFETY: valid pointers.
    let rc = unsafe { sidestep_hal_publish_sensors(handle, s, &mut sequence) };
    (rc, sequence)
}

pub fn read_targets(handle: SidestepHal, out: &mut JointTargetsV1) -> (i32, i32) {
    let mut is_new = -1;
    // SAFETY: valid pointers.
    let rc = unsafe { sidestep_hal_read_targets(handle, out, &mut is_new) };
    (rc, is_new)
}

pub fn read_telemetry(handle: SidestepHal, out: &mut TelemetryV2) -> (i32, i32) {
    let mut is_new = -1;
    // SAFETY: valid pointers.
    let rc = unsafe { sidestep_hal_read_telemetry(handle, out, &mut is_new) };
    (rc, is_new)
}

/// The controller's side of the HAL's channels.
pub struct FakeController {
    pub sensors: LatestSubscriber<SensorSnapshotV2>,
    pub sensors_ready: EventListener,
    pub targets: LatestPublisher<JointTargetsV1>,
    pub telemetry: LatestPublisher<TelemetryV2>,
    pub epoch: u64,
    pub sequence: u64,
    _node: IpcNode,
}

impl FakeController {
    pub fn new(prefix: &str) -> Self {
        ipc::iceoryx2_log_errors_only();
        let node = IpcNode::new(prefix, "fake_controller").unwrap();
        Self {
            sensors: node.subscriber(&ipc::SENSORS).unwrap(),
            sensors_ready: node.listener(&ipc::SENSORS_READY).unwrap(),
            targets: node.publisher(&ipc::JOINT_TARGETS).unwrap(),
            telemetry: node.publisher(&ipc::TELEMETRY).unwrap(),
            epoch: 77,
            sequence: 0,
            _node: node,
        }
    }

    /// A valid target for `joint_count` joints, stamped with the next sequence.
    pub fn target(&mut self, joint_count: u32, input_sequence: u64) -> JointTargetsV1 {
        self.sequence += 1;
        let now = sidestep::rt::monotonic_ns();
        let mut t = JointTargetsV1::zeroed();
        t.header = MessageHeader::new(self.sequence, self.epoch, now, now);
        t.joint_count = joint_count;
        t.solve_path = 1;
        t.solver_status = 1;
        t.tick = self.sequence;
        t.input_sensor_sequence = input_sequence;
        for (i, q) in t
            .q_target_rad
            .iter_mut()
            .take(joint_count as usize)
            .enumerate()
        {
            *q = 0.01 * i as f64 + 1e-6 * self.sequence as f64;
        }
        t
    }

    /// A valid telemetry sample for tick `tick` with `min_distance_m`.
    pub fn telemetry_sample(&mut self, tick: u64, min_distance_m: f64) -> TelemetryV2 {
        let now = sidestep::rt::monotonic_ns();
        let mut t = TelemetryV2::zeroed();
        t.header = MessageHeader::new(tick + 1, self.epoch, now, now);
        t.tick = tick;
        t.pair_count = 7;
        t.pair_distance_m[..7].fill(min_distance_m);
        t.min_distance_m = min_distance_m;
        t
    }
}
