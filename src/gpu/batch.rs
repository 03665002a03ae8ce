//! A batch of curves laid out for the GPU: knots and curve records as offsets (CSR), distinct bases, and dispatch windows.
//!
//! A batch is built on the CPU from [`Curve`]s and needs no device: it converts knots and matrices
//! to `f32` (refusing what `f32` cannot carry), numbers every curve's segments and vertices within
//! the batch, and plans the dispatches that cover the output within the device's limits.
//! [`Batch::split`] cuts curves that a device cannot take at once into batches it can;
//! [`crate::Tessellator::upload`] uploads one.

use super::records::{BasisRecord, CurveRecord, NO_CONDITIONS, SEARCH_BLOCK};
use crate::spline::per_knot::record_f32;
use crate::spline::{Basis, Curve, CurveError, Ends, Pins};
use glam::Vec4;
use std::collections::HashMap;
use std::ops::Range;

/// One dispatch of a plan: a run of consecutive segments and the window of the output they write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Dispatch {
    /// The first batch segment.
    pub first_segment: u64,
    /// How many segments.
    pub segment_count: u64,
    /// The first output vertex of the window (a multiple of the alignment).
    pub window_vertex: u64,
    /// The window's length in vertices: up to the last vertex these segments write.
    pub window_len: u64,
}

/// Why curves cannot make a batch.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BatchError {
    /// A curve has no segments.
    #[error("curve {index}: {source}")]
    Curve {
        /// The curve's position in the batch.
        index: usize,
        /// Why.
        source: CurveError,
    },
    /// Zero samples per segment.
    #[error("a curve needs at least one sample per segment")]
    NoSamples,
    /// More vertices, knots, control points or segments than 32-bit GPU indices can address.
    #[error(
        "the batch has {count} {what}, more than the 4 294 967 295 that 32-bit GPU indices address"
    )]
    TooMany {
        /// `vertices`, `knots` or `segments`.
        what: &'static str,
        /// How many.
        count: u64,
    },
    /// A tolerance the GPU cannot count with ([`crate::Tolerance::is_valid`]), or a pixel
    /// tolerance that is not a positive, finite number.
    #[error(
        "a tolerance must be a positive number from about 1.4e-20 to 2.2e12 (the GPU counts in f32), not {0}"
    )]
    Tolerance(f64),
    /// A curve that is fine in `f64` but that the GPU's `f32` cannot carry: a knot, a phantom or
    /// wrapped knot, a matrix entry, or a vertex that would overflow `f32`.
    #[error(
        "curve {index}: {what} is beyond what the GPU's f32 can carry (about ±3.4e38); the CPU reference computes it in f64"
    )]
    OutOfF32 {
        /// The curve's position in the batch.
        index: usize,
        /// What overflows, such as `knot 3` or `the basis matrix`.
        what: String,
    },
    /// One curve alone is larger than the device can take in one batch.
    #[error(
        "curve {index} alone needs {bytes} bytes of {what}, more than the device takes at once ({max} bytes)"
    )]
    CurveTooLarge {
        /// The curve's position in the input.
        index: usize,
        /// `knots`, `control points` or `output`.
        what: &'static str,
        /// What it needs.
        bytes: u64,
        /// The limit.
        max: u64,
    },
    /// One segment's vertices do not fit in one binding of the output.
    #[error("one segment of {samples} samples needs more than a whole binding ({window} vertices)")]
    SegmentTooLarge {
        /// The samples per segment.
        samples: u32,
        /// The window size in vertices.
        window: u64,
    },
}

