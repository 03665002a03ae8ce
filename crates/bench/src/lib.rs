//! The throughput benchmark: GPU tessellation, its store ceiling, the CPU reference, the peers and this
//! machine's memory write bandwidth, on the same curves, in one run.
//!
//! Every row tessellates one open curve of `segments` segments (uniform B-spline or Catmull-Rom
//! through a deterministic 3D helix) at 16 samples per segment into the crate's 32-byte vertices
//! (position and tangent), so every row writes the same `(n·16 + 1)·32` bytes. Times are medians
//! of several runs after a warm-up; pipelines and buffers are created once per size and reused.
//! Rows:
//!
//! - `gpu`: our tessellation on the adapter, output left on the device; once timed by timestamp
//!   queries around the compute pass (`timing: "timestamp"`, where the adapter has them) and once
//!   by the wall clock around submit and wait (`timing: "wall"`).
//! - `gpu+readback`: the same plus every vertex delivered into a host `Vec` the caller reuses
//!   (`read_vertices_into`); `gpu+mapped`: the same with the vertices handed to the caller where
//!   they lie (`read_vertices_with`: mapped in place where the outputs are mappable, else through
//!   a staging copy), nothing copied into a `Vec`.
//! - `cli-bin`, `cli-csv` (and `-cpu`), `cli-hair`: whole commands, `tessellate` on a knot file of
//!   the helix and the default `hair` picture, from spawn to exit, with their peak memory (see
//!   `cli.rs`; with `--baseline PATH`, another build's too).
//! - `usd-load`, `usd-tessellate`: a groom read from a USD stage and tessellated, and the same
//!   curves tessellated alone (see `usd.rs`).
//! - `gpu-store-ceiling`: `shaders/store_ceiling.wgsl`, the same dispatch shape and bytes with no
//!   loads and no arithmetic: what the adapter can store at all.
//! - `cpu-reference`: our `f64` reference evaluator writing the same records, one thread.
//! - with the `peers` feature, the peers (`bench_peers`), in host memory and `+upload`.
//! - `hair`: a procedural groom ([`matspline::hair::procedural`], 12 knots a strand, pinned
//!   Catmull-Rom) at [`HAIR_SAMPLES`] samples per segment, through tessellation and camera-facing
//!   ribbon expansion ([`matspline::gpu::ribbons`]) in one compute pass, as `matspline hair` runs them. Its
//!   `segments` are all the strands' segments, `strands` and `knots` say how many of each, and its
//!   `bytes` are what it really writes: 32 bytes a vertex, two 48-byte ribbon vertices and two
//!   4-byte indices, and a restart index a strand.
//! - `hair-adaptive`: the same groom within [`HAIR_TOLERANCE_PX`] pixels of `matspline hair`'s
//!   default picture (each strand at its own tolerance; `tolerance` is the finest, in world
//!   units, `samples: 0`), through the whole adaptive path (counts, scan, the total read back,
//!   the writes) and the ribbons, by the wall clock; `hair-adaptive-animated`, the same with the
//!   knots swaying between two poses from run to run and ribbons that follow the batch, a frame
//!   of an animated groom recorded as an app records it: knots uploaded, the adaptive run and the
//!   ribbons in one submission, nothing read back (the buffers hold the larger pose, counted on
//!   the CPU).
//!
//! `memory_write_bytes_per_s` is a two-thread fill of a 512 MiB host buffer, the machine's limit
//! for writing memory at all, measured in the same run.

use matspline::gpu::headless::Headless;
use matspline::gpu::ribbons::{Eye, Facing, GpuRibbons, RibbonError, RibbonVertex, Ribbons};
use matspline::hair::{GroomOptions, HairScene, procedural};
use matspline::low_level;
use matspline::spline::reference;
use matspline::wgpu;
use matspline::{Basis, Batch, GpuError, Tessellator, UploadOptions, Vertex};
use std::time::Instant;
use wgpu::util::DeviceExt;

mod cli;
mod peers;
mod per_knot;
mod usd;
mod workload;

pub use workload::workload;

/// The largest size at which `cpu-reference` is measured.
pub const REFERENCE_MAX_SEGMENTS: u64 = 100_000;

/// Samples per segment in every row but `hair`.
pub const SAMPLES: u32 = 16;

/// The `hair-adaptive` row's tolerance, pixels of `matspline hair`'s default 1200 × 900 picture.
pub const HAIR_TOLERANCE_PX: f32 = 0.25;

/// Samples per segment of the `hair` row, as `matspline hair` draws by default.
pub const HAIR_SAMPLES: u32 = 4;

