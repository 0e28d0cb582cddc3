//! iceoryx2 event services: a HAL tells the controller that a snapshot is ready.
//!
//! DESIGN.md's `--trigger sensor` mode: the HAL owns the cycle and, after each
//! snapshot it publishes, notifies `"<prefix>/sensors_ready"` ([`SENSORS_READY`])
//! with event id 0; the controller ticks on arrival. Every opener uses
//! `open_or_create()` with the spec's notifier and listener limits and iceoryx2's
//! defaults for everything else (iceoryx2 refuses an open asking for more).
//! Notifying a service nobody listens to is not an error (it reaches 0 listeners).
//!
//! Setup (`IpcNode::notifier`, `IpcNode::listener`) allocates; `notify` and
//! `drain` do not once the peers are connected (a listener that appears later
//! costs one connection set-up inside the next `notify`). iceoryx2 0.9.3's
//! `Listener::timed_wait_one` allocates on every call: setup and tests only.

#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

use core::time::Duration;

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::ipc;
use iceoryx2::service::port_factory::event::PortFactory;

use super::error::PortFault;

/// One event service: its name under the prefix, how many ports it admits and
/// the event id its notifiers send. Every opener must use the same spec.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EventSpec {
    /// Name under the prefix, e.g. `"sensors_ready"`.
    pub name: &'static str,
    /// Notifiers admitted at once.
    pub max_notifiers: usize,
    /// Listeners admitted at once.
    pub max_listeners: usize,
    /// The event id the notifiers send.
    pub event_id: usize,
}

/// HAL → controller: "a new snapshot is on `<prefix>/sensors`", event id 0, sent
/// after each publish. Two notifiers (the HAL and a test tool beside it), two
/// listeners (the controller and an observer).
pub const SENSORS_READY: EventSpec = EventSpec {
    name: "sensors_ready",
    max_notifiers: 2,
    max_listeners: 2,
    event_id: 0,
};

/// Most events taken by one [`EventListener::drain`].
const MAX_DRAIN: usize = 64;

/// Sends the spec's event id to every listener of the service.
pub struct EventNotifier {
    // Field order is drop order: the port before its service.
    notifier: Notifier<ipc::Service>,
    _factory: PortFactory<ipc::Service>,
    service_name: String,
}

impl EventNotifier {
    pub(super) fn new(
        notifier: Notifier<ipc::Service>,
        factory: PortFactory<ipc::Service>,
        service_name: String,
    ) -> Self {
        Self {
            notifier,
            _factory: factory,
            service_name,
        }
    }

    /// Notifies every listener; returns how many it reached (0 is not an error:
    /// nobody listens).
    #[inline]
    pub fn notify(&self) -> Result<usize, PortFault> {
        self.notifier.notify().map_err(PortFault::Notify)
    }

    /// The full service name, `"<prefix>/<event>"`.
    pub fn service_name(&self) -> &str {
        &self.service_name
    }
}

/// Receives the spec's events.
pub struct EventListener {
    // Field order is drop order: the port before its service.
    listener: Listener<ipc::Service>,
    _factory: PortFactory<ipc::Service>,
    service_name: String,
}

impl EventListener {
    pub(super) fn new(
        listener: Listener<ipc::Service>,
        factory: PortFactory<ipc::Service>,
        service_name: String,
    ) -> Self {
        Self {
            listener,
            _factory: factory,
            service_name,
        }
    }

    /// Takes every pending event without blocking; `Ok(true)` when there was one.
    #[inline]
    pub fn drain(&mut self) -> Result<bool, PortFault> {
        let mut any = false;
        for _ in 0..MAX_DRAIN {
            match self.listener.try_wait_one() {
                Ok(Some(_)) => any = true,
                Ok(None) => break,
                Err(_) if any => break,
                Err(_) => return Err(PortFault::EventWait),
            }
        }
        Ok(any)
    }

    /// Waits at most `timeout` for one event; `Ok(true)` when it came. Allocates
    /// once per call in iceoryx2 0.9.3: not for a real-time loop.
    pub fn timed_wait_one(&mut self, timeout: Duration) -> Result<bool, PortFault> {
        self.listener
            .timed_wait_one(timeout)
            .map(|id| id.is_some())
            .map_err(|_| PortFault::EventWait)
    }

    /// The full service name, `"<prefix>/<event>"`.
    pub fn service_name(&self) -> &str {
        &self.service_name
    }
}

impl core::fmt::Debug for EventNotifier {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("EventNotifier")
            .field("service", &self.service_name)
            .finish()
    }
}

impl core::fmt::Debug for EventListener {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("EventListener")
            .field("service", &self.service_name)
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::super::{IpcError, IpcNode};
    use super::*;

    #[test]
    fn a_notification_reaches_a_listener_and_nobody_listening_is_no_error() {
        let prefix = format!("sidestep_event_unit_{}", std::process::id());
        let node = IpcNode::new(&prefix, "event_unit").unwrap();
        let notifier = node.notifier(&SENSORS_READY).unwrap();
        assert_eq!(notifier.service_name(), format!("{prefix}/sensors_ready"));
        assert_eq!(notifier.notify(), Ok(0));
        let mut listener = node.listener(&SENSORS_READY).unwrap();
        assert_eq!(listener.drain(), Ok(false));
        assert_eq!(notifier.notify(), Ok(1));
        assert_eq!(listener.timed_wait_one(Duration::from_secs(5)), Ok(true));
        assert_eq!(listener.drain(), Ok(false));
        assert_eq!(notifier.notify(), Ok(1));
        assert_eq!(notifier.notify(), Ok(1));
        assert_eq!(listener.drain(), Ok(true));
        assert_eq!(listener.drain(), Ok(false));
        // A second notifier fits (two admitted), a third does not.
        let second = node.notifier(&SENSORS_READY).unwrap();
        assert!(matches!(
            node.notifier(&SENSORS_READY),
            Err(IpcError::NotifierCreation { .. })
        ));
        drop(second);
    }
}
