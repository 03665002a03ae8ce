//! The adaptive path's write and finish passes for one capacity: the write windows, their bind groups, and growing the buffers.
//!
//! A run's offsets are known only on the GPU, so the output is cut into windows of what one
//! storage binding holds, each written by the segments that start in it (`plan_adaptive_windows`
//! finds them); the bind groups here are made once per capacity and again when it grows.

use super::adaptive_state::{AdaptiveCurves, Bound, vertex_buffer};
use super::bindings::tessellate as t;
use super::dispatch::{Params, entry, init, storage};
use super::records::{AdaptiveParams, PLAN_WORKGROUP, WORKGROUP, WindowPlanParams};
use super::scope::scoped;
use super::{GpuError, Tessellator};
use crate::spline::Vertex;
use crate::spline::flatten::MAX_SAMPLES;
use std::sync::Arc;
use std::sync::atomic::Ordering;

/// The most vertices one segment writes: its samples and a curve's final vertex.
const MAX_SPAN: u64 = MAX_SAMPLES as u64 + 1;

/// The write windows over `capacity` vertices for windows of at most `window` vertices aligned to
/// `align`: `(start, length)` of each, and the stride between their starts. A segment is written by
/// the window it starts in, which must then hold the longest segment past the stride.
fn write_windows(
    capacity: u64,
    window: u64,
    align: u64,
) -> Result<(Vec<(u64, u64)>, u64), GpuError> {
    let capacity = capacity.max(1);
    if capacity <= window {
        return Ok((vec![(0, capacity)], u32::MAX as u64));
    }
    let needed = MAX_SPAN + 2 * align;
    if window < needed {
        return Err(GpuError::BindingTooSmall {
            bytes: window * Vertex::SIZE as u64,
            needed: needed * Vertex::SIZE as u64,
        });
    }
    let stride = (window - MAX_SPAN) / align * align;
    let windows = (0..capacity.div_ceil(stride))
        .map(|k| (k * stride, window.min(capacity - k * stride)))
        .collect();
    Ok((windows, stride))
}

impl Tessellator {
    /// Strip indices must fit in one storage binding.
    pub(crate) fn check_strip_indices(&self, capacity: u64, curves: u64) -> Result<(), GpuError> {
        let bytes = (capacity + curves) * 4;
        let max = self.binding();
        if bytes > max || capacity + curves >= u32::MAX as u64 {
            return Err(GpuError::InputTooLarge {
                what: "strip indices",
                bytes,
                max,
            });
        }
        Ok(())
    }

