//! A process-wide shutdown flag raised by SIGINT and SIGTERM.
//!
//! The handler only stores to an atomic (async-signal-safe); the loop polls
//! the flag once per tick and returns, so every iceoryx2 port and node is
//! dropped normally and its shared memory released. A second signal while
//! the flag is already up restores the default action and re-raises it: a
//! hung process still dies on the second Ctrl-C.
//!
//! iceoryx2 0.9.3 installs its own capture handler for SIGINT, SIGTERM and
//! other signals the first time its internal `SignalHandler` is touched
//! (creating a publisher's data segment does it). `ipc::IpcNode::new` forces
//! that moment and puts the previous dispositions back, so this handler
//! holds whether it is installed before or after the IPC setup.

#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

use std::sync::atomic::{AtomicBool, Ordering};

static SHUTDOWN: AtomicBool = AtomicBool::new(false);

extern "C" fn on_termination_signal(signal: libc::c_int) {
    if SHUTDOWN.swap(true, Ordering::SeqCst) {
        // SAFETY: signal() and raise() are async-signal-safe.
        unsafe {
            libc::signal(signal, libc::SIG_DFL);
            libc::raise(signal);
        }
    }
}

/// Installs the SIGINT/SIGTERM handler (idempotent; `SA_RESTART`) and
/// returns the flag it raises. Setup only.
pub fn install_shutdown_handler() -> &'static AtomicBool {
    for signal in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: `action` is fully initialised (zeroed, then mask emptied),
        // the handler is an `extern "C" fn(c_int)`, pointers are valid.
        let rc = unsafe {
            let mut action: libc::sigaction = core::mem::zeroed();
            action.sa_sigaction = on_termination_signal as extern "C" fn(libc::c_int) as usize;
            action.sa_flags = libc::SA_RESTART;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, core::ptr::null_mut())
        };
        // sigaction only fails for invalid signal numbers.
        debug_assert_eq!(rc, 0);
    }
    &SHUTDOWN
}

/// True once SIGINT or SIGTERM arrived or [`request_shutdown`] was called.
#[inline]
pub fn shutdown_requested() -> bool {
    SHUTDOWN.load(Ordering::Relaxed)
}

/// Raises the shutdown flag from inside the process (e.g. a fatal setup
/// error in another thread, or a test).
pub fn request_shutdown() {
    SHUTDOWN.store(true, Ordering::SeqCst);
}

// Tested in tests/ipc_processes.rs (SIGTERM to a probe process): raising a
// real signal here would leave the flag up for every other test in the lib.

/// Asks process `pid` to shut down (SIGTERM); false if it could not be signalled.
pub fn send_terminate(pid: u32) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else {
        return false;
    };
    // SAFETY: kill(2) has no memory-safety preconditions.
    unsafe { libc::kill(pid, libc::SIGTERM) == 0 }
}
