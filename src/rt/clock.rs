//! CLOCK_MONOTONIC in nanoseconds and an absolute sleep on it.
//!
//! Every timestamp in sidestep (message headers, deadlines, ages) is
//! `CLOCK_MONOTONIC` nanoseconds since an arbitrary boot-time origin, so
//! values from different processes on one machine compare directly.
//! These functions are hot-path safe: no allocation, no panic.

#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

/// Nanoseconds per second.
pub const NS_PER_S: u64 = 1_000_000_000;

/// Current `CLOCK_MONOTONIC` time in nanoseconds.
///
/// Returns 0 if the clock cannot be read (it cannot fail on Linux with a
/// valid pointer; 0 then reads as "very old" to every age check).
#[inline]
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec for the duration of the call.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    if rc != 0 {
        return 0;
    }
    timespec_to_ns(&ts)
}

/// Sleeps until `CLOCK_MONOTONIC` reaches `deadline_ns` with
/// `clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)`.
///
/// Returns at once when the deadline has already passed. A signal
/// (`EINTR`) resumes the same absolute sleep, so the wake-up time never
/// drifts; the caller checks its shutdown flag after each tick.
#[inline]
pub fn sleep_until_ns(deadline_ns: u64) {
    let ts = ns_to_timespec(deadline_ns);
    loop {
        // SAFETY: `ts` is a valid timespec; the remainder pointer may be null
        // with TIMER_ABSTIME.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                core::ptr::null_mut(),
            )
        };
        // clock_nanosleep returns the error number instead of setting errno.
        if rc != libc::EINTR {
            return;
        }
    }
}

/// Age of a timestamp `stamp_ns` seen at `now_ns`, both `CLOCK_MONOTONIC`
/// ns; negative when the stamp lies in the future (a clock or header fault).
#[inline]
pub fn age_ns(now_ns: u64, stamp_ns: u64) -> i64 {
    signed_difference_ns(now_ns, stamp_ns)
}

/// `a − b` in ns as `i64`, saturating at the `i64` range instead of wrapping.
#[inline]
pub fn signed_difference_ns(a: u64, b: u64) -> i64 {
    if a >= b {
        i64::try_from(a - b).unwrap_or(i64::MAX)
    } else {
        i64::try_from(b - a).map_or(i64::MIN, |d| -d)
    }
}

fn timespec_to_ns(ts: &libc::timespec) -> u64 {
    let s = u64::try_from(ts.tv_sec).unwrap_or(0);
    let ns = u64::try_from(ts.tv_nsec).unwrap_or(0);
    s.saturating_mul(NS_PER_S).saturating_add(ns)
}

fn ns_to_timespec(t_ns: u64) -> libc::timespec {
    let s = t_ns / NS_PER_S;
    let ns = t_ns % NS_PER_S;
    libc::timespec {
        tv_sec: libc::time_t::try_from(s).unwrap_or(libc::time_t::MAX),
        // `ns` < 1e9 always fits in c_long.
        tv_nsec: ns as libc::c_long,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn monotonic_never_goes_back() {
        let mut last = monotonic_ns();
        for _ in 0..1000 {
            let now = monotonic_ns();
            assert!(now >= last);
            last = now;
        }
    }

    #[test]
    fn sleep_until_past_deadline_returns() {
        let before = monotonic_ns();
        sleep_until_ns(before.saturating_sub(NS_PER_S));
        sleep_until_ns(0);
        assert!(monotonic_ns() >= before);
    }

    #[test]
    fn sleep_until_reaches_deadline() {
        let deadline = monotonic_ns() + 2_000_000;
        sleep_until_ns(deadline);
        assert!(monotonic_ns() >= deadline);
    }

    proptest! {
        #[test]
        fn timespec_round_trip(t in 0u64..(i64::MAX as u64)) {
            prop_assert_eq!(timespec_to_ns(&ns_to_timespec(t)), t);
        }

        #[test]
        fn signed_difference_is_antisymmetric(a in 0u64..(1u64 << 62), b in 0u64..(1u64 << 62)) {
            prop_assert_eq!(signed_difference_ns(a, b), -signed_difference_ns(b, a));
            prop_assert_eq!(signed_difference_ns(a, b) as i128, a as i128 - b as i128);
        }
    }
}
