//! Adaptive tessellation on the GPU: a sample count per segment, a parallel prefix sum, then the
//! vertices in curve and segment order.
//!
//! Three steps on the device, after the extend pass that uniform tessellation also runs:
//!
//! 1. `count` (`shaders/tessellate.wgsl`) gives every segment its count from
//!    [`crate::spline::flatten`]'s bound, computed in `f32` exactly as the CPU reference does, and its vertex
//!    span (the count, plus one for a curve's last segment, whose `t = 1` closes the curve).
//! 2. `shaders/scan.wgsl` turns the spans into each segment's first output vertex: an exclusive
//!    prefix sum, block by block and then over the block sums, for any length.
//! 3. The total is read back. An output larger than the vertex buffer grows it (never truncates);
//!    one larger than a storage binding reads back the offsets to split the writes into windows.
//!    `write_adaptive` then writes each segment's vertices at its offset. After a first run, while
//!    the output fits the buffer and one binding, the writes are recorded with the counts and the
//!    scan, before the total is known: a segment that would end past the buffer writes nothing,
//!    and a total larger than the buffer grows it and writes again.
//!
//! So the output is in order and identical from run to run, which golden images and the
//! comparison with the CPU need.

use crate::gpu::batch::{Batch, Dispatch};
use crate::gpu::tessellator::{
    GpuError, Inputs, Params, Tessellated, Tessellator, read_mapped, scoped, wait,
};
use crate::spline::Curve;
use crate::spline::Vertex;
use crate::spline::flatten::{MAX_SAMPLES, Tolerance};
use wgpu::util::DeviceExt;

/// Workgroup size of `count` and `write_adaptive`; twin of their `@workgroup_size`.
const WORKGROUP: u32 = 256;

/// Invocations of a `scan_blocks` workgroup; twin of `THREADS` in `shaders/scan.wgsl`.
const SCAN_THREADS: u64 = 256;

/// Values each scan invocation sums serially, by default; twin of `RUN` in `shaders/scan.wgsl`.
pub(crate) const SCAN_RUN: u32 = 32;

/// Twin of `struct AdaptiveParams` in `shaders/tessellate.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
struct AdaptiveParams {
    max_samples: u32,
    _pad: [u32; 3],
}

/// Twin of `struct ScanParams` in `shaders/scan.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
struct ScanParams {
    length: u32,
    groups_x: u32,
    add_groups_x: u32,
    _pad: u32,
}

/// The adaptive pipelines, made on the first adaptive upload of a [`Tessellator`].
#[derive(Debug)]
pub(crate) struct Pipelines {
    count: wgpu::ComputePipeline,
    write: wgpu::ComputePipeline,
    scan_blocks: wgpu::ComputePipeline,
    add_offsets: wgpu::ComputePipeline,
    scan_layout: wgpu::BindGroupLayout,
    /// Values one `scan_blocks` workgroup scans.
    scan_block: u64,
}

impl Pipelines {
    pub(crate) fn new(
        device: &wgpu::Device,
        tessellate: &wgpu::ShaderModule,
        scan_run: u32,
    ) -> Pipelines {
        let run = [("RUN", scan_run as f64)];
        let compute = |label, module: &wgpu::ShaderModule, entry_point, layout, scan: bool| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout,
                module,
                entry_point: Some(entry_point),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: if scan { &run } else { &[] },
                    ..Default::default()
                },
                cache: None,
            })
        };
        // The two scan entry points share one explicit layout, so one bind group serves both.
        let storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: false },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let scan_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("matspline scan"),
            entries: &[
                storage(0),
                storage(1),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("matspline scan"),
            bind_group_layouts: &[Some(&scan_layout)],
            immediate_size: 0,
        });
        let scan = device.create_shader_module(wgpu::include_wgsl!("../../shaders/scan.wgsl"));
        Pipelines {
            count: compute("matspline count", tessellate, "count", None, false),
            write: compute(
                "matspline write adaptive",
                tessellate,
                "write_adaptive",
                None,
                false,
            ),
            scan_blocks: compute(
                "matspline scan blocks",
                &scan,
                "scan_blocks",
                Some(&layout),
                true,
            ),
            add_offsets: compute(
                "matspline add offsets",
                &scan,
                "add_offsets",
                Some(&layout),
                true,
            ),
            scan_layout,
            scan_block: SCAN_THREADS * scan_run.max(1) as u64,
        }
    }
}

