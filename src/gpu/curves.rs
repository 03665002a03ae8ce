//! One GPU curve type for every sampling: [`Tessellator::upload`] with [`UploadOptions`] makes [`GpuCurves`], which encode, take knot writes, draw and read back the same way whether their samples are uniform or chosen on the GPU.
//!
//! Uniform sampling evaluates every segment at the batch's samples: the output's layout is known
//! on the CPU ([`GpuCurves::curve_ranges`]). Adaptive sampling gives each segment the fewest
//! samples that keep the polyline within a tolerance of the curve
//! ([`crate::spline::flatten`]), counted, summed and written on the GPU into buffers of a fixed
//! capacity (`adaptive.rs` says how). Either way the draws ([`GpuCurves::draws`]) and the status
//! ([`GpuCurves::status`]) are buffers of the same layout, so one frame loop serves both.

use super::adaptive_state::AdaptiveCurves;
use super::batch::Batch;
use super::inputs::Inputs;
use super::knots::Knot;
use super::options::{Sampling, Tolerances, UploadOptions};
use super::output::{AdaptiveStatus, CurveDraw, Draws, Tessellated};
use super::readback::{read_chunks, wait};
use super::scope::scoped;
use super::uniform::{FixedDraws, UniformCurves, fixed_draws};
use super::{GpuError, Tessellator};
use crate::spline::flatten::Tolerance;
use crate::spline::{Curve, Vertex};
use std::ops::Range;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Curves resident on the GPU, sampled uniformly or adaptively ([`UploadOptions::sampling`]):
/// input buffers, the output vertex buffer (and an attribute's each), the draws and the status.
/// One type encodes, takes knot writes, draws and reads back the same way whatever its sampling:
///
/// ```
/// # if std::env::var_os("MATSPLINE_SKIP_GPU_TESTS").is_some() { return Ok(()); }
/// use matspline::gpu::{Batch, Tessellator, UploadOptions, headless};
/// use matspline::{Basis, Curve, Ends, Tolerance};
/// use glam::DVec4;
/// let gpu = headless::device()?;
/// let tessellator = Tessellator::new(&gpu.device)?;
/// let knots: Vec<DVec4> = (0..6).map(|i| DVec4::new(i as f64, (i % 2) as f64, 0.0, 1.0)).collect();
/// let curves = [Curve::new(knots, Basis::catmull_rom(), Ends::Open)];
/// let batch = Batch::uniform(&curves, 8)?;
/// for options in [UploadOptions::uniform(), UploadOptions::adaptive(Tolerance::World(0.01))] {
///     let mut gpu_curves = tessellator.upload(&gpu.device, &batch, &options)?;
///     let written = tessellator.run(&gpu.device, &gpu.queue, &mut gpu_curves)?;
///     let vertices = gpu_curves.read_vertices(&gpu.device, &gpu.queue)?;
///     assert_eq!(vertices.len() as u64, written);
///     assert_eq!(gpu_curves.read_curve_draws(&gpu.device, &gpu.queue)?[0].vertex_count, written);
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct GpuCurves {
    kind: Kind,
}

#[derive(Debug)]
enum Kind {
    Uniform(Box<Uniform>),
    Adaptive(Box<AdaptiveCurves>),
}

/// Uniformly sampled curves: the curves' own output, each attribute's, and the draws and status,
/// written once since they never change.
#[derive(Debug)]
struct Uniform {
    curves: UniformCurves,
    attributes: Vec<UniformCurves>,
    samples: u32,
    segments: u64,
    fixed: FixedDraws,
    ran: AtomicBool,
}