/// Curves laid out for the GPU: knots as `f32`, curve and basis records as offsets, and the
/// output's layout at `samples` samples a segment (for adaptive sampling, lay them out at 1: the
/// GPU chooses each segment's samples, [`crate::UploadOptions::adaptive`]).
///
/// ```
/// use matspline::gpu::{Batch, BatchLimits};
/// use matspline::{Basis, Curve, Ends};
/// use glam::DVec4;
/// let knots: Vec<DVec4> = (0..6).map(|i| DVec4::new(i as f64, (i % 2) as f64, 0.0, 1.0)).collect();
/// let curves = vec![Curve::new(knots, Basis::bspline(), Ends::Open); 3];
/// let batch = Batch::uniform(&curves, 8)?;
/// // Three segments a curve, eight samples each, and each curve's last vertex at t = 1.
/// assert_eq!(batch.vertex_count(), 3 * (3 * 8 + 1));
/// assert_eq!(batch.curve_vertices(1), Some(25..50));
/// // A device that holds one curve's output per buffer gets one batch a curve.
/// let limits = BatchLimits { binding: 1 << 20, buffer: 25 * 32 };
/// let parts = Batch::split(&curves, 8, limits)?;
/// assert_eq!(parts.iter().map(Batch::first_curve).collect::<Vec<_>>(), [0, 1, 2]);
/// # Ok::<(), matspline::BatchError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Batch {
    knots: Vec<Vec4>,
    /// Each knot's conditions, two `f32` 4-vectors (zero for a curve of one basis), where a curve
    /// of the batch has per-knot conditions; empty otherwise.
    conditions: Vec<[[f32; 4]; 2]>,
    /// The largest absolute row sum of any per-knot curve's segment matrices (0 where none is).
    per_knot_weight: f32,
    curves: Vec<CurveRecord>,
    bases: Vec<BasisRecord>,
    segments: u64,
    vertices: u64,
    points: u64,
    samples: u32,
    /// The input index of the batch's first curve ([`Batch::split`]; 0 otherwise).
    first_curve: usize,
}

/// What a device takes in one batch: every input in one storage binding, the output in one buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BatchLimits {
    /// The largest storage binding, bytes (`max_storage_buffer_binding_size`).
    pub binding: u64,
    /// The largest buffer, bytes (`max_buffer_size`).
    pub buffer: u64,
}

impl BatchLimits {
    /// The limits of a device with these `wgpu::Limits`.
    pub fn of(limits: &wgpu::Limits) -> BatchLimits {
        BatchLimits {
            binding: limits.max_storage_buffer_binding_size,
            buffer: limits.max_buffer_size,
        }
    }
}

/// The largest `f32`'s magnitude that a sum of a few products can still reach safely.
const F32_SAFE: f64 = f32::MAX as f64 / 16.0;

/// Checks that the GPU's `f32` evaluation of `c` stays finite: its knots and control points are
/// finite in `f32`, so is every segment's matrix, and no vertex or derivative can overflow
/// (`|S(t)| ≤ Σ|M|·max|P|` on `[0, 1]`, and `|S'(t)|` at most 3× that). Returns the largest
/// `Σ|M|` of its segments' matrices.
fn check_f32(index: usize, c: &Curve, points: &[glam::DVec4]) -> Result<f64, BatchError> {
    let out = |what: String| BatchError::OutOfF32 { index, what };
    if let Some(k) = c.knots.iter().position(|k| !k.as_vec4().is_finite()) {
        return Err(out(format!("knot {k} ({})", c.knots[k])));
    }
    if points.iter().any(|p| !p.as_vec4().is_finite()) {
        return Err(out("a phantom knot of its pinned ends".into()));
    }
    let bases = c
        .segment_bases()
        .map_err(|e| out(format!("a segment's matrix ({e})")))?;
    let mut sum = 0.0f64;
    for b in bases.iter() {
        let m = b.matrix();
        if m.iter().flatten().any(|x| !(*x as f32).is_finite()) {
            return Err(out(format!("the basis matrix ({b})")));
        }
        sum = sum.max(m.iter().flatten().map(|x| x.abs()).sum());
    }
    let reach = points
        .iter()
        .map(|p| p.abs().max_element())
        .fold(0.0, f64::max);
    if 3.0 * sum * reach > F32_SAFE {
        return Err(out(format!(
            "a vertex (knots up to {reach:e} through a matrix of total weight {sum:e})"
        )));
    }
    Ok(sum)
}

fn basis_record(b: &Basis) -> BasisRecord {
    let pins = Pins::of(b).unwrap_or(Pins {
        start: None,
        end: None,
    });
    let pin = |w: Option<[f64; 3]>| match w {
        Some([a, b, c]) => [a as f32, b as f32, c as f32, 1.0],
        None => [0.0; 4],
    };
    BasisRecord {
        rows: b.matrix().map(|r| r.map(|x| x as f32)),
        pin_start: pin(pins.start),
        pin_end: pin(pins.end),
        step: b.step() as u32,
        _pad: [0; 3],
    }
}

