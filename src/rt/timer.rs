//! Absolute-deadline periodic timer.
//!
//! Deadlines sit on a fixed grid `first_deadline + k·period` on
//! `CLOCK_MONOTONIC`; a tick that ends late is followed at once by the next
//! one, so the schedule never drifts. After a stall of a whole period or
//! more (this VM's host preempts it for tens to hundreds of ms) the grid is
//! re-anchored to the wake-up time instead of running a burst of late ticks,
//! and the skipped cycles are counted. No allocation, no panic.

#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

use super::clock::{monotonic_ns, signed_difference_ns, sleep_until_ns};

/// Timing of one tick's release, as returned by [`PeriodicTimer::wait_next`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TickTiming {
    /// Index of this tick (0 for the first), counting ticks actually run.
    pub tick: u64,
    /// Release time this tick was scheduled for (CLOCK_MONOTONIC ns).
    pub deadline_ns: u64,
    /// Time the thread woke up (CLOCK_MONOTONIC ns).
    pub wake_ns: u64,
    /// `wake_ns − deadline_ns` in ns: scheduling latency, plus any overrun
    /// of the previous tick.
    pub wake_latency_ns: i64,
    /// Whole periods skipped before this tick (0 when on time or late by
    /// less than one period).
    pub missed_cycles: u64,
    /// True when this tick re-anchored the grid (`missed_cycles ≥ 1`): the
    /// next deadline is `wake_ns + period`.
    pub reanchored: bool,
}

/// Periodic release on absolute `CLOCK_MONOTONIC` deadlines.
#[derive(Debug, Clone)]
pub struct PeriodicTimer {
    period_ns: u64,
    next_deadline_ns: u64,
    tick: u64,
    missed_cycles_total: u64,
    reanchors_total: u64,
}

impl PeriodicTimer {
    /// A timer with period `period_ns` (ns, clamped to ≥ 1) whose first
    /// release is at `first_deadline_ns` (CLOCK_MONOTONIC ns), e.g.
    /// `monotonic_ns() + period_ns`.
    pub fn new(period_ns: u64, first_deadline_ns: u64) -> Self {
        Self {
            period_ns: period_ns.max(1),
            next_deadline_ns: first_deadline_ns,
            tick: 0,
            missed_cycles_total: 0,
            reanchors_total: 0,
        }
    }

    /// The period in ns.
    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// The release time of the next tick (CLOCK_MONOTONIC ns).
    pub fn next_deadline_ns(&self) -> u64 {
        self.next_deadline_ns
    }

    /// Whole periods skipped by re-anchoring since the start.
    pub fn missed_cycles_total(&self) -> u64 {
        self.missed_cycles_total
    }

    /// Number of re-anchorings since the start.
    pub fn reanchors_total(&self) -> u64 {
        self.reanchors_total
    }

    /// Sleeps until the next deadline with
    /// `clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)` (at once if it has
    /// passed) and returns this tick's timing. After a stall of one period
    /// or more the schedule re-anchors to now: no burst of late ticks.
    pub fn wait_next(&mut self) -> TickTiming {
        sleep_until_ns(self.next_deadline_ns);
        self.release_at(monotonic_ns())
    }

    /// The bookkeeping of [`wait_next`](Self::wait_next) without the sleep:
    /// releases the next tick as if the thread woke at `wake_ns`
    /// (CLOCK_MONOTONIC ns) and advances the schedule.
    pub fn release_at(&mut self, wake_ns: u64) -> TickTiming {
        let deadline_ns = self.next_deadline_ns;
        let late_ns = wake_ns.saturating_sub(deadline_ns);
        let missed_cycles = late_ns / self.period_ns;
        let reanchored = missed_cycles > 0;
        self.next_deadline_ns = if reanchored {
            self.missed_cycles_total = self.missed_cycles_total.saturating_add(missed_cycles);
            self.reanchors_total = self.reanchors_total.saturating_add(1);
            wake_ns.saturating_add(self.period_ns)
        } else {
            deadline_ns.saturating_add(self.period_ns)
        };
        let timing = TickTiming {
            tick: self.tick,
            deadline_ns,
            wake_ns,
            wake_latency_ns: signed_difference_ns(wake_ns, deadline_ns),
            missed_cycles,
            reanchored,
        };
        self.tick = self.tick.saturating_add(1);
        timing
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const PERIOD_NS: u64 = 2_000_000;

    /// On simulated clock readings (no sleeping, so the machine's load cannot
    /// make it flaky): a stall of 3.5 periods is counted and re-anchored.
    #[test]
    fn reanchors_after_a_stall_without_burst() {
        let start = 10 * PERIOD_NS;
        let mut timer = PeriodicTimer::new(PERIOD_NS, start);
        let first = timer.release_at(start + 1_000);
        assert_eq!(first.tick, 0);
        assert!(!first.reanchored);

        // The tick takes three and a half periods: the next wake is that late.
        let wake = start + PERIOD_NS + 3 * PERIOD_NS + PERIOD_NS / 2;
        let late = timer.release_at(wake);
        assert_eq!(late.tick, 1);
        assert!(late.reanchored, "{late:?}");
        assert_eq!(late.missed_cycles, 3, "{late:?}");
        assert_eq!(timer.missed_cycles_total(), 3);
        // The next deadline lies a full period after the late wake-up: no burst
        // of catch-up ticks.
        assert_eq!(timer.next_deadline_ns(), wake + PERIOD_NS);
        let next = timer.release_at(wake + PERIOD_NS + 500);
        assert_eq!(next.deadline_ns, wake + PERIOD_NS);
        assert!(!next.reanchored);
    }

    /// The real sleep wakes at or after its absolute deadline.
    #[test]
    fn wait_next_never_wakes_early() {
        let mut timer = PeriodicTimer::new(PERIOD_NS, monotonic_ns() + PERIOD_NS);
        for _ in 0..5 {
            let t = timer.wait_next();
            assert!(t.wake_ns >= t.deadline_ns, "{t:?}");
        }
    }

    #[test]
    fn on_time_ticks_stay_on_the_grid() {
        let mut timer = PeriodicTimer::new(PERIOD_NS, 1_000);
        for k in 0..10u64 {
            let t = timer.release_at(1_000 + k * PERIOD_NS + 10);
            assert_eq!(t.deadline_ns, 1_000 + k * PERIOD_NS);
            assert_eq!(t.wake_latency_ns, 10);
            assert_eq!(t.missed_cycles, 0);
        }
    }

    proptest! {
        /// Late by less than a period: stay on the absolute grid. Late by
        /// more: skip whole periods, re-anchor at wake + period.
        #[test]
        fn release_rule(period in 1u64..10_000_000, late in 0u64..100_000_000, start in 0u64..1_000_000_000) {
            let mut timer = PeriodicTimer::new(period, start);
            let t = timer.release_at(start + late);
            prop_assert_eq!(t.missed_cycles, late / period);
            prop_assert_eq!(t.wake_latency_ns, late as i64);
            if late < period {
                prop_assert!(!t.reanchored);
                prop_assert_eq!(timer.next_deadline_ns(), start + period);
            } else {
                prop_assert!(t.reanchored);
                prop_assert_eq!(timer.next_deadline_ns(), start + late + period);
            }
            prop_assert!(timer.next_deadline_ns() > start + late);
        }
    }
}
