//! Adaptive tessellation on the GPU: a sample count per segment, a parallel prefix sum, the vertices in curve and segment order, and the draws, all recorded with no CPU wait.
//!
//! Five steps on the device, in one compute pass ([`Tessellator::encode_adaptive`]):
//!
//! 1. `extend` (as for uniform tessellation) writes every curve's control points;
//! 2. `count` (`shaders/tessellate.wgsl`) gives every segment its count from
//!    [`crate::spline::flatten`]'s bound, computed in `f32` exactly as the CPU does, and its
//!    vertex span (the count, plus one for a curve's last segment, whose `t = 1` ends the curve);
//! 3. `shaders/scan.wgsl` turns the spans into each segment's first output vertex: an exclusive
//!    prefix sum, block by block and then over the block sums, for any length;
//! 4. `plan_adaptive_windows` finds, by binary search over the offsets, the segments that start
//!    in each write window of the output (a window is what one storage binding holds), and
//!    `write_adaptive` writes each segment's vertices at its offset (and the strip indices), one
//!    indirect dispatch per window over just its segments (a dispatch over the whole batch for
//!    every window made the writes of a million segments in three windows 1.9× slower);
//! 5. `finish_adaptive` writes every curve's indirect draw, the whole batch's draws and an
//!    [`AdaptiveStatus`].
//!
//! The output buffers have a capacity fixed when they are made. A curve whose vertices would end
//! past it is neither written nor drawn, and the status says so (`overflow`) with the vertices the
//! batch needs: an app reads the status when it arrives (a few frames later, [`StatusReadback`])
//! and grows the buffers ([`Tessellator::grow_adaptive`]). Nothing is dropped silently.
//! [`Tessellator::run_adaptive`] is the blocking convenience: it records, waits for the status,
//! and grows and writes again where the output did not fit.
//!
//! So the output is in order and identical from run to run, which golden images and the
//! comparison with the CPU need.

use super::adaptive_bind::adaptive_params;
use super::adaptive_state::{AdaptiveCurves, Target, vertex_buffer};
use super::bindings::tessellate as t;
use super::dispatch::{Params, entry, storage};
use super::inputs::Inputs;
use super::output::{AdaptiveStatus, Draws, Tessellated};
use super::readback::{read_chunks, read_mapped, read_u32s};
use super::records::WORKGROUP;
use super::scan::Scan;
use super::scope::scoped;
use super::{Batch, BatchError, GpuError, Tessellator};
use crate::spline::Curve;
use crate::spline::Vertex;
use crate::spline::flatten::Tolerance;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// The vertices adaptive tessellation of `curves` within `tolerances` (one per curve, each
/// [`Tolerance::is_valid`]) makes, counted on the CPU exactly as the GPU counts them
/// ([`crate::spline::flatten::counts`]): the capacity that fits a batch whose knots do not move.
/// Errors name the curve.
pub fn adaptive_vertex_count(curves: &[Curve], tolerances: &[Tolerance]) -> Result<u64, GpuError> {
    Ok(adaptive_vertex_counts(curves, tolerances)?.iter().sum())
}

/// [`adaptive_vertex_count`] curve by curve.
pub fn adaptive_vertex_counts(
    curves: &[Curve],
    tolerances: &[Tolerance],
) -> Result<Vec<u64>, GpuError> {
    if tolerances.len() != curves.len() {
        return Err(GpuError::PerCurve {
            what: "tolerances",
            expected: curves.len(),
            found: tolerances.len(),
        });
    }
    let mut out = Vec::with_capacity(curves.len());
    for (index, (c, t)) in curves.iter().zip(tolerances).enumerate() {
        if !t.is_valid() {
            return Err(BatchError::Tolerance(t.world()).into());
        }
        let counts = crate::spline::flatten::counts(c, *t)
            .map_err(|source| BatchError::Curve { index, source })?;
        out.push(counts.iter().map(|&n| n as u64).sum::<u64>() + 1);
    }
    Ok(out)
}

impl Tessellator {
    /// Each batch's inputs and an output of `capacity` vertices: the curves' own, then each
    /// attribute's. The counts and the scan's first level, one `u32` a segment, must each fit
    /// one binding.
    fn targets(
        &self,
        device: &wgpu::Device,
        batches: &[Batch],
        capacity: u64,
    ) -> Result<Vec<Target>, GpuError> {
        let n = batches.first().map_or(0, Batch::segment_count);
        let binding = self.limits().max_storage_buffer_binding_size;
        let bytes = n.saturating_add(1).saturating_mul(4);
        if bytes > binding {
            return Err(GpuError::InputTooLarge {
                what: "segment counts",
                bytes,
                max: binding,
            });
        }
        batches
            .iter()
            .map(|b| {
                Ok(Target {
                    inputs: self.upload_inputs(device, b)?,
                    vertices: scoped(device, self.errors(), || {
                        vertex_buffer(device, capacity, self.output_usage())
                    })?,
                })
            })
            .collect()
    }

