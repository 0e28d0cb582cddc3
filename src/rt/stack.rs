//! Stack pre-faulting: touch the pages the loop will use so it never takes
//! a page fault on its own stack (with `mlockall` they then stay resident).

/// Bytes between the current stack pointer and the low end of this
/// thread's stack, if the OS says where that is.
pub(super) fn stack_left_bytes() -> Option<usize> {
    // SAFETY: pthread_attr_t is plain data, initialised by pthread_getattr_np
    // and destroyed below; out-pointers are valid.
    unsafe {
        let mut attr: libc::pthread_attr_t = core::mem::zeroed();
        if libc::pthread_getattr_np(libc::pthread_self(), &mut attr) != 0 {
            return None;
        }
        let mut low: *mut libc::c_void = core::ptr::null_mut();
        let mut size: libc::size_t = 0;
        let rc = libc::pthread_attr_getstack(&attr, &mut low, &mut size);
        libc::pthread_attr_destroy(&mut attr);
        if rc != 0 {
            return None;
        }
        let marker = 0u8;
        let sp = core::ptr::addr_of!(marker) as usize;
        Some(sp.saturating_sub(low as usize))
    }
}

const PREFAULT_CHUNK_BYTES: usize = 16 * 1024;
const PAGE_BYTES: usize = 4096;

/// Touches `bytes` of stack below the caller, one page at a time.
pub(super) fn prefault_stack(bytes: usize) {
    if bytes == 0 {
        return;
    }
    let mut chunk = [0u8; PREFAULT_CHUNK_BYTES];
    for page in chunk.chunks_mut(PAGE_BYTES) {
        if let Some(b) = page.first_mut() {
            // SAFETY: `b` is a valid, exclusive reference into `chunk`.
            unsafe { core::ptr::write_volatile(b, 1) };
        }
    }
    std::hint::black_box(&mut chunk);
    prefault_stack(bytes.saturating_sub(PREFAULT_CHUNK_BYTES));
    // Keeps `chunk` live across the call, so the frames really nest.
    std::hint::black_box(&chunk);
}