/// One measurement.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Row {
    /// `gpu`, `gpu+readback`, `gpu-store-ceiling`, `cpu-reference`, or a peer's crate name.
    pub name: String,
    /// `bspline` or `catmull-rom`.
    pub basis: &'static str,
    /// Segments tessellated per run.
    pub segments: u64,
    /// Samples per segment.
    pub samples: u32,
    /// Vertices written per run.
    pub vertices: u64,
    /// Bytes written per run (32 per vertex).
    pub bytes: u64,
    /// The median time of a run, seconds.
    pub median_s: f64,
    /// `vertices / median_s`.
    pub vertices_per_s: f64,
    /// `bytes / median_s`.
    pub bytes_per_s: f64,
    /// How the run was timed: `timestamp` (GPU timestamp queries) or `wall`.
    pub timing: &'static str,
    /// For adaptive rows, the tolerance (world units; `samples` is then 0 and `vertices` what the
    /// tolerance produced).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Strands in the run (the `hair` row only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub strands: Option<u64>,
    /// Knots in the run (the `hair` row only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub knots: Option<u64>,
    /// The command's peak resident memory, bytes, the largest over the runs (the `cli-*` rows,
    /// where the system reports it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_rss_bytes: Option<u64>,
}

/// The whole benchmark.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Report {
    /// The wgpu adapter's name.
    pub adapter: String,
    /// The adapter's driver and its version.
    pub driver: String,
    /// Writing host memory with two threads (a 512 MiB fill), bytes per second.
    pub memory_write_bytes_per_s: f64,
    /// The same with one thread.
    pub memory_write_bytes_per_s_one_thread: f64,
    /// The measurements.
    pub rows: Vec<Row>,
}

/// What to measure.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Segment counts for the GPU rows.
    pub gpu_sizes: Vec<u64>,
    /// Segment counts for the CPU rows (ours and the peers').
    pub cpu_sizes: Vec<u64>,
    /// Segment counts for `gpu+readback`.
    pub readback_sizes: Vec<u64>,
    /// Segment counts and tolerances of the adaptive rows.
    pub adaptive: Vec<(u64, f64)>,
    /// Timed runs per row, after the warm-up.
    pub runs: usize,
    /// Bytes of the memory-bandwidth fill.
    pub fill_bytes: usize,
    /// Strand counts for the `hair` row.
    pub hair_strands: Vec<u64>,
    /// Segments of the knot file the `cli-*` rows tessellate, with `--format bin` and `csv`.
    pub cli_segments: (u64, u64),
    /// Strand counts for the `usd-load` rows.
    pub usd_strands: Vec<u64>,
    /// The `cli-hair` row's strands and picture size.
    pub cli_hair: (usize, u32, u32),
    /// Segment counts for the `gpu-per-knot` rows.
    pub per_knot_sizes: Vec<u64>,
    /// The `matspline` binary whose commands the `cli-*` rows time (the command line passes
    /// itself); without one there are no `cli-*` rows.
    pub program: Option<std::path::PathBuf>,
    /// Another build of matspline whose commands the `cli-*` rows also time, run for run with
    /// this one's (rows `…@baseline`).
    pub baseline: Option<std::path::PathBuf>,
    /// Only this group of rows (see [`GROUPS`]); `None` for all.
    pub only: Option<String>,
}

/// The groups of rows, by the names `Options::only` takes: the uniform GPU rows (with the
/// store ceiling and read-backs), the adaptive rows, the CPU rows (ours and the peers'), the
/// per-knot rows, the hair frame, USD loading and the whole commands.
pub const GROUPS: [&str; 7] = ["gpu", "adaptive", "cpu", "per-knot", "hair", "usd", "cli"];

impl Options {
    /// Whether the rows of `group` (one of [`GROUPS`]) are measured.
    fn wants(&self, group: &str) -> bool {
        debug_assert!(GROUPS.contains(&group));
        self.only.as_deref().is_none_or(|g| g == group)
    }
}

impl Options {
    /// The full benchmark: 1 000 to 10 000 000 segments on the GPU (under two minutes on lavapipe).
    pub fn full() -> Options {
        Options {
            gpu_sizes: vec![1_000, 10_000, 100_000, 1_000_000, 10_000_000],
            cpu_sizes: vec![1_000, 100_000, 1_000_000],
            readback_sizes: vec![100_000, 1_000_000],
            adaptive: vec![(100_000, 1e-4), (100_000, 1e-6), (1_000_000, 1e-5)],
            runs: 5,
            fill_bytes: 512 << 20,
            hair_strands: vec![10_000, 100_000],
            cli_segments: (1_000_000, 100_000),
            usd_strands: vec![10_000],
            cli_hair: (100_000, 1200, 900),
            per_knot_sizes: vec![1_000_000],
            program: None,
            baseline: None,
            only: None,
        }
    }

    /// A few seconds' worth, for smoke tests.
    pub fn quick() -> Options {
        Options {
            gpu_sizes: vec![1_000, 20_000],
            cpu_sizes: vec![1_000],
            readback_sizes: vec![1_000],
            adaptive: vec![(1_000, 1e-5)],
            runs: 3,
            fill_bytes: 16 << 20,
            hair_strands: vec![500],
            cli_segments: (1_000, 1_000),
            usd_strands: vec![200],
            cli_hair: (500, 160, 120),
            per_knot_sizes: vec![20_000],
            program: None,
            baseline: None,
            only: None,
        }
    }
}

