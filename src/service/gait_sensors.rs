//! The gait process's sensor input: the newest `SensorSnapshotV2` on
//! `<prefix>/sensors`, checked like the controller checks it
//! (`SensorSnapshotV2::validate` against the accepted joint ranges), and turned into
//! the stabiliser's [`Measurement`]. A snapshot that fails its checks, is stale, or
//! is not the one asked for is no measurement. Allocation-free after `new`.

use nalgebra::{Quaternion, Vector3};

use super::error::ServiceError;
use crate::gait::{Measurement, SoleWrench};
use crate::ipc::{self, IpcNode, LatestSubscriber};
use crate::msg::{Contact, JointRanges, Leg, SensorSnapshotV2, WireMessage};

/// Counts of the sensor input, for the exit summary.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct SensorFeedCounts {
    /// Snapshots received (valid or not).
    pub received: u64,
    /// Snapshots refused by their checks.
    pub rejected: u64,
    /// Generator steps that had a measurement.
    pub measured_steps: u64,
    /// Generator steps without one (none yet, refused, stale, not the tick's).
    pub unmeasured_steps: u64,
}

/// The sensor subscriber and the last valid snapshot.
pub struct SensorFeed {
    port: LatestSubscriber<SensorSnapshotV2>,
    incoming: SensorSnapshotV2,
    /// The last snapshot that passed its checks, if any.
    valid: Option<SensorSnapshotV2>,
    ranges: JointRanges,
    counts: SensorFeedCounts,
}

impl SensorFeed {
    /// Subscribes to `<prefix>/sensors` on `node` (setup).
    pub fn new(node: &IpcNode, ranges: JointRanges) -> Result<Self, ServiceError> {
        Ok(SensorFeed {
            port: node.subscriber(&ipc::SENSORS)?,
            incoming: SensorSnapshotV2::zeroed(),
            valid: None,
            ranges,
            counts: SensorFeedCounts::default(),
        })
    }

    /// Receives the newest snapshot, if one arrived, and keeps it when it passes
    /// its checks; a refused one also drops the last valid one (it is no longer
    /// the newest). A receive error counts as none.
    pub fn poll(&mut self) {
        if let Ok(true) = self.port.receive_latest(&mut self.incoming) {
            self.counts.received += 1;
            if self.incoming.validate(&self.ranges).is_ok() {
                self.valid = Some(self.incoming);
            } else {
                self.counts.rejected += 1;
                self.valid = None;
            }
        }
    }

    /// Lockstep: the measurement of the snapshot the controller ticked on (its
    /// source timestamp `source_ns`, from the telemetry); none if the last valid
    /// snapshot is another.
    pub fn measurement_of(&mut self, source_ns: u64) -> Measurement {
        let m = self
            .valid
            .as_ref()
            .filter(|s| source_ns != 0 && s.header().source_timestamp_ns == source_ns)
            .map(measurement_from_snapshot);
        self.count(m)
    }

    /// Real time: the measurement of the last valid snapshot if it is at most
    /// `stale_after_ns` old at `now_ns`.
    pub fn fresh_measurement(&mut self, now_ns: u64, stale_after_ns: u64) -> Measurement {
        let m = self
            .valid
            .as_ref()
            .filter(|s| now_ns.saturating_sub(s.header().source_timestamp_ns) <= stale_after_ns)
            .map(measurement_from_snapshot);
        self.count(m)
    }

    fn count(&mut self, m: Option<Measurement>) -> Measurement {
        if m.is_some() {
            self.counts.measured_steps += 1;
        } else {
            self.counts.unmeasured_steps += 1;
        }
        m.unwrap_or_default()
    }

    /// Connects to the publishers present now (allocates: call before the loop).
    pub fn update_connections(&self) -> bool {
        self.port.update_connections()
    }

    /// Counts so far.
    pub fn counts(&self) -> SensorFeedCounts {
        self.counts
    }
}

/// A validated snapshot as the stabiliser's input: the wrenches its flags mark
/// valid, the contact codes (UNKNOWN: none), the IMU orientation when valid.
pub fn measurement_from_snapshot(s: &SensorSnapshotV2) -> Measurement {
    let wrench = |i: usize| {
        let valid = s.sole_wrench_valid.get(i).copied() == Some(1);
        let f = s.sole_force_n.get(i)?;
        let t = s.sole_torque_n_m.get(i)?;
        valid.then(|| SoleWrench {
            force_n: Vector3::from(*f),
            torque_n_m: Vector3::from(*t),
        })
    };
    let contact = |leg: Leg| match s.contact(leg) {
        Some(Contact::Made) => Some(true),
        Some(Contact::None) => Some(false),
        Some(Contact::Unknown) | None => None,
    };
    let [w, x, y, z] = s.world_q_pelvis;
    Measurement {
        sole_wrench: [wrench(0), wrench(1)],
        contact: [contact(Leg::Left), contact(Leg::Right)],
        world_q_pelvis: (s.imu_valid == 1).then(|| Quaternion::new(w, x, y, z)),
    }
}

/// What the gait processes need to read the sensors and log the stabiliser.
#[derive(Clone, Debug)]
pub struct GaitSensing {
    /// Joint ranges a snapshot must respect (the controller's accepted ranges).
    pub ranges: JointRanges,
    /// Real time: a snapshot older than this is no measurement (ns).
    pub stale_after_ns: u64,
    /// Write the `--log` CSV here.
    pub log: Option<std::path::PathBuf>,
}

/// Opens the `--log` file of `sensing`, if any (setup).
pub fn open_log(
    sensing: &GaitSensing,
) -> Result<Option<super::gait_log::GaitLog<std::fs::File>>, ServiceError> {
    sensing
        .log
        .as_deref()
        .map(|p| {
            super::gait_log::GaitLog::create(p).map_err(|e| ServiceError::Output {
                path: p.to_path_buf(),
                reason: e.to_string(),
            })
        })
        .transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snapshot_fields_map_to_the_measurement_by_their_flags() {
        let mut s = SensorSnapshotV2 {
            foot_contact: [Contact::Made.as_u8(), Contact::Unknown.as_u8()],
            sole_wrench_valid: [1, 0],
            imu_valid: 1,
            world_q_pelvis: [0.0, 1.0, 0.0, 0.0],
            ..SensorSnapshotV2::default()
        };
        s.sole_force_n = [[1.0, 2.0, 150.0], [9.0, 9.0, 9.0]];
        s.sole_torque_n_m = [[0.5, -1.5, 0.1], [9.0; 3]];
        let m = measurement_from_snapshot(&s);
        let w = m.sole_wrench[0].expect("left valid");
        assert_eq!(w.force_n, Vector3::new(1.0, 2.0, 150.0));
        assert_eq!(w.torque_n_m, Vector3::new(0.5, -1.5, 0.1));
        assert_eq!(m.sole_wrench[1], None);
        assert_eq!(m.contact, [Some(true), None]);
        assert_eq!(m.world_q_pelvis, Some(Quaternion::new(0.0, 1.0, 0.0, 0.0)));
        s.imu_valid = 0;
        s.foot_contact = [Contact::None.as_u8(), 7];
        let m = measurement_from_snapshot(&s);
        assert_eq!(m.world_q_pelvis, None);
        assert_eq!(m.contact, [Some(false), None]);
    }
}
