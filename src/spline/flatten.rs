//! Adaptive sampling: how many uniform samples each segment needs to stay within a tolerance.
//!
//! For a matrix spline the second derivative `S_i''(t) = [6t 2 0 0] · M · K` is linear in `t`, so
//! its length on `[0, 1]` is largest at an end: `max |S''| = max(|S''(0)|, |S''(1)|)`. Sampling the
//! segment uniformly at `n` pieces and joining the samples by straight lines, each piece is the
//! chord of a curve whose second derivative is at most that large over a parameter interval of
//! `1/n`, and the chord of a `C²` curve over an interval of length `h` deviates from it by at most
//! `h² · max |S''| / 8`. So every point of the polyline lies within
//!
//! ```text
//! max |S''| / (8 n²)
//! ```
//!
//! of the curve (measured in `x, y, z`; the width `w` is not a distance), and the smallest safe count
//! is `n = ⌈√(max |S''| / (8 · tolerance))⌉`, at least 1 and at most [`MAX_SAMPLES`] (past that
//! the bound is no longer guaranteed: a segment that needs more is drawn at [`MAX_SAMPLES`]).
//!
//! The count must be the same on the CPU and the GPU, vertex for vertex. Both therefore compute it
//! in `f32` from the same `f32` data in the same order of operations, and without a square root:
//! `n` is the smallest integer with `|S''|² ≤ 64·tol²·n⁴` at both ends, found by stepping from an
//! estimate with comparisons of exactly rounded products (`count` and `count_for` in
//! `shaders/tessellate.wgsl` are the twins of [`segment_count`] and [`count_for`]).

use super::basis::Basis;
use super::conditions;
use super::curve::{Curve, CurveError};
use super::eval::{Window, eval_d2};
use glam::Vec4;

/// The most samples a segment gets, however tight the tolerance.
pub const MAX_SAMPLES: u32 = 1024;

/// A tolerance on the distance between the polyline and the curve.
///
/// It bounds how far any point of the tessellated polyline (in `x, y, z`) may be from the exact
/// curve; [`counts`] gives each segment the fewest samples that stay within it.
///
/// ```
/// use matspline::spline::flatten::{self, Tolerance};
/// use matspline::spline::eval::window;
/// use matspline::{Basis, Curve, Ends};
/// use glam::DVec4;
///
/// let knots: Vec<DVec4> = [(0.0, 0.0), (1.0, 3.0), (2.0, -3.0), (3.0, 3.0), (4.0, 0.0)]
///     .map(|(x, y)| DVec4::new(x, y, 0.0, 1.0))
///     .to_vec();
/// let curve = Curve::new(knots, Basis::catmull_rom(), Ends::Open);
/// // Half a pixel at 100 pixels a unit is 0.005 units.
/// let tolerance = Tolerance::Pixels { pixels: 0.5, pixels_per_unit: 100.0 };
/// assert_eq!(tolerance.world(), 0.005);
/// let counts = flatten::counts(&curve, tolerance)?;
/// assert_eq!(counts.len(), 2);
/// for (i, &n) in counts.iter().enumerate() {
///     let w = window(&curve.knots, i).unwrap();
///     assert!(flatten::deviation_bound(&curve.basis, w, n) <= 0.005 * 1.001);
/// }
/// assert!(flatten::counts(&curve, Tolerance::World(0.0)).is_err());
/// # Ok::<(), matspline::CurveError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tolerance {
    /// In the curve's own units.
    World(f64),
    /// In pixels, for a view that maps one world unit to `pixels_per_unit` pixels.
    Pixels {
        /// The tolerance in pixels.
        pixels: f64,
        /// The view's scale.
        pixels_per_unit: f64,
    },
}

impl Tolerance {
    /// The tolerance in world units.
    pub fn world(self) -> f64 {
        match self {
            Tolerance::World(t) => t,
            Tolerance::Pixels {
                pixels,
                pixels_per_unit,
            } => pixels / pixels_per_unit,
        }
    }

    /// `64·tol²` in `f32`, the constant both CPU and GPU compare against.
    pub fn limit(self) -> f32 {
        let t = self.world() as f32;
        64.0 * t * t
    }

    /// Whether the GPU counts with this tolerance exactly as the CPU does: it is positive, its [`Tolerance::limit`]
    /// is a normal `f32` (not 0, subnormal, infinite or NaN; a GPU may flush subnormals and
    /// assume no infinities) and so is `limit · MAX_SAMPLES⁴`, the largest product a count
    /// compares against. In world units: from about 1.4e-20 to 2.2e12.
    pub fn is_valid(self) -> bool {
        let limit = self.limit();
        self.world() > 0.0
            && limit.is_normal()
            && (limit * (MAX_SAMPLES as f32).powi(4)).is_normal()
    }
}

/// The window's four control points in `f32`, as the GPU sees them.
fn window_f32(points: &[glam::DVec4]) -> [Vec4; 4] {
    [points[0], points[1], points[2], points[3]].map(|p| p.as_vec4())
}

