//! Uniform sampling on the GPU: every segment at the batch's samples, one dispatch per output window, the output's layout known on the CPU.

use super::batch::Batch;
use super::bindings::tessellate as t;
use super::dispatch::{Params, entry, init};
use super::inputs::Inputs;
use super::options::OutputBuffer;
use super::output::Tessellated;
use super::records::{RESTART, StatusRecord, WORKGROUP};
use super::scope::scoped;
use super::{GpuError, Tessellator};
use crate::spline::Vertex;
use std::ops::Range;

/// A batch resident on the GPU: its input buffers, the output vertex buffer and one bind group per
/// dispatch of its plan.
#[derive(Debug)]
pub(crate) struct UniformCurves {
    pub(crate) inputs: Inputs,
    vertices: wgpu::Buffer,
    /// Where the vertices start in `vertices`, bytes (0 unless it is the app's buffer).
    offset: u64,
    vertex_count: u64,
    ranges: Vec<Range<u32>>,
    pipeline: wgpu::ComputePipeline,
    dispatches: Vec<(wgpu::BindGroup, [u32; 3])>,
}

impl Tessellator {
    /// Uploads `batch`: creates its buffers (the output with usage `VERTEX | STORAGE | COPY_SRC |
    /// COPY_DST`) and the bind groups of its dispatch plan. Nothing is dispatched yet, and nothing
    /// waits.
    pub(crate) fn upload_uniform(
        &self,
        device: &wgpu::Device,
        batch: &Batch,
        output: Option<OutputBuffer<'_>>,
    ) -> Result<UniformCurves, GpuError> {
        let bytes = batch.output_bytes();
        let max = self.limits().max_buffer_size;
        if bytes > max {
            return Err(GpuError::TooLarge { bytes, max });
        }
        if let Some(o) = output {
            self.check_output(o, bytes)?;
        }
        let offset = output.map_or(0, |o| o.offset);
        let (window, align) = self.window();
        let plan = batch.plan(window, align)?;
        let (params, shapes) = Params::for_plan(self.limits(), &plan, WORKGROUP);
        let inputs = self.upload_inputs(device, batch)?;
        scoped(device, self.errors(), || {
            let params_buf = params.buffer(device, "matspline dispatch params");
            let vertices = match output {
                Some(o) => o.buffer.clone(),
                None => device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("matspline vertices"),
                    size: bytes.max(Vertex::SIZE as u64),
                    usage: self.output_usage(),
                    mapped_at_creation: false,
                }),
            };
            let size = Vertex::SIZE as u64;
            let pipeline = self.main_pipeline(device, batch.samples());
            let layout = pipeline.get_bind_group_layout(0);
            let dispatches = plan
                .iter()
                .zip(shapes)
                .enumerate()
                .map(|(n, (d, shape))| {
                    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("matspline dispatch"),
                        layout: &layout,
                        entries: &[
                            entry(t::CURVES, inputs.curves.as_entire_binding()),
                            entry(t::BASES, inputs.bases.as_entire_binding()),
                            entry(t::PARAMS, params.slot(&params_buf, n)),
                            entry(
                                t::OUT,
                                wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                    buffer: &vertices,
                                    offset: offset + d.window_vertex * size,
                                    size: wgpu::BufferSize::new(d.window_len * size),
                                }),
                            ),
                            entry(t::POINTS, inputs.points().as_entire_binding()),
                            entry(t::BLOCKS, inputs.blocks.as_entire_binding()),
                        ],
                    });
                    (group, shape)
                })
                .collect();
            (vertices, pipeline, dispatches)
        })
        .map(|(vertices, pipeline, dispatches)| UniformCurves {
            inputs,
            vertices,
            offset,
            vertex_count: batch.vertex_count(),
            ranges: batch.curve_ranges(),
            pipeline,
            dispatches,
        })
    }
}

impl Tessellator {
    /// Checks an app's output buffer for `bytes` of vertices: `STORAGE`, the offset aligned for a
    /// storage binding (and to whole vertices), and room past it.
    fn check_output(&self, o: OutputBuffer<'_>, bytes: u64) -> Result<(), GpuError> {
        if !o.buffer.usage().contains(wgpu::BufferUsages::STORAGE) {
            return Err(GpuError::Output("it has no STORAGE usage"));
        }
        let align = u64::from(self.limits().min_storage_buffer_offset_alignment).max(1);
        if o.offset % align != 0 || o.offset % Vertex::SIZE as u64 != 0 {
            return Err(GpuError::Output(
                "its offset is not a multiple of min_storage_buffer_offset_alignment",
            ));
        }
        match o.offset.checked_add(bytes) {
            Some(end) if end <= o.buffer.size() => Ok(()),
            end => Err(GpuError::TooLarge {
                bytes: end.unwrap_or(u64::MAX),
                max: o.buffer.size(),
            }),
        }
    }
}

impl UniformCurves {
    /// How many vertices the output holds.
    pub(crate) fn vertex_count(&self) -> u64 {
        self.vertex_count
    }

