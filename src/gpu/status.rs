//! Reading [`AdaptiveStatus`]es back without blocking: a ring of small mappable buffers, as deep as the app's frames in flight.

use super::output::AdaptiveStatus;
use super::scope::{Deferred, scoped};
use super::{GpuCurves, GpuError};
use std::sync::atomic::{AtomicU8, AtomicU64, Ordering};
use std::sync::{Arc, Weak};

/// Reads [`AdaptiveStatus`]es back without blocking, for a frame loop: a few small mappable
/// buffers used in turn.
///
/// Each frame: [`StatusReadback::encode`] after the run (in the same encoder), submit,
/// [`StatusReadback::map`]; then, whenever the app polls its device (`PollType::Poll` does not
/// block), [`StatusReadback::latest`] gives the newest status that has arrived, and the curves it
/// was copied from take its count ([`GpuCurves::vertex_count`]: recorded runs report through
/// the status). A frame whose buffers are all still in flight records no copy; later frames
/// catch up.
#[derive(Debug)]
pub struct StatusReadback {
    slots: Vec<Slot>,
    /// The newest generation handed out, so that an older status is never returned after a newer.
    newest: Option<u32>,
}

#[derive(Debug)]
struct Slot {
    buffer: wgpu::Buffer,
    /// [`FREE`], [`COPIED`], [`MAPPING`], [`READY`] or [`FAILED`].
    state: Arc<AtomicU8>,
    /// The order in which slots were copied, to hand out the newest.
    sequence: u64,
    /// The vertex count of the curves whose status was copied: weak, so that a read-back never
    /// keeps curves alive, and curves that grew since (a new count) are not told an old one.
    seen: Option<Weak<AtomicU64>>,
}

const FREE: u8 = 0;
const COPIED: u8 = 1;
const MAPPING: u8 = 2;
const READY: u8 = 3;
const FAILED: u8 = 4;

impl StatusReadback {
    /// Three slots: enough for a status a frame with two frames in flight.
    pub fn new(device: &wgpu::Device) -> Result<StatusReadback, GpuError> {
        Self::with_depth(device, 3)
    }

    /// `depth` slots (at least one): one more than the frames an app keeps in flight, so that
    /// every frame finds a free one.
    pub fn with_depth(device: &wgpu::Device, depth: usize) -> Result<StatusReadback, GpuError> {
        let slots = scoped(device, &Deferred::default(), || {
            (0..depth.max(1))
                .map(|_| Slot {
                    buffer: device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("matspline status read-back"),
                        size: AdaptiveStatus::SIZE,
                        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                        mapped_at_creation: false,
                    }),
                    state: Arc::new(AtomicU8::new(FREE)),
                    sequence: 0,
                    seen: None,
                })
                .collect()
        })?;
        Ok(StatusReadback {
            slots,
            newest: None,
        })
    }

    /// How many slots it has.
    pub fn depth(&self) -> usize {
        self.slots.len()
    }

    /// Records a copy of `curves`' status into a free slot; `false` where every slot is still in
    /// flight (nothing is recorded).
    pub fn encode(&mut self, encoder: &mut wgpu::CommandEncoder, curves: &GpuCurves) -> bool {
        let next = self.slots.iter().map(|s| s.sequence).max().unwrap_or(0) + 1;
        let Some(slot) = self
            .slots
            .iter_mut()
            .find(|s| s.state.load(Ordering::Acquire) == FREE)
        else {
            return false;
        };
        encoder.copy_buffer_to_buffer(curves.status(), 0, &slot.buffer, 0, AdaptiveStatus::SIZE);
        slot.state.store(COPIED, Ordering::Release);
        slot.sequence = next;
        slot.seen = curves.seen().map(Arc::downgrade);
        true
    }

    /// Starts mapping the slots copied into since the last call; call it after submitting the
    /// encoder [`StatusReadback::encode`] recorded into.
    pub fn map(&mut self) {
        for slot in &self.slots {
            if slot.state.load(Ordering::Acquire) != COPIED {
                continue;
            }
            slot.state.store(MAPPING, Ordering::Release);
            let state = slot.state.clone();
            slot.buffer
                .slice(..)
                .map_async(wgpu::MapMode::Read, move |r| {
                    state.store(if r.is_ok() { READY } else { FAILED }, Ordering::Release);
                });
        }
    }

    /// The newest status that has arrived since the last call, if any (never older than one
    /// returned before). Does not block; the device must be polled for mappings to complete.
    /// The curves it came from take its drawn vertices as their [`GpuCurves::vertex_count`].
    pub fn latest(&mut self) -> Option<AdaptiveStatus> {
        let mut best: Option<(u64, AdaptiveStatus, Option<Weak<AtomicU64>>)> = None;
        for slot in &mut self.slots {
            match slot.state.load(Ordering::Acquire) {
                READY => {
                    let status = slot
                        .buffer
                        .slice(..)
                        .get_mapped_range()
                        .ok()
                        .and_then(|v| AdaptiveStatus::from_bytes(&v));
                    slot.buffer.unmap();
                    slot.state.store(FREE, Ordering::Release);
                    let seen = slot.seen.take();
                    if let Some(s) = status
                        && best.as_ref().is_none_or(|(q, _, _)| slot.sequence > *q)
                    {
                        best = Some((slot.sequence, s, seen));
                    }
                }
                FAILED => slot.state.store(FREE, Ordering::Release),
                _ => {}
            }
        }
        let (_, status, seen) = best?;
        // Generations wrap; an older one than already returned is dropped.
        if let Some(n) = self.newest
            && status.generation.wrapping_sub(n) as i32 <= 0
        {
            return None;
        }
        self.newest = Some(status.generation);
        if let Some(count) = seen.and_then(|w| w.upgrade()) {
            count.store(status.drawn_vertices, Ordering::Relaxed);
        }
        Some(status)
    }
}
