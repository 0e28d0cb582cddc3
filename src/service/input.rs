//! One input channel of the controller's shell: receive the newest sample and run
//! the message's own checks; the supervisor judges the rest. Allocation-free.

use crate::control::{Poll, Stamp};
use crate::ipc::{IpcPayload, LatestSubscriber};
use crate::msg::{MessageHeader, RejectReason, WireMessage};

/// The newest sample of one channel, as received.
pub struct InputChannel<T: IpcPayload + WireMessage> {
    subscriber: LatestSubscriber<T>,
    incoming: T,
    received: u64,
}

impl<T: IpcPayload + WireMessage> InputChannel<T> {
    /// A channel whose receive buffer starts as `zero`.
    pub fn new(subscriber: LatestSubscriber<T>, zero: T) -> Self {
        Self {
            subscriber,
            incoming: zero,
            received: 0,
        }
    }

    /// The newest sample since the last call, if one arrived. A receive error (a
    /// peer's shared memory unreachable) counts as none.
    pub fn receive(&mut self) -> Option<&T> {
        match self.subscriber.receive_latest(&mut self.incoming) {
            Ok(true) => {
                self.received = self.received.saturating_add(1);
                Some(&self.incoming)
            }
            _ => None,
        }
    }

    /// Connects to the publishers present now (allocates: call before the loop).
    pub fn update_connections(&self) -> bool {
        self.subscriber.update_connections()
    }

    /// Header of the last sample received, valid or not (zeroed before any).
    pub fn last_received_header(&self) -> &MessageHeader {
        self.incoming.header()
    }

    /// Samples received so far, valid or not.
    pub fn received(&self) -> u64 {
        self.received
    }
}

/// The supervisor's view of a header.
pub fn stamp_of(h: &MessageHeader) -> Stamp {
    Stamp {
        epoch: h.publisher_epoch,
        sequence: h.sequence,
        source_ns: h.source_timestamp_ns,
    }
}

/// A received sample as the supervisor's poll: refused by its own checks, or
/// converted into `buffer` by `convert`.
pub fn poll_of<'a, T: WireMessage, D>(
    received: Option<&T>,
    check: impl FnOnce(&T) -> Result<(), RejectReason>,
    convert: impl FnOnce(&T, &mut D),
    buffer: &'a mut D,
) -> Poll<'a, D> {
    let Some(m) = received else {
        return Poll::Nothing;
    };
    match check(m) {
        Err(reason) => Poll::Rejected(reason.category()),
        Ok(()) => {
            convert(m, buffer);
            Poll::Sample {
                stamp: stamp_of(m.header()),
                value: buffer,
            }
        }
    }
}
