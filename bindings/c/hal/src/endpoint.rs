//! One HAL endpoint: the iceoryx2 node and ports a HAL needs on one prefix, the
//! publisher epoch and sequence of its snapshots, and the checks on what it reads.
//!
//! Built once by `sidestep_hal_open` (allocates: node, services, ports); every
//! other method is allocation-free and panic-free, reusing `sidestep::ipc` ports
//! (latest-sample semantics, the controller's service settings) and
//! `sidestep::msg` validation.

#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

use sidestep::ipc::{
    self, EventNotifier, IpcError, IpcNode, LatestPublisher, LatestSubscriber, SENSORS_READY,
};
use sidestep::msg::{
    fresh_publisher_epoch, JointRanges, JointTargetsV1, MessageHeader, SensorSnapshotV2,
    TelemetryV2, MAX_JOINTS,
};
use sidestep::rt::monotonic_ns;

use crate::status::Status;

/// The iceoryx2 node name of every HAL endpoint.
pub const NODE_NAME: &str = "sidestep_hal";

/// A HAL's ports on one prefix and the state of its snapshot stream.
pub struct Endpoint {
    // Field order is drop order: ports first, the node last.
    sensors: LatestPublisher<SensorSnapshotV2>,
    sensors_ready: EventNotifier,
    targets: LatestSubscriber<JointTargetsV1>,
    telemetry: LatestSubscriber<TelemetryV2>,
    incoming_targets: JointTargetsV1,
    incoming_telemetry: TelemetryV2,
    target_sequence: sidestep::control::SequenceRule,
    /// Every finite angle and speed, for `JointTargetsV1::validate`: the library
    /// knows no joint limits, the HAL's drives enforce their own.
    any_finite_joint: JointRanges,
    joint_count: u32,
    epoch: u64,
    sequence: u64,
    _node: IpcNode,
}

// SAFETY: iceoryx2's `ipc::Service` ports are !Send only because they share
// reference-counted (`Rc`) service state with each other and with their port
// factories. An `Endpoint` owns the node, every factory and every port that
// holds such a clone, and hands none of them out, so all clones move together;
// the handle table (`slots`) only touches an `Endpoint` under its slot's mutex,
// so no two threads ever use its reference counts at once.
unsafe impl Send for Endpoint {}

impl Endpoint {
    /// Creates the node (after cleaning dead nodes' leftovers) and the ports:
    /// publisher on `<prefix>/sensors`, notifier on `<prefix>/sensors_ready`,
    /// subscribers on `<prefix>/joint_targets` and `<prefix>/telemetry`.
    pub fn open(prefix: &str, joint_count: u32) -> Result<Self, OpenError> {
        let n = joint_count as usize;
        if n == 0 || n > MAX_JOINTS {
            return Err(OpenError::JointCount);
        }
        let any_finite_joint =
            JointRanges::new(&vec![f64::MIN; n], &vec![f64::MAX; n], &vec![f64::MAX; n])
                .map_err(|_| OpenError::JointCount)?;
        ipc::validate_prefix(prefix).map_err(|_| OpenError::InvalidPrefix)?;
        ipc::iceoryx2_log_errors_only();
        let node = IpcNode::new(prefix, NODE_NAME)?;
        let sensors = node.publisher::<SensorSnapshotV2>(&ipc::SENSORS)?;
        let sensors_ready = node.notifier(&SENSORS_READY)?;
        let targets = node.subscriber::<JointTargetsV1>(&ipc::JOINT_TARGETS)?;
        let telemetry = node.subscriber::<TelemetryV2>(&ipc::TELEMETRY)?;
        Ok(Self {
            sensors,
            sensors_ready,
            targets,
            telemetry,
            incoming_targets: JointTargetsV1::zeroed(),
            incoming_telemetry: TelemetryV2::zeroed(),
            target_sequence: sidestep::control::SequenceRule::new(
                sidestep::service::MAX_SEQUENCE_JUMP,
            ),
            any_finite_joint,
            joint_count,
            epoch: fresh_publisher_epoch(),
            sequence: 0,
            _node: node,
        })
    }

