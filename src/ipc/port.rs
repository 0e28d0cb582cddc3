//! Latest-sample publisher and subscriber over iceoryx2 shared memory.
//!
//! Loop-safe: with iceoryx2 =0.9.3 neither `publish` nor `receive_latest`
//! allocates on the heap (tests/ipc_alloc.rs counts it) and neither panics.
//! Exception, inherent to iceoryx2: the first call after a peer port
//! appears maps that peer's shared memory (allocates once per new
//! connection). Ports are not `Send`: create them on the thread that runs
//! the loop, before it enters RT mode.

#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

use core::fmt::Debug;

use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections as _;
use iceoryx2::prelude::{ipc, ZeroCopySend};
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;
use iceoryx2::service::port_factory::PortFactory as _;

use super::channel::ChannelSpec;
use super::error::PortFault;

/// What a channel can carry: a fixed-size, pointer-free `#[repr(C)]` type
/// deriving `ZeroCopySend` with a versioned `#[type_name("sidestep::XxxV1")]`
/// (iceoryx2 refuses a peer whose type name or layout differs).
pub trait IpcPayload: Debug + ZeroCopySend + Copy + 'static {}

impl<T: Debug + ZeroCopySend + Copy + 'static> IpcPayload for T {}

/// Publishes copies of `T` into shared memory; a subscriber that has not
/// read the previous sample gets it overwritten (safe overflow).
pub struct LatestPublisher<T: IpcPayload> {
    // Field order is drop order: the port before its service.
    publisher: Publisher<ipc::Service, T, ()>,
    factory: PortFactory<ipc::Service, T, ()>,
    service_name: String,
    published: u64,
}

impl<T: IpcPayload> LatestPublisher<T> {
    pub(super) fn new(
        publisher: Publisher<ipc::Service, T, ()>,
        service: PortFactory<ipc::Service, T, ()>,
        service_name: String,
    ) -> Self {
        Self {
            publisher,
            factory: service,
            service_name,
            published: 0,
        }
    }

    /// Loans a sample, copies `value` into it and sends it. Returns how many
    /// subscribers it reached (0 is not an error: nobody listens yet).
    #[inline]
    pub fn publish(&mut self, value: &T) -> Result<usize, PortFault> {
        let sample = self.publisher.loan_uninit().map_err(PortFault::Loan)?;
        let reached = sample
            .write_payload(*value)
            .send()
            .map_err(PortFault::Send)?;
        self.published = self.published.saturating_add(1);
        Ok(reached)
    }

    /// Samples published successfully so far.
    pub fn update_connections(&self) -> bool {
        self.publisher.update_connections().is_ok()
    }

    /// Samples sent so far.
    pub fn published(&self) -> u64 {
        self.published
    }

    /// The full service name, `"<prefix>/<channel>"`.
    pub fn service_name(&self) -> &str {
        &self.service_name
    }
    /// The iceoryx2 port id; its decimal form names the port's data segment
    /// in `/dev/shm` (for leftover checks and diagnostics).
    pub fn port_id(&self) -> u128 {
        self.publisher.id().value()
    }

    /// The iceoryx2 service hash, which names the service's files.
    pub fn service_hash(&self) -> &str {
        self.factory.service_hash().as_str()
    }
}

/// Reads the newest sample of a channel and drops older ones.
pub struct LatestSubscriber<T: IpcPayload> {
    // Field order is drop order: the port before its service.
    subscriber: Subscriber<ipc::Service, T, ()>,
    factory: PortFactory<ipc::Service, T, ()>,
    service_name: String,
    drain_limit: usize,
    received: u64,
    superseded: u64,
}

impl<T: IpcPayload> LatestSubscriber<T> {
    pub(super) fn new(
        subscriber: Subscriber<ipc::Service, T, ()>,
        service: PortFactory<ipc::Service, T, ()>,
        service_name: String,
        channel: &ChannelSpec,
    ) -> Self {
        Self {
            subscriber,
            factory: service,
            service_name,
            // One queued sample per publisher (buffer 1), plus one that may
            // land while draining; anything later waits for the next call.
            drain_limit: channel.max_publishers.saturating_add(1).max(2),
            received: 0,
            superseded: 0,
        }
    }

    /// Drains the queue and copies the newest sample into `out`. Returns
    /// `Ok(true)` if at least one new sample arrived since the last call,
    /// `Ok(false)` (with `out` untouched) if none did. With several
    /// publishers, the one drained last wins.
    #[inline]
    pub fn receive_latest(&mut self, out: &mut T) -> Result<bool, PortFault> {
        let mut fresh = false;
        for _ in 0..self.drain_limit {
            match self.subscriber.receive() {
                Ok(Some(sample)) => {
                    *out = *sample.payload();
                    self.superseded = self.superseded.saturating_add(u64::from(fresh));
                    self.received = self.received.saturating_add(1);
                    fresh = true;
                }
                Ok(None) => break,
                // A sample already copied is still the newest we have.
                Err(_) if fresh => break,
                Err(e) => return Err(PortFault::Receive(e)),
            }
        }
        Ok(fresh)
    }

    /// Takes the oldest queued sample into `out` (for queued channels such as
    /// telemetry, whose reader wants every sample). `Ok(false)`: queue empty.
    #[inline]
    pub fn receive_next(&mut self, out: &mut T) -> Result<bool, PortFault> {
        match self.subscriber.receive() {
            Ok(Some(sample)) => {
                *out = *sample.payload();
                self.received = self.received.saturating_add(1);
                Ok(true)
            }
            Ok(None) => Ok(false),
            Err(e) => Err(PortFault::Receive(e)),
        }
    }

    /// Connects to every publisher present now (maps their shared memory: this
    /// allocates, so call it before the loop). False if a connection failed.
    pub fn update_connections(&self) -> bool {
        self.subscriber.update_connections().is_ok()
    }

    /// Samples taken out of the queue so far.
    pub fn received(&self) -> u64 {
        self.received
    }

    /// Samples taken out of the queue but replaced by a newer one in the
    /// same [`receive_latest`](Self::receive_latest) call. (Samples
    /// overwritten in the queue by safe overflow are never seen at all.)
    pub fn superseded(&self) -> u64 {
        self.superseded
    }

    /// The full service name, `"<prefix>/<channel>"`.
    pub fn service_name(&self) -> &str {
        &self.service_name
    }

    /// The iceoryx2 port id (decimal in connection file names).
    pub fn port_id(&self) -> u128 {
        self.subscriber.id().value()
    }

    /// The iceoryx2 service hash, which names the service's files.
    pub fn service_hash(&self) -> &str {
        self.factory.service_hash().as_str()
    }
}

impl<T: IpcPayload> Debug for LatestPublisher<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("LatestPublisher")
            .field("service", &self.service_name)
            .field("port_id", &self.port_id())
            .field("published", &self.published)
            .finish()
    }
}

impl<T: IpcPayload> Debug for LatestSubscriber<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("LatestSubscriber")
            .field("service", &self.service_name)
            .field("port_id", &self.port_id())
            .field("received", &self.received)
            .field("superseded", &self.superseded)
            .finish()
    }
}