/// The batches of `attributes`, checked against `batch`'s shape curve by curve.
fn attribute_batches(batch: &Batch, attributes: &[&[Curve]]) -> Result<Vec<Batch>, GpuError> {
    // Same records (knots, ends, segments) and the same basis, curve by curve.
    let shape = |b: &Batch, c: usize| b.curves().get(c).map(|r| (*r, b.bases()[r.basis as usize]));
    let mut out = Vec::with_capacity(attributes.len());
    for (attribute, set) in attributes.iter().enumerate() {
        let b = Batch::uniform(set, batch.samples())?;
        let n = batch.curve_count().max(b.curve_count());
        if let Some(curve) = (0..n).find(|&c| shape(batch, c) != shape(&b, c)) {
            return Err(GpuError::AttributeShape { attribute, curve });
        }
        out.push(b);
    }
    Ok(out)
}

impl Tessellator {
    /// Uploads `batch` as `options` say: creates its buffers (outputs with usage `VERTEX |
    /// STORAGE | COPY_SRC | COPY_DST`), its draws and status, and the bind groups of its passes.
    /// Nothing is dispatched yet, and nothing waits.
    pub fn upload(
        &self,
        device: &wgpu::Device,
        batch: &Batch,
        options: &UploadOptions<'_>,
    ) -> Result<GpuCurves, GpuError> {
        self.errors().check()?;
        let attributes = attribute_batches(batch, options.attributes)?;
        let kind = match options.sampling {
            Sampling::Uniform => Kind::Uniform(Box::new(self.upload_uniform_with(
                device,
                batch,
                &attributes,
                options,
            )?)),
            Sampling::Adaptive { .. } if options.output.is_some() => {
                return Err(GpuError::Output(
                    "adaptive sampling writes buffers of its own, which a run may grow",
                ));
            }
            Sampling::Adaptive {
                tolerances,
                capacity,
            } => {
                let all;
                let tolerances = match tolerances {
                    Tolerances::One(t) => {
                        all = vec![t; batch.curve_count()];
                        &all[..]
                    }
                    Tolerances::PerCurve(ts) => ts,
                };
                Kind::Adaptive(Box::new(self.upload_adaptive(
                    device,
                    batch.clone(),
                    attributes,
                    tolerances,
                    capacity,
                    options.strip_indices,
                )?))
            }
        };
        Ok(GpuCurves { kind })
    }

    fn upload_uniform_with(
        &self,
        device: &wgpu::Device,
        batch: &Batch,
        attributes: &[Batch],
        options: &UploadOptions<'_>,
    ) -> Result<Uniform, GpuError> {
        let curves = self.upload_uniform(device, batch, options.output)?;
        // Attributes have buffers of their own: the app's holds the curves' vertices.
        let attributes = attributes
            .iter()
            .map(|b| self.upload_uniform(device, b, None))
            .collect::<Result<Vec<_>, _>>()?;
        let fixed = fixed_draws(device, self, &curves, options.strip_indices)?;
        Ok(Uniform {
            curves,
            attributes,
            samples: batch.samples(),
            segments: batch.segment_count(),
            fixed,
            ran: AtomicBool::new(false),
        })
    }

