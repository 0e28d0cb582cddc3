//! Per-channel sequence check: within one publisher epoch the sequence must
//! strictly increase; a new epoch (the publisher restarted) starts afresh.

use super::{MessageHeader, RejectReason};

/// Last accepted `(publisher_epoch, sequence)` of one input channel, with restart
/// and gap counts. Allocation-free and panic-free.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SequenceTracker {
    last: Option<(u64, u64)>,
    epoch_changes: u64,
    skipped: u64,
}

impl SequenceTracker {
    /// A tracker that accepts any first sample.
    #[must_use]
    pub const fn new() -> Self {
        Self {
            last: None,
            epoch_changes: 0,
            skipped: 0,
        }
    }

    /// Whether `header` would be accepted, without recording it.
    pub fn check(&self, header: &MessageHeader) -> Result<(), RejectReason> {
        match self.last {
            Some((epoch, last)) if epoch == header.publisher_epoch && header.sequence <= last => {
                Err(RejectReason::SequenceNotIncreasing {
                    last,
                    found: header.sequence,
                })
            }
            _ => Ok(()),
        }
    }

    /// Records `header` as the last accepted sample (call after every other check
    /// passed), counting epoch changes and sequence gaps.
    pub fn commit(&mut self, header: &MessageHeader) {
        match self.last {
            Some((epoch, last)) if epoch == header.publisher_epoch => {
                let gap = header.sequence.saturating_sub(last).saturating_sub(1);
                self.skipped = self.skipped.saturating_add(gap);
            }
            Some(_) => self.epoch_changes = self.epoch_changes.saturating_add(1),
            None => {}
        }
        self.last = Some((header.publisher_epoch, header.sequence));
    }

    /// [`Self::check`], then [`Self::commit`] if accepted.
    pub fn accept(&mut self, header: &MessageHeader) -> Result<(), RejectReason> {
        self.check(header)?;
        self.commit(header);
        Ok(())
    }

    /// Last accepted `(publisher_epoch, sequence)`, if any.
    #[must_use]
    pub const fn last(&self) -> Option<(u64, u64)> {
        self.last
    }

    /// How many times the publisher epoch changed after the first sample
    /// (publisher restarts seen).
    #[must_use]
    pub const fn epoch_changes(&self) -> u64 {
        self.epoch_changes
    }

    /// Samples never seen: the sum of the sequence gaps within each epoch.
    #[must_use]
    pub const fn skipped(&self) -> u64 {
        self.skipped
    }

    /// Forgets the last sample and the counts.
    pub fn reset(&mut self) {
        *self = Self::new();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn header(epoch: u64, sequence: u64) -> MessageHeader {
        MessageHeader::new(sequence, epoch, 0, 0)
    }

    #[test]
    fn first_sample_is_accepted_then_repeats_are_not() {
        let mut t = SequenceTracker::new();
        assert_eq!(t.accept(&header(7, 42)), Ok(()));
        assert_eq!(
            t.accept(&header(7, 42)),
            Err(RejectReason::SequenceNotIncreasing {
                last: 42,
                found: 42
            })
        );
        assert_eq!(
            t.accept(&header(7, 3)),
            Err(RejectReason::SequenceNotIncreasing { last: 42, found: 3 })
        );
        assert_eq!(t.last(), Some((7, 42)));
    }

    #[test]
    fn new_epoch_resets_and_is_counted() {
        let mut t = SequenceTracker::new();
        t.accept(&header(1, 100)).unwrap();
        assert_eq!(t.accept(&header(2, 0)), Ok(()));
        assert_eq!(t.epoch_changes(), 1);
        assert_eq!(t.last(), Some((2, 0)));
    }

    #[test]
    fn gaps_are_counted_and_check_does_not_record() {
        let mut t = SequenceTracker::new();
        t.accept(&header(1, 1)).unwrap();
        assert_eq!(t.check(&header(1, 5)), Ok(()));
        assert_eq!(t.last(), Some((1, 1)));
        t.accept(&header(1, 5)).unwrap();
        assert_eq!(t.skipped(), 3);
        t.reset();
        assert_eq!(t, SequenceTracker::new());
    }

    proptest! {
        /// Within one epoch the accepted sequences are exactly the running records.
        #[test]
        fn accepts_exactly_strict_records(seqs in proptest::collection::vec(any::<u64>(), 1..50)) {
            let mut t = SequenceTracker::new();
            let mut best: Option<u64> = None;
            for s in seqs {
                let expected = best.is_none_or(|b| s > b);
                prop_assert_eq!(t.accept(&header(9, s)).is_ok(), expected);
                if expected {
                    best = Some(s);
                }
            }
            prop_assert_eq!(t.last(), best.map(|b| (9, b)));
        }
    }
}