/// An exclusive prefix sum of `u32`s on the GPU, for any length: level 0 holds the values (and
/// then their prefix sums), each further level the block totals of the one below.
#[derive(Debug)]
struct Scan {
    /// Values one workgroup scans: the pipelines' block when this was made.
    block: u64,
    levels: Vec<wgpu::Buffer>,
    groups: Vec<(wgpu::BindGroup, [u32; 3], [u32; 3])>,
    _params: wgpu::Buffer,
}

impl Scan {
    fn new(device: &wgpu::Device, pipelines: &Pipelines, length: u64) -> Scan {
        let limits = device.limits();
        let mut lengths = vec![length.max(1)];
        let block = pipelines.scan_block;
        while *lengths.last().expect("one level") > block {
            lengths.push(lengths.last().expect("one level").div_ceil(block));
        }
        let per_row = limits.max_compute_workgroups_per_dimension;
        let grid = |invocations: u64, per_group: u64| {
            crate::gpu::tessellator::grid(invocations, per_group as u32, per_row)
        };
        let rw = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let mut levels: Vec<wgpu::Buffer> = lengths
            .iter()
            .map(|&len| storage_buffer(device, "matspline scan level", len, rw))
            .collect();
        levels.push(storage_buffer(device, "matspline scan total", 1, rw));
        // One parameter slot per level, at the uniform offset alignment.
        let stride = (limits.min_uniform_buffer_offset_alignment as usize).max(16);
        let mut bytes = vec![0u8; stride * lengths.len()];
        let mut shapes = Vec::new();
        for (l, &len) in lengths.iter().enumerate() {
            let (blocks, adds) = (grid(len, block), grid(len, 256));
            let p = ScanParams {
                length: len as u32,
                groups_x: blocks[0],
                add_groups_x: adds[0],
                _pad: 0,
            };
            bytes[l * stride..][..16].copy_from_slice(bytemuck::bytes_of(&p));
            shapes.push((blocks, adds));
        }
        let params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("matspline scan params"),
            contents: &bytes,
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let groups = shapes
            .into_iter()
            .enumerate()
            .map(|(l, (blocks, adds))| {
                let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("matspline scan level"),
                    layout: &pipelines.scan_layout,
                    entries: &[
                        entry(0, levels[l].as_entire_binding()),
                        entry(1, levels[l + 1].as_entire_binding()),
                        entry(
                            2,
                            wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                buffer: &params,
                                offset: (l * stride) as u64,
                                size: wgpu::BufferSize::new(16),
                            }),
                        ),
                    ],
                });
                (group, blocks, adds)
            })
            .collect();
        Scan {
            block,
            levels,
            groups,
            _params: params,
        }
    }

    /// Records the scan: blocks at every level, then block offsets added back from the top down.
    fn encode(&self, pass: &mut wgpu::ComputePass<'_>, pipelines: &Pipelines) {
        pass.set_pipeline(&pipelines.scan_blocks);
        for (group, [x, y, z], _) in &self.groups {
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(*x, *y, *z);
        }
        pass.set_pipeline(&pipelines.add_offsets);
        for (group, _, [x, y, z]) in self.groups.iter().rev().skip(1) {
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(*x, *y, *z);
        }
    }
}

/// An adaptively tessellated batch resident on the GPU.
#[derive(Debug)]
pub struct GpuAdaptive {
    /// The curves' own output first, then each attribute's ([`Tessellator::upload_adaptive_with`]).
    targets: Vec<Target>,
    segments: u64,
    /// Each curve's first segment, and the segment count after the last curve.
    curve_segments: Vec<u32>,
    /// The curves' records as uploaded, for rewriting their tolerances.
    records: Vec<crate::gpu::batch::CurveRecord>,
    counts: wgpu::Buffer,
    /// Its level 0 holds the spans, then the offsets (`segments + 1` values: the last is the total).
    scan: Scan,
    count_group: wgpu::BindGroup,
    count_shape: [u32; 3],
    _adaptive_params: wgpu::Buffer,
    _count_params: wgpu::Buffer,
    total: wgpu::Buffer,
    vertex_count: u64,
    /// Where the writes bind every target's buffer as one window from vertex 0: its length, so
    /// that the next run can write in the same submission as the counts (0: no such writes yet,
    /// or writes planned from the offsets).
    bound: u64,
    _write_params: Option<wgpu::Buffer>,
}