/// `p0·r[0] + p1·r[1] + p2·r[2] + p3·r[3]`, left to right, as the shader writes it.
fn combine(p: &[Vec4; 4], r: [f32; 4]) -> Vec4 {
    ((p[0] * r[0] + p[1] * r[1]) + p[2] * r[2]) + p[3] * r[3]
}

fn length_squared(v: Vec4) -> f32 {
    (v.x * v.x + v.y * v.y) + v.z * v.z
}

/// The sample count of one segment from the `f32` rows of its matrix and its `f32` window, and
/// the constant `limit = 64·tol²` ([`Tolerance::limit`]).
pub fn segment_count(rows: &[[f32; 4]; 4], window: &[Vec4; 4], limit: f32) -> u32 {
    let a3 = combine(window, rows[0]);
    let a2 = combine(window, rows[1]);
    // S''(0) = 2·a2, S''(1) = 6·a3 + 2·a2.
    let d0 = a2 * 2.0;
    let d1 = a3 * 6.0 + d0;
    let q = length_squared(d0).max(length_squared(d1));
    count_for(q, limit)
}

/// The smallest `n` in `1..=MAX_SAMPLES` with `q ≤ limit·n⁴` (`MAX_SAMPLES` where there is none).
pub fn count_for(q: f32, limit: f32) -> u32 {
    let fits = |n: u32| {
        let m = n as f32;
        q <= limit * (m * m) * (m * m)
    };
    if !(q.is_finite() && limit > 0.0 && fits(MAX_SAMPLES)) {
        return MAX_SAMPLES;
    }
    // An estimate from roots, then exact steps: the roots may round either way.
    let mut n = ((q / limit).sqrt().sqrt().ceil() as u32).clamp(1, MAX_SAMPLES);
    while n < MAX_SAMPLES && !fits(n) {
        n += 1;
    }
    while n > 1 && fits(n - 1) {
        n -= 1;
    }
    n
}

/// The `f32` rows of a basis, as the GPU's basis record holds them.
pub fn rows_f32(basis: &Basis) -> [[f32; 4]; 4] {
    basis.matrix().map(|r| r.map(|x| x as f32))
}

/// The sample count of every segment of `curve`, exactly as the GPU computes them; an error where
/// the tolerance is not [`Tolerance::is_valid`].
pub fn counts(curve: &Curve, tolerance: Tolerance) -> Result<Vec<u32>, CurveError> {
    if !tolerance.is_valid() {
        return Err(CurveError::Tolerance(tolerance.world()));
    }
    let points = curve.control_points()?;
    let limit = tolerance.limit();
    let n = curve.segment_count()?;
    let window = |first: usize| window_f32(&points[first..first + 4]);
    let Some(cs) = &curve.conditions else {
        let rows = rows_f32(&curve.basis);
        let step = curve.basis.step();
        return Ok((0..n)
            .map(|i| segment_count(&rows, &window(i * step), limit))
            .collect());
    };
    // Each segment's rows as the GPU builds them from its two knots' f32 conditions, once the
    // reference's own checks pass (every segment's f64 matrix finite).
    curve.segment_bases()?;
    let knot = curve.point_knots()?;
    Ok((0..n)
        .map(|i| {
            let rows = conditions::rows_f32(&cs[knot(i + 1)], &cs[knot(i + 2)]);
            segment_count(&rows, &window(i), limit)
        })
        .collect())
}

/// The deviation bound of a segment sampled `n` times: `max |S''| / (8 n²)`, in `f64`.
pub fn deviation_bound(basis: &Basis, window: &Window, n: u32) -> f64 {
    let d = |t| eval_d2(basis, window, t).truncate().length();
    d(0.0).max(d(1.0)) / (8.0 * (n as f64) * (n as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn count_is_the_smallest_that_fits() {
        let limit = Tolerance::World(0.01).limit();
        for q in [0.0f32, 1e-9, 0.5, 1.0, 3.0, 1e3, 1e6, 1e9] {
            let n = count_for(q, limit);
            let m = n as f32;
            assert!(q <= limit * (m * m) * (m * m) || n == MAX_SAMPLES);
            if n > 1 {
                let m = (n - 1) as f32;
                assert!(
                    q > limit * (m * m) * (m * m),
                    "{q}: {n} is not the smallest"
                );
            }
        }
        assert_eq!(count_for(f32::NAN, limit), MAX_SAMPLES);
        assert_eq!(count_for(1e30, limit), MAX_SAMPLES);
        assert_eq!(count_for(0.0, limit), 1);
    }

    #[test]
    fn straight_lines_need_one_sample() {
        let knots = (0..6)
            .map(|k| glam::DVec4::new(k as f64, 2.0 * k as f64, 0.0, 1.0))
            .collect();
        let c = Curve::new(knots, Basis::catmull_rom(), crate::Ends::Open);
        assert_eq!(counts(&c, Tolerance::World(1e-6)).unwrap(), vec![1, 1, 1]);
    }

    #[test]
    fn pixels_divide_by_the_scale() {
        let t = Tolerance::Pixels {
            pixels: 0.25,
            pixels_per_unit: 100.0,
        };
        assert_eq!(t.world(), 0.0025);
    }
}
