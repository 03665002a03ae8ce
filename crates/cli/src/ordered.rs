//! Blocks of output made on every core and written in order, the writing overlapping the making.
//!
//! Worker `w` of `T` makes blocks `w`, `w + T`, `w + 2T`, … each into a buffer of its own, and
//! hands it to the writer (the calling thread), which takes the blocks in order and hands each
//! buffer back to be reused. Each worker has two buffers, so it makes its next block while the
//! writer writes its last: the output is the same bytes as making the blocks one after another.

use std::io;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};

/// The workers to use: one per core, at most 16.
pub fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get().min(16))
}

/// Makes blocks `0..blocks` with `make(block, buffer)` (the buffer empty, its capacity kept from
/// earlier blocks) on `threads` workers and hands each, in order, to `write`. Stops at the first
/// error of `write` (the workers stop at their next block) and returns it. With one thread or
/// one block, everything happens on the calling thread.
pub fn write_blocks<B, M, W>(blocks: usize, threads: usize, make: M, mut write: W) -> io::Result<()>
where
    B: Clear + Default + Send,
    M: Fn(usize, &mut B) + Sync,
    W: FnMut(&B) -> io::Result<()>,
{
    if threads <= 1 || blocks <= 1 {
        let mut buffer = B::default();
        for b in 0..blocks {
            buffer.clear_kept();
            make(b, &mut buffer);
            write(&buffer)?;
        }
        return Ok(());
    }
    let threads = threads.min(blocks);
    std::thread::scope(|scope| {
        // Per worker: filled buffers to the writer, empty ones back.
        let mut filled: Vec<Receiver<B>> = Vec::with_capacity(threads);
        let mut empty: Vec<SyncSender<B>> = Vec::with_capacity(threads);
        for w in 0..threads {
            let (to_writer, from_worker) = sync_channel::<B>(2);
            let (to_worker, returned) = sync_channel::<B>(2);
            for _ in 0..2 {
                // Cannot fail: the channel holds two and its receiver is alive.
                let _ = to_worker.send(B::default());
            }
            let make = &make;
            scope.spawn(move || worker(w, threads, blocks, make, &returned, &to_writer));
            filled.push(from_worker);
            empty.push(to_worker);
        }
        for b in 0..blocks {
            let w = b % threads;
            let Ok(buffer) = filled[w].recv() else {
                // A worker ended early: it panicked (the scope re-raises it).
                break;
            };
            write(&buffer)?;
            // A worker with no blocks left has ended: its buffer is not wanted.
            let _ = empty[w].send(buffer);
        }
        Ok(())
        // Dropping the channels here ends any worker still waiting, on an error.
    })
}

/// One worker's blocks, each into a buffer the writer handed back.
fn worker<B: Clear, M: Fn(usize, &mut B)>(
    w: usize,
    threads: usize,
    blocks: usize,
    make: &M,
    returned: &Receiver<B>,
    to_writer: &SyncSender<B>,
) {
    for b in (w..blocks).step_by(threads) {
        let Ok(mut buffer) = returned.recv() else {
            return;
        };
        buffer.clear_kept();
        make(b, &mut buffer);
        if to_writer.send(buffer).is_err() {
            return;
        }
    }
}

/// A buffer emptied for its next block, its capacity kept.
pub trait Clear {
    /// Empties it.
    fn clear_kept(&mut self);
}

impl Clear for String {
    fn clear_kept(&mut self) {
        self.clear();
    }
}

impl<T> Clear for Vec<T> {
    fn clear_kept(&mut self) {
        self.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_are_written_in_order_on_any_number_of_threads() {
        for threads in [1, 2, 3, 7] {
            for blocks in [0, 1, 2, 5, 64] {
                let mut got = Vec::new();
                write_blocks(
                    blocks,
                    threads,
                    |b, buf: &mut Vec<usize>| buf.extend([b; 3]),
                    |buf| {
                        got.extend_from_slice(buf);
                        Ok(())
                    },
                )
                .unwrap();
                let want: Vec<usize> = (0..blocks).flat_map(|b| [b; 3]).collect();
                assert_eq!(got, want, "{threads} threads, {blocks} blocks");
            }
        }
    }

    #[test]
    fn a_write_error_stops_the_workers_and_is_returned() {
        let made = std::sync::atomic::AtomicUsize::new(0);
        let mut written = 0;
        let err = write_blocks(
            10_000,
            2,
            |b, buf: &mut Vec<usize>| {
                made.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                buf.push(b);
            },
            |_| {
                written += 1;
                if written == 3 {
                    Err(io::Error::other("disk full"))
                } else {
                    Ok(())
                }
            },
        )
        .unwrap_err();
        assert_eq!(err.to_string(), "disk full");
        assert_eq!(written, 3);
        // Each worker makes at most its two buffers' worth past what was written.
        assert!(made.into_inner() < 12);
    }
}
