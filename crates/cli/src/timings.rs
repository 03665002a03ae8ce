//! `MATSPLINE_TIMINGS=1`: each phase of a run and the seconds since the last, on standard error.
//!
//! What the benchmark's whole-command rows (`cli-*`) cannot say is where a run's time goes; this
//! says it without a profiler: `matspline: 0.412 s (0.108 s) read the knots`, the first number
//! since the process started, the second since the phase before.

use std::io::Write;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// When the process started its `main`, and whether timings are wanted.
static START: OnceLock<Option<Instant>> = OnceLock::new();

/// Nanoseconds from the start to the last phase ended.
static LAST: AtomicU64 = AtomicU64::new(0);

/// Starts the clock, where `MATSPLINE_TIMINGS` is set to anything but `0`.
pub fn start() {
    START.get_or_init(|| {
        std::env::var_os("MATSPLINE_TIMINGS")
            .filter(|v| !v.is_empty() && v != "0")
            .map(|_| Instant::now())
    });
}

/// Ends the phase `what`: its times on standard error, where timings are wanted.
pub fn phase(what: &str) {
    let Some(Some(start)) = START.get() else {
        return;
    };
    let now = start.elapsed().as_nanos() as u64;
    let last = LAST.swap(now, Ordering::Relaxed);
    let s = |ns: u64| ns as f64 / 1e9;
    // A closed standard error is no reason to fail a run.
    let _ = writeln!(
        std::io::stderr(),
        "matspline: {:.3} s ({:.3} s) {what}",
        s(now),
        s(now.saturating_sub(last))
    );
}
