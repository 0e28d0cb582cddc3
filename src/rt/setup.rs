//! Entering real-time mode: pin the calling thread to a core, `SCHED_FIFO`,
//! `mlockall`, pre-fault the stack.
//!
//! Every step that the OS refuses (no privileges, core absent) becomes an
//! [`RtWarning`] in the [`RtReport`], never an error: the controller still
//! runs, with its deadlines measured and reported. Call [`enter_rt`] after
//! every buffer and every IPC port exists and before the first tick; it
//! allocates (the report) and must never be called from the loop.

use super::report::{PreviousState, RtReport, RtWarning};
use super::stack::{prefault_stack, stack_left_bytes};

/// What real-time mode to ask for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RtConfig {
    /// Logical CPU to pin the calling thread to (`None`: do not pin).
    pub core: Option<usize>,
    /// `SCHED_FIFO` priority, 1..=99 on Linux (`None`: keep `SCHED_OTHER`).
    pub fifo_priority: Option<i32>,
    /// `mlockall(MCL_CURRENT | MCL_FUTURE)`: no page faults on locked memory.
    pub lock_memory: bool,
    /// Bytes of stack to touch now so the loop never faults on it (clamped
    /// to what the thread's stack has left, minus a 64 KiB margin).
    pub prefault_stack_bytes: usize,
}

impl Default for RtConfig {
    /// No pinning, no FIFO, no locking, 256 KiB of stack pre-faulted.
    fn default() -> Self {
        Self {
            core: None,
            fifo_priority: None,
            lock_memory: false,
            prefault_stack_bytes: DEFAULT_PREFAULT_STACK_BYTES,
        }
    }
}

/// Stack pre-faulted by default, bytes.
pub const DEFAULT_PREFAULT_STACK_BYTES: usize = 256 * 1024;

/// Safety margin kept untouched at the far end of the stack, bytes.
const STACK_MARGIN_BYTES: usize = 64 * 1024;

impl RtConfig {
    /// From the `[service]` keys of `config/robots/coman.toml`: `cpu_core` < 0 means
    /// "do not pin", `fifo_priority` ≤ 0 means "do not ask for SCHED_FIFO".
    pub fn from_service_keys(cpu_core: i64, fifo_priority: i32, lock_memory: bool) -> Self {
        Self {
            core: usize::try_from(cpu_core).ok(),
            fifo_priority: (fifo_priority > 0).then_some(fifo_priority),
            lock_memory,
            prefault_stack_bytes: DEFAULT_PREFAULT_STACK_BYTES,
        }
    }
}

/// Puts the calling thread in real-time mode as far as permitted.
///
/// Order: affinity, SCHED_FIFO, mlockall, then stack pre-fault (so the
/// touched pages are locked). Refusals are warnings in the report.
pub fn enter_rt(cfg: &RtConfig) -> RtReport {
    let previous = current_state();
    let mut warnings = Vec::new();

    let pinned_core = cfg.core.and_then(|core| pin(core, &mut warnings));
    let fifo_priority = cfg.fifo_priority.and_then(|p| set_fifo(p, &mut warnings));

    let memory_locked = cfg.lock_memory && {
        // SAFETY: plain syscall, no pointers.
        let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
        if rc != 0 {
            warnings.push(RtWarning::MlockallFailed {
                errno: last_errno(),
            });
        }
        rc == 0
    };

    let available = stack_left_bytes().map_or(0, |left| left.saturating_sub(STACK_MARGIN_BYTES));
    let stack_prefaulted_bytes = cfg.prefault_stack_bytes.min(available);
    if stack_prefaulted_bytes < cfg.prefault_stack_bytes {
        warnings.push(RtWarning::StackClamped {
            requested: cfg.prefault_stack_bytes,
            prefaulted: stack_prefaulted_bytes,
        });
    }
    prefault_stack(stack_prefaulted_bytes);

    RtReport {
        pinned_core,
        fifo_priority,
        memory_locked,
        stack_prefaulted_bytes,
        warnings,
        previous,
    }
}

/// Undoes [`enter_rt`] on the calling thread: the previous scheduling policy
/// and affinity, and `munlockall` if memory was locked. For clean shutdown
/// and tests; best effort, failures are ignored.
pub fn leave_rt(report: &RtReport) {
    let p = report.previous;
    let param = libc::sched_param {
        sched_priority: p.priority,
    };
    // SAFETY: valid thread handle and param pointer.
    unsafe { libc::pthread_setschedparam(libc::pthread_self(), p.policy, &param) };
    if let Some(set) = p.affinity {
        // SAFETY: `set` is a valid cpu_set_t of the size passed.
        unsafe { libc::sched_setaffinity(0, core::mem::size_of::<libc::cpu_set_t>(), &set) };
    }
    if report.memory_locked {
        // SAFETY: plain syscall.
        unsafe { libc::munlockall() };
    }
}