fn basis_key(b: &Basis) -> ([u64; 16], usize) {
    let m = b.matrix();
    let mut k = [0u64; 16];
    for (n, x) in m.iter().flatten().enumerate() {
        k[n] = x.to_bits();
    }
    (k, b.step())
}

fn u32_of(what: &'static str, count: u64) -> Result<u32, BatchError> {
    u32::try_from(count).map_err(|_| BatchError::TooMany { what, count })
}

impl Batch {
    /// Lays out `curves`, each sampled `samples` times per segment (uniform sampling, `docs/conventions.md`).
    pub fn uniform(curves: &[Curve], samples: u32) -> Result<Batch, BatchError> {
        if samples == 0 {
            return Err(BatchError::NoSamples);
        }
        let per_knot = curves.iter().any(|c| c.conditions.is_some());
        let knot_total = curves.iter().map(|c| c.knots.len()).sum();
        let mut batch = Batch {
            knots: Vec::with_capacity(knot_total),
            conditions: Vec::with_capacity(if per_knot { knot_total } else { 0 }),
            per_knot_weight: 0.0,
            curves: Vec::with_capacity(curves.len()),
            bases: Vec::new(),
            segments: 0,
            vertices: 0,
            points: 0,
            samples,
            first_curve: 0,
        };
        let mut seen: HashMap<([u64; 16], usize), u32> = HashMap::new();
        for (index, c) in curves.iter().enumerate() {
            let curve_error = |source| BatchError::Curve { index, source };
            let n = c.segment_count().map_err(curve_error)? as u64;
            let weight = check_f32(index, c, &c.control_points().map_err(curve_error)?)?;
            // A per-knot curve's record holds its end basis: its step and pinned phantoms (its
            // rows are not used; the shader builds each segment's from the knots' conditions).
            let shape = c.end_basis().map_err(curve_error)?.into_owned();
            let basis = *seen.entry(basis_key(&shape)).or_insert_with(|| {
                batch.bases.push(basis_record(&shape));
                (batch.bases.len() - 1) as u32
            });
            let record = CurveRecord {
                first_knot: u32_of("knots", batch.knots.len() as u64)?,
                knot_count: u32_of("knots", c.knots.len() as u64)?,
                basis,
                ends: match c.ends {
                    Ends::Open => 0,
                    Ends::Pinned => 1,
                    Ends::Closed => 2,
                },
                first_vertex: u32_of("vertices", batch.vertices)?,
                samples,
                segments: u32_of("segments", n)?,
                first_segment: u32_of("segments", batch.segments)?,
                first_point: u32_of("control points", batch.points)?,
                point_count: u32_of("control points", (n - 1) * shape.step() as u64 + 4)?,
                limit: 0.0,
                // Set below, once the batch's control points are counted.
                conditions: NO_CONDITIONS,
            };
            batch.knots.extend(c.knots.iter().map(|k| k.as_vec4()));
            if per_knot {
                match &c.conditions {
                    Some(cs) => {
                        batch.conditions.extend(cs.iter().map(record_f32));
                        batch.per_knot_weight = batch.per_knot_weight.max(weight as f32);
                    }
                    None => batch
                        .conditions
                        .extend(std::iter::repeat_n([[0.0; 4]; 2], c.knots.len())),
                }
            }
            batch.curves.push(record);
            batch.segments += n;
            batch.vertices = (n * samples as u64 + 1).checked_add(batch.vertices).ok_or(
                BatchError::TooMany {
                    what: "vertices",
                    count: u64::MAX,
                },
            )?;
            batch.points += record.point_count as u64;
        }
        u32_of("knots", batch.knots.len() as u64)?;
        u32_of("segments", batch.segments)?;
        u32_of("vertices", batch.vertices)?;
        u32_of("control points", batch.points)?;
        if per_knot {
            // The conditions follow the control points in their buffer, two elements each.
            u32_of("control points and their conditions", 3 * batch.points)?;
            let base = batch.points as u32;
            for (r, c) in batch.curves.iter_mut().zip(curves) {
                if c.conditions.is_some() {
                    r.conditions = base;
                }
            }
        }
        Ok(batch)
    }

