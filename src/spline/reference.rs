//! The CPU reference evaluator, in `f64`: points and derivatives of any basis, and uniform sampling.
//!
//! This is what every GPU result is checked against, so it is written to be obviously right rather
//! than fast: each vertex is the basis's weight rows applied to the segment's window of control
//! points (see [`Curve::control_points`]), in `f64`.

use crate::spline::{Basis, Weights};
use crate::spline::{Curve, CurveError};
use glam::{DVec3, DVec4};

/// A segment's window: the four control points its weights apply to.
pub type Window = [DVec4; 4];

/// The window of four control points from `first`, `None` where `points` ends before it does:
/// segment `i` of a curve is `window(&curve.control_points()?, i · step)`.
pub fn window(points: &[DVec4], first: usize) -> Option<&Window> {
    points.get(first..)?.first_chunk()
}

/// `Σ w_k · K_k` over a window.
pub fn apply(w: Weights, window: &Window) -> DVec4 {
    w[0] * window[0] + w[1] * window[1] + w[2] * window[2] + w[3] * window[3]
}

/// `S(t)` of one segment.
pub fn eval(basis: &Basis, window: &Window, t: f64) -> DVec4 {
    apply(basis.weights(t), window)
}

/// `S'(t)` of one segment, the analytic derivative.
pub fn eval_d1(basis: &Basis, window: &Window, t: f64) -> DVec4 {
    apply(basis.d1_weights(t), window)
}

/// `S''(t)` of one segment.
pub fn eval_d2(basis: &Basis, window: &Window, t: f64) -> DVec4 {
    apply(basis.d2_weights(t), window)
}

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
    if samples == 0 {
        return Err(CurveError::NoSamples);
    }
    let points = curve.control_points()?;
    let n = curve.segment_count()?;
    let bases = curve.segment_bases()?;
    let step = bases.get(0).step();
    // The control points are in memory, so n·S + 1 vertices are addressable unless S is absurd:
    // the iterator counts in u64 and yields them one by one.
    let count = vertex_count(n as u64, samples).ok_or(CurveError::NoSamples)?;
    Ok((0..count).map(move |k| {
        let (i, t) = uniform_site(k as usize, n, samples);
        let window = window(&points, i * step).expect("the control points cover every segment");
        let basis = bases.get(i);
        RefVertex {
            segment: i,
            t,
            position: eval(basis, window, t),
            tangent: eval_d1(basis, window, t).truncate(),
            u: (i as f64 + t) / n as f64,
        }
    }))
}

/// The adaptive tessellation of `curve`: segment `i` gets its own count `S_i` from
/// [`crate::spline::flatten::counts`] (the same counts as the GPU's), sampled at `t = j / S_i`, and the
/// last vertex is `t = 1` of the last segment (`docs/conventions.md`).
pub fn adaptive(
    curve: &Curve,
    tolerance: crate::spline::flatten::Tolerance,
) -> Result<impl Iterator<Item = RefVertex> + '_, CurveError> {
    at_counts(curve, crate::spline::flatten::counts(curve, tolerance)?)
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
    use crate::spline::Ends;

    #[test]
    fn bspline_by_hand() {
        // One B-spline segment over (0,0) (1,0) (2,2) (3,0): S(0) = (K0 + 4K1 + K2)/6 = (1, 1/3),
        // S(1) = (K1 + 4K2 + K3)/6 = (2, 4/3), S'(0) = (K2 − K0)/2 = (1, 1), S'(1) = (K3 − K1)/2 = (1, 0),
        // S(1/2) = (K0 + 23K1 + 23K2 + K3)/48 = (1.5, 46/48).
        let k = [(0.0, 0.0), (1.0, 0.0), (2.0, 2.0), (3.0, 0.0)]
            .map(|(x, y)| DVec4::new(x, y, 0.0, 1.0));
        let b = Basis::bspline();
        let near = |a: DVec4, x: f64, y: f64| (a.x - x).abs() < 1e-14 && (a.y - y).abs() < 1e-14;
        assert!(near(eval(&b, &k, 0.0), 1.0, 1.0 / 3.0));
        assert!(near(eval(&b, &k, 1.0), 2.0, 4.0 / 3.0));
        assert!(near(eval(&b, &k, 0.5), 1.5, 46.0 / 48.0));
        assert!(near(eval_d1(&b, &k, 0.0), 1.0, 1.0));
        assert!(near(eval_d1(&b, &k, 1.0), 1.0, 0.0));
        // S'' = (K0 − 2K1 + K2)(1 − t) + (K1 − 2K2 + K3) t: (0, 2) at 0, (0, −4) at 1.
        assert!(near(eval_d2(&b, &k, 0.0), 0.0, 2.0));
        assert!(near(eval_d2(&b, &k, 1.0), 0.0, -4.0));
        assert!((eval(&b, &k, 0.3).w - 1.0).abs() < 1e-15);
    }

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
