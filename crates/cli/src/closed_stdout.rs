//! Whether standard output was closed when the process started (`matspline … >&-`).
//!
//! Rust's runtime, before `main`, opens `/dev/null` on any of descriptors 0, 1 and 2 that is
//! closed, so that nothing else the process opens lands there; a closed standard output then
//! takes every write and loses it, and a command would end with status 0 having written nothing.
//! By `main` that `/dev/null` cannot be told from one the user redirected to (`> /dev/null`,
//! or Python's `subprocess.DEVNULL`, opened read-write as the runtime's is). So descriptor 1 is
//! looked at before the runtime starts: a function in `.init_array`, which the dynamic loader
//! runs before `main` (Linux and Android). Elsewhere nothing is detected: a closed standard output
//! is then a discarded one.

use std::sync::atomic::{AtomicBool, Ordering};

/// Set before `main` where descriptor 1 was not open.
static CLOSED: AtomicBool = AtomicBool::new(false);

/// Whether standard output was closed when the process started.
pub fn closed() -> bool {
    CLOSED.load(Ordering::Relaxed)
}

#[cfg(any(target_os = "linux", target_os = "android"))]
#[allow(unsafe_code)]
mod before_main {
    /// Run by the loader with the program's other constructors, before Rust's runtime reopens
    /// closed standard descriptors.
    #[used]
    #[unsafe(link_section = ".init_array")]
    static LOOK: extern "C" fn() = look;

    extern "C" fn look() {
        // SAFETY: `fcntl(F_GETFD)` reads a descriptor's flags: it takes no pointer and changes
        // nothing; on a descriptor that is not open it fails with EBADF.
        let closed = unsafe { libc::fcntl(1, libc::F_GETFD) } == -1;
        super::CLOSED.store(closed, super::Ordering::Relaxed);
    }
}