/// The two bases measured, by name.
pub fn bases() -> [(&'static str, Basis); 2] {
    [
        ("bspline", Basis::bspline()),
        ("catmull-rom", Basis::catmull_rom()),
    ]
}

/// The median of `samples` (sorted in place).
pub fn median(samples: &mut [f64]) -> f64 {
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// Times `f` `runs` times after one warm-up call and returns the median, seconds.
pub fn time(runs: usize, mut f: impl FnMut()) -> f64 {
    f();
    let mut t: Vec<f64> = (0..runs.max(1))
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    median(&mut t)
}

/// A row from a measurement of `segments` segments.
pub fn row(
    name: &str,
    basis: &'static str,
    segments: u64,
    median_s: f64,
    timing: &'static str,
) -> Row {
    let vertices = segments * SAMPLES as u64 + 1;
    let bytes = vertices * Vertex::SIZE as u64;
    Row {
        name: name.to_string(),
        basis,
        segments,
        samples: SAMPLES,
        vertices,
        bytes,
        median_s,
        vertices_per_s: vertices as f64 / median_s,
        bytes_per_s: bytes as f64 / median_s,
        timing,
        tolerance: None,
        strands: None,
        knots: None,
        peak_rss_bytes: None,
    }
}

/// An adaptive row: `vertices` produced for `tolerance`, `bytes_per_vertex` written each.
pub fn adaptive_row(
    name: &str,
    basis: &'static str,
    segments: u64,
    tolerance: f64,
    vertices: u64,
    bytes_per_vertex: u64,
    median_s: f64,
) -> Row {
    Row {
        name: name.to_string(),
        basis,
        segments,
        samples: 0,
        vertices,
        bytes: vertices * bytes_per_vertex,
        median_s,
        vertices_per_s: vertices as f64 / median_s,
        bytes_per_s: (vertices * bytes_per_vertex) as f64 / median_s,
        timing: "wall",
        tolerance: Some(tolerance),
        strands: None,
        knots: None,
        peak_rss_bytes: None,
    }
}

/// Host memory write bandwidth: `threads` threads filling `bytes` of already-touched memory.
pub fn memory_bandwidth(bytes: usize, threads: usize, runs: usize) -> f64 {
    let mut buf = vec![1u8; bytes];
    let chunk = bytes.div_ceil(threads);
    let mut value = 0u8;
    let t = time(runs, || {
        value = value.wrapping_add(1);
        std::thread::scope(|s| {
            for part in buf.chunks_mut(chunk) {
                s.spawn(move || part.fill(value));
            }
        });
    });
    std::hint::black_box(&buf);
    bytes as f64 / t
}

/// Curves of more vertices than `max_output` bytes run as repeated passes over one smaller batch:
/// the same work, in a buffer the device can hold (lavapipe's largest is 2 GiB).
fn chunking(segments: u64, max_output: u64) -> (u64, u64) {
    let per_segment = SAMPLES as u64 * Vertex::SIZE as u64;
    let max_segments = (max_output / per_segment).max(1);
    let passes = segments.div_ceil(max_segments);
    (segments / passes, passes)
}

/// Blocks until the device has finished all submitted work.
fn wait(device: &wgpu::Device) -> Result<(), GpuError> {
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map(|_| ())
        .map_err(|e| GpuError::Poll(e.to_string()))
}

/// Maps a `MAP_READ` buffer (after its copy was submitted) and hands its bytes to `f`.
fn read_mapped<T>(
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
    let out = f(&slice
        .get_mapped_range()
        .map_err(|e| GpuError::Map(e.to_string()))?);
    buffer.unmap();
    Ok(out)
}

/// GPU timestamps around one compute pass, where the adapter has them.
struct Timestamps {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    period_ns: f64,
}

impl Timestamps {
    fn new(gpu: &Headless) -> Option<Timestamps> {
        let device = &gpu.device;
        if !device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            return None;
        }
        Some(Timestamps {
            set: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("matspline bench timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            }),
            resolve: device.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size: 16,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            read: device.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size: 16,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            period_ns: gpu.queue.get_timestamp_period() as f64,
        })
    }

    fn writes(&self) -> wgpu::ComputePassTimestampWrites<'_> {
        wgpu::ComputePassTimestampWrites {
            query_set: &self.set,
            beginning_of_pass_write_index: Some(0),
            end_of_pass_write_index: Some(1),
        }
    }

    fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.set, 0..2, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.read, 0, 16);
    }

    fn seconds(&self, device: &wgpu::Device) -> Result<f64, GpuError> {
        let ticks: Vec<u64> = read_mapped(device, &self.read, bytemuck::pod_collect_to_vec)?;
        Ok(ticks[1].saturating_sub(ticks[0]) as f64 * self.period_ns * 1e-9)
    }
}