    /// Lays out `curves` in as many batches as a device with `limits` needs to take them: each
    /// batch's knots, control points, curve records and search table fit in one storage binding
    /// and its output in one buffer, curves in order and never split ([`Batch::first_curve`] says
    /// where each batch begins in `curves`). One batch where one suffices.
    pub fn split(
        curves: &[Curve],
        samples: u32,
        limits: BatchLimits,
    ) -> Result<Vec<Batch>, BatchError> {
        if samples == 0 {
            return Err(BatchError::NoSamples);
        }
        let per_knot = curves.iter().any(|c| c.conditions.is_some());
        // Each curve's bytes of each input and of the output.
        let sizes = |index: usize, c: &Curve| -> Result<[u64; 4], BatchError> {
            let n = c
                .segment_count()
                .map_err(|source| BatchError::Curve { index, source })? as u64;
            let step = c
                .end_basis()
                .map_err(|source| BatchError::Curve { index, source })?
                .step();
            let points = (n - 1) * step as u64 + 4;
            let vertices = n * samples as u64 + 1;
            // Where any curve has per-knot conditions, every knot carries 32 bytes of them and
            // every control point 32 more, after the points, in their buffer.
            let (knot, point) = if per_knot { (48, 48) } else { (16, 16) };
            Ok([
                c.knots.len() as u64 * knot,
                points * point,
                size_of::<CurveRecord>() as u64 + 4 * (n + points).div_ceil(SEARCH_BLOCK),
                vertices * crate::Vertex::SIZE as u64,
            ])
        };
        const WHAT: [&str; 4] = ["knots", "control points", "curve records", "output"];
        // The search table's fixed entries and rounding, and the output's, leave some room.
        let max = [
            limits.binding,
            limits.binding,
            limits.binding.saturating_sub(64),
            limits.buffer,
        ];
        let mut parts = Vec::new();
        let (mut start, mut used) = (0, [0u64; 4]);
        for (index, c) in curves.iter().enumerate() {
            let need = sizes(index, c)?;
            if let Some(k) = (0..4).find(|&k| need[k] > max[k]) {
                return Err(BatchError::CurveTooLarge {
                    index,
                    what: WHAT[k],
                    bytes: need[k],
                    max: max[k],
                });
            }
            if (0..4).any(|k| used[k] + need[k] > max[k]) {
                parts.push(start..index);
                (start, used) = (index, [0; 4]);
            }
            for k in 0..4 {
                used[k] += need[k];
            }
        }
        parts.push(start..curves.len());
        parts
            .into_iter()
            .map(|r| {
                let mut b = Batch::uniform(&curves[r.clone()], samples).map_err(|e| match e {
                    BatchError::Curve { index, source } => BatchError::Curve {
                        index: index + r.start,
                        source,
                    },
                    BatchError::OutOfF32 { index, what } => BatchError::OutOfF32 {
                        index: index + r.start,
                        what,
                    },
                    other => other,
                })?;
                b.first_curve = r.start;
                Ok(b)
            })
            .collect()
    }

    /// The knots of all curves, curve after curve, as `f32`.
    pub fn knots(&self) -> &[Vec4] {
        &self.knots
    }

    /// How many curves the batch has.
    pub fn curve_count(&self) -> usize {
        self.curves.len()
    }

    /// Where the batch's first curve is in the curves it was made from: 0, or for a batch of
    /// [`Batch::split`] the index of its first curve.
    pub fn first_curve(&self) -> usize {
        self.first_curve
    }

    /// Curve `c`'s knots in [`Batch::knots`] (and on the GPU), `None` past the last curve.
    pub fn curve_knots(&self, c: usize) -> Option<Range<u32>> {
        let r = self.curves.get(c)?;
        Some(r.first_knot..r.first_knot + r.knot_count)
    }

    /// Curve `c`'s vertices in the output, `None` past the last curve.
    pub fn curve_vertices(&self, c: usize) -> Option<Range<u32>> {
        let r = self.curves.get(c)?;
        Some(r.first_vertex..r.first_vertex + r.segments * r.samples + 1)
    }

    /// Every curve's vertices in the output, in order.
    pub fn curve_ranges(&self) -> Vec<Range<u32>> {
        (0..self.curves.len())
            .filter_map(|c| self.curve_vertices(c))
            .collect()
    }