/// Control points tessellated at the batch's counts into a vertex buffer of their own: the curves'
/// positions, or an attribute's.
#[derive(Debug)]
struct Target {
    inputs: Inputs,
    vertices: wgpu::Buffer,
    writes: Vec<(wgpu::BindGroup, [u32; 3])>,
}

fn storage_buffer(
    device: &wgpu::Device,
    label: &str,
    values: u64,
    extra: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: (values * 4).max(16),
        usage: wgpu::BufferUsages::STORAGE | extra,
        mapped_at_creation: false,
    })
}

/// The dispatches that cover every segment when segment `g`'s vertices are
/// `offsets[g]..offsets[g + 1]`, each writing a window of at most `window` vertices starting at a
/// multiple of `align`.
pub fn plan_offsets(offsets: &[u32], window: u64, align: u64) -> Result<Vec<Dispatch>, GpuError> {
    let mut plan: Vec<Dispatch> = Vec::new();
    for g in 0..offsets.len().saturating_sub(1) {
        let (start, end) = (offsets[g] as u64, offsets[g + 1] as u64);
        if end - start > window.saturating_sub(align) {
            return Err(GpuError::Batch(
                crate::gpu::batch::BatchError::SegmentTooLarge {
                    samples: (end - start) as u32,
                    window,
                },
            ));
        }
        match plan.last_mut() {
            Some(d) if end - d.window_vertex <= window => {
                d.segment_count += 1;
                d.window_len = end - d.window_vertex;
            }
            _ => {
                let window_vertex = start / align * align;
                plan.push(Dispatch {
                    first_segment: g as u64,
                    segment_count: 1,
                    window_vertex,
                    window_len: end - window_vertex,
                });
            }
        }
    }
    Ok(plan)
}

impl Tessellator {
    /// Uploads `curves` for adaptive tessellation within `tolerance` (see [`crate::spline::flatten`]; a
    /// tolerance must be [`Tolerance::is_valid`]). Nothing is dispatched until
    /// [`Tessellator::run_adaptive`].
    pub fn upload_adaptive(
        &self,
        device: &wgpu::Device,
        curves: &[Curve],
        tolerance: Tolerance,
    ) -> Result<GpuAdaptive, GpuError> {
        self.upload_adaptive_with(device, curves, tolerance, &[])
    }

    /// Uploads `curves` for adaptive tessellation within `tolerance`, and with them `attributes`:
    /// further sets of curves of the same shape (knot counts, bases and ends, curve by curve) whose
    /// knots carry something else, such as a groom's normals. Every attribute is tessellated at
    /// the counts of `curves`, so its vertex `k` lies at the same segment and `t` as the curves'
    /// vertex `k` ([`GpuAdaptive::attribute`]); its own shape does not change the counts.
    pub fn upload_adaptive_with(
        &self,
        device: &wgpu::Device,
        curves: &[Curve],
        tolerance: Tolerance,
        attributes: &[&[Curve]],
    ) -> Result<GpuAdaptive, GpuError> {
        let tolerances = vec![tolerance; curves.len()];
        self.upload_adaptive_per_curve(device, curves, &tolerances, attributes)
    }