/// Times `passes` repetitions of `record` in one compute pass: (timestamp median, wall median).
fn time_passes(
    gpu: &Headless,
    stamps: Option<&Timestamps>,
    runs: usize,
    mut record: impl FnMut(&mut wgpu::ComputePass<'_>),
) -> Result<(Option<f64>, f64), GpuError> {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let mut gpu_times = Vec::new();
    let mut wall = Vec::new();
    for run in 0..runs + 2 {
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("matspline bench"),
                timestamp_writes: stamps.map(Timestamps::writes),
            });
            record(&mut pass);
        }
        if let Some(s) = stamps {
            s.resolve(&mut encoder);
        }
        let start = Instant::now();
        queue.submit([encoder.finish()]);
        wait(device)?;
        let elapsed = start.elapsed().as_secs_f64();
        if run >= 2 {
            // Two warm-up runs: shader compilation and first-touch of new buffers.
            wall.push(elapsed);
            if let Some(s) = stamps {
                gpu_times.push(s.seconds(device)?);
            }
        }
    }
    let stamp = (!gpu_times.is_empty()).then(|| median(&mut gpu_times));
    Ok((stamp, median(&mut wall)))
}

/// Twin of `struct StoreShape` in `store_ceiling.wgsl` beside this file.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
struct StoreShape {
    samples: u32,
    segments: u32,
    _pad: [u32; 2],
}

/// The store-ceiling kernel's own source; it runs after the crate's shared records
/// ([`low_level::compose`]), as the crate's shaders do.
const STORE_CEILING: &str = include_str!("store_ceiling.wgsl");

/// The store-ceiling kernel composed after the shared records.
fn store_ceiling_source() -> String {
    low_level::compose(STORE_CEILING)
}

/// The store-ceiling kernel's bindings: its own shape, and the tessellator's parameters and output.
const SHAPE_BINDING: u32 = 0;

/// One store-ceiling dispatch: a run of segments of the benchmark's one open curve and the window
/// of the output they write, as the tessellator plans them (each window within one binding, its
/// start aligned).
struct StoreWindow {
    first_segment: u64,
    segment_count: u64,
    window_vertex: u64,
    window_len: u64,
}

/// The windows over `segments` segments of [`SAMPLES`] vertices (and the curve's last one).
fn store_windows(segments: u64, binding: u64, align: u64) -> Vec<StoreWindow> {
    let s = SAMPLES as u64;
    let per_segment = s * Vertex::SIZE as u64;
    // Segments per window: the binding less the final vertex, in whole segments whose starts stay
    // aligned.
    let step = (align / per_segment.min(align).max(1)).max(1);
    let per = ((binding / Vertex::SIZE as u64).saturating_sub(1) / s / step * step).max(1);
    let mut out = Vec::new();
    let mut first = 0;
    while first < segments {
        let count = per.min(segments - first);
        let last = u64::from(first + count == segments);
        out.push(StoreWindow {
            first_segment: first,
            segment_count: count,
            window_vertex: first * s,
            window_len: count * s + last,
        });
        first += count;
    }
    out
}

/// The store-ceiling kernel over the same windows as the tessellator's plan for `batch`.
struct StoreCeiling {
    groups: Vec<(wgpu::BindGroup, [u32; 3])>,
    pipeline: wgpu::ComputePipeline,
    _buffers: Vec<wgpu::Buffer>,
}

impl StoreCeiling {
    fn new(gpu: &Headless, batch: &Batch, output: &wgpu::Buffer) -> Result<StoreCeiling, GpuError> {
        let device = &gpu.device;
        let limits = device.limits();
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("store_ceiling.wgsl"),
            source: wgpu::ShaderSource::Wgsl(store_ceiling_source().into()),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("matspline store ceiling"),
            layout: None,
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        let size = Vertex::SIZE as u64;
        let plan = store_windows(
            batch.segment_count(),
            limits.max_storage_buffer_binding_size,
            limits.min_storage_buffer_offset_alignment as u64,
        );
        let shape = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: None,
            contents: bytemuck::bytes_of(&StoreShape {
                samples: SAMPLES,
                segments: batch.segment_count() as u32,
                _pad: [0; 2],
            }),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let mut buffers = vec![];
        let mut groups = vec![];
        let per_row = limits.max_compute_workgroups_per_dimension;
        for d in &plan {
            let [x, y, _] = low_level::grid(d.segment_count, low_level::WORKGROUP, per_row);
            let params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: None,
                contents: bytemuck::bytes_of(&low_level::DispatchParams {
                    first_segment: d.first_segment as u32,
                    segment_count: d.segment_count as u32,
                    window_vertex: d.window_vertex as u32,
                    row_pitch: x * low_level::WORKGROUP,
                }),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &pipeline.get_bind_group_layout(0),
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: SHAPE_BINDING,
                        resource: shape.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: low_level::PARAMS_BINDING,
                        resource: params.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: low_level::OUT_BINDING,
                        resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                            buffer: output,
                            offset: d.window_vertex * size,
                            size: wgpu::BufferSize::new(d.window_len * size),
                        }),
                    },
                ],
            });
            buffers.push(params);
            groups.push((group, [x, y, 1]));
        }
        buffers.push(shape);
        Ok(StoreCeiling {
            groups,
            pipeline,
            _buffers: buffers,
        })
    }

    fn record(&self, pass: &mut wgpu::ComputePass<'_>) {
        pass.set_pipeline(&self.pipeline);
        for (group, [x, y, z]) in &self.groups {
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(*x, *y, *z);
        }
    }
}