    /// The output and its vertex count together.
    pub(crate) fn tessellated(&self) -> Tessellated<'_> {
        Tessellated {
            buffer: &self.vertices,
            vertex_count: self.vertex_count,
            offset: self.offset,
        }
    }

    /// How many curves the batch has.
    pub(crate) fn curve_count(&self) -> usize {
        self.ranges.len()
    }

    /// Every curve's vertices in the output, in order: `draw(range, 0..1)` draws curve `c` as
    /// a line strip.
    pub(crate) fn curve_ranges(&self) -> &[Range<u32>] {
        &self.ranges
    }

    /// Records the extend pass and one dispatch per output window.
    pub(crate) fn encode_pass(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        extend: &wgpu::ComputePipeline,
    ) {
        self.inputs.encode_extend(pass, extend);
        pass.set_pipeline(&self.pipeline);
        for (group, [x, y, z]) in &self.dispatches {
            // One dispatch per output window; the shader offsets its writes by the window's start.
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(*x, *y, *z);
        }
    }
}

#[derive(Debug)]
/// The draws and status of uniformly sampled curves ([`crate::gpu::Draws`]).
pub(crate) struct FixedDraws {
    pub(crate) curves: wgpu::Buffer,
    pub(crate) all: wgpu::Buffer,
    pub(crate) strips: wgpu::Buffer,
    pub(crate) status: wgpu::Buffer,
    pub(crate) strip_indices: Option<wgpu::Buffer>,
}

/// The draws and status of uniformly sampled curves: what an adaptive run writes on the GPU,
/// written here once from the CPU's layout.
pub(crate) fn fixed_draws(
    device: &wgpu::Device,
    tessellator: &Tessellator,
    curves: &UniformCurves,
    strip_indices: bool,
) -> Result<FixedDraws, GpuError> {
    let ranges = curves.curve_ranges();
    let DrawCounts {
        vertex_count,
        curve_count,
        index_count,
        first,
        base_vertex,
    } = draw_counts(curves)?;
    let args: Vec<wgpu::util::DrawIndirectArgs> = ranges
        .iter()
        .map(|r| wgpu::util::DrawIndirectArgs {
            vertex_count: r.len() as u32,
            instance_count: 1,
            first_vertex: first + r.start,
            first_instance: 0,
        })
        .collect();
    let status = StatusRecord {
        needed: vertex_count,
        capacity: vertex_count,
        overflow: 0,
        drawn_curves: curve_count,
        drawn_vertices: vertex_count,
        curves: curve_count,
        generation: 0,
        _pad: 0,
    };
    let indices = strip_indices.then(|| strip_index_list(ranges, index_count));
    let indirect =
        wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
    scoped(device, tessellator.errors(), || FixedDraws {
        // An empty batch still binds a record.
        curves: init(
            device,
            "matspline curve draws",
            if args.is_empty() {
                &[0; 16]
            } else {
                bytemuck::cast_slice(&args)
            },
            indirect,
        ),
        all: init(
            device,
            "matspline batch draw",
            bytemuck::bytes_of(&wgpu::util::DrawIndirectArgs {
                vertex_count,
                instance_count: 1,
                first_vertex: first,
                first_instance: 0,
            }),
            indirect,
        ),
        strips: init(
            device,
            "matspline batch strips",
            bytemuck::bytes_of(&wgpu::util::DrawIndexedIndirectArgs {
                index_count,
                instance_count: 1,
                first_index: 0,
                base_vertex,
                first_instance: 0,
            }),
            indirect,
        ),
        status: init(
            device,
            "matspline status",
            bytemuck::bytes_of(&status),
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        ),
        strip_indices: indices.map(|i| {
            init(
                device,
                "matspline strip indices",
                bytemuck::cast_slice(&i),
                wgpu::BufferUsages::INDEX
                    | wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC,
            )
        }),
    })
}

/// The counts of uniformly sampled curves' draws, each checked to fit its `u32` (or `i32`).
struct DrawCounts {
    vertex_count: u32,
    curve_count: u32,
    index_count: u32,
    /// The first vertex of the batch, counted from the output buffer's start.
    first: u32,
    base_vertex: i32,
}

/// The draws' counts of `curves`, refused where one does not fit its draw's field.
fn draw_counts(curves: &UniformCurves) -> Result<DrawCounts, GpuError> {
    let ranges = curves.curve_ranges();
    let vertices = curves.vertex_count();
    // The draws count vertices from the buffer's start: an app's buffer is drawn bound whole.
    let base = curves.offset / Vertex::SIZE as u64;
    let count = |n: u64, what| {
        u32::try_from(n).map_err(|_| GpuError::InputTooLarge {
            what,
            bytes: n.saturating_mul(4),
            max: u32::MAX as u64 * 4,
        })
    };
    let vertex_count = count(vertices, "vertices")?;
    let curve_count = count(ranges.len() as u64, "curves")?;
    let index_count = count(vertices + ranges.len() as u64, "strip indices")?;
    let first = count(base + vertices, "vertices before the output's end")?;
    let base_vertex = i32::try_from(base).map_err(|_| {
        GpuError::Output("its offset is past what an indexed draw's base vertex reaches")
    })?;
    Ok(DrawCounts {
        vertex_count,
        curve_count,
        index_count,
        first: first - vertex_count,
        base_vertex,
    })
}

/// The strips' index list: each curve's vertices, then a restart.
fn strip_index_list(ranges: &[Range<u32>], index_count: u32) -> Vec<u32> {
    let mut indices = Vec::with_capacity(index_count as usize);
    for r in ranges {
        indices.extend(r.clone());
        indices.push(RESTART);
    }
    indices
}
