//! One validated input channel of the controller: the newest sample, checked for
//! version, finiteness, ranges, age and sequence; rejected samples are counted and
//! never used. Allocation-free per tick.

use crate::ipc::{IpcPayload, LatestSubscriber};
use crate::msg::{MessageHeader, RejectCounters, RejectReason, SequenceTracker, WireMessage};

/// What one poll found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PollResult {
    /// A new sample arrived and was refused.
    pub rejected: bool,
    /// The kept sample is younger than the channel's max age.
    pub fresh: bool,
}

/// The newest accepted sample of one channel.
pub struct InputChannel<T: IpcPayload + WireMessage> {
    subscriber: LatestSubscriber<T>,
    incoming: T,
    last: T,
    have: bool,
    tracker: SequenceTracker,
    /// Rejected samples by reason (totals).
    pub rejects: RejectCounters,
    max_age_ns: u64,
}

impl<T: IpcPayload + WireMessage> InputChannel<T> {
    /// A channel keeping samples at most `max_age_ns` old; `zero` fills the buffers.
    pub fn new(subscriber: LatestSubscriber<T>, zero: T, max_age_ns: u64) -> Self {
        Self {
            subscriber,
            incoming: zero,
            last: zero,
            have: false,
            tracker: SequenceTracker::new(),
            rejects: RejectCounters::zeroed(),
            max_age_ns,
        }
    }

    /// Takes the newest sample if there is one, validates it with `validate`, and
    /// reports whether the kept sample is fresh. Returns the clock reading used:
    /// it is taken after the receive, so a sample published a moment ago is never
    /// mistaken for one from the future.
    pub fn poll(&mut self, validate: impl Fn(&T) -> Result<(), RejectReason>) -> (PollResult, u64) {
        let mut result = PollResult::default();
        // A receive error (a peer's shared memory unreachable) counts as no sample.
        let received = matches!(self.subscriber.receive_latest(&mut self.incoming), Ok(true));
        let now_ns = crate::rt::monotonic_ns();
        if received {
            let checked = validate(&self.incoming)
                .and_then(|()| self.incoming.header().check_fresh(now_ns, self.max_age_ns))
                .and_then(|()| self.tracker.accept(self.incoming.header()));
            match checked {
                Ok(()) => {
                    self.last = self.incoming;
                    self.have = true;
                }
                Err(reason) => {
                    self.rejects.record(reason);
                    result.rejected = true;
                }
            }
        }
        result.fresh =
            self.have && self.age_ns(now_ns) <= i64::try_from(self.max_age_ns).unwrap_or(i64::MAX);
        if self.have && !result.fresh {
            self.rejects.record(RejectReason::Stale {
                age_ns: u64::try_from(self.age_ns(now_ns)).unwrap_or(u64::MAX),
            });
            self.have = false;
        }
        (result, now_ns)
    }

    /// Connects to the publishers present now (allocates: call before the loop).
    pub fn update_connections(&self) -> bool {
        self.subscriber.update_connections()
    }

    /// The kept sample (meaningful after a fresh poll).
    pub fn sample(&self) -> &T {
        &self.last
    }

    /// Header of the kept sample.
    pub fn header(&self) -> &MessageHeader {
        self.last.header()
    }

    /// Age of the kept sample at `now_ns` (i64::MAX when there is none).
    pub fn age_ns(&self, now_ns: u64) -> i64 {
        if self.have {
            self.last.header().age_ns(now_ns)
        } else {
            i64::MAX
        }
    }
}