    /// Checks adaptive uploads' arguments: a valid tolerance for each of `curves` curves, and a
    /// capacity (`None`: one vertex, for the first blocking run to grow) that one buffer holds.
    fn check_adaptive(
        &self,
        curves: usize,
        tolerances: &[Tolerance],
        capacity: Option<u64>,
    ) -> Result<u64, GpuError> {
        if tolerances.len() != curves {
            return Err(GpuError::PerCurve {
                what: "tolerances",
                expected: curves,
                found: tolerances.len(),
            });
        }
        if let Some(t) = tolerances.iter().find(|t| !t.is_valid()) {
            return Err(BatchError::Tolerance(t.world()).into());
        }
        let capacity = capacity.unwrap_or(1).max(1);
        let max_vertices = self.limits().max_buffer_size / Vertex::SIZE as u64;
        if capacity > max_vertices.min(u32::MAX as u64) {
            return Err(GpuError::TooLarge {
                bytes: capacity.saturating_mul(Vertex::SIZE as u64),
                max: self.limits().max_buffer_size,
            });
        }
        Ok(capacity)
    }

    /// Uploads `batch` and its `attributes` (batches of the same shape, which `curves.rs`
    /// checks) for adaptive tessellation within `tolerances` (one per curve, checked here), into
    /// buffers of `capacity` vertices (`None`: one, for the first blocking run to grow).
    /// Nothing is dispatched.
    pub(crate) fn upload_adaptive(
        &self,
        device: &wgpu::Device,
        mut batch: Batch,
        attributes: Vec<Batch>,
        tolerances: &[Tolerance],
        capacity: Option<u64>,
        strip_indices: bool,
    ) -> Result<AdaptiveCurves, GpuError> {
        self.errors().check()?;
        let curve_count = batch.curve_count();
        let capacity = self.check_adaptive(curve_count, tolerances, capacity)?;
        // Every target reads its curve records, but only the curves' own are counted.
        batch.set_limits(tolerances.iter().map(|t| t.limit()));
        let mut batches = vec![batch];
        batches.extend(attributes);
        let curve_count = curve_count as u64;
        if strip_indices {
            self.check_strip_indices(capacity, curve_count)?;
        }
        let pipelines = self.adaptive_pipelines(device)?.clone();
        let n = batches[0].segment_count();
        let mut curve_segments: Vec<u32> = batches[0]
            .curves()
            .iter()
            .map(|c| c.first_segment)
            .collect();
        curve_segments.push(n as u32);
        let targets = self.targets(device, &batches, capacity)?;
        let mut params = Params::new(self.limits(), 1);
        let count_shape = params.put(0, 0, n, 0, WORKGROUP);
        let records = batches[0].curves().to_vec();
        let mut batch = scoped(device, self.errors(), || {
            let inputs = &targets[0].inputs;
            let counts = storage(
                device,
                "matspline counts",
                n * 4,
                wgpu::BufferUsages::COPY_SRC,
            );
            let scan = Scan::new(device, &pipelines, n + 1);
            let count_params = params.buffer(device, "matspline count params");
            // The counts read only the tolerance limit from the adaptive parameters.
            let count_adaptive = adaptive_params(device, capacity, u32::MAX as u64, 0);
            let count_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("matspline count"),
                layout: &pipelines.count.get_bind_group_layout(0),
                entries: &[
                    entry(t::CURVES, inputs.curves.as_entire_binding()),
                    entry(t::BASES, inputs.bases.as_entire_binding()),
                    entry(t::PARAMS, params.slot(&count_params, 0)),
                    entry(t::POINTS, inputs.points().as_entire_binding()),
                    entry(t::SEG_COUNTS, counts.as_entire_binding()),
                    entry(t::SPANS, scan.values().as_entire_binding()),
                    entry(t::ADAPTIVE, count_adaptive.as_entire_binding()),
                    entry(t::BLOCKS, inputs.blocks.as_entire_binding()),
                ],
            });
            let indirect = wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::COPY_SRC;
            let copy = wgpu::BufferUsages::COPY_SRC;
            AdaptiveCurves {
                pipelines: pipelines.clone(),
                errors: self.errors().clone(),
                targets,
                segments: n,
                curve_segments,
                records,
                counts,
                scan,
                count_group,
                count_shape,
                _count_params: count_params,
                curve_draws: storage(device, "matspline curve draws", curve_count * 16, indirect),
                batch_draw: storage(device, "matspline batch draw", 16, indirect),
                batch_strips: storage(device, "matspline batch strips", 20, indirect),
                status: storage(
                    device,
                    "matspline adaptive status",
                    AdaptiveStatus::SIZE,
                    copy,
                ),
                strip_indices: strip_indices.then(|| {
                    storage(
                        device,
                        "matspline adaptive strip indices",
                        (capacity + curve_count) * 4,
                        wgpu::BufferUsages::INDEX | wgpu::BufferUsages::COPY_SRC,
                    )
                }),
                capacity,
                bound: None,
                seen: Arc::default(),
                ran: AtomicBool::new(false),
            }
        })?;
        // Keep the curves' count bindings alive with the batch.
        self.bind(device, &mut batch)?;
        Ok(batch)
    }

    /// Records a whole adaptive run of `batch` into a compute pass the caller has begun:
    /// control points, counts, scan, the writes of the curves and every attribute, the draws and
    /// the status. No CPU wait and no read-back.
    pub(crate) fn encode_adaptive_pass(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        batch: &AdaptiveCurves,
    ) {
        batch.encode_counts(pass);
        batch.encode_writes(pass);
        batch.ran.store(true, Ordering::Relaxed);
    }

    /// Tessellates `batch` now and returns how many vertices it wrote: one recorded run, the
    /// status read back, and where the output did not fit, the buffers grown (a quarter more
    /// than needed, so that a growing groom does not reallocate every frame) and the writes done
    /// again. Blocks: a convenience for tools and tests.
    pub(crate) fn run_adaptive(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        batch: &mut AdaptiveCurves,
    ) -> Result<u64, GpuError> {
        let result = self.run_adaptive_once(device, queue, batch);
        if result.is_err() {
            // A failed run leaves no tessellation: nothing is drawn until a run succeeds.
            batch.seen = Arc::default();
            batch.ran.store(false, Ordering::Relaxed);
        }
        result
    }

    fn run_adaptive_once(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        batch: &mut AdaptiveCurves,
    ) -> Result<u64, GpuError> {
        batch.errors.check()?;
        if batch.bound.is_none() {
            self.bind(device, batch)?;
        }
        let submit = |batch: &mut AdaptiveCurves, counts: bool| {
            // A 32-byte staging buffer for the status, made for the run.
            let staging = scoped(device, &batch.errors, || {
                let staging = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("matspline status read-back"),
                    size: AdaptiveStatus::SIZE,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                let mut encoder = device.create_command_encoder(&Default::default());
                {
                    let mut pass = encoder.begin_compute_pass(&Default::default());
                    if counts {
                        batch.encode_counts(&mut pass);
                    }
                    batch.encode_writes(&mut pass);
                }
                encoder.copy_buffer_to_buffer(&batch.status, 0, &staging, 0, AdaptiveStatus::SIZE);
                queue.submit([encoder.finish()]);
                staging
            })?;
            batch.ran.store(true, Ordering::Relaxed);
            read_mapped(device, &staging, 0..AdaptiveStatus::SIZE, |b| {
                AdaptiveStatus::from_bytes(b).unwrap_or_default()
            })
        };
        let mut status = submit(batch, true)?;
        let max = self.limits().max_buffer_size;
        let needed = status.needed;
        // The scan saturates: u32::MAX means that many vertices or more, more than any buffer holds.
        if needed >= u32::MAX as u64 || needed * Vertex::SIZE as u64 > max {
            return Err(GpuError::TooLarge {
                bytes: needed * Vertex::SIZE as u64,
                max,
            });
        }
        if status.overflowed() {
            let room = (needed + needed / 4)
                .min(max / Vertex::SIZE as u64)
                .min(u32::MAX as u64 - 1);
            self.grow_adaptive(device, batch, room)?;
            // The counts and offsets of the first submission stand: only the writes again.
            status = submit(batch, false)?;
            debug_assert!(!status.overflowed());
        }
        let drawn = status.drawn_vertices;
        batch.seen.store(drawn, Ordering::Relaxed);
        Ok(drawn)
    }

    /// The exclusive prefix sum of `values` on the GPU: the scan the adaptive passes use, here on
    /// its own (it is tested at lengths around every power of two up to several million). Sums
    /// saturate: a prefix past `u32::MAX` is `u32::MAX`, never a wrapped small number. Blocks.
    pub fn prefix_sum(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        values: &[u32],
    ) -> Result<Vec<u32>, GpuError> {
        let pipelines = self.adaptive_pipelines(device)?.clone();
        let scan = scoped(device, self.errors(), || {
            let scan = Scan::new(device, &pipelines, values.len() as u64);
            queue.write_buffer(scan.values(), 0, bytemuck::cast_slice(values));
            let mut encoder = device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                scan.encode(&mut pass, &pipelines);
            }
            queue.submit([encoder.finish()]);
            scan
        })?;
        read_u32s(device, queue, scan.values(), values.len() as u64)
    }
}

