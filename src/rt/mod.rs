//! rt: the real-time runtime around the tick.
//!
//! Pins the controller thread to a core, asks for `SCHED_FIFO`, locks memory
//! and pre-faults the stack ([`enter_rt`]); releases ticks on absolute
//! `CLOCK_MONOTONIC` deadlines with re-anchoring after stalls
//! ([`PeriodicTimer`]); measures wake latency, compute time and end of tick
//! against the deadline, counting misses and skipped cycles
//! ([`DeadlineAccounting`]); and turns SIGINT/SIGTERM into a flag the loop
//! polls ([`install_shutdown_handler`]).
//!
//! Must never: allocate, block on a lock or panic once the loop runs
//! (everything here except [`enter_rt`], [`leave_rt`] and
//! [`install_shutdown_handler`] is loop-safe); treat a refused privilege as
//! fatal (it is a warning, and the deadlines are measured either way).
//!
//! Typical service loop:
//! ```no_run
//! use sidestep::rt;
//! let shutdown = rt::install_shutdown_handler();
//! // ... create every buffer and IPC port here ...
//! let report = rt::enter_rt(&rt::RtConfig::default());
//! eprintln!("{report}");
//! let period_ns = 5_000_000;
//! let mut timer = rt::PeriodicTimer::new(period_ns, rt::monotonic_ns() + period_ns);
//! let mut accounting = rt::DeadlineAccounting::new(period_ns);
//! while !shutdown.load(std::sync::atomic::Ordering::Relaxed) {
//!     let timing = timer.wait_next();
//!     // ... read inputs, tick, publish ...
//!     let _record = accounting.end_tick(&timing, rt::monotonic_ns());
//! }
//! rt::leave_rt(&report);
//! ```

mod clock;
mod deadline;
mod report;
mod setup;
mod shutdown;
mod stack;
mod timer;

pub use clock::{age_ns, monotonic_ns, signed_difference_ns, sleep_until_ns, NS_PER_S};
pub use deadline::{DeadlineAccounting, DeadlineSummary, TickRecord};
pub use report::{PreviousState, RtReport, RtWarning};
pub use setup::{current_scheduling, enter_rt, leave_rt, RtConfig, DEFAULT_PREFAULT_STACK_BYTES};
pub use shutdown::{
    install_shutdown_handler, request_shutdown, send_terminate, shutdown_requested,
};
pub use timer::{PeriodicTimer, TickTiming};
