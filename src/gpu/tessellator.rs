//! The GPU tessellator: compute pipelines that evaluate a [`Batch`] into a vertex buffer an app can draw.
//!
//! [`Tessellator::new`] checks the device against [`Tessellator::required_limits`] and compiles
//! the pipelines once (a clone shares them: an app and the crate's renderers can hold one each).
//! [`Tessellator::upload`] turns a batch into a [`GpuBatch`], whose buffers are made once and can
//! be tessellated again every frame after new knots ([`GpuBatch::write_knots`], per curve or per
//! range too), by recording into the app's encoder ([`Tessellator::encode`]). Nothing here
//! blocks but the conveniences that say so ([`Tessellator::run`], [`GpuBatch::read_vertices`]):
//! wgpu's validation and out-of-memory errors are caught with error scopes that are never waited
//! on, and reported as [`GpuError`]s at once, or by the next call where the backend reports late.

use super::batch::{Batch, BatchLimits};
use super::dispatch::{Params, entry, init, storage};
use super::knots::{Knot, checked};
use super::readback::{read_chunks, wait};
use super::records::{EXTEND_WORKGROUP, KNOT_CONDITIONS_BINDING, RESTART, WORKGROUP};
use super::scope::{Deferred, scoped};
use super::{GpuError, adaptive};
use crate::spline::Vertex;
use glam::Vec4;
use std::ops::Range;
use std::sync::{Arc, Mutex, OnceLock};

/// Sample counts up to this get a pipeline of their own, whose loop the shader compiler unrolls.
const SPECIALISE_UP_TO: u32 = 64;

/// How a [`Tessellator`] plans its work.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct TessellatorOptions {
    /// The largest window of an output bound per dispatch, bytes; `None` for the device's
    /// `max_storage_buffer_binding_size`. Smaller values split outputs into more windows (tests
    /// use it to exercise the split on small batches).
    pub binding_limit: Option<u64>,
    /// Values each invocation of the adaptive path's prefix sum adds up serially, from 1 to
    /// 4 096 (32 by default): a workgroup scans 256 times that many, longer inputs in levels.
    pub scan_run: u32,
    /// Outputs made mappable (`MAP_READ`), so that reading them back maps them in place instead
    /// of copying them through a staging buffer: for adapters whose memory is the host's (CPU
    /// and integrated GPUs), where it saves a copy of the whole output. The device must have
    /// `Features::MAPPABLE_PRIMARY_BUFFERS`; on a discrete GPU a mappable buffer may live in
    /// slower memory, so it is off by default ([`crate::gpu::headless::Headless::tessellator_options`]
    /// turns it on where it pays).
    pub mapped_output: bool,
}

impl Default for TessellatorOptions {
    fn default() -> Self {
        TessellatorOptions {
            binding_limit: None,
            scan_run: adaptive::SCAN_RUN,
            mapped_output: false,
        }
    }
}

/// The compute pipelines for tessellation on one device; cheap to clone (clones share them).
#[derive(Clone, Debug)]
pub struct Tessellator {
    inner: Arc<Inner>,
}

