//! A batch's inputs on the GPU (knots, curve and basis records, control points) and the knot writes that move them, for every sampling.

use super::batch::Batch;
use super::bindings::tessellate as t;
use super::dispatch::{Params, entry, init, storage};
use super::knots::{Knot, checked};
use super::records::EXTEND_WORKGROUP;
use super::scope::scoped;
use super::{GpuError, Tessellator};
use glam::Vec4;
use std::ops::Range;

/// A batch's inputs on the GPU: knots, curve and basis records, and (unless every curve is open,
/// when they are the knots) the control points that the extend pass writes.
#[derive(Debug)]
pub(crate) struct Inputs {
    pub(crate) knots: wgpu::Buffer,
    pub(crate) curves: wgpu::Buffer,
    /// The curve search table ([`Batch::search_blocks`]).
    pub(crate) blocks: wgpu::Buffer,
    pub(crate) bases: wgpu::Buffer,
    extended: Option<wgpu::Buffer>,
    extend: Option<(wgpu::BindGroup, [u32; 3])>,
    /// Each curve's knots.
    pub(crate) curve_knots: Vec<Range<u32>>,
    knot_count: usize,
    /// The largest coordinate a written knot may have ([`Batch::knot_bound`]).
    pub(crate) knot_bound: f32,
    _extend_params: wgpu::Buffer,
    /// Each knot's conditions (the extend pass's input), where a curve of the batch has them.
    _conditions: Option<wgpu::Buffer>,
}

impl Inputs {
    /// The byte offset of knot `first` after checking that `count` knots from it are in the batch.
    fn knot_offset(&self, first: usize, count: usize) -> Result<u64, GpuError> {
        match first.checked_add(count) {
            Some(end) if end <= self.knot_count => Ok(first as u64 * 16),
            _ => Err(GpuError::KnotRange {
                first,
                end: first.saturating_add(count),
                knots: self.knot_count,
            }),
        }
    }

    /// Replaces `knots.len()` knots from knot `first` before the next tessellation.
    pub(crate) fn write_range<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        first: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        let offset = self.knot_offset(first, knots.len())?;
        let f = checked(knots, first, self.knot_bound)?;
        if !f.is_empty() {
            queue.write_buffer(&self.knots, offset, bytemuck::cast_slice(&f));
        }
        Ok(())
    }

    /// Replaces every knot (same count) before the next tessellation.
    pub(crate) fn write_all<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        knots: &[K],
    ) -> Result<(), GpuError> {
        if knots.len() != self.knot_count {
            return Err(GpuError::KnotCount {
                expected: self.knot_count,
                found: knots.len(),
            });
        }
        self.write_range(queue, 0, knots)
    }

    /// Replaces curve `curve`'s knots (its own count).
    pub(crate) fn write_curve<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        curve: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        let r = self.curve(curve)?;
        if knots.len() != r.len() {
            return Err(GpuError::KnotCount {
                expected: r.len(),
                found: knots.len(),
            });
        }
        self.write_range(queue, r.start as usize, knots)
    }

    fn curve(&self, curve: usize) -> Result<Range<u32>, GpuError> {
        self.curve_knots
            .get(curve)
            .cloned()
            .ok_or(GpuError::NoCurve {
                curve,
                curves: self.curve_knots.len(),
            })
    }

    /// Records a copy of `knots` into knots `first..` through `belt`, in the caller's encoder.
    pub(crate) fn encode_range<K: Knot>(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        belt: &mut wgpu::util::StagingBelt,
        first: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        let offset = self.knot_offset(first, knots.len())?;
        let f = checked(knots, first, self.knot_bound)?;
        if let Some(size) = wgpu::BufferSize::new(f.len() as u64 * 16) {
            belt.write_buffer(encoder, &self.knots, offset, size)
                .copy_from_slice(bytemuck::cast_slice(&f));
        }
        Ok(())
    }

    /// The control points the segment passes read.
    pub(crate) fn points(&self) -> &wgpu::Buffer {
        self.extended.as_ref().unwrap_or(&self.knots)
    }

    /// Records the extend pass, where the batch needs it.
    pub(crate) fn encode_extend(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        pipeline: &wgpu::ComputePipeline,
    ) {
        if let Some((group, [x, y, z])) = &self.extend {
            // Phantom and wrapped-around knots, so that every window is a straight read.
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(*x, *y, *z);
        }
    }
}