    /// The largest coordinate a knot of this batch may have on the GPU: through the batch's
    /// bases (and their pinned phantoms), every vertex and derivative of knots within it stays
    /// well inside `f32` (the bound [`Batch::uniform`] checks its own knots against).
    pub(crate) fn knot_bound(&self) -> f32 {
        let worst = self
            .bases
            .iter()
            .map(|b| {
                let weight: f32 = b.rows.iter().flatten().map(|x| x.abs()).sum();
                let pin = |p: [f32; 4]| p[..3].iter().map(|x| x.abs()).sum::<f32>();
                // A per-knot curve's segments weigh as much as its largest segment matrix.
                weight.max(self.per_knot_weight) * pin(b.pin_start).max(pin(b.pin_end)).max(1.0)
            })
            .fold(1.0f32, f32::max);
        (F32_SAFE / (3.0 * worst as f64)) as f32
    }

    /// Each knot's conditions as the GPU takes them, where a curve of the batch has per-knot
    /// conditions (zero for the knots of curves that have none); empty otherwise.
    pub(crate) fn knot_conditions(&self) -> &[[[f32; 4]; 2]] {
        &self.conditions
    }

    /// The control points' buffer's length in 4-vectors: the points, and where a curve has
    /// per-knot conditions, two more per point for the conditions after them.
    pub(crate) fn extended_len(&self) -> u64 {
        if self.conditions.is_empty() {
            self.points
        } else {
            3 * self.points
        }
    }

    /// The curve records.
    pub(crate) fn curves(&self) -> &[CurveRecord] {
        &self.curves
    }

    /// The distinct bases.
    pub(crate) fn bases(&self) -> &[BasisRecord] {
        &self.bases
    }

    /// Total segments.
    pub fn segment_count(&self) -> u64 {
        self.segments
    }

    /// The samples per segment of every curve.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// Total control points: the length of the extended knot sequence the GPU builds.
    pub fn point_count(&self) -> u64 {
        self.points
    }

    /// Total output vertices: `Σ (n·S + 1)` over the curves.
    pub fn vertex_count(&self) -> u64 {
        self.vertices
    }

    /// The output size in bytes.
    pub fn output_bytes(&self) -> u64 {
        self.vertices * crate::Vertex::SIZE as u64
    }

    /// The curve search table of `shaders/tessellate.wgsl`: entry 0 is where the points' part
    /// begins; then, for every block of 256 segments and then of 256 control points, the curve
    /// that holds the block's first one, and one more entry (the last curve) past each part.
    pub(crate) fn search_blocks(&self) -> Vec<u32> {
        const BLOCK: u64 = SEARCH_BLOCK;
        let part = |total: u64, first: fn(&CurveRecord) -> u32| {
            let blocks = total.div_ceil(BLOCK);
            let mut out = Vec::with_capacity(blocks as usize + 1);
            let mut c = 0usize;
            for b in 0..blocks {
                let key = b * BLOCK;
                while c + 1 < self.curves.len() && first(&self.curves[c + 1]) as u64 <= key {
                    c += 1;
                }
                out.push(c as u32);
            }
            out.push(self.curves.len().saturating_sub(1) as u32);
            out
        };
        let segments = part(self.segments, |c| c.first_segment);
        let points = part(self.points, |c| c.first_point);
        let mut table = Vec::with_capacity(1 + segments.len() + points.len());
        table.push(1 + segments.len() as u32);
        table.extend(segments);
        table.extend(points);
        table
    }

    /// Gives curve `c` the adaptive limit `limits[c]` (see [`CurveRecord::limit`]).
    pub(crate) fn set_limits(&mut self, limits: impl IntoIterator<Item = f32>) {
        for (record, limit) in self.curves.iter_mut().zip(limits) {
            record.limit = limit;
        }
    }