    /// Makes the write and finish passes' bind groups for the batch's current buffers.
    pub(crate) fn bind(
        &self,
        device: &wgpu::Device,
        batch: &mut AdaptiveCurves,
    ) -> Result<(), GpuError> {
        batch.bound = None;
        let n = batch.segments;
        let (window, align) = self.window();
        let (windows, stride) = write_windows(batch.capacity, window, align)?;
        let limits = self.limits();
        let mut params = Params::new(limits, windows.len() + 1);
        // A window's slot says where it starts; its segments are planned on the GPU.
        for (k, &(start, _)) in windows.iter().enumerate() {
            params.put(k, 0, 0, start, WORKGROUP);
        }
        let curves = batch.records.len() as u64;
        let finish_shape = params.put(windows.len(), 0, curves, 0, WORKGROUP);
        let plan_shape = [(windows.len() as u32).div_ceil(PLAN_WORKGROUP), 1, 1];
        let p = &batch.pipelines;
        let bound = scoped(device, &batch.errors, || {
            let buffer = params.buffer(device, "matspline write params");
            let plan_params = init(
                device,
                "matspline window plan params",
                bytemuck::bytes_of(&WindowPlanParams {
                    segments: n as u32,
                    windows: windows.len() as u32,
                    stride: stride.min(u32::MAX as u64) as u32,
                    per_row: limits.max_compute_workgroups_per_dimension.max(1),
                }),
                wgpu::BufferUsages::UNIFORM,
            );
            let window_records = storage(
                device,
                "matspline write windows",
                windows.len() as u64 * size_of::<super::records::DispatchParams>() as u64,
                wgpu::BufferUsages::empty(),
            );
            let window_groups = storage(
                device,
                "matspline write window grids",
                windows.len() as u64 * 12,
                wgpu::BufferUsages::INDIRECT,
            );
            let plan = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("matspline plan adaptive windows"),
                layout: &p.plan.get_bind_group_layout(0),
                entries: &[
                    entry(t::SPANS, batch.scan.values().as_entire_binding()),
                    entry(t::WINDOWS, window_records.as_entire_binding()),
                    entry(t::WINDOW_GROUPS, window_groups.as_entire_binding()),
                    entry(t::PLAN, plan_params.as_entire_binding()),
                ],
            });
            let (writes, mut kept) = write_groups(
                device,
                batch,
                &windows,
                stride,
                (&params, &buffer),
                &window_records,
            );
            let inputs = &batch.targets[0].inputs;
            let finish_adaptive = adaptive_params(device, batch.capacity, stride, 0);
            let finish = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("matspline finish adaptive"),
                layout: &p.finish.get_bind_group_layout(0),
                entries: &[
                    entry(t::CURVES, inputs.curves.as_entire_binding()),
                    entry(t::PARAMS, params.slot(&buffer, windows.len())),
                    entry(t::SPANS, batch.scan.values().as_entire_binding()),
                    entry(t::ADAPTIVE, finish_adaptive.as_entire_binding()),
                    entry(t::CURVE_DRAWS, batch.curve_draws.as_entire_binding()),
                    entry(t::BATCH_DRAW, batch.batch_draw.as_entire_binding()),
                    entry(t::BATCH_STRIPS, batch.batch_strips.as_entire_binding()),
                    entry(t::STATUS, batch.status.as_entire_binding()),
                ],
            });
            kept.extend([buffer, finish_adaptive, plan_params, window_records]);
            Bound {
                plan: (plan, plan_shape),
                writes,
                window_groups,
                finish: (finish, finish_shape),
                _params: kept,
            }
        })?;
        batch.bound = Some(bound);
        Ok(())
    }

    /// Makes `batch`'s output buffers hold `capacity` vertices (new buffers, zeroed: record a
    /// run before drawing them), and its strip indices as many. For an app whose
    /// [`AdaptiveStatus`] reported an overflow: `needed` and some room to spare.
    pub(crate) fn grow_adaptive(
        &self,
        device: &wgpu::Device,
        batch: &mut AdaptiveCurves,
        capacity: u64,
    ) -> Result<(), GpuError> {
        batch.errors.check()?;
        let capacity = capacity.max(1);
        if capacity == batch.capacity {
            return Ok(());
        }
        let max = self.limits().max_buffer_size;
        if capacity > (max / Vertex::SIZE as u64).min(u32::MAX as u64) {
            return Err(GpuError::TooLarge {
                bytes: capacity.saturating_mul(Vertex::SIZE as u64),
                max,
            });
        }
        let curves = batch.records.len() as u64;
        if batch.strip_indices.is_some() {
            self.check_strip_indices(capacity, curves)?;
        }
        // Refused before anything changes: the batch stays as it was.
        let (window, align) = self.window();
        write_windows(capacity, window, align)?;
        // Until the new buffers are bound and written there is nothing to draw.
        batch.bound = None;
        batch.seen = Arc::default();
        batch.ran.store(false, Ordering::Relaxed);
        let (targets, indices) = scoped(device, &batch.errors, || {
            let targets: Vec<wgpu::Buffer> = batch
                .targets
                .iter()
                .map(|_| vertex_buffer(device, capacity, self.output_usage()))
                .collect();
            let indices = batch.strip_indices.as_ref().map(|_| {
                storage(
                    device,
                    "matspline adaptive strip indices",
                    (capacity + curves) * 4,
                    wgpu::BufferUsages::INDEX | wgpu::BufferUsages::COPY_SRC,
                )
            });
            (targets, indices)
        })?;
        for (t, v) in batch.targets.iter_mut().zip(targets) {
            t.vertices = v;
        }
        batch.strip_indices = indices;
        batch.capacity = capacity;
        self.bind(device, batch)
    }
}

