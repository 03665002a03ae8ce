//! The CPU reference evaluator, in `f64`: points and derivatives of any basis, and uniform sampling.
//!
//! This is what every GPU result is checked against, so it is written to be obviously right rather
//! than fast: each vertex is the basis's weight rows applied to the segment's window of control
//! points (see [`Curve::control_points`]), in `f64`.

use super::curve::{Curve, CurveError};
use super::flatten::{Tolerance, counts};
use glam::{DVec3, DVec4};

// The evaluation of one segment lives in `eval` (which `flatten` uses too); re-exported so that
// `reference::eval` reads as it always has.
pub use super::eval::{Window, apply, eval, eval_d1, eval_d2, window};

/// One vertex of a tessellation, in `f64`, with the fields of `tessellate --format csv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefVertex {
    /// The segment `i`.
    pub segment: usize,
    /// The segment parameter `t` in `[0, 1]`.
    pub t: f64,
    /// `S_i(t)`: `x, y, z` and the interpolated width `w`.
    pub position: DVec4,
    /// `x, y, z` of `S_i'(t)`.
    pub tangent: DVec3,
    /// The curve parameter `(i + t)/n` in `[0, 1]`.
    pub u: f64,
}

/// The number of vertices of `segments` segments sampled `samples` times each: `n·S + 1`, or `None`
/// where that overflows `u64`.
pub fn vertex_count(segments: u64, samples: u32) -> Option<u64> {
    segments.checked_mul(samples as u64)?.checked_add(1)
}

/// Where vertex `k` of a uniform tessellation lies: segment `i = min(⌊k/S⌋, n − 1)` and
/// `t = (k − i·S)/S`, so the last vertex is `t = 1` of the last segment (`docs/conventions.md`).
/// `segments` and `samples` are at least 1.
pub fn uniform_site(k: usize, segments: usize, samples: u32) -> (usize, f64) {
    let s = (samples as usize).max(1);
    let i = (k / s).min(segments.max(1) - 1);
    (i, (k - i * s) as f64 / s as f64)
}

/// The uniform tessellation of `curve` with `samples ≥ 1` vertices per segment, vertex by vertex
/// (nothing is allocated per vertex, so it streams outputs of any size). An error where the curve
/// has no segments, or `samples` is 0.
pub fn uniform(
    curve: &Curve,
    samples: u32,
) -> Result<impl Iterator<Item = RefVertex> + '_, CurveError> {
    let sampler = Uniform::new(curve, samples)?;
    Ok((0..sampler.len()).map(move |k| sampler.vertex(k)))
}

/// A curve made ready for uniform sampling at `samples` vertices a segment: its control points
/// and segment matrices, found once, and any vertex of the tessellation ([`uniform`]) by its
/// number. It is `Sync`, so that threads can each evaluate their own range of one curve:
///
/// ```
/// use matspline::{Basis, Curve, Ends};
/// use matspline::spline::reference::{self, Uniform};
/// use glam::DVec4;
///
/// let knots = (0..9).map(|i| DVec4::new(i as f64, (i * i) as f64, 0.0, 1.0)).collect();
/// let curve = Curve::new(knots, Basis::bspline(), Ends::Open);
/// let sampler = Uniform::new(&curve, 8)?;
/// let (sampler, half) = (&sampler, sampler.len() / 2);
/// let halves: Vec<_> = std::thread::scope(|s| {
///     let a = s.spawn(move || sampler.range(0..half).collect::<Vec<_>>());
///     let b = s.spawn(move || sampler.range(half..sampler.len()).collect::<Vec<_>>());
///     [a.join().unwrap(), b.join().unwrap()].concat()
/// });
/// assert_eq!(halves, reference::uniform(&curve, 8)?.collect::<Vec<_>>());
/// # Ok::<(), matspline::CurveError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Uniform<'a> {
    points: Vec<DVec4>,
    bases: crate::spline::SegmentBases<'a>,
    step: usize,
    segments: usize,
    samples: u32,
    count: u64,
}