    /// Stamps a copy of `snapshot` (format version, this endpoint's epoch, the
    /// next sequence, source time = the caller's `header.source_timestamp_ns` or
    /// now when that is 0, publish time = now) and publishes it. Returns the
    /// sequence it carries.
    pub fn publish_sensors(&mut self, snapshot: &SensorSnapshotV2) -> Result<u64, Status> {
        if snapshot.joint_count != self.joint_count {
            return Err(Status::JointCount);
        }
        let now_ns = monotonic_ns();
        let source_ns = match snapshot.header.source_timestamp_ns {
            0 => now_ns,
            t if t > now_ns => return Err(Status::Timestamp),
            t => t,
        };
        let sequence = self.sequence.saturating_add(1);
        let mut out = *snapshot;
        out.header = MessageHeader::new(
            sequence,
            self.epoch,
            source_ns,
            monotonic_ns().max(source_ns),
        );
        // A failed send still uses up its sequence number: the receiver sees a
        // gap, which is what a dropped sample is.
        self.sequence = sequence;
        self.sensors
            .publish(&out)
            .map(|_| sequence)
            .map_err(|_| Status::Publish)
    }

    /// Notifies `<prefix>/sensors_ready` (event id 0). Nobody listening is fine.
    pub fn notify(&self) -> Result<(), Status> {
        self.sensors_ready
            .notify()
            .map(|_| ())
            .map_err(|_| Status::Notify)
    }

    /// The newest joint targets, if a new valid sample arrived since the last
    /// call. A sample for another joint count or one that fails validation
    /// (version, timestamps, non-finite values, codes, sequence not increasing
    /// within its publisher epoch) is consumed and refused.
    pub fn read_targets(&mut self) -> Result<Option<&JointTargetsV1>, Status> {
        match self.targets.receive_latest(&mut self.incoming_targets) {
            Err(_) => Err(Status::Receive),
            Ok(false) => Ok(None),
            Ok(true) => {
                let t = &self.incoming_targets;
                if t.joint_count != self.joint_count {
                    return Err(Status::JointCount);
                }
                let h = t.header;
                t.validate(&self.any_finite_joint)
                    .map_err(|_| Status::SampleRejected)?;
                if !self.target_sequence.accept(h.publisher_epoch, h.sequence) {
                    return Err(Status::SampleRejected);
                }
                Ok(Some(&self.incoming_targets))
            }
        }
    }

    /// The oldest telemetry sample not read yet (the channel is queued: call
    /// until it returns `None` to see every tick), validated.
    pub fn read_telemetry(&mut self) -> Result<Option<&TelemetryV2>, Status> {
        match self.telemetry.receive_next(&mut self.incoming_telemetry) {
            Err(_) => Err(Status::Receive),
            Ok(false) => Ok(None),
            Ok(true) => {
                self.incoming_telemetry
                    .validate()
                    .map_err(|_| Status::SampleRejected)?;
                Ok(Some(&self.incoming_telemetry))
            }
        }
    }

    /// Snapshots published so far (the last sequence).
    pub fn sequence(&self) -> u64 {
        self.sequence
    }
}

/// Why an endpoint could not be opened.
#[derive(Debug)]
pub enum OpenError {
    /// `joint_count` is 0 or above `MAX_JOINTS`.
    JointCount,
    /// The prefix is not a valid service prefix.
    InvalidPrefix,
    /// iceoryx2 refused the node, a service or a port.
    Ipc(IpcError),
}

impl From<IpcError> for OpenError {
    fn from(e: IpcError) -> Self {
        OpenError::Ipc(e)
    }
}

impl OpenError {
    /// The C return code.
    pub fn status(&self) -> Status {
        match self {
            OpenError::JointCount => Status::JointCount,
            OpenError::InvalidPrefix => Status::InvalidPrefix,
            OpenError::Ipc(_) => Status::IpcSetup,
        }
    }
}
