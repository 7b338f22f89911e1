//! Whether the process was started with its standard output closed (`idim identify … >&-`).
//!
//! Before `main`, Rust's runtime opens `/dev/null` on any of the descriptors 0, 1 and 2 that
//! is closed (so that a file opened later cannot take their place), and from then on a
//! report written to standard output vanishes without an error: `identify` printed nothing
//! and exited 0. A closed output cannot be told from `>/dev/null` after that, so the check
//! runs before the runtime does, as a constructor in `.init_array`, which the C library calls
//! before it calls the program's entry point (the way std itself reads the arguments on
//! glibc). Elsewhere than Linux it says "open" and idim behaves as before.

use std::sync::atomic::{AtomicBool, Ordering};

static CLOSED_AT_START: AtomicBool = AtomicBool::new(false);

/// The descriptor 1 was not open when the process started.
pub fn was_closed_at_start() -> bool {
    CLOSED_AT_START.load(Ordering::Relaxed)
}

#[cfg(target_os = "linux")]
mod before_main {
    use std::ffi::c_int;
    use std::sync::atomic::Ordering;

    const F_GETFD: c_int = 1;

    unsafe extern "C" {
        fn fcntl(fd: c_int, cmd: c_int, ...) -> c_int;
    }

    extern "C" fn record_closed_stdout() {
        // SAFETY: F_GETFD reads the descriptor's flags and changes nothing; it fails with
        // EBADF exactly when the descriptor is not open.
        let closed = unsafe { fcntl(1, F_GETFD) } == -1;
        super::CLOSED_AT_START.store(closed, Ordering::Relaxed);
    }

    #[used]
    #[unsafe(link_section = ".init_array")]
    static RECORD_CLOSED_STDOUT: extern "C" fn() = record_closed_stdout;
}