/// Runs the benchmark, reporting each row to `progress` as it is measured.
pub fn run(
    gpu: &Headless,
    options: &Options,
    mut progress: impl FnMut(&Row),
) -> Result<Report, GpuError> {
    let mut rows = Vec::new();
    let mut push = |r: Row| {
        progress(&r);
        rows.push(r);
    };
    let memory = memory_bandwidth(options.fill_bytes, 2, options.runs);
    let memory_one = memory_bandwidth(options.fill_bytes, 1, options.runs);
    let tessellator = gpu.tessellator()?;
    let stamps = Timestamps::new(gpu);
    let limits = gpu.device.limits();
    let bench = Bench {
        gpu,
        tessellator: &tessellator,
        stamps: stamps.as_ref(),
        options,
        max_output: limits.max_buffer_size.min(1 << 30),
    };
    for (name, basis) in bases() {
        if options.wants("gpu") {
            bench.uniform_rows(name, &basis, &mut push)?;
        }
        if options.wants("adaptive") {
            bench.adaptive_rows(name, &basis, &mut push)?;
        }
        if options.wants("cpu") {
            bench.cpu_rows(name, &basis, &mut push)?;
        }
    }
    if options.wants("per-knot") {
        for r in per_knot::rows(
            gpu,
            &tessellator,
            stamps.as_ref(),
            &options.per_knot_sizes,
            options.runs,
        )? {
            push(r);
        }
    }
    if options.wants("hair") {
        for &strands in &options.hair_strands {
            for r in hair_rows(gpu, &tessellator, stamps.as_ref(), strands, options.runs)? {
                push(r);
            }
        }
    }
    if options.wants("usd") {
        for &strands in &options.usd_strands {
            for r in usd::rows(gpu, &tessellator, strands, options.runs)? {
                push(r);
            }
        }
    }
    if options.wants("cli") {
        for r in cli::rows(options)? {
            push(r);
        }
    }
    Ok(Report {
        adapter: gpu.info.name.clone(),
        driver: format!("{} {}", gpu.info.driver, gpu.info.driver_info),
        memory_write_bytes_per_s: memory,
        memory_write_bytes_per_s_one_thread: memory_one,
        rows,
    })
}

/// What every measurement of one benchmark run shares.
struct Bench<'a> {
    gpu: &'a Headless,
    tessellator: &'a Tessellator,
    stamps: Option<&'a Timestamps>,
    options: &'a Options,
    /// The largest output one pass writes; larger sizes are chunked into several passes.
    max_output: u64,
}

