//! The GPU tessellator: the compute pipelines, compiled once per device, that evaluate a [`Batch`] into a vertex buffer an app can draw.
//!
//! [`Tessellator::new`] checks the device against [`Tessellator::required_limits`] and compiles
//! the pipelines once (a clone shares them: an app and the crate's renderers can hold one each).
//! [`Tessellator::upload`] (in `curves.rs`) turns a batch into a [`crate::GpuCurves`], whatever
//! its sampling; this file holds what every upload plans with: the device's limits, the
//! options, the specialised `main` pipelines and the adaptive ones. Nothing here blocks: wgpu's
//! validation and out-of-memory errors are caught with error scopes that are never waited on,
//! and reported as [`GpuError`]s at once, or by the next call where the backend reports late.

use super::GpuError;
#[cfg(doc)]
use super::batch::Batch;
use super::batch::BatchLimits;
use super::dispatch::init;
use super::pipelines::{self, Pipelines};
use super::scope::{Deferred, scoped};
use crate::spline::Vertex;
use std::sync::{Arc, Mutex, OnceLock};

/// Sample counts up to this get a pipeline of their own, whose loop the shader compiler unrolls.
const SPECIALISE_UP_TO: u32 = 64;

/// How a [`Tessellator`] plans its work, and where it keeps its compiled pipelines.
#[derive(Clone, Debug, PartialEq, Eq)]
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
    /// A pipeline cache that every pipeline of this tessellator, and of the renderers made with
    /// it ([`crate::render::Renderer`], the hair renderer), is compiled through: where the
    /// caller made it from the data of an earlier run ([`wgpu::PipelineCache::get_data`]), the
    /// driver skips the compilation it kept. The device must have `Features::PIPELINE_CACHE`
    /// (Vulkan offers it). `None` (the default) leaves caching to the driver. Saving the data,
    /// and trusting it when it is read back, is the caller's: creating a cache from data is
    /// `unsafe` in wgpu, so this crate only uses one it is given.
    pub pipeline_cache: Option<wgpu::PipelineCache>,
}

impl Default for TessellatorOptions {
    fn default() -> Self {
        TessellatorOptions {
            binding_limit: None,
            scan_run: pipelines::SCAN_RUN,
            mapped_output: false,
            pipeline_cache: None,
        }
    }
}

/// The compute pipelines for tessellation on one device; cheap to clone (clones share them).
///
/// ```
/// # if std::env::var_os("MATSPLINE_SKIP_GPU_TESTS").is_some() { return Ok(()); }
/// use matspline::gpu::{Batch, Tessellator, headless};
/// let gpu = headless::device()?;
/// let tessellator = Tessellator::new(&gpu.device)?;
/// // What one batch may hold on this device: Batch::split cuts larger sets of curves.
/// let limits = tessellator.batch_limits();
/// assert!(limits.binding >= 128 << 20);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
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
    adaptive: OnceLock<Pipelines>,
    limits: wgpu::Limits,
    options: TessellatorOptions,
    errors: Deferred,
    /// One zero knot-conditions record: what the extend pass binds for a batch whose curves have
    /// none (its layout has the binding either way).
    no_conditions: wgpu::Buffer,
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
                cache: options.pipeline_cache.as_ref(),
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
            ..self.inner.options.clone()
        };
        self.with(options)
    }

    /// This tessellator with every output window capped at `bytes` (never above the device's
    /// limit), so that tests can exercise the split of large batches on small ones.
    pub fn with_binding_limit(self, bytes: u64) -> Tessellator {
        let options = TessellatorOptions {
            binding_limit: Some(bytes),
            ..self.inner.options.clone()
        };
        self.with(options)
    }

    /// Its options.
    pub fn options(&self) -> TessellatorOptions {
        self.inner.options.clone()
    }

    /// The pipeline cache its pipelines, and its renderers', are compiled through
    /// ([`TessellatorOptions::pipeline_cache`]).
    pub(crate) fn pipeline_cache(&self) -> Option<&wgpu::PipelineCache> {
        self.inner.options.pipeline_cache.as_ref()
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
    pub(crate) fn main_pipeline(
        &self,
        device: &wgpu::Device,
        samples: u32,
    ) -> wgpu::ComputePipeline {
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
                    cache: self.pipeline_cache(),
                })
            })
            .clone()
    }

    /// The adaptive passes (compiled on the first adaptive upload).
    /// Pipelines that failed to build are not kept: the error is returned, and the next call
    /// tries again.
    pub(crate) fn adaptive_pipelines(&self, device: &wgpu::Device) -> Result<&Pipelines, GpuError> {
        if let Some(p) = self.inner.adaptive.get() {
            return Ok(p);
        }
        let made = scoped(device, self.errors(), || {
            Pipelines::new(
                device,
                &self.inner.module,
                &self.inner.extend,
                self.inner.options.scan_run,
                self.pipeline_cache(),
            )
        })?;
        // Another thread may have made them meanwhile: either set is as good.
        Ok(self.inner.adaptive.get_or_init(|| made))
    }

    /// The `extend` pipeline, which every upload's inputs bind.
    pub(crate) fn extend_pipeline(&self) -> &wgpu::ComputePipeline {
        &self.inner.extend
    }

    /// One zero knot-conditions record, for batches whose curves have none.
    pub(crate) fn no_conditions(&self) -> &wgpu::Buffer {
        &self.inner.no_conditions
    }

    /// The dispatch-window limits: vertices per binding and the offset alignment in vertices.
    pub(crate) fn window(&self) -> (u64, u64) {
        let size = Vertex::SIZE as u64;
        let limits = &self.inner.limits;
        let align = (limits.min_storage_buffer_offset_alignment as u64 / size).max(1);
        let binding = self.binding().min(limits.max_buffer_size);
        (binding / size, align)
    }
}