    /// The dispatches that cover every segment, each writing a window of at most `window` vertices
    /// that starts at a multiple of `align` vertices (the binding-size and offset-alignment limits).
    pub(crate) fn plan(&self, window: u64, align: u64) -> Result<Vec<Dispatch>, BatchError> {
        let align = align.max(1);
        let window = window / align * align;
        let mut plan = Vec::new();
        let mut cur: Option<Dispatch> = None;
        for c in &self.curves {
            let (fv, s, n) = (c.first_vertex as u64, c.samples as u64, c.segments as u64);
            // End (exclusive) of segment i's vertices: the last segment also writes t = 1.
            let end = |i: u64| fv + (i + 1) * s + (i + 1 == n) as u64;
            let mut i = 0;
            while i < n {
                let d = cur.get_or_insert(Dispatch {
                    first_segment: c.first_segment as u64 + i,
                    segment_count: 0,
                    window_vertex: (fv + i * s) / align * align,
                    window_len: 0,
                });
                let limit = d.window_vertex + window;
                let room = limit.saturating_sub(fv + i * s);
                let mut take = (room / s).min(n - i);
                if take > 0 && end(i + take - 1) > limit {
                    take -= 1;
                }
                if take == 0 {
                    if d.segment_count == 0 {
                        return Err(BatchError::SegmentTooLarge {
                            samples: c.samples,
                            window,
                        });
                    }
                    plan.extend(cur.take());
                    continue;
                }
                d.segment_count += take;
                d.window_len = end(i + take - 1) - d.window_vertex;
                i += take;
                if i < n {
                    plan.extend(cur.take());
                }
            }
        }
        plan.extend(cur);
        Ok(plan)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec4;

    fn line(m: usize) -> Vec<DVec4> {
        (0..m)
            .map(|i| DVec4::new(i as f64, 0.0, 0.0, 1.0))
            .collect()
    }

    /// `split` cuts where a limit would be passed, never inside a curve, and numbers the parts.
    #[test]
    fn split_keeps_every_part_within_the_limits() {
        let curves: Vec<Curve> = (0..100)
            .map(|n| Curve::new(line(4 + n % 9), Basis::bspline(), Ends::Pinned))
            .collect();
        let whole = Batch::uniform(&curves, 4).unwrap();
        let limits = BatchLimits {
            binding: 2048,
            buffer: 4096,
        };
        let parts = Batch::split(&curves, 4, limits).unwrap();
        assert!(parts.len() > 1);
        let mut next = 0;
        for p in &parts {
            assert_eq!(p.first_curve(), next);
            assert!(p.knots().len() as u64 * 16 <= limits.binding);
            assert!(p.point_count() * 16 <= limits.binding);
            assert!(p.output_bytes() <= limits.buffer);
            next += p.curve_count();
        }
        assert_eq!(next, curves.len());
        let total: u64 = parts.iter().map(|p| p.vertex_count()).sum();
        assert_eq!(total, whole.vertex_count());
        let one = Batch::split(
            &curves,
            4,
            BatchLimits {
                binding: 1 << 30,
                buffer: 1 << 30,
            },
        )
        .unwrap();
        assert_eq!(one, vec![whole]);
        assert!(matches!(
            Batch::split(
                &curves,
                4,
                BatchLimits {
                    binding: 100,
                    buffer: 1 << 20
                }
            ),
            Err(BatchError::CurveTooLarge { index: 0, .. })
        ));
    }

    /// What `f32` cannot carry is refused, naming the curve, where `f64` is fine.
    #[test]
    fn values_beyond_f32_are_errors() {
        let mut k = line(5);
        k[2].x = 1e39;
        let far = Curve::new(k, Basis::catmull_rom(), Ends::Open);
        let ok = Curve::new(line(5), Basis::catmull_rom(), Ends::Open);
        assert!(matches!(
            Batch::uniform(&[ok.clone(), far], 4),
            Err(BatchError::OutOfF32 { index: 1, .. })
        ));
        let steep = Curve::new(line(5), Basis::cardinal(1e39).unwrap(), Ends::Open);
        assert!(matches!(
            Batch::uniform(&[steep], 4),
            Err(BatchError::OutOfF32 { index: 0, .. })
        ));
        let mut k = line(5);
        k[0].x = 3e37;
        let overflowing = Curve::new(k, Basis::catmull_rom(), Ends::Open);
        assert!(Batch::uniform(&[overflowing], 4).is_err());
        assert!(Batch::uniform(&[ok], 4).is_ok());
    }

    #[test]
    fn csr_offsets_and_distinct_bases() {
        let cr = Basis::catmull_rom();
        let curves = [
            Curve::new(line(5), cr, Ends::Open),
            Curve::new(line(4), Basis::bspline(), Ends::Pinned),
            Curve::new(line(6), cr, Ends::Closed),
        ];
        let b = Batch::uniform(&curves, 4).unwrap();
        assert_eq!(b.bases().len(), 2);
        let r = b.curves();
        assert_eq!((r[0].segments, r[1].segments, r[2].segments), (2, 3, 6));
        assert_eq!((r[1].first_knot, r[2].first_knot), (5, 9));
        assert_eq!((r[1].first_vertex, r[2].first_vertex), (9, 9 + 13));
        assert_eq!((r[1].first_segment, r[2].first_segment), (2, 5));
        assert_eq!(b.vertex_count(), 9 + 13 + 25);
        assert_eq!(r[2].basis, 0);
        // Control points: 5 open; 4 + 2 phantoms; 6 + 3 wrapped.
        assert_eq!(
            (r[1].first_point, r[2].first_point, b.point_count()),
            (5, 11, 20)
        );
    }

    /// Every segment is planned exactly once, each window holds its segments' vertices, starts
    /// aligned and stays within the limit.
    fn check_plan(b: &Batch, window: u64, align: u64) {
        let plan = b.plan(window, align).unwrap();
        let mut next = 0;
        for d in &plan {
            assert_eq!(d.first_segment, next);
            assert!(d.segment_count > 0);
            assert_eq!(d.window_vertex % align, 0);
            assert!(d.window_len <= window);
            next += d.segment_count;
        }
        assert_eq!(next, b.segment_count());
        // Each vertex is inside the window of the dispatch of its segment.
        for c in b.curves() {
            for i in 0..c.segments as u64 {
                let g = c.first_segment as u64 + i;
                let d = plan
                    .iter()
                    .find(|d| (d.first_segment..d.first_segment + d.segment_count).contains(&g))
                    .unwrap();
                let first = c.first_vertex as u64 + i * c.samples as u64;
                let last = first + c.samples as u64 - (i + 1 != c.segments as u64) as u64;
                assert!(first >= d.window_vertex && last < d.window_vertex + d.window_len);
            }
        }
    }

    /// The search table brackets every segment's and point's curve, as the shader assumes.
    #[test]
    fn search_blocks_bracket_every_curve() {
        let curves: Vec<Curve> = (0..700)
            .map(|n| {
                Curve::new(
                    line(4 + n % 37),
                    Basis::bspline(),
                    [Ends::Open, Ends::Pinned][n % 2],
                )
            })
            .collect();
        let b = Batch::uniform(&curves, 3).unwrap();
        let t = b.search_blocks();
        let owner = |key: u64, first: fn(&CurveRecord) -> u32| {
            b.curves()
                .iter()
                .rposition(|c| first(c) as u64 <= key)
                .unwrap() as u32
        };
        let check = |base: usize, total: u64, first: fn(&CurveRecord) -> u32| {
            for key in 0..total {
                let blk = base + (key / 256) as usize;
                let c = owner(key, first);
                assert!(
                    t[blk] <= c && c <= t[blk + 1],
                    "key {key}: {c} not in {}..={}",
                    t[blk],
                    t[blk + 1]
                );
            }
        };
        check(1, b.segment_count(), |c| c.first_segment);
        check(t[0] as usize, b.point_count(), |c| c.first_point);
        let single = Batch::uniform(&curves[..1], 3).unwrap().search_blocks();
        assert!(single[1..].iter().all(|&c| c == 0));
    }

    #[test]
    fn plans_split_at_the_window() {
        let curves: Vec<Curve> = (4..40)
            .map(|m| Curve::new(line(m), Basis::bspline(), Ends::Open))
            .collect();
        let b = Batch::uniform(&curves, 5).unwrap();
        for (window, align) in [(1 << 20, 8), (64, 8), (17, 1), (13, 4), (6, 1)] {
            check_plan(&b, window, align);
        }
        assert!(matches!(
            b.plan(4, 1),
            Err(BatchError::SegmentTooLarge { .. })
        ));
        assert_eq!(b.plan(1 << 20, 8).unwrap().len(), 1);
    }
}