impl Bench<'_> {
    /// The uniform rows of one basis at every GPU size: the passes, the store ceiling
    /// (B-spline) and, at read-back sizes, the runs with their read-backs.
    fn uniform_rows(
        &self,
        name: &'static str,
        basis: &Basis,
        push: &mut impl FnMut(Row),
    ) -> Result<(), GpuError> {
        let (gpu, tessellator, options) = (self.gpu, self.tessellator, self.options);
        let (stamps, max_output) = (self.stamps, self.max_output);
        for &n in &options.gpu_sizes {
            let (chunk, passes) = chunking(n, max_output);
            let batch = Batch::uniform(&[workload(basis, chunk)], SAMPLES)?;
            let mut resident =
                tessellator.upload(&gpu.device, &batch, &UploadOptions::uniform())?;
            let (stamp, wall) = time_passes(gpu, stamps, options.runs, |pass| {
                for _ in 0..passes {
                    tessellator.encode_pass(pass, &resident);
                }
            })?;
            let segments = chunk * passes;
            if let Some(s) = stamp {
                push(row("gpu", name, segments, s, "timestamp"));
            }
            push(row("gpu", name, segments, wall, "wall"));
            if name == "bspline" {
                let ceiling = StoreCeiling::new(gpu, &batch, resident.vertices())?;
                let (stamp, wall) = time_passes(gpu, stamps, options.runs, |pass| {
                    for _ in 0..passes {
                        ceiling.record(pass);
                    }
                })?;
                let (t, how) = stamp.map_or((wall, "wall"), |s| (s, "timestamp"));
                push(row("gpu-store-ceiling", name, segments, t, how));
            }
            if options.readback_sizes.contains(&n) && passes == 1 {
                // Into a Vec the caller keeps from run to run, as an app would.
                let mut host = vec![Vertex::default(); batch.vertex_count() as usize];
                let mut failure = None;
                let t = time(options.runs, || {
                    let run = tessellator
                        .run(&gpu.device, &gpu.queue, &mut resident)
                        .and_then(|_| {
                            resident.read_vertices_into(&gpu.device, &gpu.queue, &mut host)
                        });
                    std::hint::black_box(&host);
                    failure = failure.take().or(run.err());
                });
                if let Some(e) = failure {
                    return Err(e);
                }
                push(row("gpu+readback", name, n, t, "wall"));
                // Handed over where they lie: mapped in place on a host-memory adapter.
                let t = time(options.runs, || {
                    let run = tessellator
                        .run(&gpu.device, &gpu.queue, &mut resident)
                        .and_then(|_| {
                            resident.read_vertices_with(&gpu.device, &gpu.queue, |v| {
                                std::hint::black_box(v);
                            })
                        });
                    failure = failure.take().or(run.err());
                });
                if let Some(e) = failure {
                    return Err(e);
                }
                push(row("gpu+mapped", name, n, t, "wall"));
            }
        }
        Ok(())
    }

    /// The adaptive rows of one basis: the whole adaptive path each run, and its peers.
    fn adaptive_rows(
        &self,
        name: &'static str,
        basis: &Basis,
        push: &mut impl FnMut(Row),
    ) -> Result<(), GpuError> {
        let (gpu, tessellator, options) = (self.gpu, self.tessellator, self.options);
        for &(n, tol) in &options.adaptive {
            // Count, scan, read the total back, write: the whole adaptive path, each run.
            let curve = workload(basis, n);
            let tolerance = matspline::Tolerance::World(tol);
            let batch = Batch::uniform(std::slice::from_ref(&curve), 1)?;
            let mut resident =
                tessellator.upload(&gpu.device, &batch, &UploadOptions::adaptive(tolerance))?;
            let mut produced = 0;
            let mut failure = None;
            let t = time(options.runs, || {
                match tessellator.run(&gpu.device, &gpu.queue, &mut resident) {
                    Ok(v) => produced = v,
                    Err(e) => failure = Some(e),
                }
            });
            if let Some(e) = failure {
                return Err(e);
            }
            push(adaptive_row(
                "gpu-adaptive",
                name,
                n,
                tol,
                produced,
                Vertex::SIZE as u64,
                t,
            ));
            for r in peers::flatten_rows(name, &curve, tol, options.runs) {
                push(r);
            }
        }
        Ok(())
    }

    /// The CPU rows of one basis: the reference (where it is quick enough) and the peers.
    fn cpu_rows(
        &self,
        name: &'static str,
        basis: &Basis,
        push: &mut impl FnMut(Row),
    ) -> Result<(), GpuError> {
        let (gpu, options) = (self.gpu, self.options);
        for &n in &options.cpu_sizes {
            let curve = workload(basis, n);
            let mut out: Vec<Vertex> = Vec::with_capacity((n * SAMPLES as u64 + 1) as usize);
            // The reference costs the same per vertex at every size (it is written to be obviously
            // right, not fast): measured where a run takes well under a second.
            if n <= REFERENCE_MAX_SEGMENTS {
                let t = time(options.runs, || {
                    out.clear();
                    out.extend(
                        reference::uniform(&curve, SAMPLES)
                            .expect("the workload is valid")
                            .map(|v| Vertex::from(&v)),
                    );
                    std::hint::black_box(&out);
                });
                push(row("cpu-reference", name, n, t, "wall"));
            }
            for r in peers::rows(gpu, name, basis, n, options.runs)? {
                push(r);
            }
        }
        Ok(())
    }
}

/// The ribbon errors a fixed, valid groom can meet are the GPU's own.
fn gpu_error(e: RibbonError) -> GpuError {
    match e {
        RibbonError::Gpu(e) => e,
        RibbonError::TooLarge { bytes, max } => GpuError::TooLarge { bytes, max },
        other => GpuError::Validation(other.to_string()),
    }
}

/// The `hair` rows for a groom of `strands` strands: tessellation and ribbon expansion recorded
/// into one compute pass, timed by timestamps where the adapter has them and by the wall clock.
fn hair_rows(
    gpu: &Headless,
    tessellator: &Tessellator,
    stamps: Option<&Timestamps>,
    strands: u64,
    runs: usize,
) -> Result<Vec<Row>, GpuError> {
    let groom = procedural(&GroomOptions {
        strands: strands as usize,
        ..Default::default()
    });
    let batch = Batch::uniform(&groom.strands, HAIR_SAMPLES)?;
    let resident = tessellator.upload(&gpu.device, &batch, &UploadOptions::uniform())?;
    let ribbons = Ribbons::new(&gpu.device).map_err(gpu_error)?;
    let eye = Eye::Point(glam::Vec3::new(4.0, 1.5, -2.5));
    let built = ribbons
        .upload(&gpu.device, &resident, Facing::Camera(eye))
        .map_err(gpu_error)?;
    let (stamp, wall) = time_passes(gpu, stamps, runs, |pass| {
        tessellator.encode_pass(pass, &resident);
        ribbons.encode_pass(pass, &built);
    })?;
    let vertices = batch.vertex_count();
    let bytes =
        vertices * (Vertex::SIZE as u64 + 2 * RibbonVertex::SIZE as u64) + built.index_count() * 4;
    let row = |median_s: f64, timing| Row {
        name: "hair".into(),
        basis: "catmull-rom",
        segments: batch.segment_count(),
        samples: HAIR_SAMPLES,
        vertices,
        bytes,
        median_s,
        vertices_per_s: vertices as f64 / median_s,
        bytes_per_s: bytes as f64 / median_s,
        timing,
        tolerance: None,
        strands: Some(strands),
        knots: Some(groom.knot_count() as u64),
        peak_rss_bytes: None,
    };
    let mut out: Vec<Row> = stamp.map(|s| row(s, "timestamp")).into_iter().collect();
    out.push(row(wall, "wall"));
    out.extend(hair_adaptive_rows(
        gpu,
        tessellator,
        &ribbons,
        &groom,
        runs,
    )?);
    Ok(out)
}