    /// Records the curves' tessellation into the caller's encoder, as one compute pass: control
    /// points, then (uniform) one dispatch per output window, or (adaptive) counts, scan, writes,
    /// draws and status. No CPU wait and no read-back: draw with [`GpuCurves::draws`], and read
    /// [`GpuCurves::status`] later to learn whether an adaptive output fitted.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, curves: &GpuCurves) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("matspline tessellate"),
            timestamp_writes: None,
        });
        self.encode_pass(&mut pass, curves);
    }

    /// [`Tessellator::encode`] into a compute pass the caller has begun (to time it, or to put
    /// other dispatches of its own after it).
    pub fn encode_pass(&self, pass: &mut wgpu::ComputePass<'_>, curves: &GpuCurves) {
        match &curves.kind {
            Kind::Uniform(u) => {
                for target in std::iter::once(&u.curves).chain(&u.attributes) {
                    target.encode_pass(pass, self.extend_pipeline());
                }
                u.ran.store(true, Ordering::Relaxed);
            }
            Kind::Adaptive(a) => self.encode_adaptive_pass(pass, a),
        }
    }

    /// Tessellates `curves` now and returns how many vertices it wrote: encodes, submits and
    /// waits; for adaptive curves, reads the status back and, where the output did not fit,
    /// grows the buffers (a quarter more than needed, so that a growing groom does not
    /// reallocate every frame) and writes again. Blocks: a convenience for tools and tests.
    pub fn run(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        curves: &mut GpuCurves,
    ) -> Result<u64, GpuError> {
        match &mut curves.kind {
            Kind::Uniform(u) => {
                scoped(device, self.errors(), || {
                    let mut encoder = device.create_command_encoder(&Default::default());
                    {
                        let mut pass = encoder.begin_compute_pass(&Default::default());
                        for target in std::iter::once(&u.curves).chain(&u.attributes) {
                            target.encode_pass(&mut pass, self.extend_pipeline());
                        }
                    }
                    queue.submit([encoder.finish()]);
                })?;
                wait(device)?;
                u.ran.store(true, Ordering::Relaxed);
                Ok(u.curves.vertex_count())
            }
            Kind::Adaptive(a) => self.run_adaptive(device, queue, a),
        }
    }

    /// Makes adaptive `curves`' output buffers hold `capacity` vertices (new buffers, zeroed:
    /// record a run before drawing them), and their strip indices as many. For an app whose
    /// [`AdaptiveStatus`] reported an overflow: `needed` and some room to spare. Curves sampled
    /// uniformly hold their vertices exactly: [`GpuError::NotAdaptive`].
    pub fn grow(
        &self,
        device: &wgpu::Device,
        curves: &mut GpuCurves,
        capacity: u64,
    ) -> Result<(), GpuError> {
        match &mut curves.kind {
            Kind::Uniform(_) => Err(GpuError::NotAdaptive("capacity to grow")),
            Kind::Adaptive(a) => self.grow_adaptive(device, a, capacity),
        }
    }

    /// Uploads `batch` for uniform sampling, tessellates and reads back in one call. Blocks.
    pub fn tessellate(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        batch: &Batch,
    ) -> Result<Vec<Vertex>, GpuError> {
        let mut gpu = self.upload(device, batch, &UploadOptions::uniform())?;
        self.run(device, queue, &mut gpu)?;
        gpu.read_vertices(device, queue)
    }
}

impl GpuCurves {
    /// Whether the curves are sampled adaptively.
    pub fn is_adaptive(&self) -> bool {
        matches!(self.kind, Kind::Adaptive(_))
    }

    /// The adaptive internals, for the passes that follow an adaptive run (ribbons).
    pub(crate) fn as_adaptive(&self) -> Option<&AdaptiveCurves> {
        match &self.kind {
            Kind::Adaptive(a) => Some(a),
            Kind::Uniform(_) => None,
        }
    }

    /// The count a status read-back updates (adaptive curves only: uniform ones know theirs).
    pub(crate) fn seen(&self) -> Option<&Arc<AtomicU64>> {
        self.as_adaptive().map(|a| a.seen())
    }

    pub(crate) fn inputs(&self) -> &Inputs {
        match &self.kind {
            Kind::Uniform(u) => &u.curves.inputs,
            Kind::Adaptive(a) => &a.targets[0].inputs,
        }
    }

    pub(crate) fn attribute_inputs(&self, a: usize) -> Result<&Inputs, GpuError> {
        let missing = GpuError::NoAttribute {
            attribute: a,
            attributes: self.attribute_count(),
        };
        match &self.kind {
            Kind::Uniform(u) => u.attributes.get(a).map(|t| &t.inputs).ok_or(missing),
            Kind::Adaptive(ad) => ad.attribute_inputs(a),
        }
    }

    /// The output vertex buffer: its first [`GpuCurves::vertex_count`] records of the 32-byte
    /// [`Vertex`] layout are the last run's, usable as a vertex buffer ([`Vertex::LAYOUT`]).
    pub fn vertices(&self) -> &wgpu::Buffer {
        self.tessellated().buffer
    }

