//! Streaming a uniform tessellation through two small output buffers, window after window, each handed over as it is done while the next runs.
//!
//! [`Tessellator::upload`] makes one output buffer for a whole batch, which a tool writing the
//! vertices to a file pays for three times over: the device's memory for all of it, its
//! zero-fill before the first use, and (on a CPU or integrated adapter, where the device's
//! memory is the host's) a page fault for every page of it. [`Tessellator::stream`] instead runs
//! the batch's dispatch plan one output window at a time into two reused buffers of
//! [`StreamOptions::window`] bytes: while the caller consumes window `k`, window `k + 1` runs
//! into the other buffer. The vertices are the same bytes as [`Tessellator::tessellate`]'s, in
//! the same order, in memory that no longer grows with the output.

use super::batch::Batch;
use super::bindings::tessellate as t;
use super::dispatch::{Params, entry};
use super::readback::read_mapped_after;
use super::records::WORKGROUP;
use super::scope::scoped;
use super::{GpuError, Tessellator};
use crate::spline::Vertex;

/// How [`Tessellator::stream`] streams.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct StreamOptions {
    /// The most bytes of vertices each of the two output buffers holds: 32 MiB by default,
    /// rounded down to whole vertices and to at most one storage binding. Smaller windows hold
    /// less and submit more often.
    pub window: u64,
}

impl Default for StreamOptions {
    fn default() -> Self {
        StreamOptions { window: 32 << 20 }
    }
}

impl StreamOptions {
    /// Windows of `bytes` bytes.
    pub fn with_window(bytes: u64) -> StreamOptions {
        StreamOptions { window: bytes }
    }
}