/// The `hair-adaptive` rows: the same groom within [`HAIR_TOLERANCE_PX`] pixels of the picture
/// `matspline hair` draws by default, each strand at its own tolerance, through the whole adaptive
/// path (counts, scan, the total read back, the writes) and the ribbon expansion, timed by the wall
/// clock; and `hair-adaptive-animated`, the same with the knots swaying between two poses from run
/// to run (so the counts change) and ribbons that follow the batch ([`Ribbons::upload_following`]):
/// a frame of an animated groom recorded in one submission, knots uploaded, nothing read back. Its
/// `vertices` are the mean of its runs'.
fn hair_adaptive_rows(
    gpu: &Headless,
    tessellator: &Tessellator,
    ribbons: &Ribbons,
    groom: &matspline::hair::Groom,
    runs: usize,
) -> Result<Vec<Row>, GpuError> {
    let mut scene = HairScene::framing(groom, 1200, 900, HAIR_SAMPLES);
    scene.tolerance = Some(HAIR_TOLERANCE_PX);
    let tolerances = scene
        .world_tolerances(&groom.strands)?
        .expect("the scene has a tolerance");
    let (device, queue) = (&gpu.device, &gpu.queue);
    let strands = Batch::uniform(&groom.strands, 1)?;
    let mut resident = tessellator.upload(
        device,
        &strands,
        &UploadOptions::adaptive_per_curve(&tolerances),
    )?;
    let vertices = tessellator.run(device, queue, &mut resident)?;
    let eye = Facing::Camera(Eye::Point(scene.camera.eye.as_vec3()));
    // The knots do not move, so the counts and the ribbons' buffers stay as they are.
    let built = ribbons
        .upload_read_back(device, queue, &resident, eye)
        .map_err(gpu_error)?;
    // The ribbons of a run, and the wait for them.
    let expand = |built: &GpuRibbons| {
        let mut encoder = device.create_command_encoder(&Default::default());
        ribbons.encode(&mut encoder, built);
        queue.submit([encoder.finish()]);
        wait(device)
    };
    let mut failure = None;
    let median_s = time(runs, || {
        let done = tessellator
            .run(device, queue, &mut resident)
            .and_then(|_| expand(&built));
        if let Err(e) = done {
            failure = Some(e);
        }
    });
    if let Some(e) = failure.take() {
        return Err(e);
    }
    let poses = sway_poses(groom, &tolerances)?;
    let options =
        UploadOptions::adaptive_per_curve(&tolerances).with_capacity(poses[0].1.max(poses[1].1));
    let (produced, frames, animated_s) = time_animated(
        gpu,
        tessellator,
        ribbons,
        &strands,
        &options,
        &poses,
        eye,
        runs,
    )?;
    let finest = tolerances
        .iter()
        .map(|t| t.world())
        .fold(f64::INFINITY, f64::min);
    let segments = resident.segment_count();
    let row = |name: &str, vertices: u64, median_s: f64| {
        hair_adaptive_row(name, groom, segments, finest, vertices, median_s)
    };
    Ok(vec![
        row("hair-adaptive", vertices, median_s),
        row(
            "hair-adaptive-animated",
            produced / frames.max(1),
            animated_s,
        ),
    ])
}

/// A pose of the groom: its knots and the CPU's count of its vertices (which is the GPU's).
type Pose = (Vec<matspline::glam::Vec4>, u64);

/// Two poses: the groom swayed along x by its height, and the groom. The CPU's counts of both
/// are the GPU's: the buffers hold the larger.
fn sway_poses(
    groom: &matspline::hair::Groom,
    tolerances: &[matspline::Tolerance],
) -> Result<[Pose; 2], GpuError> {
    let swayed: Vec<matspline::Curve> = groom
        .strands
        .iter()
        .map(|c| {
            let knots = c
                .knots
                .iter()
                .map(|k| *k + matspline::glam::DVec4::new(0.04 * (3.0 * k.y).sin(), 0.0, 0.0, 0.0))
                .collect();
            matspline::Curve::new(knots, c.basis, c.ends)
        })
        .collect();
    let counts = |cs: &[matspline::Curve]| {
        matspline::gpu::adaptive_vertex_count(cs, tolerances)
            .map_err(|e| GpuError::Validation(e.to_string()))
    };
    Ok([
        (
            Batch::uniform(&swayed, 1)?.knots().to_vec(),
            counts(&swayed)?,
        ),
        (
            Batch::uniform(&groom.strands, 1)?.knots().to_vec(),
            counts(&groom.strands)?,
        ),
    ])
}