impl Tessellator {
    /// Every input of `batch` fits one storage binding ([`Batch::split`] makes batches that do).
    fn check_inputs(&self, batch: &Batch) -> Result<(), GpuError> {
        let binding = self.limits().max_storage_buffer_binding_size;
        for (what, bytes) in [
            ("knots", batch.knots().len() as u64 * 16),
            ("control points", batch.extended_len() * 16),
            (
                "knot conditions",
                std::mem::size_of_val(batch.knot_conditions()) as u64,
            ),
            (
                "curve records",
                std::mem::size_of_val(batch.curves()) as u64,
            ),
        ] {
            if bytes > binding {
                return Err(GpuError::InputTooLarge {
                    what,
                    bytes,
                    max: binding,
                });
            }
        }
        Ok(())
    }

    /// Uploads a batch's inputs and prepares its extend pass: shared by uniform and adaptive
    /// tessellation. Inputs larger than one storage binding are an error ([`Batch::split`]
    /// makes batches that are not).
    pub(crate) fn upload_inputs(
        &self,
        device: &wgpu::Device,
        batch: &Batch,
    ) -> Result<Inputs, GpuError> {
        self.check_inputs(batch)?;
        let mut params = Params::new(self.limits(), 1);
        let shape = params.put(0, 0, batch.point_count(), 0, EXTEND_WORKGROUP);
        scoped(device, self.errors(), || {
            let storage_usage = wgpu::BufferUsages::STORAGE;
            let knots = init(
                device,
                "matspline knots",
                bytemuck::cast_slice(batch.knots()),
                storage_usage | wgpu::BufferUsages::COPY_DST,
            );
            // COPY_DST: an adaptive batch rewrites its records' tolerances.
            let curves = init(
                device,
                "matspline curves",
                bytemuck::cast_slice(batch.curves()),
                storage_usage | wgpu::BufferUsages::COPY_DST,
            );
            let bases = init(
                device,
                "matspline bases",
                bytemuck::cast_slice(batch.bases()),
                storage_usage,
            );
            let blocks = init(
                device,
                "matspline curve search",
                bytemuck::cast_slice(&batch.search_blocks()),
                storage_usage,
            );
            // Each knot's conditions, where a curve has them (else the tessellator's zero record).
            let conditions = (!batch.knot_conditions().is_empty()).then(|| {
                init(
                    device,
                    "matspline knot conditions",
                    bytemuck::cast_slice(batch.knot_conditions()),
                    storage_usage,
                )
            });
            // A batch of open curves has its control points already: its knots (unless they
            // carry conditions, which the extend pass lays out beside the points).
            let all_open = batch.curves().iter().all(|c| c.ends == 0);
            let plain = all_open && batch.knot_conditions().is_empty();
            let extended = (!plain).then(|| {
                storage(
                    device,
                    "matspline control points",
                    batch.extended_len() * size_of::<Vec4>() as u64,
                    wgpu::BufferUsages::empty(),
                )
            });
            let params_buf = params.buffer(device, "matspline extend params");
            let extend = extended
                .as_ref()
                .filter(|_| batch.point_count() > 0)
                .map(|points| {
                    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("matspline extend"),
                        layout: &self.extend_pipeline().get_bind_group_layout(0),
                        entries: &[
                            entry(t::KNOTS, knots.as_entire_binding()),
                            entry(t::CURVES, curves.as_entire_binding()),
                            entry(t::BASES, bases.as_entire_binding()),
                            entry(t::PARAMS, params.slot(&params_buf, 0)),
                            entry(t::POINTS_OUT, points.as_entire_binding()),
                            entry(t::BLOCKS, blocks.as_entire_binding()),
                            entry(
                                t::KNOT_CONDITIONS,
                                conditions
                                    .as_ref()
                                    .unwrap_or(self.no_conditions())
                                    .as_entire_binding(),
                            ),
                        ],
                    });
                    (group, shape)
                });
            Inputs {
                knots,
                curves,
                blocks,
                bases,
                extended,
                extend,
                curve_knots: (0..batch.curve_count())
                    .filter_map(|c| batch.curve_knots(c))
                    .collect(),
                knot_count: batch.knots().len(),
                knot_bound: batch.knot_bound(),
                _extend_params: params_buf,
                _conditions: conditions,
            }
        })
    }
}
