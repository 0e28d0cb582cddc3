//! The handle table's limit, alone in its process (the table is process-wide):
//! `SIDESTEP_HAL_MAX_HANDLES` endpoints open at once, the next open refused with
//! `SIDESTEP_HAL_ERROR_TOO_MANY_HANDLES`, and a slot freed by close reusable.

mod support;

use sidestep_hal::*;
use support::*;

#[test]
fn the_table_holds_max_handles_and_refuses_one_more() {
    let handles: Vec<SidestepHal> = (0..MAX_HANDLES)
        .map(|_| open_ok(&unique_prefix("table"), 12))
        .collect();
    let mut unique = handles.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), MAX_HANDLES);
    assert_eq!(
        open(&unique_prefix("table"), 12),
        (Status::TooManyHandles.code(), SIDESTEP_HAL_INVALID_HANDLE)
    );
    assert_eq!(sidestep_hal_close(handles[3]), OK);
    let again = open_ok(&unique_prefix("table"), 12);
    assert!(!handles.contains(&again));
    for h in handles.iter().filter(|h| **h != handles[3]).chain([&again]) {
        assert_eq!(sidestep_hal_close(*h), OK);
    }
}