/// Times frames of the groom swaying between `poses`, each recorded whole in one submission with
/// ribbons that follow the batch and nothing read back (the wait is the timing's), then checks
/// the last frame against the CPU's counts: the vertices produced, the frames and the median.
#[allow(clippy::too_many_arguments)]
fn time_animated(
    gpu: &Headless,
    tessellator: &Tessellator,
    ribbons: &Ribbons,
    strands: &Batch,
    options: &UploadOptions<'_>,
    poses: &[Pose; 2],
    eye: Facing<'_>,
    runs: usize,
) -> Result<(u64, u64, f64), GpuError> {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let animated = tessellator.upload(device, strands, options)?;
    let following = ribbons
        .upload_following(device, &animated, eye)
        .map_err(gpu_error)?;
    let mut cycle = poses.iter().cycle();
    let (mut produced, mut frames) = (0u64, 0u64);
    let mut failure = None;
    let animated_s = time(runs, || {
        let (knots, vertices) = cycle.next().expect("cycles");
        let done = animated.write_knots(queue, knots).and_then(|()| {
            let mut encoder = device.create_command_encoder(&Default::default());
            tessellator.encode(&mut encoder, &animated);
            ribbons.encode(&mut encoder, &following);
            queue.submit([encoder.finish()]);
            produced += vertices;
            frames += 1;
            wait(device)
        });
        if let Err(e) = done {
            failure = Some(e);
        }
    });
    if let Some(e) = failure {
        return Err(e);
    }
    // The capacity held every frame (the GPU's counts are the CPU's): nothing was left out.
    let status = animated.read_status(device, queue)?;
    if status.overflowed() || status.drawn_vertices != poses[(frames as usize + 1) % 2].1 {
        return Err(GpuError::Validation(format!(
            "the animated groom's last frame does not match the CPU's counts: {status:?}"
        )));
    }
    Ok((produced, frames, animated_s))
}

/// One `hair-adaptive` row: `vertices` tessellated and expanded into ribbons in `median_s`.
fn hair_adaptive_row(
    name: &str,
    groom: &matspline::hair::Groom,
    segments: u64,
    finest: f64,
    vertices: u64,
    median_s: f64,
) -> Row {
    let bytes = vertices * (Vertex::SIZE as u64 + 2 * RibbonVertex::SIZE as u64)
        + (2 * vertices + groom.strands.len() as u64) * 4;
    Row {
        name: name.into(),
        basis: "catmull-rom",
        segments,
        samples: 0,
        vertices,
        bytes,
        median_s,
        vertices_per_s: vertices as f64 / median_s,
        bytes_per_s: bytes as f64 / median_s,
        timing: "wall",
        // Each strand has its own; the rows give the nearest strand's (the finest).
        tolerance: Some(finest),
        strands: Some(groom.strands.len() as u64),
        knots: Some(groom.knot_count() as u64),
        peak_rss_bytes: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_cover_the_work_in_equal_passes() {
        assert_eq!(chunking(1_000_000, 1 << 30), (1_000_000, 1));
        let (chunk, passes) = chunking(10_000_000, 1 << 30);
        assert_eq!(chunk * passes, 10_000_000);
        assert!(chunk * 16 * 32 <= 1 << 30);
    }

    /// The kernel validates with naga, and its records are the Rust twins' size.
    #[test]
    fn the_store_ceiling_validates() {
        let source = store_ceiling_source();
        let module = naga::front::wgsl::parse_str(&source)
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&source)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(&source)));
        let size = |name: &str| {
            module.types.iter().find_map(|(_, t)| match &t.inner {
                naga::TypeInner::Struct { span, .. } if t.name.as_deref() == Some(name) => {
                    Some(*span as usize)
                }
                _ => None,
            })
        };
        assert_eq!(
            size("DispatchParams"),
            Some(size_of::<low_level::DispatchParams>())
        );
        assert_eq!(size("StoreShape"), Some(size_of::<StoreShape>()));
        // The tessellator's dispatch shape: its workgroup and its parameter and output bindings.
        let main = module.entry_points.iter().find(|e| e.name == "main");
        assert_eq!(
            main.map(|e| e.workgroup_size),
            Some([low_level::WORKGROUP, 1, 1])
        );
        let binding = |name: &str| {
            module.global_variables.iter().find_map(|(_, g)| {
                (g.name.as_deref() == Some(name)).then(|| g.binding.as_ref().map(|b| b.binding))
            })
        };
        assert_eq!(binding("shape"), Some(Some(SHAPE_BINDING)));
        assert_eq!(binding("params"), Some(Some(low_level::PARAMS_BINDING)));
        assert_eq!(binding("out"), Some(Some(low_level::OUT_BINDING)));
    }

    #[test]
    fn rows_count_the_bytes_they_write() {
        let r = row("gpu", "bspline", 1000, 0.5, "wall");
        assert_eq!(r.vertices, 16_001);
        assert_eq!(r.bytes, 16_001 * 32);
        assert_eq!(r.vertices_per_s, 32_002.0);
    }
}