impl AdaptiveCurves {
    /// Records control points, counts and the scan.
    fn encode_counts(&self, pass: &mut wgpu::ComputePass<'_>) {
        if self.segments == 0 {
            return;
        }
        for target in &self.targets {
            target.inputs.encode_extend(pass, &self.pipelines.extend);
        }
        // Counts and spans, one invocation per segment.
        pass.set_pipeline(&self.pipelines.count);
        pass.set_bind_group(0, &self.count_group, &[]);
        let [x, y, z] = self.count_shape;
        pass.dispatch_workgroups(x, y, z);
        self.scan.encode(pass, &self.pipelines);
    }

    /// Records the writes of every target and the finish pass.
    fn encode_writes(&self, pass: &mut wgpu::ComputePass<'_>) {
        let Some(bound) = &self.bound else {
            return;
        };
        if self.segments == 0 {
            return;
        }
        // Which segments each window writes, from this run's offsets.
        let (plan, [x, y, z]) = &bound.plan;
        pass.set_pipeline(&self.pipelines.plan);
        pass.set_bind_group(0, plan, &[]);
        pass.dispatch_workgroups(*x, *y, *z);
        pass.set_pipeline(&self.pipelines.write);
        for groups in &bound.writes {
            for (k, group) in groups.iter().enumerate() {
                pass.set_bind_group(0, group, &[]);
                pass.dispatch_workgroups_indirect(&bound.window_groups, 12 * k as u64);
            }
        }
        pass.set_pipeline(&self.pipelines.finish);
        let (group, [x, y, z]) = &bound.finish;
        pass.set_bind_group(0, group, &[]);
        pass.dispatch_workgroups(*x, *y, *z);
    }