    /// Where the vertices start in [`GpuCurves::vertices`], bytes: 0, but for curves tessellated
    /// into a buffer of the app's ([`crate::gpu::OutputBuffer`]).
    pub fn vertex_offset(&self) -> u64 {
        self.tessellated().offset
    }

    /// How many vertices the last run wrote, as far as the CPU knows. Uniform: the batch's,
    /// from the upload on. Adaptive: from [`Tessellator::run`], [`GpuCurves::read_status`] or a
    /// [`crate::gpu::StatusReadback`] that read this curves' status (so recorded runs report
    /// their counts, a frame or two late); 0 before any of them and after the buffers grew.
    /// The GPU's own count is in [`GpuCurves::draws`].
    pub fn vertex_count(&self) -> u64 {
        match &self.kind {
            Kind::Uniform(u) => u.curves.vertex_count(),
            Kind::Adaptive(a) => a.vertex_count(),
        }
    }

    /// The output and [`GpuCurves::vertex_count`] together.
    pub fn tessellated(&self) -> Tessellated<'_> {
        match &self.kind {
            Kind::Uniform(u) => u.curves.tessellated(),
            Kind::Adaptive(a) => a.tessellated(),
        }
    }

    /// The vertices the output buffers hold: the batch's exactly (uniform), or the capacity
    /// (adaptive).
    pub fn capacity(&self) -> u64 {
        match &self.kind {
            Kind::Uniform(u) => u.curves.vertex_count(),
            Kind::Adaptive(a) => a.capacity(),
        }
    }

    /// How many curves the batch has.
    pub fn curve_count(&self) -> usize {
        match &self.kind {
            Kind::Uniform(u) => u.curves.curve_count(),
            Kind::Adaptive(a) => a.curve_count(),
        }
    }

    /// How many segments the curves have.
    pub fn segment_count(&self) -> u64 {
        match &self.kind {
            Kind::Uniform(u) => u.segments,
            Kind::Adaptive(a) => a.segment_count(),
        }
    }

    /// Every curve's vertices in the output, in order, where the CPU knows them (uniform
    /// sampling): `draw(range, 0..1)` draws curve `c` as a line strip. `None` for adaptive
    /// curves, whose ranges the GPU writes every run ([`GpuCurves::read_curve_draws`]).
    pub fn curve_ranges(&self) -> Option<&[Range<u32>]> {
        match &self.kind {
            Kind::Uniform(u) => Some(u.curves.curve_ranges()),
            Kind::Adaptive(_) => None,
        }
    }

    /// How many attributes were uploaded with the curves ([`UploadOptions::attributes`]).
    pub fn attribute_count(&self) -> usize {
        match &self.kind {
            Kind::Uniform(u) => u.attributes.len(),
            Kind::Adaptive(a) => a.attribute_count(),
        }
    }

    /// Attribute `a`'s vertices of the last run, with their count; `None` where there is no
    /// attribute `a`. Vertex `k` is the attribute's curve (value and derivative) at the segment
    /// and `t` of the curves' vertex `k`.
    pub fn attribute(&self, a: usize) -> Option<Tessellated<'_>> {
        match &self.kind {
            Kind::Uniform(u) => u.attributes.get(a).map(UniformCurves::tessellated),
            Kind::Adaptive(ad) => ad.attribute(a),
        }
    }

    /// The buffers to draw the last run with ([`Draws`]).
    pub fn draws(&self) -> Draws<'_> {
        match &self.kind {
            Kind::Uniform(u) => Draws {
                curves: &u.fixed.curves,
                all: &u.fixed.all,
                strips: &u.fixed.strips,
                strip_indices: u.fixed.strip_indices.as_ref(),
            },
            Kind::Adaptive(a) => a.draws(),
        }
    }

    /// The [`AdaptiveStatus`] of the last run (`STORAGE | COPY_SRC`, [`AdaptiveStatus::SIZE`]
    /// bytes): copy it into a mappable buffer of your own, or use
    /// [`crate::gpu::StatusReadback`].
    pub fn status(&self) -> &wgpu::Buffer {
        match &self.kind {
            Kind::Uniform(u) => &u.fixed.status,
            Kind::Adaptive(a) => a.status(),
        }
    }

    /// Whether a run has been recorded since the buffers were made.
    pub fn has_run(&self) -> bool {
        match &self.kind {
            Kind::Uniform(u) => u.ran.load(Ordering::Relaxed),
            Kind::Adaptive(a) => a.has_run(),
        }
    }

    /// The knot buffer (`STORAGE | COPY_DST`, `f32` 4-vectors, curve after curve), for apps that
    /// copy knots into it themselves ([`crate::Batch::curve_knots`] says where each curve's are).
    pub fn knots(&self) -> &wgpu::Buffer {
        &self.inputs().knots
    }

    /// Replaces every knot (the same count: an animated groom) before the next run. Takes
    /// [`glam::Vec4`], `[f32; 4]` or [`glam::DVec4`]; each must be a finite `f32` within the
    /// batch's bound ([`GpuError::KnotNotFinite`], [`GpuError::KnotOutOfRange`]; a wrong count
    /// is [`GpuError::KnotCount`]). Nothing is written unless every knot is good.
    pub fn write_knots<K: Knot>(&self, queue: &wgpu::Queue, knots: &[K]) -> Result<(), GpuError> {
        self.inputs().write_all(queue, knots)
    }

    /// Replaces curve `curve`'s knots (its own count) before the next run.
    pub fn write_curve_knots<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        curve: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        self.inputs().write_curve(queue, curve, knots)
    }

    /// Replaces `knots.len()` knots from knot `first` (knots are numbered curve after curve,
    /// [`crate::Batch::curve_knots`]) before the next run.
    pub fn write_knot_range<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        first: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        self.inputs().write_range(queue, first, knots)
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
        self.inputs().encode_range(encoder, belt, first, knots)
    }

    /// Replaces attribute `a`'s knots (same counts) before the next run.
    pub fn write_attribute_knots<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        a: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        self.attribute_inputs(a)?.write_all(queue, knots)
    }

    /// Replaces every curve's tolerance (`tolerances[c]` for curve `c`, each
    /// [`Tolerance::is_valid`]) before the next run: a camera that moved, for a groom's
    /// tolerances in pixels. Uniform curves have none: [`GpuError::NotAdaptive`].
    pub fn write_tolerances(
        &mut self,
        queue: &wgpu::Queue,
        tolerances: &[Tolerance],
    ) -> Result<(), GpuError> {
        match &mut self.kind {
            Kind::Uniform(_) => Err(GpuError::NotAdaptive("tolerances")),
            Kind::Adaptive(a) => a.write_tolerances(queue, tolerances),
        }
    }

    /// The last run's status. Blocks; sets [`GpuCurves::vertex_count`] of adaptive curves.
    pub fn read_status(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<AdaptiveStatus, GpuError> {
        match &self.kind {
            Kind::Uniform(u) => {
                let mut status = AdaptiveStatus::default();
                read_chunks(
                    device,
                    queue,
                    &u.fixed.status,
                    0,
                    AdaptiveStatus::SIZE,
                    4,
                    |b| {
                        status = AdaptiveStatus::from_bytes(b).unwrap_or_default();
                    },
                )?;
                Ok(status)
            }
            Kind::Adaptive(a) => a.read_status(device, queue),
        }
    }

    /// The last run's sample count of every segment, in batch order (uniform: the batch's
    /// samples, each). Blocks.
    pub fn read_counts(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<u32>, GpuError> {
        match &self.kind {
            Kind::Uniform(u) => Ok(vec![u.samples; u.segments as usize]),
            Kind::Adaptive(a) => a.read_counts(device, queue),
        }
    }

    /// The last run's vertex count of every curve, in batch order: curve `c`'s vertices follow
    /// those of the curves before it. [`GpuError::NotRun`] before an adaptive batch's first run.
    /// Blocks.
    pub fn read_curve_vertex_counts(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<u64>, GpuError> {
        match &self.kind {
            Kind::Uniform(u) => Ok(u
                .curves
                .curve_ranges()
                .iter()
                .map(|r| r.len() as u64)
                .collect()),
            Kind::Adaptive(a) => a.read_curve_vertex_counts(device, queue),
        }
    }

    /// The last run's draw of every curve ([`Draws::curves`]) as typed records. Blocks.
    pub fn read_curve_draws(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<CurveDraw>, GpuError> {
        let bytes = self.curve_count() as u64 * CurveDraw::SIZE;
        let mut out = Vec::with_capacity(self.curve_count());
        read_chunks(
            device,
            queue,
            self.draws().curves,
            0,
            bytes,
            CurveDraw::SIZE,
            |b| out.extend(CurveDraw::from_bytes(b)),
        )?;
        Ok(out)
    }

    /// The last run's vertices (the first [`GpuCurves::vertex_count`]), copied to the host.
    /// Blocks; the staging buffer is made for the copy (at most 64 MiB at a time).
    pub fn read_vertices(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<Vertex>, GpuError> {
        read_all(device, queue, self.tessellated())
    }

    /// Copies the last run's vertices into `out`, which must hold [`GpuCurves::vertex_count`]
    /// of them (an app's reused buffer; [`GpuError::OutputLength`] otherwise). Blocks.
    pub fn read_vertices_into(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        out: &mut [Vertex],
    ) -> Result<(), GpuError> {
        let t = self.tessellated();
        if out.len() as u64 != t.vertex_count {
            return Err(GpuError::OutputLength {
                expected: t.vertex_count,
                found: out.len(),
            });
        }
        let bytes: &mut [u8] = bytemuck::cast_slice_mut(out);
        let mut at = 0;
        let size = Vertex::SIZE as u64;
        read_chunks(
            device,
            queue,
            t.buffer,
            t.offset,
            bytes.len() as u64,
            size,
            |b| {
                bytes[at..at + b.len()].copy_from_slice(b);
                at += b.len();
            },
        )
    }

    /// Hands the last run's vertices to `f` in order, a piece at a time (whole vertices, at most
    /// 64 MiB at once), so that an output larger than host memory can stream to a file. Blocks.
    pub fn read_vertices_with(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mut f: impl FnMut(&[Vertex]),
    ) -> Result<(), GpuError> {
        let t = self.tessellated();
        let size = Vertex::SIZE as u64;
        read_chunks(
            device,
            queue,
            t.buffer,
            t.offset,
            t.vertex_count * size,
            size,
            |b| f(bytemuck::cast_slice(b)),
        )
    }

    /// The last run's vertices of attribute `a`, copied to the host. Blocks.
    pub fn read_attribute_vertices(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        a: usize,
    ) -> Result<Vec<Vertex>, GpuError> {
        let t = self.attribute(a).ok_or(GpuError::NoAttribute {
            attribute: a,
            attributes: self.attribute_count(),
        })?;
        read_all(device, queue, t)
    }
}

/// Every vertex of `t`, copied to the host. Blocks.
fn read_all(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    t: Tessellated<'_>,
) -> Result<Vec<Vertex>, GpuError> {
    let size = Vertex::SIZE as u64;
    let mut out = Vec::with_capacity(usize::try_from(t.vertex_count).unwrap_or(0));
    read_chunks(
        device,
        queue,
        t.buffer,
        t.offset,
        t.vertex_count * size,
        size,
        |b| out.extend_from_slice(bytemuck::cast_slice(b)),
    )?;
    Ok(out)
}
