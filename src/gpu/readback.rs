//! Blocking conveniences for tools and tests: waiting for the device, and copying buffers back to
//! host memory through staging buffers made on demand and dropped after.

use super::GpuError;
use super::scope::{Deferred, scoped};

/// The largest staging buffer a read-back makes at once: reads of more are done in pieces of
/// this size through one reused buffer, so host memory holds the output once, not twice.
pub(crate) const STAGING_CHUNK: u64 = 64 << 20;

/// Blocks until the device has finished all submitted work.
pub(crate) fn wait(device: &wgpu::Device) -> Result<(), GpuError> {
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map(|_| ())
        .map_err(|e| GpuError::Poll(e.to_string()))
}

/// Maps a `MAP_READ` buffer (after its copy was submitted), hands `range`'s bytes to `f`, and
/// unmaps it. Blocks until all submitted work is done.
pub(crate) fn read_mapped<T>(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    range: std::ops::Range<u64>,
    f: impl FnOnce(&[u8]) -> T,
) -> Result<T, GpuError> {
    read_mapped_when(
        device,
        buffer,
        range,
        wgpu::PollType::wait_indefinitely(),
        f,
    )
}

/// [`read_mapped`], waiting only for `submission` (the one that wrote `buffer`), so that work
/// submitted after it goes on meanwhile.
pub(crate) fn read_mapped_after<T>(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    range: std::ops::Range<u64>,
    submission: wgpu::SubmissionIndex,
    f: impl FnOnce(&[u8]) -> T,
) -> Result<T, GpuError> {
    let wait = wgpu::PollType::Wait {
        submission_index: Some(submission),
        timeout: None,
    };
    read_mapped_when(device, buffer, range, wait, f)
}

fn read_mapped_when<T>(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    range: std::ops::Range<u64>,
    wait: wgpu::PollType,
    f: impl FnOnce(&[u8]) -> T,
) -> Result<T, GpuError> {
    let slice = buffer.slice(range);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wait)
        .map_err(|e| GpuError::Poll(e.to_string()))?;
    rx.recv()
        .map_err(|e| GpuError::Map(e.to_string()))?
        .map_err(|e| GpuError::Map(e.to_string()))?;
    let view = slice
        .get_mapped_range()
        .map_err(|e| GpuError::Map(e.to_string()))?;
    let out = f(&view);
    drop(view);
    buffer.unmap();
    Ok(out)
}

/// Copies `bytes` bytes of `source` from `offset` back to the host, handing them to `f` in order,
/// in pieces of at most [`STAGING_CHUNK`] bytes, each a whole number of `record`-byte records
/// (`record` a multiple of 4). A `MAP_READ` source is mapped in place instead. Blocks.
pub(crate) fn read_chunks(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    source: &wgpu::Buffer,
    offset: u64,
    bytes: u64,
    record: u64,
    mut f: impl FnMut(&[u8]),
) -> Result<(), GpuError> {
    if bytes == 0 {
        return Ok(());
    }
    let record = record.max(4);
    let whole = (STAGING_CHUNK / record).max(1) * record;
    if source.usage().contains(wgpu::BufferUsages::MAP_READ) && offset % wgpu::MAP_ALIGNMENT == 0 {
        // A mappable output (host memory: lavapipe, integrated GPUs) is read in place, a piece
        // at a time, with no staging copy.
        let mut done = 0;
        while done < bytes {
            let n = (bytes - done).min(whole);
            let mapped = n.next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT);
            let at = offset + done;
            read_mapped(device, source, at..at + mapped, |b| f(&b[..n as usize]))?;
            done += n;
        }
        return Ok(());
    }
    let chunk = bytes
        .min(whole)
        .next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT);
    let errors = Deferred::default();
    let staging = scoped(device, &errors, || {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("matspline read-back"),
            size: chunk,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    })?;
    let mut done = 0;
    while done < bytes {
        let n = (bytes - done).min(chunk);
        let copied = n.next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT);
        scoped(device, &errors, || {
            let mut encoder = device.create_command_encoder(&Default::default());
            encoder.copy_buffer_to_buffer(source, offset + done, &staging, 0, copied);
            queue.submit([encoder.finish()]);
        })?;
        read_mapped(device, &staging, 0..copied, |b| f(&b[..n as usize]))?;
        done += n;
    }
    Ok(())
}

/// `count` `u32`s from the start of `buffer` (a `COPY_SRC` buffer). Blocks.
pub(crate) fn read_u32s(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    buffer: &wgpu::Buffer,
    count: u64,
) -> Result<Vec<u32>, GpuError> {
    let mut out = Vec::with_capacity(count as usize);
    read_chunks(device, queue, buffer, 0, count * 4, 4, |b| {
        out.extend(
            b.chunks_exact(4)
                .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])),
        );
    })?;
    Ok(out)
}