impl<'a> Uniform<'a> {
    /// `curve` made ready for `samples` vertices a segment: an error where it has no segments, or
    /// `samples` is 0.
    pub fn new(curve: &'a Curve, samples: u32) -> Result<Uniform<'a>, CurveError> {
        if samples == 0 {
            return Err(CurveError::NoSamples);
        }
        let points = curve.control_points()?;
        let segments = curve.segment_count()?;
        let bases = curve.segment_bases()?;
        let step = bases.get(0).step();
        // The control points are in memory, so n·S + 1 vertices are addressable unless S is
        // absurd: vertices are counted in u64.
        let count = vertex_count(segments as u64, samples).ok_or(CurveError::NoSamples)?;
        Ok(Uniform {
            points,
            bases,
            step,
            segments,
            samples,
            count,
        })
    }

    /// The number of vertices, `n·S + 1`.
    pub fn len(&self) -> u64 {
        self.count
    }

    /// Whether there are none (never: a curve that samples has a vertex at least).
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Vertex `k` (less than [`len`](Self::len)), as [`uniform`] yields it.
    pub fn vertex(&self, k: u64) -> RefVertex {
        let (i, t) = uniform_site(k as usize, self.segments, self.samples);
        let window =
            window(&self.points, i * self.step).expect("the control points cover every segment");
        let basis = self.bases.get(i);
        RefVertex {
            segment: i,
            t,
            position: eval(basis, window, t),
            tangent: eval_d1(basis, window, t).truncate(),
            u: (i as f64 + t) / self.segments as f64,
        }
    }

    /// Vertices `range` (within [`len`](Self::len)), in order.
    pub fn range(&self, range: std::ops::Range<u64>) -> impl Iterator<Item = RefVertex> + '_ {
        range.map(|k| self.vertex(k))
    }
}

/// The adaptive tessellation of `curve`: segment `i` gets its own count `S_i` from
/// [`flatten::counts`](counts) (the same counts as the GPU's), sampled at `t = j / S_i`, and the
/// last vertex is `t = 1` of the last segment (`docs/conventions.md`).
pub fn adaptive(
    curve: &Curve,
    tolerance: Tolerance,
) -> Result<impl Iterator<Item = RefVertex> + '_, CurveError> {
    at_counts(curve, counts(curve, tolerance)?)
}

/// `curve` tessellated with `counts[i]` samples on segment `i`, numbered as [`adaptive`] numbers
/// them: the reference for an attribute tessellated at another curve's counts (the GPU's
/// adaptive attributes). An error where `counts` does not have one entry per segment, or an entry
/// is 0.
pub fn at_counts(
    curve: &Curve,
    counts: Vec<u32>,
) -> Result<impl Iterator<Item = RefVertex> + '_, CurveError> {
    let points = curve.control_points()?;
    let n = counts.len();
    let segments = curve.segment_count()?;
    if n != segments {
        return Err(CurveError::CountMismatch {
            counts: n,
            segments,
        });
    }
    if counts.contains(&0) {
        return Err(CurveError::NoSamples);
    }
    let bases = curve.segment_bases()?;
    let step = bases.get(0).step();
    Ok(counts.into_iter().enumerate().flat_map(move |(i, s)| {
        let window = *window(&points, i * step).expect("the control points cover every segment");
        let basis = *bases.get(i);
        let last = usize::from(i + 1 == n);
        (0..s as usize + last).map(move |j| {
            let t = j as f64 / s as f64;
            RefVertex {
                segment: i,
                t,
                position: eval(&basis, &window, t),
                tangent: eval_d1(&basis, &window, t).truncate(),
                u: (i as f64 + t) / n as f64,
            }
        })
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spline::{Basis, Ends};

    #[test]
    fn uniform_numbering() {
        let k: Vec<DVec4> = (0..6)
            .map(|i| DVec4::new(i as f64, 0.0, 0.0, 1.0))
            .collect();
        let c = Curve::new(k, Basis::catmull_rom(), Ends::Open);
        let v: Vec<RefVertex> = uniform(&c, 4).unwrap().collect();
        assert_eq!(v.len(), 3 * 4 + 1);
        assert_eq!((v[0].segment, v[0].t), (0, 0.0));
        assert_eq!((v[5].segment, v[5].t), (1, 0.25));
        assert_eq!((v[12].segment, v[12].t, v[12].u), (2, 1.0, 1.0));
        // Catmull-Rom through collinear, evenly spaced knots moves at unit speed.
        assert!(v.iter().all(|x| (x.tangent.x - 1.0).abs() < 1e-14));
        assert!((v[12].position.x - 4.0).abs() < 1e-14);
    }
}
