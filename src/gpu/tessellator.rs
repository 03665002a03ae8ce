//! The GPU tessellator: a compute pipeline that evaluates a [`Batch`] into a vertex buffer the host can draw.
//!
//! The library borrows the host's `wgpu::Device` and `Queue` and creates no instance or adapter of
//! its own (see [`crate::gpu::headless`] for a device of our own). The long-lived [`Tessellator`] holds
//! the pipeline; [`Tessellator::upload`] turns a batch into a [`GpuBatch`] whose buffers are
//! created once and can be re-tessellated every frame after [`GpuBatch::write_knots`], by recording
//! into the caller's encoder ([`Tessellator::encode`]) or with [`Tessellator::run`]. Validation and
//! out-of-memory errors are caught with error scopes and returned as [`GpuError`], never as a panic.

use crate::gpu::batch::{Batch, BatchError, DispatchParams};
use crate::spline::Vertex;
use glam::Vec4;
use wgpu::util::DeviceExt;

/// Invocations per workgroup of `main`; twin of its `@workgroup_size` in `shaders/tessellate.wgsl`.
const WORKGROUP: u32 = 256;

/// Invocations per workgroup of `extend`; twin of its `@workgroup_size`.
const EXTEND_WORKGROUP: u32 = 64;

/// Sample counts up to this get a pipeline of their own, whose loop the shader compiler unrolls.
const SPECIALISE_UP_TO: u32 = 64;

/// The workgroup grid for `invocations` invocations in workgroups of `workgroup`: one row, or
/// several of `per_row` workgroups where one dimension cannot hold them all (a shader finds its
/// invocation as `id.x + id.y · per_row · workgroup`).
pub(crate) fn grid(invocations: u64, workgroup: u32, per_row: u32) -> [u32; 3] {
    let groups = invocations.div_ceil(workgroup as u64) as u32;
    let per_row = per_row.max(1);
    if groups <= per_row {
        [groups, 1, 1]
    } else {
        [per_row, groups.div_ceil(per_row), 1]
    }
}

/// A GPU failure.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter at all.
    #[error(
        "no GPU adapter found; on Debian or Ubuntu install the software Vulkan driver with `apt-get install -y mesa-vulkan-drivers`"
    )]
    NoAdapter,
    /// The adapter refused to create a device.
    #[error("the GPU adapter could not create a device: {0}")]
    RequestDevice(String),
    /// wgpu reported a validation error.
    #[error("wgpu validation error: {0}")]
    Validation(String),
    /// The device ran out of memory.
    #[error("the GPU ran out of memory: {0}")]
    OutOfMemory(String),
    /// Waiting for the device failed (device lost, timeout).
    #[error("waiting for the GPU failed: {0}")]
    Poll(String),
    /// Mapping the read-back buffer failed.
    #[error("reading vertices back from the GPU failed: {0}")]
    Map(String),
    /// The knots do not fit in one storage binding of this device.
    #[error(
        "the batch's {what} need {bytes} bytes, more than one storage binding of this device ({max} bytes); split the batch"
    )]
    InputTooLarge {
        /// `knots` or `control points`.
        what: &'static str,
        /// Their size.
        bytes: u64,
        /// `max_storage_buffer_binding_size`.
        max: u64,
    },
    /// The output does not fit in one buffer of this device.
    #[error(
        "the output needs at least {bytes} bytes, more than this device's largest buffer ({max} bytes); split the batch"
    )]
    TooLarge {
        /// The output size.
        bytes: u64,
        /// `max_buffer_size`.
        max: u64,
    },
    /// `write_knots` was given a different number of knots than the batch has.
    #[error("the batch has {expected} knots, {found} were written")]
    KnotCount {
        /// The batch's knot count.
        expected: usize,
        /// What was given.
        found: usize,
    },
    /// An attribute's curves differ in shape from the curves they go with.
    #[error(
        "attribute {attribute}'s curve {curve} differs from the curves' own in knot count, basis or ends"
    )]
    AttributeShape {
        /// Which attribute.
        attribute: usize,
        /// The first curve that differs (or is missing from one of the two).
        curve: usize,
    },
    /// An adaptive batch was asked for what its first run makes.
    #[error(
        "the adaptive batch has not been tessellated yet; call Tessellator::run_adaptive first"
    )]
    NotRun,
    /// The curves do not make a batch.
    #[error(transparent)]
    Batch(#[from] BatchError),
}