    /// The output vertex buffer: its first [`AdaptiveStatus::drawn_vertices`] records are the
    /// last run's.
    pub(crate) fn vertices(&self) -> &wgpu::Buffer {
        &self.targets[0].vertices
    }

    /// The vertices the output buffers hold.
    pub(crate) fn capacity(&self) -> u64 {
        self.capacity
    }

    /// How many vertices the last run wrote, as far as the CPU knows: from
    /// [`Tessellator::run_adaptive`] or [`AdaptiveCurves::read_status`]; 0 before either, and after
    /// runs recorded since (the GPU's own count is in [`AdaptiveCurves::status`]).
    pub(crate) fn vertex_count(&self) -> u64 {
        self.seen.load(Ordering::Relaxed)
    }

    /// The curves' vertices of the last run, with their count ([`AdaptiveCurves::vertex_count`]).
    pub(crate) fn tessellated(&self) -> Tessellated<'_> {
        Tessellated {
            buffer: &self.targets[0].vertices,
            vertex_count: self.vertex_count(),
            offset: 0,
        }
    }

    /// Attribute `a`'s vertices of the last run, with their count; `None` where there is no
    /// attribute `a`.
    pub(crate) fn attribute(&self, a: usize) -> Option<Tessellated<'_>> {
        let t = self.targets.get(1 + a)?;
        Some(Tessellated {
            buffer: &t.vertices,
            vertex_count: self.vertex_count(),
            offset: 0,
        })
    }

    /// How many segments the curves have.
    pub(crate) fn segment_count(&self) -> u64 {
        self.segments
    }

    /// How many curves the batch has.
    pub(crate) fn curve_count(&self) -> usize {
        self.curve_segments.len() - 1
    }

    /// How many attributes were uploaded with the curves.
    pub(crate) fn attribute_count(&self) -> usize {
        self.targets.len() - 1
    }

    /// Attribute `a`'s vertex buffer, laid out like [`AdaptiveCurves::vertices`]: vertex `k` is the
    /// attribute's curve (value and derivative) at the segment and `t` of the curves' vertex `k`.
    pub(crate) fn attribute_vertices(&self, a: usize) -> Option<&wgpu::Buffer> {
        self.targets.get(1 + a).map(|t| &t.vertices)
    }

    /// The buffers to draw the last run with, written by the GPU.
    pub(crate) fn draws(&self) -> Draws<'_> {
        Draws {
            curves: &self.curve_draws,
            all: &self.batch_draw,
            strips: &self.batch_strips,
            strip_indices: self.strip_indices.as_ref(),
        }
    }

    /// The [`AdaptiveStatus`] of the last run (`STORAGE | COPY_SRC`, 32 bytes): copy it into a
    /// mappable buffer of your own, or use [`StatusReadback`].
    pub(crate) fn status(&self) -> &wgpu::Buffer {
        &self.status
    }

    /// Whether a run has been recorded since the buffers were made.
    pub(crate) fn has_run(&self) -> bool {
        self.ran.load(Ordering::Relaxed)
    }

    /// The scan's buffer: after a run, segment `g`'s first vertex at `g` and the total at the
    /// segment count, for passes that follow the batch on the GPU ([`crate::gpu::ribbons`]).
    pub(crate) fn offsets(&self) -> &wgpu::Buffer {
        self.scan.values()
    }

    /// Each curve's first segment, then the segment count.
    pub(crate) fn curve_first_segments(&self) -> &[u32] {
        &self.curve_segments
    }

    /// The buffer's identity, for ribbons that follow it.
    pub(crate) fn same_vertices(&self, buffer: &wgpu::Buffer) -> bool {
        self.targets[0].vertices == *buffer
    }

    /// Replaces every curve's tolerance (`tolerances[c]` for curve `c`, each
    /// [`Tolerance::is_valid`]) before the next run: a camera that moved, for a groom's
    /// tolerances in pixels.
    pub(crate) fn write_tolerances(
        &mut self,
        queue: &wgpu::Queue,
        tolerances: &[Tolerance],
    ) -> Result<(), GpuError> {
        if tolerances.len() != self.records.len() {
            return Err(GpuError::PerCurve {
                what: "tolerances",
                expected: self.records.len(),
                found: tolerances.len(),
            });
        }
        if let Some(t) = tolerances.iter().find(|t| !t.is_valid()) {
            return Err(BatchError::Tolerance(t.world()).into());
        }
        for (record, t) in self.records.iter_mut().zip(tolerances) {
            record.limit = t.limit();
        }
        if !self.records.is_empty() {
            queue.write_buffer(
                &self.targets[0].inputs.curves,
                0,
                bytemuck::cast_slice(&self.records),
            );
        }
        Ok(())
    }

    /// Attribute `a`'s inputs, for its knot writes.
    pub(crate) fn attribute_inputs(&self, a: usize) -> Result<&Inputs, GpuError> {
        Ok(&self.target(a.wrapping_add(1))?.inputs)
    }

    fn target(&self, t: usize) -> Result<&Target, GpuError> {
        self.targets.get(t).ok_or(GpuError::NoAttribute {
            attribute: t.wrapping_sub(1),
            attributes: self.targets.len() - 1,
        })
    }

    /// The last run's status. Blocks; sets [`AdaptiveCurves::vertex_count`].
    pub(crate) fn read_status(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<AdaptiveStatus, GpuError> {
        let mut status = AdaptiveStatus::default();
        read_chunks(
            device,
            queue,
            &self.status,
            0,
            AdaptiveStatus::SIZE,
            4,
            |b| {
                status = AdaptiveStatus::from_bytes(b).unwrap_or_default();
            },
        )?;
        if self.has_run() {
            self.seen.store(status.drawn_vertices, Ordering::Relaxed);
        }
        Ok(status)
    }

    /// The last run's sample count of every segment, in batch order. Blocks.
    pub(crate) fn read_counts(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<u32>, GpuError> {
        read_u32s(device, queue, &self.counts, self.segments)
    }

    /// The last run's vertex count of every curve, in batch order: curve `c`'s vertices follow
    /// those of the curves before it. [`GpuError::NotRun`] before the first run. Blocks.
    pub(crate) fn read_curve_vertex_counts(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<u64>, GpuError> {
        if self.segments == 0 {
            return Ok(vec![0; self.curve_count()]);
        }
        if !self.has_run() {
            return Err(GpuError::NotRun);
        }
        let offsets = read_u32s(device, queue, self.scan.values(), self.segments + 1)?;
        Ok(self
            .curve_segments
            .windows(2)
            .map(|w| u64::from(offsets[w[1] as usize].saturating_sub(offsets[w[0] as usize])))
            .collect())
    }

    /// The count a status read-back updates.
    pub(crate) fn seen(&self) -> &Arc<AtomicU64> {
        &self.seen
    }
}