impl Tessellator {
    /// Tessellates `batch` at its samples ([`Batch::samples`]) and hands its vertices, in order,
    /// to `consume`, a window of at most [`StreamOptions::window`] bytes at a time; returns how
    /// many vertices it handed over ([`Batch::vertex_count`]). Blocks.
    ///
    /// The device holds the batch's inputs and two windows, however large the output: window
    /// `k + 1` is tessellated while `consume` has window `k`. On a tessellator with
    /// [`TessellatorOptions::mapped_output`](super::TessellatorOptions::mapped_output) the
    /// windows are read where the kernel wrote them; otherwise each is copied to a staging
    /// buffer first. The bytes are those of [`Tessellator::tessellate`].
    ///
    /// ```
    /// # if std::env::var_os("MATSPLINE_SKIP_GPU_TESTS").is_some() { return Ok(()); }
    /// use matspline::gpu::{StreamOptions, headless};
    /// use matspline::{Basis, Batch, Curve, Ends, Vertex};
    /// use matspline::glam::DVec4;
    ///
    /// let gpu = headless::device()?;
    /// let tessellator = gpu.tessellator()?;
    /// let knots = (0..2_000).map(|i| DVec4::new(i as f64, (i % 7) as f64, 0.0, 1.0)).collect();
    /// let batch = Batch::uniform(&[Curve::new(knots, Basis::bspline(), Ends::Open)], 16)?;
    /// let mut streamed: Vec<Vertex> = Vec::new();
    /// // Windows of 64 KiB: 2 048 vertices each, 16 windows for this curve.
    /// let count = tessellator.stream(&gpu.device, &gpu.queue, &batch, StreamOptions::with_window(64 << 10),
    ///     |window| streamed.extend_from_slice(window))?;
    /// assert_eq!(count, batch.vertex_count());
    /// assert_eq!(streamed, tessellator.tessellate(&gpu.device, &gpu.queue, &batch)?);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn stream(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        batch: &Batch,
        options: StreamOptions,
        mut consume: impl FnMut(&[Vertex]),
    ) -> Result<u64, GpuError> {
        let size = Vertex::SIZE as u64;
        // Windows of whole vertices, aligned as a storage binding's offset must be, at most
        // one binding.
        let (binding, align) = self.window();
        let window = (options.window / size / align * align).clamp(align, binding.max(align));
        let plan = batch.plan(window, align)?;
        let inputs = self.upload_inputs(device, batch)?;
        let (params, shapes) = Params::for_plan(self.limits(), &plan, WORKGROUP);
        let largest = plan.iter().map(|d| d.window_len).max().unwrap_or(1).max(1) * size;
        let mapped = self.output_usage().contains(wgpu::BufferUsages::MAP_READ);

        // 1. Two output buffers (and, where they cannot be mapped, two staging buffers), and
        //    one bind group per dispatch of the plan, its window bound at the start of the
        //    buffer it takes turns with: the kernel writes vertex `v` at `v - window_vertex`.
        let (outputs, staging, groups, pipeline) = scoped(device, self.errors(), || {
            let params_buf = params.buffer(device, "matspline stream params");
            let buffer = |label, usage| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: largest,
                    usage,
                    mapped_at_creation: false,
                })
            };
            let out_usage = wgpu::BufferUsages::STORAGE
                | if mapped {
                    wgpu::BufferUsages::MAP_READ
                } else {
                    wgpu::BufferUsages::COPY_SRC
                };
            let outputs = [0, 1].map(|_| buffer("matspline stream window", out_usage));
            let staging = (!mapped).then(|| {
                let usage = wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST;
                [0, 1].map(|_| buffer("matspline stream staging", usage))
            });
            let pipeline = self.main_pipeline(device, batch.samples());
            let layout = pipeline.get_bind_group_layout(0);
            let groups: Vec<wgpu::BindGroup> = plan
                .iter()
                .enumerate()
                .map(|(n, d)| {
                    device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("matspline stream dispatch"),
                        layout: &layout,
                        entries: &[
                            entry(t::CURVES, inputs.curves.as_entire_binding()),
                            entry(t::BASES, inputs.bases.as_entire_binding()),
                            entry(t::PARAMS, params.slot(&params_buf, n)),
                            entry(
                                t::OUT,
                                wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                    buffer: &outputs[n % 2],
                                    offset: 0,
                                    size: wgpu::BufferSize::new(d.window_len.max(1) * size),
                                }),
                            ),
                            entry(t::POINTS, inputs.points().as_entire_binding()),
                            entry(t::BLOCKS, inputs.blocks.as_entire_binding()),
                        ],
                    })
                })
                .collect();
            (outputs, staging, groups, pipeline)
        })?;

        // 2. Dispatch `n` into its buffer (the extend pass first, in the first submission),
        //    copied to its staging buffer where the output cannot be mapped.
        let submit = |n: usize| {
            scoped(device, self.errors(), || {
                let mut encoder = device.create_command_encoder(&Default::default());
                {
                    let mut pass = encoder.begin_compute_pass(&Default::default());
                    if n == 0 {
                        inputs.encode_extend(&mut pass, self.extend_pipeline());
                    }
                    pass.set_pipeline(&pipeline);
                    pass.set_bind_group(0, &groups[n], &[]);
                    let [x, y, z] = shapes[n];
                    pass.dispatch_workgroups(x, y, z);
                }
                if let Some(staging) = &staging {
                    let bytes = (plan[n].window_len * size).next_multiple_of(4);
                    encoder.copy_buffer_to_buffer(&outputs[n % 2], 0, &staging[n % 2], 0, bytes);
                }
                queue.submit([encoder.finish()])
            })
        };

        // 3. Window after window: the next one submitted before this one is read, so that the
        //    device works while `consume` does. A window's binding starts at an aligned vertex
        //    at or before its first segment's first vertex; the vertices before that are the
        //    window before's, and are skipped.
        if plan.is_empty() {
            return Ok(0);
        }
        let mut submitted = vec![submit(0)?];
        let mut next = 0u64;
        for (n, d) in plan.iter().enumerate() {
            if n + 1 < plan.len() {
                submitted.push(submit(n + 1)?);
            }
            let read = staging.as_ref().map_or(&outputs[n % 2], |s| &s[n % 2]);
            let from = (next - d.window_vertex) * size;
            let to = d.window_len * size;
            read_mapped_after(device, read, from..to, submitted[n].clone(), |bytes| {
                consume(bytemuck::cast_slice(bytes))
            })?;
            next = d.window_vertex + d.window_len;
        }
        if next != batch.vertex_count() {
            return Err(GpuError::Validation(format!(
                "streamed {next} vertices of a batch of {}; this is a bug",
                batch.vertex_count()
            )));
        }
        Ok(next)
    }
}