    /// [`Tessellator::upload_adaptive_with`] with a tolerance of its own for each curve
    /// (`tolerances[c]` for `curves[c]`; [`crate::spline::flatten::counts`] with the same tolerance is the
    /// CPU's count of that curve): a groom whose strands lie at different depths from the camera.
    ///
    /// # Panics
    ///
    /// If `tolerances` does not have one tolerance per curve.
    pub fn upload_adaptive_per_curve(
        &self,
        device: &wgpu::Device,
        curves: &[Curve],
        tolerances: &[Tolerance],
        attributes: &[&[Curve]],
    ) -> Result<GpuAdaptive, GpuError> {
        assert_eq!(tolerances.len(), curves.len(), "one tolerance per curve");
        if let Some(t) = tolerances.iter().find(|t| !t.is_valid()) {
            return Err(crate::gpu::batch::BatchError::Tolerance(t.world()).into());
        }
        let batch = Batch::uniform(curves, 1)?;
        let mut batches = vec![batch];
        for (a, set) in attributes.iter().enumerate() {
            let b = Batch::uniform(set, 1)?;
            // Same records (knots, ends, segments) and the same basis, curve by curve.
            let shape =
                |b: &Batch, c: usize| b.curves().get(c).map(|r| (*r, b.bases()[r.basis as usize]));
            let curve =
                (0..curves.len().max(set.len())).find(|&c| shape(&batches[0], c) != shape(&b, c));
            if let Some(curve) = curve {
                return Err(GpuError::AttributeShape {
                    attribute: a,
                    curve,
                });
            }
            batches.push(b);
        }
        // Every target reads its curve records, but only the curves' own are counted.
        batches[0].set_limits(tolerances.iter().map(|t| t.limit()));
        let pipelines = self.adaptive_pipelines(device);
        let limits = device.limits();
        let n = batches[0].segment_count();
        let mut curve_segments: Vec<u32> = batches[0]
            .curves()
            .iter()
            .map(|c| c.first_segment)
            .collect();
        curve_segments.push(n as u32);
        scoped(device, || -> Result<GpuAdaptive, GpuError> {
            let targets = batches
                .iter()
                .map(|b| {
                    Ok(Target {
                        inputs: self.upload_inputs(device, b)?,
                        vertices: vertex_buffer(device, 1),
                        writes: Vec::new(),
                    })
                })
                .collect::<Result<Vec<_>, GpuError>>()?;
            let inputs = &targets[0].inputs;
            let counts =
                storage_buffer(device, "matspline counts", n, wgpu::BufferUsages::COPY_SRC);
            let scan = Scan::new(device, pipelines, n + 1);
            let adaptive_params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("matspline tolerance"),
                contents: bytemuck::bytes_of(&AdaptiveParams {
                    max_samples: MAX_SAMPLES,
                    _pad: [0; 3],
                }),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let mut params = Params::new(&limits, 1);
            let count_shape = params.put(0, 0, n, 0, WORKGROUP);
            let count_params = params.buffer(device, "matspline count params");
            let count_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("matspline count"),
                layout: &pipelines.count.get_bind_group_layout(0),
                entries: &[
                    entry(1, inputs.curves.as_entire_binding()),
                    entry(2, inputs.bases.as_entire_binding()),
                    entry(3, params.slot(&count_params, 0)),
                    entry(6, inputs.points().as_entire_binding()),
                    entry(7, counts.as_entire_binding()),
                    entry(8, scan.levels[0].as_entire_binding()),
                    entry(9, adaptive_params.as_entire_binding()),
                    entry(10, inputs.blocks.as_entire_binding()),
                ],
            });
            let total = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("matspline total"),
                size: 16,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            Ok(GpuAdaptive {
                targets,
                segments: n,
                curve_segments,
                records: batches[0].curves().to_vec(),
                counts,
                scan,
                count_group,
                count_shape,
                _adaptive_params: adaptive_params,
                _count_params: count_params,
                total,
                vertex_count: 0,
                bound: 0,
                _write_params: None,
            })
        })?
    }

    /// Tessellates `batch` now and returns how many vertices it wrote: counts, scan, the total
    /// read back (growing the vertex buffers if they are too small), then the vertices of the
    /// curves and of every attribute.
    ///
    /// After the first run, while the output fits the vertex buffers and one storage binding, the
    /// writes go in the same submission as the counts and the scan, and each segment that would
    /// end past the buffer writes nothing; only a total larger than the buffers (which then grow)
    /// costs a second submission. So a batch whose counts change from run to run (animated knots)
    /// usually costs one submission and one wait.
    ///
    /// # Panics
    ///
    /// If `batch` was uploaded before [`Tessellator::with_scan_run`] changed the scan.
    pub fn run_adaptive(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        batch: &mut GpuAdaptive,
    ) -> Result<u64, GpuError> {
        let result = self.run_adaptive_once(device, queue, batch);
        if result.is_err() {
            // A failed run leaves no tessellation, and bindings it may have half rebuilt: the
            // next run starts afresh, as a first one.
            batch.bound = 0;
            batch.vertex_count = 0;
            for target in &mut batch.targets {
                target.writes.clear();
            }
        }
        result
    }

    fn run_adaptive_once(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        batch: &mut GpuAdaptive,
    ) -> Result<u64, GpuError> {
        let pipelines = self.adaptive_pipelines(device);
        assert_eq!(
            batch.scan.block, pipelines.scan_block,
            "the batch was uploaded for another scan run (Tessellator::with_scan_run)"
        );
        let n = batch.segments;
        if n == 0 {
            batch.vertex_count = 0;
            return Ok(0);
        }
        scoped(device, || {
            let mut encoder = device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                for target in &batch.targets {
                    target
                        .inputs
                        .encode_extend(&mut pass, self.extend_pipeline());
                }
                // Counts and spans, one invocation per segment.
                pass.set_pipeline(&pipelines.count);
                pass.set_bind_group(0, &batch.count_group, &[]);
                let [x, y, z] = batch.count_shape;
                pass.dispatch_workgroups(x, y, z);
                batch.scan.encode(&mut pass, pipelines);
                if batch.bound > 0 {
                    // Optimistically, the writes of the last run's binding (guarded in the shader).
                    encode_writes(&mut pass, pipelines, &batch.targets);
                }
            }
            encoder.copy_buffer_to_buffer(&batch.scan.levels[0], n * 4, &batch.total, 0, 4);
            queue.submit([encoder.finish()]);
        })?;
        let total: u64 = read_mapped(device, &batch.total, |b| {
            u32::from_le_bytes([b[0], b[1], b[2], b[3]])
        })? as u64;
        // The scan saturates: u32::MAX means that many vertices or more, more than any buffer holds.
        let bytes = total * Vertex::SIZE as u64;
        let max = device.limits().max_buffer_size;
        if bytes > max || total == u32::MAX as u64 {
            return Err(GpuError::TooLarge { bytes, max });
        }
        // Mapping the total waited for the whole submission, the optimistic writes included.
        if batch.bound > 0 && total <= batch.bound {
            batch.vertex_count = total;
            return Ok(total);
        }
        let (window, align) = self.window();
        let capacity = |b: &wgpu::Buffer| b.size() / Vertex::SIZE as u64;
        if total > capacity(&batch.targets[0].vertices) {
            scoped(device, || {
                for target in &mut batch.targets {
                    // A quarter more than needed, so that a growing groom does not reallocate
                    // every frame.
                    target.vertices = vertex_buffer(device, total + total / 4);
                }
            })?;
        }
        // The windows depend on every offset only when the output outgrows one binding; else one
        // window binds the whole buffer (up to a binding), and the next runs write into it
        // optimistically.
        let plan = if total <= window {
            vec![Dispatch {
                first_segment: 0,
                segment_count: n,
                window_vertex: 0,
                window_len: capacity(&batch.targets[0].vertices).min(window),
            }]
        } else {
            let offsets = read_u32s(device, queue, &batch.scan.levels[0], n + 1)?;
            plan_offsets(&offsets, window, align)?
        };
        // No optimistic writes until the new bindings exist.
        batch.bound = 0;
        let bound = if total <= window {
            plan[0].window_len
        } else {
            0
        };
        scoped(device, || {
            let (params, shapes) = Params::for_plan(&device.limits(), &plan, WORKGROUP);
            let buffer = params.buffer(device, "matspline write params");
            let size = Vertex::SIZE as u64;
            let layout = pipelines.write.get_bind_group_layout(0);
            for target in &mut batch.targets {
                let inputs = &target.inputs;
                target.writes = plan
                    .iter()
                    .zip(&shapes)
                    .enumerate()
                    .map(|(k, (d, shape))| {
                        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                            label: Some("matspline write adaptive"),
                            layout: &layout,
                            entries: &[
                                entry(1, inputs.curves.as_entire_binding()),
                                entry(2, inputs.bases.as_entire_binding()),
                                entry(3, params.slot(&buffer, k)),
                                entry(
                                    4,
                                    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                        buffer: &target.vertices,
                                        offset: d.window_vertex * size,
                                        size: wgpu::BufferSize::new(d.window_len.max(1) * size),
                                    }),
                                ),
                                // The curves' own points, or the attribute's.
                                entry(6, inputs.points().as_entire_binding()),
                                // The counts and offsets are always the curves'.
                                entry(7, batch.counts.as_entire_binding()),
                                entry(8, batch.scan.levels[0].as_entire_binding()),
                                entry(10, inputs.blocks.as_entire_binding()),
                            ],
                        });
                        (group, *shape)
                    })
                    .collect();
            }
            batch._write_params = Some(buffer);
        })?;
        batch.bound = bound;
        batch.vertex_count = total;
        scoped(device, || {
            let mut encoder = device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                encode_writes(&mut pass, pipelines, &batch.targets);
            }
            queue.submit([encoder.finish()]);
        })?;
        wait(device)?;
        Ok(total)
    }
}