/// Runs `f` inside validation and out-of-memory error scopes and returns what they caught.
pub(crate) fn scoped<T>(device: &wgpu::Device, f: impl FnOnce() -> T) -> Result<T, GpuError> {
    let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let value = f();
    let v = pollster::block_on(validation.pop());
    let o = pollster::block_on(oom.pop());
    if let Some(e) = v {
        return Err(GpuError::Validation(e.to_string()));
    }
    if let Some(e) = o {
        return Err(GpuError::OutOfMemory(e.to_string()));
    }
    Ok(value)
}

/// The compute pipeline for uniform tessellation; create it once per device.
#[derive(Debug)]
pub struct Tessellator {
    module: wgpu::ShaderModule,
    extend: wgpu::ComputePipeline,
    /// `main` specialised for each sample count met so far (`SAMPLES` in the shader): a constant
    /// loop count lets the shader compiler unroll, worth 5% on lavapipe.
    specialised: std::sync::Mutex<std::collections::HashMap<u32, wgpu::ComputePipeline>>,
    limits: wgpu::Limits,
    /// The largest output window bound per dispatch, in bytes.
    window_limit: u64,
    /// The adaptive passes, made on first use.
    adaptive: std::sync::OnceLock<crate::gpu::adaptive::Pipelines>,
    /// Values each invocation of the scan sums serially ([`Tessellator::with_scan_run`]).
    scan_run: u32,
}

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
    knot_count: usize,
    _extend_params: wgpu::Buffer,
}

