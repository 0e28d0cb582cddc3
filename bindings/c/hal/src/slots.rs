//! The handle table: a fixed array of slots, each holding at most one open
//! [`Endpoint`] under a mutex, and a generation counter that makes every handle
//! unique, so a closed (or never opened, or made-up) handle is recognised and
//! refused instead of touching freed memory.
//!
//! A handle is `generation << 8 | (slot index + 1)`: 0 is never a handle, and a
//! slot reused by a later open has a newer generation, so the old handle stays
//! invalid. No allocation: the table is a static array; `std::sync::Mutex` is a
//! futex, uncontended when one thread drives one handle.

#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

use std::sync::{Mutex, MutexGuard, TryLockError};

use crate::endpoint::Endpoint;
use crate::status::Status;

/// Endpoints open at once in one process.
pub const MAX_HANDLES: usize = 16;

/// Bits of a handle that hold the slot index + 1.
const INDEX_BITS: u32 = 8;

/// Generations count in the bits above the index.
const GENERATION_MAX: u64 = u64::MAX >> INDEX_BITS;

struct SlotState {
    /// The generation of the current (or last) endpoint; 0: never used.
    generation: u64,
    endpoint: Option<Endpoint>,
}

type Slot = Mutex<SlotState>;

#[allow(clippy::declare_interior_mutable_const)] // each array element is its own mutex
const EMPTY: Slot = Mutex::new(SlotState {
    generation: 0,
    endpoint: None,
});

static SLOTS: [Slot; MAX_HANDLES] = [EMPTY; MAX_HANDLES];

fn encode(index: usize, generation: u64) -> u64 {
    (generation << INDEX_BITS) | (index as u64 + 1)
}

/// `(slot index, generation)` of a handle, if it can be one at all.
fn decode(handle: u64) -> Option<(usize, u64)> {
    let index = usize::try_from(handle & ((1 << INDEX_BITS) - 1))
        .ok()?
        .checked_sub(1)?;
    let generation = handle >> INDEX_BITS;
    (index < MAX_HANDLES && generation > 0).then_some((index, generation))
}

/// Locks a slot. A poisoned slot (a panic while an endpoint was in use, caught
/// at the ABI) is still locked and reported as poisoned.
fn lock(slot: &Slot) -> (MutexGuard<'_, SlotState>, bool) {
    match slot.lock() {
        Ok(guard) => (guard, false),
        Err(poisoned) => (poisoned.into_inner(), true),
    }
}

/// Puts `endpoint` into a free slot and returns its handle; `None` (and the
/// endpoint closed) when every slot is taken.
pub fn insert(endpoint: Endpoint) -> Option<u64> {
    for (index, slot) in SLOTS.iter().enumerate() {
        // A slot busy right now is in use by a call on its open handle.
        let mut guard = match slot.try_lock() {
            Ok(guard) => guard,
            Err(TryLockError::Poisoned(poisoned)) => poisoned.into_inner(),
            Err(TryLockError::WouldBlock) => continue,
        };
        if guard.endpoint.is_some() {
            continue;
        }
        let generation = if guard.generation >= GENERATION_MAX {
            1
        } else {
            guard.generation + 1
        };
        guard.generation = generation;
        guard.endpoint = Some(endpoint);
        drop(guard);
        slot.clear_poison();
        return Some(encode(index, generation));
    }
    None
}

/// Runs `f` on the endpoint of `handle`, holding its slot's lock.
pub fn with_endpoint<R>(
    handle: u64,
    f: impl FnOnce(&mut Endpoint) -> Result<R, Status>,
) -> Result<R, Status> {
    let (index, generation) = decode(handle).ok_or(Status::InvalidHandle)?;
    let slot = SLOTS.get(index).ok_or(Status::InvalidHandle)?;
    let (mut guard, poisoned) = lock(slot);
    if guard.generation != generation {
        return Err(Status::InvalidHandle);
    }
    match guard.endpoint.as_mut() {
        None => Err(Status::InvalidHandle),
        Some(_) if poisoned => Err(Status::Internal),
        Some(endpoint) => f(endpoint),
    }
}

/// Takes the endpoint of `handle` out of its slot (the caller drops it, which
/// closes its ports and node). The handle is invalid from then on.
pub fn remove(handle: u64) -> Result<Endpoint, Status> {
    let (index, generation) = decode(handle).ok_or(Status::InvalidHandle)?;
    let slot = SLOTS.get(index).ok_or(Status::InvalidHandle)?;
    let (mut guard, _) = lock(slot);
    if guard.generation != generation {
        return Err(Status::InvalidHandle);
    }
    let endpoint = guard.endpoint.take().ok_or(Status::InvalidHandle)?;
    drop(guard);
    slot.clear_poison();
    Ok(endpoint)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handles_round_trip_and_impossible_ones_are_refused() {
        for index in [0, 7, MAX_HANDLES - 1] {
            for generation in [1, 2, 1 << 40, GENERATION_MAX] {
                assert_eq!(decode(encode(index, generation)), Some((index, generation)));
            }
        }
        assert_eq!(decode(0), None);
        assert_eq!(decode(1), None, "generation 0 is never handed out");
        assert_eq!(decode(encode(MAX_HANDLES, 1)), None);
        assert_eq!(decode(u64::MAX), None);
    }
}
