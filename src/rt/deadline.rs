//! Per-tick deadline accounting: compute time, end of tick against its
//! deadline, deadline misses and missed cycles, counted.
//!
//! A tick released at `deadline_ns` must end by `deadline_ns + budget_ns`
//! (the budget defaults to the period). A miss is counted and reported, never
//! acted on here: the schedule stays absolute (see `PeriodicTimer`). Plain
//! integer arithmetic, no allocation, no panic.

#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

use super::clock::signed_difference_ns;
use super::timer::TickTiming;

/// What one tick cost, as returned by [`DeadlineAccounting::end_tick`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TickRecord {
    /// Index of the tick (from [`TickTiming::tick`]).
    pub tick: u64,
    /// Wake-up latency in ns (from [`TickTiming::wake_latency_ns`]).
    pub wake_latency_ns: i64,
    /// Time from wake-up to end of tick in ns.
    pub compute_ns: u64,
    /// End of tick minus its deadline (`deadline_ns + budget_ns`) in ns:
    /// negative is slack, positive is an overrun.
    pub end_minus_deadline_ns: i64,
    /// True when the tick ended after its deadline.
    pub deadline_missed: bool,
    /// Whole periods skipped before this tick (from the timer).
    pub missed_cycles: u64,
}

/// Running totals since start-up; `Copy`, cheap to publish every tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DeadlineSummary {
    /// Ticks accounted.
    pub ticks: u64,
    /// Ticks that ended after their deadline.
    pub deadline_misses: u64,
    /// Whole periods skipped by re-anchoring.
    pub missed_cycles: u64,
    /// Largest wake-up latency seen, ns.
    pub worst_wake_latency_ns: i64,
    /// Largest compute time seen, ns.
    pub worst_compute_ns: u64,
    /// Largest end-minus-deadline seen, ns (negative: every tick had slack).
    pub worst_end_minus_deadline_ns: i64,
}

/// Accumulates [`TickRecord`]s into a [`DeadlineSummary`].
#[derive(Debug, Clone)]
pub struct DeadlineAccounting {
    budget_ns: u64,
    summary: DeadlineSummary,
}

impl DeadlineAccounting {
    /// Accounting where every tick must end within `budget_ns` (ns) of its
    /// release; pass the period for "before the next release".
    pub fn new(budget_ns: u64) -> Self {
        Self {
            budget_ns,
            summary: DeadlineSummary {
                worst_wake_latency_ns: i64::MIN,
                worst_end_minus_deadline_ns: i64::MIN,
                ..DeadlineSummary::default()
            },
        }
    }

    /// The per-tick budget in ns.
    pub fn budget_ns(&self) -> u64 {
        self.budget_ns
    }

    /// Closes the tick released with `timing` that ended at `end_ns`
    /// (CLOCK_MONOTONIC ns), updates the counters and returns its record.
    pub fn end_tick(&mut self, timing: &TickTiming, end_ns: u64) -> TickRecord {
        let deadline_ns = timing.deadline_ns.saturating_add(self.budget_ns);
        let end_minus_deadline_ns = signed_difference_ns(end_ns, deadline_ns);
        let record = TickRecord {
            tick: timing.tick,
            wake_latency_ns: timing.wake_latency_ns,
            compute_ns: end_ns.saturating_sub(timing.wake_ns),
            end_minus_deadline_ns,
            deadline_missed: end_minus_deadline_ns > 0,
            missed_cycles: timing.missed_cycles,
        };
        let s = &mut self.summary;
        s.ticks = s.ticks.saturating_add(1);
        s.deadline_misses = s
            .deadline_misses
            .saturating_add(u64::from(record.deadline_missed));
        s.missed_cycles = s.missed_cycles.saturating_add(record.missed_cycles);
        s.worst_wake_latency_ns = s.worst_wake_latency_ns.max(record.wake_latency_ns);
        s.worst_compute_ns = s.worst_compute_ns.max(record.compute_ns);
        s.worst_end_minus_deadline_ns = s
            .worst_end_minus_deadline_ns
            .max(record.end_minus_deadline_ns);
        record
    }

    /// Totals so far. The `worst_*` fields read `i64::MIN` before the first tick.
    pub fn summary(&self) -> DeadlineSummary {
        self.summary
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn timing(tick: u64, deadline_ns: u64, wake_ns: u64, missed_cycles: u64) -> TickTiming {
        TickTiming {
            tick,
            deadline_ns,
            wake_ns,
            wake_latency_ns: wake_ns as i64 - deadline_ns as i64,
            missed_cycles,
            reanchored: missed_cycles > 0,
        }
    }

    #[test]
    fn counts_misses_and_cycles() {
        let mut acc = DeadlineAccounting::new(1_000);
        let on_time = acc.end_tick(&timing(0, 10_000, 10_050, 0), 10_500);
        assert!(!on_time.deadline_missed);
        assert_eq!(on_time.end_minus_deadline_ns, -500);
        assert_eq!(on_time.compute_ns, 450);
        let late = acc.end_tick(&timing(1, 11_000, 14_100, 3), 12_500 + 2_000);
        assert!(late.deadline_missed);
        let s = acc.summary();
        assert_eq!(s.ticks, 2);
        assert_eq!(s.deadline_misses, 1);
        assert_eq!(s.missed_cycles, 3);
        assert_eq!(s.worst_wake_latency_ns, 3_100);
        assert_eq!(s.worst_end_minus_deadline_ns, 2_500);
    }

    proptest! {
        #[test]
        fn miss_iff_end_after_deadline(deadline in 0u64..1 << 40, wake_off in 0u64..1 << 20,
                                       compute in 0u64..1 << 20, budget in 0u64..1 << 21) {
            let mut acc = DeadlineAccounting::new(budget);
            let t = timing(0, deadline, deadline + wake_off, 0);
            let end = deadline + wake_off + compute;
            let r = acc.end_tick(&t, end);
            prop_assert_eq!(r.deadline_missed, end > deadline + budget);
            prop_assert_eq!(r.compute_ns, compute);
            prop_assert_eq!(acc.summary().deadline_misses, u64::from(r.deadline_missed));
        }
    }
}