/// The write pass's bind groups: per target (the curves, then each attribute), one per write
/// window, and the buffers they need kept.
fn write_groups(
    device: &wgpu::Device,
    batch: &AdaptiveCurves,
    windows: &[(u64, u64)],
    stride: u64,
    (params, buffer): (&Params, &wgpu::Buffer),
    window_records: &wgpu::Buffer,
) -> (Vec<Vec<wgpu::BindGroup>>, Vec<wgpu::Buffer>) {
    let size = Vertex::SIZE as u64;
    let layout = batch.pipelines.write.get_bind_group_layout(0);
    // Indices go with the curves' own writes; attributes write their vertices only.
    let dummy_indices = storage(
        device,
        "matspline no strip indices",
        16,
        wgpu::BufferUsages::empty(),
    );
    let mut kept = vec![];
    let writes = batch
        .targets
        .iter()
        .enumerate()
        .map(|(n, target)| {
            let flags = u32::from(n == 0 && batch.strip_indices.is_some());
            let adaptive = adaptive_params(device, batch.capacity, stride, flags);
            let indices = match (&batch.strip_indices, n) {
                (Some(b), 0) => b,
                _ => &dummy_indices,
            };
            let inputs = &target.inputs;
            let groups = windows
                .iter()
                .enumerate()
                .map(|(k, &(start, len))| {
                    device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("matspline write adaptive"),
                        layout: &layout,
                        entries: &[
                            entry(t::CURVES, inputs.curves.as_entire_binding()),
                            entry(t::BASES, inputs.bases.as_entire_binding()),
                            entry(t::PARAMS, params.slot(buffer, k)),
                            entry(
                                t::OUT,
                                wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                    buffer: &target.vertices,
                                    offset: start * size,
                                    size: wgpu::BufferSize::new(len.max(1) * size),
                                }),
                            ),
                            // The curves' own points, or the attribute's.
                            entry(t::POINTS, inputs.points().as_entire_binding()),
                            // The offsets and the windows are always the curves'.
                            entry(t::SPANS, batch.scan.values().as_entire_binding()),
                            entry(t::ADAPTIVE, adaptive.as_entire_binding()),
                            entry(t::BLOCKS, inputs.blocks.as_entire_binding()),
                            entry(t::STRIP_INDICES, indices.as_entire_binding()),
                            entry(t::WINDOWS, window_records.as_entire_binding()),
                        ],
                    })
                })
                .collect();
            kept.push(adaptive);
            groups
        })
        .collect();
    kept.push(dummy_indices);
    (writes, kept)
}

/// A uniform buffer of adaptive parameters.
pub(crate) fn adaptive_params(
    device: &wgpu::Device,
    capacity: u64,
    stride: u64,
    flags: u32,
) -> wgpu::Buffer {
    init(
        device,
        "matspline adaptive params",
        bytemuck::bytes_of(&AdaptiveParams {
            max_samples: MAX_SAMPLES,
            capacity: capacity.min(u32::MAX as u64) as u32,
            window_stride: stride.min(u32::MAX as u64) as u32,
            flags,
        }),
        wgpu::BufferUsages::UNIFORM,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_cover_the_capacity_and_hold_any_segment() {
        let (w, s) = write_windows(100, 4096, 8).unwrap();
        assert_eq!((w, s), (vec![(0, 100)], u32::MAX as u64));
        let (window, align) = (4096, 8);
        let (w, stride) = write_windows(20_000, window, align).unwrap();
        assert_eq!(stride % align, 0);
        assert!(stride + MAX_SPAN <= window);
        for (k, &(start, len)) in w.iter().enumerate() {
            assert_eq!(start, k as u64 * stride);
            assert!(len <= window);
            // A segment starting anywhere in the window's stride ends inside the window, or at
            // the buffer's end.
            assert!(start + len >= (start + stride + MAX_SPAN).min(20_000));
        }
        assert!(w.last().unwrap().0 + w.last().unwrap().1 == 20_000);
        assert!(matches!(
            write_windows(20_000, 1000, 8),
            Err(GpuError::BindingTooSmall { .. })
        ));
    }
}