#[derive(Debug)]
struct Inner {
    module: wgpu::ShaderModule,
    extend: wgpu::ComputePipeline,
    /// `main` specialised for each sample count met so far (`SAMPLES` in the shader): a constant
    /// loop count lets the shader compiler unroll, worth 5% on lavapipe.
    specialised: Mutex<std::collections::HashMap<u32, wgpu::ComputePipeline>>,
    /// The adaptive passes, made on first use.
    adaptive: OnceLock<adaptive::Pipelines>,
    limits: wgpu::Limits,
    options: TessellatorOptions,
    errors: Deferred,
    /// One zero knot-conditions record: what the extend pass binds for a batch whose curves have
    /// none (its layout has the binding either way).
    no_conditions: wgpu::Buffer,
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
    /// Each curve's knots.
    pub(crate) curve_knots: Vec<Range<u32>>,
    knot_count: usize,
    /// The largest coordinate a written knot may have ([`Batch::knot_bound`]).
    knot_bound: f32,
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

/// An index buffer that draws every curve of a batch as one line strip in one draw: each curve's
/// vertices, then [`RESTART`] (use `PrimitiveTopology::LineStrip` with
/// `strip_index_format: Some(IndexFormat::Uint32)`).
#[derive(Debug)]
pub struct StripIndices {
    /// The `INDEX` buffer of `u32`s.
    pub buffer: wgpu::Buffer,
    /// How many indices it holds: every vertex and one restart a curve.
    pub count: u32,
}

/// A batch resident on the GPU: its input buffers, the output vertex buffer and one bind group per
/// dispatch of its plan.
#[derive(Debug)]
pub struct GpuBatch {
    inputs: Inputs,
    vertices: wgpu::Buffer,
    vertex_count: u64,
    ranges: Vec<Range<u32>>,
    pipeline: wgpu::ComputePipeline,
    dispatches: Vec<(wgpu::BindGroup, [u32; 3])>,
    errors: Deferred,
}

/// Checks `have` against `needed`, limit by limit: the first that falls short, by name.
pub(crate) fn check_limits(have: &wgpu::Limits, needed: &wgpu::Limits) -> Result<(), GpuError> {
    let mut short = None;
    needed.check_limits_with_fail_fn(have, true, |limit, needed, have| {
        short = Some(GpuError::Limit {
            limit,
            needed,
            have,
        });
    });
    short.map_or(Ok(()), Err)
}

impl Tessellator {
    /// The limits a device must have for every pipeline of the crate (the tessellator, adaptive
    /// tessellation, ribbons and the renderers): WebGPU's downlevel defaults, with 8 storage
    /// buffers a shader stage (the adaptive writes bind 8). Larger limits (the adapter's own)
    /// let larger batches go in one piece; any device whose limits are at least these works.
    pub fn required_limits() -> wgpu::Limits {
        wgpu::Limits {
            max_storage_buffers_per_shader_stage: 8,
            ..wgpu::Limits::downlevel_defaults()
        }
    }

    /// The device features the crate needs: none.
    pub fn required_features() -> wgpu::Features {
        wgpu::Features::empty()
    }

    /// The downlevel capabilities the crate needs: compute shaders; storage buffers read in
    /// vertex shaders (the curve renderer's lines and dots); indirect draws (the ribbons' and
    /// adaptive batches' draws, which the hair renderer uses). A `wgpu::Device` does not say what
    /// its adapter can do, so [`Tessellator::new`] cannot check these:
    /// [`Tessellator::check_adapter`] does, before the device is made.
    pub fn required_downlevel_flags() -> wgpu::DownlevelFlags {
        wgpu::DownlevelFlags::COMPUTE_SHADERS
            | wgpu::DownlevelFlags::VERTEX_STORAGE
            | wgpu::DownlevelFlags::INDIRECT_EXECUTION
    }

    /// Checks that `adapter` can make a device the crate works on: its limits are at least
    /// [`Tessellator::required_limits`] ([`GpuError::Limit`]), and it has
    /// [`Tessellator::required_downlevel_flags`] ([`GpuError::Capability`]).
    pub fn check_adapter(adapter: &wgpu::Adapter) -> Result<(), GpuError> {
        check_limits(&adapter.limits(), &Self::required_limits())?;
        let have = adapter.get_downlevel_capabilities().flags;
        let needed = [
            (wgpu::DownlevelFlags::COMPUTE_SHADERS, "run compute shaders"),
            (
                wgpu::DownlevelFlags::VERTEX_STORAGE,
                "read storage buffers in vertex shaders",
            ),
            (wgpu::DownlevelFlags::INDIRECT_EXECUTION, "draw indirectly"),
        ];
        match needed.iter().find(|(flag, _)| !have.contains(*flag)) {
            Some((_, what)) => Err(GpuError::Capability(what)),
            None => Ok(()),
        }
    }