impl Inputs {
    /// Replaces the knots (same counts) before the next tessellation.
    pub(crate) fn write_knots(&self, queue: &wgpu::Queue, knots: &[Vec4]) -> Result<(), GpuError> {
        if knots.len() != self.knot_count {
            return Err(GpuError::KnotCount {
                expected: self.knot_count,
                found: knots.len(),
            });
        }
        queue.write_buffer(&self.knots, 0, bytemuck::cast_slice(knots));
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

/// Tessellated vertices on the GPU, as the passes that read them take them: [`Vertex`] records
/// from the start of a buffer, and how many there are ([`GpuBatch::tessellated`],
/// [`crate::GpuAdaptive::tessellated`] and [`crate::GpuAdaptive::attribute`]).
#[derive(Clone, Copy, Debug)]
pub struct Tessellated<'a> {
    /// The buffer, `STORAGE` (and `VERTEX`).
    pub buffer: &'a wgpu::Buffer,
    /// How many vertices it holds from its start.
    pub vertex_count: u64,
}

/// A batch resident on the GPU: its input buffers, the output vertex buffer and one bind group per
/// dispatch of its plan.
#[derive(Debug)]
pub struct GpuBatch {
    inputs: Inputs,
    vertices: wgpu::Buffer,
    vertex_count: u64,
    pipeline: wgpu::ComputePipeline,
    dispatches: Vec<(wgpu::BindGroup, [u32; 3])>,
    /// The mappable copy of the output, made on the first read-back and reused.
    staging: std::sync::OnceLock<wgpu::Buffer>,
}

impl Tessellator {
    /// Compiles the pipeline on `device`, reading its limits for splitting large batches.
    pub fn new(device: &wgpu::Device) -> Result<Tessellator, GpuError> {
        scoped(device, || {
            // The shader, validated by naga in this crate's tests.
            let module =
                device.create_shader_module(wgpu::include_wgsl!("../../shaders/tessellate.wgsl"));
            let extend = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("matspline extend"),
                layout: None,
                module: &module,
                entry_point: Some("extend"),
                compilation_options: Default::default(),
                cache: None,
            });
            Tessellator {
                module,
                extend,
                specialised: Default::default(),
                limits: device.limits(),
                window_limit: device.limits().max_storage_buffer_binding_size,
                adaptive: std::sync::OnceLock::new(),
                scan_run: crate::gpu::adaptive::SCAN_RUN,
            }
        })
    }

    /// `main` for `samples` samples per segment, compiled on first use (about 40 ms on lavapipe).
    /// Counts above [`SPECIALISE_UP_TO`] share one pipeline that reads the count at run time.
    fn main_pipeline(&self, device: &wgpu::Device, samples: u32) -> wgpu::ComputePipeline {
        let samples = if samples <= SPECIALISE_UP_TO {
            samples
        } else {
            0
        };
        let mut cache = self.specialised.lock().unwrap_or_else(|e| e.into_inner());
        cache
            .entry(samples)
            .or_insert_with(|| {
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("matspline tessellate"),
                    layout: None,
                    module: &self.module,
                    entry_point: Some("main"),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &[("SAMPLES", samples as f64)],
                        ..Default::default()
                    },
                    cache: None,
                })
            })
            .clone()
    }

    /// Sets how many values each invocation of the adaptive path's prefix sum adds up serially
    /// (32 by default, from 1 to 4 096): a workgroup scans 256 times that many, and longer inputs
    /// are scanned in levels. Tests use 1 to exercise several levels on small inputs. Set it on a
    /// new tessellator: adaptive batches uploaded before belong to the pipelines they were made
    /// with, which this replaces.
    pub fn with_scan_run(mut self, run: u32) -> Tessellator {
        self.scan_run = run.clamp(1, 4096);
        // Pipelines made with another run would scan in blocks of another size.
        self.adaptive = std::sync::OnceLock::new();
        self
    }

    /// Caps the output window bound per dispatch at `bytes` (never above the device's limit), so
    /// that tests can exercise the split of large batches on small ones.
    pub fn with_binding_limit(mut self, bytes: u64) -> Tessellator {
        self.window_limit = self.window_limit.min(bytes);
        self
    }

    /// The adaptive passes (compiled on the first adaptive upload).
    pub(crate) fn adaptive_pipelines(
        &self,
        device: &wgpu::Device,
    ) -> &crate::gpu::adaptive::Pipelines {
        self.adaptive.get_or_init(|| {
            crate::gpu::adaptive::Pipelines::new(device, &self.module, self.scan_run)
        })
    }

    /// The extend pass's pipeline.
    pub(crate) fn extend_pipeline(&self) -> &wgpu::ComputePipeline {
        &self.extend
    }

    /// The dispatch-window limits: vertices per binding and the offset alignment in vertices.
    pub(crate) fn window(&self) -> (u64, u64) {
        let size = Vertex::SIZE as u64;
        let align = (self.limits.min_storage_buffer_offset_alignment as u64 / size).max(1);
        let binding = self.window_limit.min(self.limits.max_buffer_size);
        (binding / size, align)
    }

    /// Uploads `batch`: creates its buffers (the output with usage `VERTEX | STORAGE | COPY_SRC |
    /// COPY_DST`) and the bind groups of its dispatch plan. Nothing is dispatched yet.
    pub fn upload(&self, device: &wgpu::Device, batch: &Batch) -> Result<GpuBatch, GpuError> {
        let bytes = batch.output_bytes();
        if bytes > self.limits.max_buffer_size {
            return Err(GpuError::TooLarge {
                bytes,
                max: self.limits.max_buffer_size,
            });
        }
        let (window, align) = self.window();
        let plan = batch.plan(window, align)?;
        let (params, shapes) = Params::for_plan(&self.limits, &plan, WORKGROUP);
        scoped(device, || -> Result<GpuBatch, GpuError> {
            let inputs = self.upload_inputs(device, batch)?;
            let params_buf = params.buffer(device, "matspline dispatch params");
            let vertices = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("matspline vertices"),
                size: bytes.max(Vertex::SIZE as u64),
                usage: wgpu::BufferUsages::VERTEX
                    | wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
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
                            entry(1, inputs.curves.as_entire_binding()),
                            entry(2, inputs.bases.as_entire_binding()),
                            entry(3, params.slot(&params_buf, n)),
                            entry(
                                4,
                                wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                    buffer: &vertices,
                                    offset: d.window_vertex * size,
                                    size: wgpu::BufferSize::new(d.window_len * size),
                                }),
                            ),
                            entry(6, inputs.points().as_entire_binding()),
                            entry(10, inputs.blocks.as_entire_binding()),
                        ],
                    });
                    (group, shape)
                })
                .collect();
            Ok(GpuBatch {
                inputs,
                vertices,
                vertex_count: batch.vertex_count(),
                pipeline,
                dispatches,
                staging: std::sync::OnceLock::new(),
            })
        })?
    }

    /// Uploads a batch's inputs and prepares its extend pass: shared by uniform and adaptive
    /// tessellation. Inputs larger than one storage binding are an error.
    pub(crate) fn upload_inputs(
        &self,
        device: &wgpu::Device,
        batch: &Batch,
    ) -> Result<Inputs, GpuError> {
        let binding = self.limits.max_storage_buffer_binding_size;
        for (what, count) in [
            ("knots", batch.knots().len() as u64),
            ("control points", batch.point_count()),
        ] {
            let bytes = count * size_of::<Vec4>() as u64;
            if bytes > binding {
                return Err(GpuError::InputTooLarge {
                    what,
                    bytes,
                    max: binding,
                });
            }
        }
        // Storage buffers may not be empty: give empty inputs one element.
        let init = |label, contents: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: if contents.is_empty() {
                    &[0; 48]
                } else {
                    contents
                },
                usage,
            })
        };
        let storage = wgpu::BufferUsages::STORAGE;
        let knots = init(
            "matspline knots",
            bytemuck::cast_slice(batch.knots()),
            storage | wgpu::BufferUsages::COPY_DST,
        );
        // COPY_DST: an adaptive batch rewrites its records' tolerances (GpuAdaptive::write_tolerances).
        let curves = init(
            "matspline curves",
            bytemuck::cast_slice(batch.curves()),
            storage | wgpu::BufferUsages::COPY_DST,
        );
        let bases = init(
            "matspline bases",
            bytemuck::cast_slice(batch.bases()),
            storage,
        );
        let blocks = init(
            "matspline curve search",
            bytemuck::cast_slice(&batch.search_blocks()),
            storage,
        );
        // A batch of open curves has its control points already: its knots.
        let all_open = batch.curves().iter().all(|c| c.ends == 0);
        let extended = (!all_open).then(|| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("matspline control points"),
                size: (batch.point_count() * size_of::<Vec4>() as u64).max(16),
                usage: storage,
                mapped_at_creation: false,
            })
        });
        let mut params = Params::new(&self.limits, 1);
        let shape = params.put(0, 0, batch.point_count(), 0, EXTEND_WORKGROUP);
        let params_buf = params.buffer(device, "matspline extend params");
        let extend = extended
            .as_ref()
            .filter(|_| batch.point_count() > 0)
            .map(|points| {
                let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("matspline extend"),
                    layout: &self.extend.get_bind_group_layout(0),
                    entries: &[
                        entry(0, knots.as_entire_binding()),
                        entry(1, curves.as_entire_binding()),
                        entry(2, bases.as_entire_binding()),
                        entry(3, params.slot(&params_buf, 0)),
                        entry(5, points.as_entire_binding()),
                        entry(10, blocks.as_entire_binding()),
                    ],
                });
                (group, shape)
            });
        Ok(Inputs {
            knots,
            curves,
            blocks,
            bases,
            extended,
            extend,
            knot_count: batch.knots().len(),
            _extend_params: params_buf,
        })
    }

    /// Records the tessellation of `batch` into the caller's encoder, as one compute pass: the
    /// extended knot sequences first, then one dispatch per output window.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, batch: &GpuBatch) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("matspline tessellate"),
            timestamp_writes: None,
        });
        self.encode_pass(&mut pass, batch);
    }

    /// Records the tessellation into a compute pass the caller has begun (to time it, say).
    pub fn encode_pass(&self, pass: &mut wgpu::ComputePass<'_>, batch: &GpuBatch) {
        batch.inputs.encode_extend(pass, &self.extend);
        pass.set_pipeline(&batch.pipeline);
        for (group, [x, y, z]) in &batch.dispatches {
            // One dispatch per output window; the shader offsets its writes by the window's start.
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(*x, *y, *z);
        }
    }

    /// Tessellates `batch` now: encodes, submits and waits until the vertices are written.
    pub fn run(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        batch: &GpuBatch,
    ) -> Result<(), GpuError> {
        scoped(device, || {
            let mut encoder = device.create_command_encoder(&Default::default());
            self.encode(&mut encoder, batch);
            queue.submit([encoder.finish()]);
        })?;
        wait(device)
    }

    /// Uploads, tessellates and reads back in one call: the convenience path of the command line.
    pub fn tessellate(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        batch: &Batch,
    ) -> Result<Vec<Vertex>, GpuError> {
        let gpu = self.upload(device, batch)?;
        self.run(device, queue, &gpu)?;
        gpu.read_vertices(device, queue)
    }
}

