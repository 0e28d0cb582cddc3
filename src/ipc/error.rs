//! IPC errors in two tiers: [`IpcError`] for setup (rich, with the service
//! or node it concerns) and [`PortFault`] for the loop (`Copy`, no heap).

use iceoryx2::node::NodeCreationFailure;
use iceoryx2::port::listener::ListenerCreateError;
use iceoryx2::port::notifier::{NotifierCreateError, NotifierNotifyError};
use iceoryx2::port::publisher::PublisherCreateError;
use iceoryx2::port::subscriber::SubscriberCreateError;
use iceoryx2::port::{LoanError, ReceiveError, SendError};
use iceoryx2::prelude::SemanticStringError;
use iceoryx2::service::builder::event::EventOpenOrCreateError;
use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenOrCreateError;
use iceoryx2::service::service_name::ServiceNameError;

/// A setup failure: bad names, or iceoryx2 refusing a node, service or port.
#[derive(Debug, thiserror::Error)]
pub enum IpcError {
    /// The `--prefix` is not usable as the first part of a service name.
    #[error("invalid service prefix {prefix:?}: {reason}")]
    InvalidPrefix {
        /// The prefix given.
        prefix: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The node name is refused by iceoryx2.
    #[error("invalid node name {name:?}: {source}")]
    InvalidNodeName {
        /// The name given.
        name: String,
        /// iceoryx2's reason.
        source: SemanticStringError,
    },
    /// The service name is refused by iceoryx2.
    #[error("invalid service name {service:?}: {source}")]
    InvalidServiceName {
        /// The full service name.
        service: String,
        /// iceoryx2's reason.
        source: ServiceNameError,
    },
    /// The iceoryx2 node could not be created.
    #[error("cannot create iceoryx2 node {node:?}: {source}")]
    NodeCreation {
        /// The node name.
        node: String,
        /// iceoryx2's reason.
        source: NodeCreationFailure,
    },
    /// The service could not be opened or created — typically another
    /// process created it with a different payload type, version or settings.
    #[error("cannot open or create service {service:?} (payload {payload}): {source}")]
    Service {
        /// The full service name.
        service: String,
        /// The payload's iceoryx2 type name.
        payload: &'static str,
        /// iceoryx2's reason.
        source: PublishSubscribeOpenOrCreateError,
    },
    /// The publisher could not be created; `ExceedsMaxSupportedPublishers`
    /// means another live process already publishes on a single-publisher
    /// channel.
    #[error("cannot create publisher on {service:?}: {source}")]
    PublisherCreation {
        /// The full service name.
        service: String,
        /// iceoryx2's reason.
        source: PublisherCreateError,
    },
    /// The subscriber could not be created.
    #[error("cannot create subscriber on {service:?}: {source}")]
    SubscriberCreation {
        /// The full service name.
        service: String,
        /// iceoryx2's reason.
        source: SubscriberCreateError,
    },
    /// The event service could not be opened or created (another process made
    /// it with other limits, or as another messaging pattern).
    #[error("cannot open or create event service {service:?}: {source}")]
    EventService {
        /// The full service name.
        service: String,
        /// iceoryx2's reason.
        source: EventOpenOrCreateError,
    },
    /// The notifier could not be created (e.g. the service's notifier slots
    /// are taken).
    #[error("cannot create notifier on {service:?}: {source}")]
    NotifierCreation {
        /// The full service name.
        service: String,
        /// iceoryx2's reason.
        source: NotifierCreateError,
    },
    /// The listener could not be created.
    #[error("cannot create listener on {service:?}: {source}")]
    ListenerCreation {
        /// The full service name.
        service: String,
        /// iceoryx2's reason.
        source: ListenerCreateError,
    },
}

/// A failure of one publish or receive in the loop: small, `Copy`, no heap.
/// The caller counts it and carries on (see DESIGN.md "Faults").
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum PortFault {
    /// No shared-memory sample could be loaned.
    #[error("loan failed: {0}")]
    Loan(LoanError),
    /// The sample could not be delivered.
    #[error("send failed: {0}")]
    Send(SendError),
    /// Receiving failed (e.g. a connection to a publisher could not be made).
    #[error("receive failed: {0}")]
    Receive(ReceiveError),
    /// An event notification could not be sent.
    #[error("notify failed: {0}")]
    Notify(NotifierNotifyError),
    /// Taking an event from the listener failed.
    #[error("event wait failed")]
    EventWait,
}