    /// Checks `device` against [`Tessellator::required_limits`] and compiles the pipelines, with
    /// the default options. Creates no instance, adapter or device, and does not block.
    pub fn new(device: &wgpu::Device) -> Result<Tessellator, GpuError> {
        Self::with_options(device, TessellatorOptions::default())
    }

    /// [`Tessellator::new`] with options.
    pub fn with_options(
        device: &wgpu::Device,
        options: TessellatorOptions,
    ) -> Result<Tessellator, GpuError> {
        let limits = device.limits();
        check_limits(&limits, &Self::required_limits())?;
        if options.mapped_output
            && !device
                .features()
                .contains(wgpu::Features::MAPPABLE_PRIMARY_BUFFERS)
        {
            return Err(GpuError::Capability(
                "map its output buffers (mapped_output needs Features::MAPPABLE_PRIMARY_BUFFERS)",
            ));
        }
        let options = TessellatorOptions {
            scan_run: options.scan_run.clamp(1, 4096),
            ..options
        };
        let errors = Deferred::default();
        let (module, extend, no_conditions) = scoped(device, &errors, || {
            let module =
                crate::shaders::module(device, "matspline tessellate", crate::shaders::TESSELLATE);
            let extend = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("matspline extend"),
                layout: None,
                module: &module,
                entry_point: Some("extend"),
                compilation_options: Default::default(),
                cache: None,
            });
            let no_conditions = init(
                device,
                "matspline no knot conditions",
                &[0; 32],
                wgpu::BufferUsages::STORAGE,
            );
            (module, extend, no_conditions)
        })?;
        Ok(Tessellator {
            inner: Arc::new(Inner {
                module,
                extend,
                specialised: Default::default(),
                adaptive: OnceLock::new(),
                limits,
                options,
                errors,
                no_conditions,
            }),
        })
    }

    /// This tessellator with other options: a new one (its clones keep the old), sharing the
    /// compiled shader. Batches uploaded before keep the options they were made with.
    fn with(&self, options: TessellatorOptions) -> Tessellator {
        let i = &self.inner;
        Tessellator {
            inner: Arc::new(Inner {
                module: i.module.clone(),
                extend: i.extend.clone(),
                specialised: Default::default(),
                adaptive: OnceLock::new(),
                limits: i.limits.clone(),
                options: TessellatorOptions {
                    scan_run: options.scan_run.clamp(1, 4096),
                    ..options
                },
                errors: Deferred::default(),
                no_conditions: i.no_conditions.clone(),
            }),
        }
    }

    /// This tessellator with the adaptive prefix sum's run set to `run` (see
    /// [`TessellatorOptions::scan_run`]).
    pub fn with_scan_run(self, run: u32) -> Tessellator {
        let options = TessellatorOptions {
            scan_run: run,
            ..self.inner.options
        };
        self.with(options)
    }

    /// This tessellator with every output window capped at `bytes` (never above the device's
    /// limit), so that tests can exercise the split of large batches on small ones.
    pub fn with_binding_limit(self, bytes: u64) -> Tessellator {
        let options = TessellatorOptions {
            binding_limit: Some(bytes),
            ..self.inner.options
        };
        self.with(options)
    }

    /// Its options.
    pub fn options(&self) -> TessellatorOptions {
        self.inner.options
    }

    /// The usage of every output buffer it makes: drawn, bound as storage, copied, and mapped
    /// where [`TessellatorOptions::mapped_output`] asks.
    pub(crate) fn output_usage(&self) -> wgpu::BufferUsages {
        let usage = wgpu::BufferUsages::VERTEX
            | wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST;
        if self.inner.options.mapped_output {
            usage | wgpu::BufferUsages::MAP_READ
        } else {
            usage
        }
    }

    /// The device limits it plans with (read from the device by [`Tessellator::new`]).
    pub fn limits(&self) -> &wgpu::Limits {
        &self.inner.limits
    }

    /// What one batch may hold on this device ([`Batch::split`] cuts larger sets of curves).
    pub fn batch_limits(&self) -> BatchLimits {
        BatchLimits {
            binding: self.binding(),
            ..BatchLimits::of(&self.inner.limits)
        }
    }

    /// The largest storage binding it uses, bytes.
    pub(crate) fn binding(&self) -> u64 {
        let device = self.inner.limits.max_storage_buffer_binding_size;
        self.inner
            .options
            .binding_limit
            .map_or(device, |b| b.min(device))
    }

    /// Errors of earlier calls whose error scopes had not yet reported (never, on native
    /// backends): checked at the start of every call that makes something (`upload*`, the
    /// blocking runs), and here on demand. Recording (`encode*`) and knot writes check nothing:
    /// they cannot return an error to a frame that is being recorded.
    pub fn check_errors(&self) -> Result<(), GpuError> {
        self.inner.errors.check()
    }

    pub(crate) fn errors(&self) -> &Deferred {
        &self.inner.errors
    }

    /// `main` for `samples` samples per segment, compiled on first use (about 40 ms on lavapipe).
    /// Counts above [`SPECIALISE_UP_TO`] share one pipeline that reads the count at run time.
    fn main_pipeline(&self, device: &wgpu::Device, samples: u32) -> wgpu::ComputePipeline {
        let samples = if samples <= SPECIALISE_UP_TO {
            samples
        } else {
            0
        };
        let mut cache = self
            .inner
            .specialised
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        cache
            .entry(samples)
            .or_insert_with(|| {
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("matspline tessellate"),
                    layout: None,
                    module: &self.inner.module,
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

    /// The adaptive passes (compiled on the first adaptive upload).
    /// Pipelines that failed to build are not kept: the error is returned, and the next call
    /// tries again.
    pub(crate) fn adaptive_pipelines(
        &self,
        device: &wgpu::Device,
    ) -> Result<&adaptive::Pipelines, GpuError> {
        if let Some(p) = self.inner.adaptive.get() {
            return Ok(p);
        }
        let made = scoped(device, self.errors(), || {
            adaptive::Pipelines::new(
                device,
                &self.inner.module,
                &self.inner.extend,
                self.inner.options.scan_run,
            )
        })?;
        // Another thread may have made them meanwhile: either set is as good.
        Ok(self.inner.adaptive.get_or_init(|| made))
    }

    /// The dispatch-window limits: vertices per binding and the offset alignment in vertices.
    pub(crate) fn window(&self) -> (u64, u64) {
        let size = Vertex::SIZE as u64;
        let limits = &self.inner.limits;
        let align = (limits.min_storage_buffer_offset_alignment as u64 / size).max(1);
        let binding = self.binding().min(limits.max_buffer_size);
        (binding / size, align)
    }

    /// Uploads `batch`: creates its buffers (the output with usage `VERTEX | STORAGE | COPY_SRC |
    /// COPY_DST`) and the bind groups of its dispatch plan. Nothing is dispatched yet, and nothing
    /// waits.
    pub fn upload(&self, device: &wgpu::Device, batch: &Batch) -> Result<GpuBatch, GpuError> {
        let bytes = batch.output_bytes();
        let max = self.inner.limits.max_buffer_size;
        if bytes > max {
            return Err(GpuError::TooLarge { bytes, max });
        }
        let (window, align) = self.window();
        let plan = batch.plan(window, align)?;
        let (params, shapes) = Params::for_plan(&self.inner.limits, &plan, WORKGROUP);
        let inputs = self.upload_inputs(device, batch)?;
        scoped(device, self.errors(), || {
            let params_buf = params.buffer(device, "matspline dispatch params");
            let vertices = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("matspline vertices"),
                size: bytes.max(Vertex::SIZE as u64),
                usage: self.output_usage(),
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
            (vertices, pipeline, dispatches)
        })
        .map(|(vertices, pipeline, dispatches)| GpuBatch {
            inputs,
            vertices,
            vertex_count: batch.vertex_count(),
            ranges: batch.curve_ranges(),
            pipeline,
            dispatches,
            errors: self.errors().clone(),
        })
    }

    /// Uploads a batch's inputs and prepares its extend pass: shared by uniform and adaptive
    /// tessellation. Inputs larger than one storage binding are an error ([`Batch::split`]
    /// makes batches that are not).
    pub(crate) fn upload_inputs(
        &self,
        device: &wgpu::Device,
        batch: &Batch,
    ) -> Result<Inputs, GpuError> {
        let binding = self.inner.limits.max_storage_buffer_binding_size;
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
        let mut params = Params::new(&self.inner.limits, 1);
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
                        layout: &self.inner.extend.get_bind_group_layout(0),
                        entries: &[
                            entry(0, knots.as_entire_binding()),
                            entry(1, curves.as_entire_binding()),
                            entry(2, bases.as_entire_binding()),
                            entry(3, params.slot(&params_buf, 0)),
                            entry(5, points.as_entire_binding()),
                            entry(10, blocks.as_entire_binding()),
                            entry(
                                KNOT_CONDITIONS_BINDING,
                                conditions
                                    .as_ref()
                                    .unwrap_or(&self.inner.no_conditions)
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

    /// Records the tessellation of `batch` into the caller's encoder, as one compute pass: the
    /// extended knot sequences first, then one dispatch per output window.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, batch: &GpuBatch) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("matspline tessellate"),
            timestamp_writes: None,
        });
        self.encode_pass(&mut pass, batch);
    }

    /// Records the tessellation into a compute pass the caller has begun (to time it, or to put
    /// other dispatches of its own after it).
    pub fn encode_pass(&self, pass: &mut wgpu::ComputePass<'_>, batch: &GpuBatch) {
        batch.inputs.encode_extend(pass, &self.inner.extend);
        pass.set_pipeline(&batch.pipeline);
        for (group, [x, y, z]) in &batch.dispatches {
            // One dispatch per output window; the shader offsets its writes by the window's start.
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(*x, *y, *z);
        }
    }

    /// Tessellates `batch` now: encodes, submits and waits until the vertices are written.
    /// Blocks: a convenience for tools and tests.
    pub fn run(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        batch: &GpuBatch,
    ) -> Result<(), GpuError> {
        scoped(device, self.errors(), || {
            let mut encoder = device.create_command_encoder(&Default::default());
            self.encode(&mut encoder, batch);
            queue.submit([encoder.finish()]);
        })?;
        wait(device)
    }

    /// Uploads, tessellates and reads back in one call. Blocks.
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

impl GpuBatch {
    /// The output: [`GpuBatch::vertex_count`] records of the 32-byte [`Vertex`] layout, usable as
    /// a vertex buffer ([`Vertex::LAYOUT`]).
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

    /// How many curves the batch has.
    pub fn curve_count(&self) -> usize {
        self.ranges.len()
    }

    /// Every curve's vertices in the output, in order: `draw(range, 0..1)` draws curve `c` as
    /// a line strip.
    pub fn curve_ranges(&self) -> &[Range<u32>] {
        &self.ranges
    }

    /// The knot buffer (`STORAGE | COPY_DST`, `f32` 4-vectors, curve after curve), for apps that
    /// copy knots into it themselves ([`crate::Batch::curve_knots`] says where each curve's are).
    pub fn knots(&self) -> &wgpu::Buffer {
        &self.inputs.knots
    }

    /// Replaces every knot (the same count: an animated groom) before the next tessellation.
    /// Takes [`Vec4`], `[f32; 4]` or [`glam::DVec4`]; each must be a finite `f32`.
    pub fn write_knots<K: Knot>(&self, queue: &wgpu::Queue, knots: &[K]) -> Result<(), GpuError> {
        self.inputs.write_all(queue, knots)
    }

    /// Replaces curve `curve`'s knots (its own count).
    pub fn write_curve_knots<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        curve: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        self.inputs.write_curve(queue, curve, knots)
    }

    /// Replaces `knots.len()` knots of the batch from knot `first` (knots are numbered curve
    /// after curve, [`crate::Batch::curve_knots`]).
    pub fn write_knot_range<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        first: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        self.inputs.write_range(queue, first, knots)
    }

    /// Records the same write into the caller's encoder, through its staging belt, so that it is
    /// ordered with the caller's other commands (finish the belt before submitting, as wgpu's
    /// `StagingBelt` asks).
    pub fn encode_knot_range<K: Knot>(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        belt: &mut wgpu::util::StagingBelt,
        first: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        self.inputs.encode_range(encoder, belt, first, knots)
    }

    /// An index buffer (`INDEX | COPY_SRC`) that draws every curve as a line strip in one
    /// `draw_indexed` (made now; the batch does not keep it).
    pub fn strip_indices(&self, device: &wgpu::Device) -> Result<StripIndices, GpuError> {
        let mut indices = Vec::with_capacity(self.vertex_count as usize + self.ranges.len());
        for r in &self.ranges {
            indices.extend(r.clone());
            indices.push(RESTART);
        }
        let count = u32::try_from(indices.len()).map_err(|_| GpuError::TooLarge {
            bytes: indices.len() as u64 * 4,
            max: u32::MAX as u64 * 4,
        })?;
        scoped(device, &self.errors, || StripIndices {
            buffer: init(
                device,
                "matspline strip indices",
                bytemuck::cast_slice(&indices),
                wgpu::BufferUsages::INDEX | wgpu::BufferUsages::COPY_SRC,
            ),
            count,
        })
    }

    /// One `wgpu::util::DrawIndirectArgs` per curve (its vertices as one draw), in an
    /// `INDIRECT | STORAGE | COPY_SRC` buffer made now: `draw_indirect(&buffer, 16·c)` draws curve `c`, and
    /// `multi_draw_indirect` all of them where the device has it.
    pub fn draw_args(&self, device: &wgpu::Device) -> Result<wgpu::Buffer, GpuError> {
        let args: Vec<wgpu::util::DrawIndirectArgs> = self
            .ranges
            .iter()
            .map(|r| wgpu::util::DrawIndirectArgs {
                vertex_count: r.len() as u32,
                instance_count: 1,
                first_vertex: r.start,
                first_instance: 0,
            })
            .collect();
        scoped(device, &self.errors, || {
            init(
                device,
                "matspline draw args",
                bytemuck::cast_slice(&args),
                wgpu::BufferUsages::INDIRECT
                    | wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC,
            )
        })
    }

    /// Copies the output back to host memory. Blocks (waits for the GPU); the staging buffer is
    /// made for the copy (at most 64 MiB at a time) and dropped after.
    pub fn read_vertices(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<Vertex>, GpuError> {
        let mut out = vec![Vertex::default(); self.vertex_count as usize];
        self.read_vertices_into(device, queue, &mut out)?;
        Ok(out)
    }

    /// Copies the output into `out`, which must hold [`GpuBatch::vertex_count`] vertices (an
    /// app's reused buffer). Blocks.
    pub fn read_vertices_into(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        out: &mut [Vertex],
    ) -> Result<(), GpuError> {
        if out.len() as u64 != self.vertex_count {
            return Err(GpuError::OutputLength {
                expected: self.vertex_count,
                found: out.len(),
            });
        }
        let bytes: &mut [u8] = bytemuck::cast_slice_mut(out);
        let mut at = 0;
        read_chunks(
            device,
            queue,
            &self.vertices,
            0,
            bytes.len() as u64,
            Vertex::SIZE as u64,
            |b| {
                bytes[at..at + b.len()].copy_from_slice(b);
                at += b.len();
            },
        )
    }

    /// Hands the output to `f` in order, a piece at a time (whole vertices, at most 64 MiB at
    /// once), so that an output larger than host memory can stream to a file. Blocks.
    pub fn read_vertices_with(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mut f: impl FnMut(&[Vertex]),
    ) -> Result<(), GpuError> {
        let bytes = self.vertex_count * Vertex::SIZE as u64;
        read_chunks(
            device,
            queue,
            &self.vertices,
            0,
            bytes,
            Vertex::SIZE as u64,
            |b| f(bytemuck::cast_slice(b)),
        )
    }
}