fn entry(binding: u32, resource: wgpu::BindingResource<'_>) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource }
}

/// Blocks until the device has finished all submitted work.
pub(crate) fn wait(device: &wgpu::Device) -> Result<(), GpuError> {
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map(|_| ())
        .map_err(|e| GpuError::Poll(e.to_string()))
}

/// Maps a `MAP_READ` buffer (after its copy was submitted), hands its bytes to `f`, and unmaps it.
pub(crate) fn read_mapped<T>(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    f: impl FnOnce(&[u8]) -> T,
) -> Result<T, GpuError> {
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    wait(device)?;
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

impl GpuBatch {
    /// The output: `vertex_count()` records of DESIGN.md's 32-byte layout, usable as a vertex buffer.
    pub fn vertices(&self) -> &wgpu::Buffer {
        &self.vertices
    }

    /// How many vertices the output holds.
    pub fn vertex_count(&self) -> u64 {
        self.vertex_count
    }

    /// The output and its vertex count together.
    pub fn tessellated(&self) -> Tessellated<'_> {
        Tessellated {
            buffer: &self.vertices,
            vertex_count: self.vertex_count,
        }
    }

    /// Replaces the knots (same curves, same counts: an animated groom) before the next tessellation.
    pub fn write_knots(&self, queue: &wgpu::Queue, knots: &[Vec4]) -> Result<(), GpuError> {
        self.inputs.write_knots(queue, knots)
    }

    /// Copies the output back to host memory (waits for the GPU).
    pub fn read_vertices(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<Vertex>, GpuError> {
        let bytes = self.vertex_count * Vertex::SIZE as u64;
        if bytes == 0 {
            return Ok(Vec::new());
        }
        let staging = scoped(device, || {
            // A mappable copy of the output, kept for the next read-back.
            let staging = self.staging.get_or_init(|| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("matspline read-back"),
                    size: bytes,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            });
            let mut encoder = device.create_command_encoder(&Default::default());
            encoder.copy_buffer_to_buffer(&self.vertices, 0, staging, 0, bytes);
            queue.submit([encoder.finish()]);
            staging
        })?;
        read_mapped(device, staging, bytemuck::pod_collect_to_vec)
    }
}