/// Records the writing pass of every target.
fn encode_writes(pass: &mut wgpu::ComputePass<'_>, pipelines: &Pipelines, targets: &[Target]) {
    pass.set_pipeline(&pipelines.write);
    for target in targets {
        for (group, [x, y, z]) in &target.writes {
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(*x, *y, *z);
        }
    }
}

fn entry(binding: u32, resource: wgpu::BindingResource<'_>) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource }
}

fn vertex_buffer(device: &wgpu::Device, vertices: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("matspline adaptive vertices"),
        size: (vertices.max(1) * Vertex::SIZE as u64).next_multiple_of(256),
        usage: wgpu::BufferUsages::VERTEX
            | wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// Copies `count` u32s from the start of `buffer` to the host.
fn read_u32s(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    buffer: &wgpu::Buffer,
    count: u64,
) -> Result<Vec<u32>, GpuError> {
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("matspline read-back"),
        size: (count * 4).max(4),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, count * 4);
    queue.submit([encoder.finish()]);
    read_mapped(device, &staging, bytemuck::pod_collect_to_vec)
}

impl Tessellator {
    /// The exclusive prefix sum of `values` on the GPU: the scan the adaptive passes use, here on
    /// its own (it is tested at lengths around every power of two up to several million). Sums
    /// saturate: a prefix past `u32::MAX` is `u32::MAX`, never a wrapped small number.
    pub fn prefix_sum(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        values: &[u32],
    ) -> Result<Vec<u32>, GpuError> {
        let pipelines = self.adaptive_pipelines(device);
        let scan = scoped(device, || {
            let scan = Scan::new(device, pipelines, values.len() as u64);
            queue.write_buffer(&scan.levels[0], 0, bytemuck::cast_slice(values));
            let mut encoder = device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                scan.encode(&mut pass, pipelines);
            }
            queue.submit([encoder.finish()]);
            scan
        })?;
        read_u32s(device, queue, &scan.levels[0], values.len() as u64)
    }
}

