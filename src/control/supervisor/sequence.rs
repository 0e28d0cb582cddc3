//! The sequence rule of one input channel: within a publisher epoch the sequence
//! must strictly increase, and may not leap further than `max_jump` away from the
//! last accepted sample (a poisoned counter). A new epoch (the publisher restarted)
//! is accepted as it comes. A leap, ahead or far behind, is refused but remembered:
//! if the next sample continues from it, the publisher really moved its count (or
//! the poisoned one was the reference, e.g. the very first sample a subscriber saw),
//! and the count re-anchors there. Allocation-free and panic-free.

/// Where a sample's sequence stands against the channel's history.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SequenceVerdict {
    /// Acceptable: the first sample, a new epoch, or a step in `1..=max_jump`.
    Ok,
    /// Within the epoch, not past the last accepted sequence, by at most `max_jump`
    /// (a repeat, a replay, a step back).
    NotIncreasing,
    /// Within the epoch, more than `max_jump` past or behind the last accepted sequence.
    Leap,
}

/// Last accepted `(epoch, sequence)` plus the one leap candidate that a second,
/// consistent sample would confirm.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SequenceRule {
    last: Option<(u64, u64)>,
    /// The last sample refused as a leap: if the publisher really did jump (it was
    /// paused, or restarted its counter without a new epoch), its next sample
    /// follows this one within `max_jump`, and that confirms the new count.
    leap: Option<(u64, u64)>,
    max_jump: u64,
    epoch_changes: u64,
    skipped: u64,
}

impl SequenceRule {
    /// A rule refusing leaps of more than `max_jump` (at least 1).
    #[must_use]
    pub fn new(max_jump: u64) -> Self {
        Self {
            max_jump: max_jump.max(1),
            ..Self::default()
        }
    }

    /// Judges `(epoch, sequence)` without recording it. A leap is remembered as the
    /// candidate (never as the reference) so that a confirming successor is accepted.
    pub fn check(&mut self, epoch: u64, sequence: u64) -> SequenceVerdict {
        let Some((last_epoch, last)) = self.last else {
            return SequenceVerdict::Ok;
        };
        if last_epoch != epoch {
            return SequenceVerdict::Ok;
        }
        if sequence > last && sequence - last <= self.max_jump {
            return SequenceVerdict::Ok;
        }
        if sequence <= last && last - sequence <= self.max_jump {
            return SequenceVerdict::NotIncreasing;
        }
        let confirms = matches!(self.leap, Some((e, l))
            if e == epoch && sequence > l && sequence - l <= self.max_jump);
        if confirms {
            return SequenceVerdict::Ok;
        }
        self.leap = Some((epoch, sequence));
        SequenceVerdict::Leap
    }

    /// Records an accepted sample as the new reference (after every other check).
    pub fn commit(&mut self, epoch: u64, sequence: u64) {
        match self.last {
            Some((e, last)) if e == epoch => {
                let gap = sequence.saturating_sub(last).saturating_sub(1);
                self.skipped = self.skipped.saturating_add(gap);
            }
            Some(_) => self.epoch_changes = self.epoch_changes.saturating_add(1),
            None => {}
        }
        self.last = Some((epoch, sequence));
        self.leap = None;
    }

    /// [`Self::check`], then [`Self::commit`] if acceptable: the whole rule for a
    /// receiver with no other checks after it. Returns whether it was accepted.
    pub fn accept(&mut self, epoch: u64, sequence: u64) -> bool {
        let ok = self.check(epoch, sequence) == SequenceVerdict::Ok;
        if ok {
            self.commit(epoch, sequence);
        }
        ok
    }

    /// Last accepted `(epoch, sequence)`.
    #[must_use]
    pub const fn last(&self) -> Option<(u64, u64)> {
        self.last
    }

    /// Publisher restarts seen (epoch changes after the first sample).
    #[must_use]
    pub const fn epoch_changes(&self) -> u64 {
        self.epoch_changes
    }

