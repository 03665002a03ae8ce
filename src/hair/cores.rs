//! Work shared out over every core: each item made on its own, the results in order.

/// `f(0), …, f(n − 1)` in order, made in contiguous runs on every core (one thread for a small
/// `n`, where starting threads would cost more than it saves).
pub(super) fn on_every_core<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    const PER_THREAD_AT_LEAST: usize = 2048;
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get().min(16));
    let threads = cores.min(n / PER_THREAD_AT_LEAST).max(1);
    if threads == 1 {
        return (0..n).map(f).collect();
    }
    let run = n.div_ceil(threads);
    let f = &f;
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                scope.spawn(move || (t * run..n.min((t + 1) * run)).map(f).collect::<Vec<T>>())
            })
            .collect();
        let mut all = Vec::with_capacity(n);
        for h in handles {
            all.extend(h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)));
        }
        all
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The runs made on each core come back whole and in order, the threshold's either side.
    #[test]
    fn work_done_on_every_core_comes_back_in_order() {
        for n in [0, 1, 4095, 4096, 10_001] {
            let expected: Vec<usize> = (0..n).map(|i| i * 3).collect();
            assert_eq!(on_every_core(n, |i| i * 3), expected, "{n}");
        }
    }
}