fn pin(core: usize, warnings: &mut Vec<RtWarning>) -> Option<usize> {
    let available: Vec<usize> = core_affinity::get_core_ids()
        .unwrap_or_default()
        .into_iter()
        .map(|c| c.id)
        .collect();
    if !available.contains(&core) {
        warnings.push(RtWarning::CoreUnavailable { core, available });
        return None;
    }
    if core_affinity::set_for_current(core_affinity::CoreId { id: core }) {
        Some(core)
    } else {
        warnings.push(RtWarning::PinFailed { core });
        None
    }
}

fn set_fifo(priority: i32, warnings: &mut Vec<RtWarning>) -> Option<i32> {
    // SAFETY: plain syscalls.
    let (min, max) = unsafe {
        (
            libc::sched_get_priority_min(libc::SCHED_FIFO),
            libc::sched_get_priority_max(libc::SCHED_FIFO),
        )
    };
    if priority < min || priority > max {
        warnings.push(RtWarning::PriorityOutOfRange { priority, min, max });
        return None;
    }
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: valid thread handle and param pointer; returns an error number.
    let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
    if rc == 0 {
        Some(priority)
    } else {
        warnings.push(RtWarning::FifoRefused {
            priority,
            errno: rc,
        });
        None
    }
}

fn current_state() -> PreviousState {
    let mut policy: libc::c_int = libc::SCHED_OTHER;
    let mut param = libc::sched_param { sched_priority: 0 };
    // SAFETY: valid out-pointers.
    unsafe { libc::pthread_getschedparam(libc::pthread_self(), &mut policy, &mut param) };
    // SAFETY: cpu_set_t is plain data; all-zero is the empty set.
    let mut set: libc::cpu_set_t = unsafe { core::mem::zeroed() };
    // SAFETY: `set` is writable and of the size passed.
    let rc =
        unsafe { libc::sched_getaffinity(0, core::mem::size_of::<libc::cpu_set_t>(), &mut set) };
    PreviousState {
        policy,
        priority: param.sched_priority,
        affinity: (rc == 0).then_some(set),
    }
}

/// The scheduling policy and priority of the calling thread:
/// `(libc::SCHED_*, priority)`.
pub fn current_scheduling() -> (i32, i32) {
    let s = current_state();
    (s.policy, s.priority)
}

fn last_errno() -> i32 {
    std::io::Error::last_os_error().raw_os_error().unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_service_keys_maps_sentinels() {
        let c = RtConfig::from_service_keys(-1, 0, false);
        assert_eq!((c.core, c.fifo_priority), (None, None));
        let c = RtConfig::from_service_keys(1, 80, true);
        assert_eq!(
            (c.core, c.fifo_priority, c.lock_memory),
            (Some(1), Some(80), true)
        );
    }

    #[test]
    fn impossible_requests_are_warnings() {
        let before = current_scheduling();
        let cfg = RtConfig {
            core: Some(100_000),
            fifo_priority: Some(1_000),
            lock_memory: false,
            prefault_stack_bytes: usize::MAX / 2,
        };
        let report = enter_rt(&cfg);
        assert_eq!(report.pinned_core, None);
        assert_eq!(report.fifo_priority, None);
        assert!(matches!(
            report.warnings[0],
            RtWarning::CoreUnavailable { core: 100_000, .. }
        ));
        assert!(matches!(
            report.warnings[1],
            RtWarning::PriorityOutOfRange {
                priority: 1_000,
                ..
            }
        ));
        assert!(matches!(report.warnings[2], RtWarning::StackClamped { .. }));
        assert!(report.stack_prefaulted_bytes > 0);
        assert!(!report.to_string().is_empty());
        leave_rt(&report);
        assert_eq!(current_scheduling(), before);
    }

    /// Runs as root here, so FIFO and mlockall may succeed; either outcome
    /// must be reported consistently, and the thread restored to SCHED_OTHER
    /// at once so it cannot starve the (2-core, shared) machine.
    #[test]
    fn full_request_reports_and_restores() {
        let before = current_scheduling();
        let cfg = RtConfig {
            core: Some(0),
            fifo_priority: Some(10),
            lock_memory: true,
            prefault_stack_bytes: 64 * 1024,
        };
        let report = enter_rt(&cfg);
        let now = current_scheduling();
        leave_rt(&report);
        let after = current_scheduling();
        println!("{report}");

        match report.fifo_priority {
            Some(p) => assert_eq!(now, (libc::SCHED_FIFO, p)),
            None => {
                assert_ne!(now.0, libc::SCHED_FIFO);
                assert!(report
                    .warnings
                    .iter()
                    .any(|w| matches!(w, RtWarning::FifoRefused { .. })));
            }
        }
        assert_eq!(
            report.memory_locked,
            !report
                .warnings
                .iter()
                .any(|w| matches!(w, RtWarning::MlockallFailed { .. }))
        );
        assert_eq!(
            report.pinned_core.is_some(),
            !report.warnings.iter().any(|w| matches!(
                w,
                RtWarning::CoreUnavailable { .. } | RtWarning::PinFailed { .. }
            ))
        );
        assert_eq!(report.stack_prefaulted_bytes, 64 * 1024);
        assert_eq!(after, before);
        assert_eq!(after.0, libc::SCHED_OTHER);
    }
}