    /// Sequence numbers never accepted within an epoch (the gaps).
    #[must_use]
    pub const fn skipped(&self) -> u64 {
        self.skipped
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn accept(r: &mut SequenceRule, epoch: u64, seq: u64) -> SequenceVerdict {
        let v = r.check(epoch, seq);
        if v == SequenceVerdict::Ok {
            r.commit(epoch, seq);
        }
        v
    }

    #[test]
    fn accept_is_check_then_commit() {
        let mut r = SequenceRule::new(5);
        assert!(r.accept(1, 1));
        assert!(!r.accept(1, 1));
        assert!(!r.accept(1, 100));
        assert!(r.accept(1, 2));
    }

    #[test]
    fn repeats_and_steps_back_are_refused() {
        let mut r = SequenceRule::new(1000);
        assert_eq!(accept(&mut r, 7, 42), SequenceVerdict::Ok);
        assert_eq!(accept(&mut r, 7, 42), SequenceVerdict::NotIncreasing);
        assert_eq!(accept(&mut r, 7, 3), SequenceVerdict::NotIncreasing);
        assert_eq!(accept(&mut r, 7, 45), SequenceVerdict::Ok);
        assert_eq!(r.skipped(), 2);
    }

    #[test]
    fn a_poisoned_sequence_never_becomes_the_reference() {
        let mut r = SequenceRule::new(1000);
        assert_eq!(accept(&mut r, 7, 10), SequenceVerdict::Ok);
        assert_eq!(accept(&mut r, 7, u64::MAX), SequenceVerdict::Leap);
        for s in 11..300 {
            assert_eq!(accept(&mut r, 7, s), SequenceVerdict::Ok, "seq {s}");
        }
        assert_eq!(r.last(), Some((7, 299)));
    }

    #[test]
    fn a_real_leap_is_confirmed_by_the_next_sample() {
        let mut r = SequenceRule::new(1000);
        accept(&mut r, 1, 5);
        assert_eq!(accept(&mut r, 1, 1_000_000), SequenceVerdict::Leap);
        assert_eq!(accept(&mut r, 1, 1_000_001), SequenceVerdict::Ok);
        assert_eq!(accept(&mut r, 1, 1_000_002), SequenceVerdict::Ok);
    }

    #[test]
    fn a_poisoned_first_sample_does_not_lock_the_publisher_out() {
        let mut r = SequenceRule::new(1000);
        assert_eq!(
            accept(&mut r, 7, u64::MAX),
            SequenceVerdict::Ok,
            "nothing to judge it by"
        );
        assert_eq!(accept(&mut r, 7, 12), SequenceVerdict::Leap);
        assert_eq!(
            accept(&mut r, 7, 13),
            SequenceVerdict::Ok,
            "the honest count re-anchors"
        );
        assert_eq!(accept(&mut r, 7, 14), SequenceVerdict::Ok);
        assert_eq!(accept(&mut r, 7, 5), SequenceVerdict::NotIncreasing);
    }

    #[test]
    fn a_new_epoch_restarts_the_count() {
        let mut r = SequenceRule::new(10);
        accept(&mut r, 1, 100);
        assert_eq!(accept(&mut r, 2, 1), SequenceVerdict::Ok);
        assert_eq!(r.epoch_changes(), 1);
        assert_eq!(
            accept(&mut r, 1, 101),
            SequenceVerdict::Ok,
            "old epoch again"
        );
        assert_eq!(r.epoch_changes(), 2);
    }

    proptest! {
        /// Whatever one poisoned sample carries, the honest successors keep flowing.
        #[test]
        fn one_poison_costs_nothing(start in 0u64..1_000_000, poison in any::<u64>(), n in 1usize..50) {
            let mut r = SequenceRule::new(1000);
            prop_assert_eq!(accept(&mut r, 3, start), SequenceVerdict::Ok);
            let _ = accept(&mut r, 3, poison);
            let base = r.last().map_or(start, |(_, s)| s.max(start));
            for k in 1..=n as u64 {
                prop_assert_eq!(accept(&mut r, 3, base + k), SequenceVerdict::Ok);
            }
        }
    }
}