/// Dispatch parameters, one 256-byte-aligned uniform slot per dispatch, and the 2D shape of each.
pub(crate) struct Params {
    bytes: Vec<u8>,
    stride: usize,
    per_row: u32,
}

impl Params {
    pub(crate) fn new(limits: &wgpu::Limits, slots: usize) -> Params {
        let stride =
            (limits.min_uniform_buffer_offset_alignment as usize).max(size_of::<DispatchParams>());
        Params {
            bytes: vec![0; stride * slots.max(1)],
            stride,
            per_row: limits.max_compute_workgroups_per_dimension.max(1),
        }
    }

    /// Fills slot `n` for `count` invocations from `first`, returning the workgroup grid: more
    /// workgroups than one dimension holds become a second dimension.
    pub(crate) fn put(
        &mut self,
        n: usize,
        first: u64,
        count: u64,
        window_vertex: u64,
        workgroup: u32,
    ) -> [u32; 3] {
        let shape = grid(count, workgroup, self.per_row);
        let p = DispatchParams {
            first_segment: first as u32,
            segment_count: count as u32,
            window_vertex: window_vertex as u32,
            row_pitch: shape[0] * workgroup,
        };
        self.bytes[n * self.stride..][..size_of::<DispatchParams>()]
            .copy_from_slice(bytemuck::bytes_of(&p));
        shape
    }

    /// One slot per dispatch of `plan`, and each dispatch's workgroup grid.
    pub(crate) fn for_plan(
        limits: &wgpu::Limits,
        plan: &[crate::gpu::batch::Dispatch],
        workgroup: u32,
    ) -> (Params, Vec<[u32; 3]>) {
        let mut params = Params::new(limits, plan.len());
        let shapes = plan
            .iter()
            .enumerate()
            .map(|(n, d)| {
                params.put(
                    n,
                    d.first_segment,
                    d.segment_count,
                    d.window_vertex,
                    workgroup,
                )
            })
            .collect();
        (params, shapes)
    }

    pub(crate) fn buffer(&self, device: &wgpu::Device, label: &str) -> wgpu::Buffer {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: &self.bytes,
            usage: wgpu::BufferUsages::UNIFORM,
        })
    }

    pub(crate) fn slot<'a>(&self, buffer: &'a wgpu::Buffer, n: usize) -> wgpu::BindingResource<'a> {
        wgpu::BindingResource::Buffer(wgpu::BufferBinding {
            buffer,
            offset: (n * self.stride) as u64,
            size: wgpu::BufferSize::new(size_of::<DispatchParams>() as u64),
        })
    }
}