impl GpuAdaptive {
    /// The output vertex buffer (its first [`GpuAdaptive::vertex_count`] records are this run's).
    pub fn vertices(&self) -> &wgpu::Buffer {
        &self.targets[0].vertices
    }

    /// How many vertices the last run wrote (for the curves, and for every attribute).
    pub fn vertex_count(&self) -> u64 {
        self.vertex_count
    }

    /// The curves' vertices of the last run, with their count.
    pub fn tessellated(&self) -> Tessellated<'_> {
        self.target(0)
    }

    /// Attribute `a`'s vertices of the last run, with their count.
    ///
    /// # Panics
    ///
    /// If there is no attribute `a`.
    pub fn attribute(&self, a: usize) -> Tessellated<'_> {
        self.target(1 + a)
    }

    fn target(&self, t: usize) -> Tessellated<'_> {
        Tessellated {
            buffer: &self.targets[t].vertices,
            vertex_count: self.vertex_count,
        }
    }

    /// How many segments the curves have.
    pub fn segment_count(&self) -> u64 {
        self.segments
    }

    /// How many curves the batch has.
    pub fn curve_count(&self) -> usize {
        self.curve_segments.len() - 1
    }

    /// The scan's buffer: after a run, segment `g`'s first vertex at `g` and the total at the
    /// segment count, for passes that follow the batch on the GPU ([`crate::gpu::ribbons`]).
    pub(crate) fn offsets(&self) -> &wgpu::Buffer {
        &self.scan.levels[0]
    }

    /// Each curve's first segment, then the segment count.
    pub(crate) fn curve_first_segments(&self) -> &[u32] {
        &self.curve_segments
    }

    /// How many attributes were uploaded with the curves.
    pub fn attribute_count(&self) -> usize {
        self.targets.len() - 1
    }

    /// Attribute `a`'s vertex buffer, laid out like [`GpuAdaptive::vertices`]: vertex `k` is the
    /// attribute's curve (value and derivative) at the segment and `t` of the curves' vertex `k`.
    ///
    /// # Panics
    ///
    /// If there is no attribute `a`.
    pub fn attribute_vertices(&self, a: usize) -> &wgpu::Buffer {
        &self.targets[1 + a].vertices
    }

    /// Replaces the knots (same counts) before the next run.
    pub fn write_knots(&self, queue: &wgpu::Queue, knots: &[glam::Vec4]) -> Result<(), GpuError> {
        self.targets[0].inputs.write_knots(queue, knots)
    }

    /// Replaces every curve's tolerance (`tolerances[c]` for curve `c`, each
    /// [`Tolerance::is_valid`]) before the next run: a camera that moved, for a groom's
    /// tolerances in pixels.
    ///
    /// # Panics
    ///
    /// If `tolerances` does not have one tolerance per curve.
    pub fn write_tolerances(
        &mut self,
        queue: &wgpu::Queue,
        tolerances: &[Tolerance],
    ) -> Result<(), GpuError> {
        assert_eq!(
            tolerances.len(),
            self.records.len(),
            "one tolerance per curve"
        );
        if let Some(t) = tolerances.iter().find(|t| !t.is_valid()) {
            return Err(crate::gpu::batch::BatchError::Tolerance(t.world()).into());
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

    /// Replaces attribute `a`'s knots (same counts) before the next run.
    ///
    /// # Panics
    ///
    /// If there is no attribute `a`.
    pub fn write_attribute_knots(
        &self,
        queue: &wgpu::Queue,
        a: usize,
        knots: &[glam::Vec4],
    ) -> Result<(), GpuError> {
        self.targets[1 + a].inputs.write_knots(queue, knots)
    }

    /// The last run's sample count of every segment, in batch order.
    pub fn read_counts(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<u32>, GpuError> {
        read_u32s(device, queue, &self.counts, self.segments)
    }

    /// The last run's vertex count of every curve, in batch order: curve `c`'s vertices follow
    /// those of the curves before it. [`GpuError::NotRun`] before the first run.
    pub fn read_curve_vertex_counts(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<u32>, GpuError> {
        if self.segments == 0 {
            return Ok(vec![0; self.curve_segments.len() - 1]);
        }
        if self.targets[0].writes.is_empty() {
            return Err(GpuError::NotRun);
        }
        let offsets = read_u32s(device, queue, &self.scan.levels[0], self.segments + 1)?;
        Ok(self
            .curve_segments
            .windows(2)
            .map(|w| offsets[w[1] as usize] - offsets[w[0] as usize])
            .collect())
    }

    /// The last run's vertices, copied to the host.
    pub fn read_vertices(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<Vertex>, GpuError> {
        self.read_target(device, queue, 0)
    }

    /// The last run's vertices of attribute `a`, copied to the host.
    ///
    /// # Panics
    ///
    /// If there is no attribute `a`.
    pub fn read_attribute_vertices(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        a: usize,
    ) -> Result<Vec<Vertex>, GpuError> {
        self.read_target(device, queue, 1 + a)
    }

    fn read_target(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        t: usize,
    ) -> Result<Vec<Vertex>, GpuError> {
        let words = read_u32s(
            device,
            queue,
            &self.targets[t].vertices,
            self.vertex_count * 8,
        )?;
        Ok(bytemuck::cast_slice(&words).to_vec())
    }
}
