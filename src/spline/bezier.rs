//! Exact conversion of any matrix-spline segment to its cubic Bézier control points, and SVG output.
//!
//! Every cubic segment is a cubic Bézier: with `P = [S(0), S(0) + S'(0)/3, S(1) − S'(1)/3, S(1)]`
//! the Bézier polynomial reproduces `S` exactly. In matrix form the control points are
//! `B⁻¹·M·K`, where `B` is the Bézier basis matrix, so the conversion is a change of basis
//! computed once per basis, not a fit.
//!
//! ```
//! use matspline::spline::{bezier, reference};
//! use matspline::{Basis, Curve, Ends};
//! use glam::DVec4;
//!
//! let knots: Vec<DVec4> = [(0.0, 0.0), (1.0, 2.0), (3.0, 2.0), (4.0, 0.0), (5.0, 1.0)]
//!     .map(|(x, y)| DVec4::new(x, y, 0.0, 1.0))
//!     .to_vec();
//! let curve = Curve::new(knots, Basis::bspline(), Ends::Open);
//! let segments = bezier::curve_to_beziers(&curve)?;
//! assert_eq!(segments.len(), 2);
//! // Each segment's Bézier polynomial is the segment itself: compare at t = 0.3.
//! let t = 0.3;
//! let [p0, p1, p2, p3] = segments[1];
//! let u = 1.0 - t;
//! let b = p0 * u * u * u + p1 * 3.0 * u * u * t + p2 * 3.0 * u * t * t + p3 * t * t * t;
//! let exact = reference::eval(&curve.basis, reference::window(&curve.knots, 1).unwrap(), t);
//! assert!((b - exact).length() < 1e-12);
//! // And as SVG, one path per curve.
//! let svg = bezier::to_svg(&[curve])?;
//! assert!(svg.starts_with("<svg") && svg.contains("<path d=\"M "));
//! # Ok::<(), matspline::CurveError>(())
//! ```

use super::basis::{Basis, Matrix4};
use super::curve::{Curve, CurveError, Ends, SegmentBases};
use super::eval::{apply, window};
use glam::DVec4;
use std::fmt::Write;

/// `B⁻¹` in the memo's row order: row `r` gives control point `P_r` as a combination of the
/// coefficient rows `(t³, t², t, 1)`: `P0 = d`, `P1 = d + c/3`, `P2 = d + 2c/3 + b/3`, `P3 = a + b + c + d`.
const BEZIER_INVERSE: Matrix4 = [
    [0.0, 0.0, 0.0, 1.0],
    [0.0, 0.0, 1.0 / 3.0, 1.0],
    [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0],
    [1.0, 1.0, 1.0, 1.0],
];

/// The matrix `B⁻¹·M` whose row `r` gives Bézier control point `P_r` as weights of the window's knots.
pub fn to_bezier_matrix(basis: &Basis) -> Matrix4 {
    let m = basis.matrix();
    let mut out = [[0.0; 4]; 4];
    for (r, row) in out.iter_mut().enumerate() {
        for (k, x) in row.iter_mut().enumerate() {
            *x = (0..4).map(|j| BEZIER_INVERSE[r][j] * m[j][k]).sum();
        }
    }
    out
}

/// The four Bézier control points of every segment of `curve`, in order.
pub fn curve_to_beziers(curve: &Curve) -> Result<Vec<[DVec4; 4]>, CurveError> {
    let bases = curve.segment_bases()?;
    let points = curve.control_points()?;
    let step = bases.get(0).step();
    let uniform = to_bezier_matrix(bases.get(0));
    Ok((0..curve.segment_count()?)
        .map(|i| {
            let w = window(&points, i * step).expect("the control points cover every segment");
            let c = match bases {
                SegmentBases::Uniform(_) => uniform,
                SegmentBases::PerSegment(_) => to_bezier_matrix(bases.get(i)),
            };
            c.map(|row| apply(row, w))
        })
        .collect())
}

/// Bézier segments that join (each starts where the one before ends) as the points of one
/// Bézier curve: the first segment's four, then three of each later one.
pub fn join(segments: &[[DVec4; 4]]) -> Vec<DVec4> {
    let mut out = Vec::with_capacity(3 * segments.len() + 1);
    for (i, s) in segments.iter().enumerate() {
        if i == 0 {
            out.push(s[0]);
        }
        out.extend_from_slice(&s[1..]);
    }
    out
}

/// Whether a segment starting at `start` continues one that ended at `end`, to within `1e-12` of
/// the coordinates' scale `size`.
fn joins(end: DVec4, start: DVec4, size: f64) -> bool {
    (end - start).abs().max_element() <= 1e-12 * (1.0 + size)
}

/// A curve's Bézier segments in runs that join ([`join`] each): one run for a C0 curve, a new
/// one wherever a segment does not start where the one before it ended (a basis that is not C0).
pub fn c0_runs(segments: &[[DVec4; 4]]) -> Vec<&[[DVec4; 4]]> {
    let size = segments
        .iter()
        .flatten()
        .map(|p| p.abs().max_element())
        .fold(0.0, f64::max);
    let mut runs = Vec::new();
    let mut start = 0;
    for i in 1..segments.len() {
        if !joins(segments[i - 1][3], segments[i][0], size) {
            runs.push(&segments[start..i]);
            start = i;
        }
    }
    if !segments.is_empty() {
        runs.push(&segments[start..]);
    }
    runs
}

/// An SVG document drawing each curve as one `<path>` of exact cubic Bézier commands.
///
/// Curves are drawn in the `x, y` plane with `y` up (the document flips its `y` axis); the view
/// box is the control points' bounding box, which contains every curve, with a 5% margin. A segment
/// that does not start where the previous one ended (a basis that is not C0) starts a new subpath;
/// a closed curve's path ends with `Z`.
pub fn to_svg(curves: &[Curve]) -> Result<String, CurveError> {
    let beziers = curves
        .iter()
        .map(curve_to_beziers)
        .collect::<Result<Vec<_>, _>>()?;
    let (mut lo, mut hi) = (DVec4::splat(f64::INFINITY), DVec4::splat(f64::NEG_INFINITY));
    for p in beziers.iter().flatten().flatten() {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    if beziers.iter().all(|b| b.is_empty()) {
        (lo, hi) = (DVec4::ZERO, DVec4::ONE);
    }
    let size = (hi - lo).truncate().truncate().max_element().max(1e-9);
    let margin = 0.05 * size;
    let (x0, y0) = (lo.x - margin, lo.y - margin);
    let (w, h) = (hi.x - lo.x + 2.0 * margin, hi.y - lo.y + 2.0 * margin);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="{x0:?} {:?} {w:?} {h:?}" width="800" height="{:.0}">"#,
        -(y0 + h),
        // The ratio first: `800 · h` overflows where `h` is near f64's limit (the curve check
        // allows points up to about 1e306), the ratio is within [1/11, 11] (each side is at least
        // the margin, a tenth of the larger one).
        800.0 * (h / w)
    );
    let _ = writeln!(
        s,
        r#"<g transform="scale(1,-1)" fill="none" stroke="black" stroke-width="{:?}" stroke-linecap="round" stroke-linejoin="round">"#,
        size / 300.0
    );
    for (curve, segs) in curves.iter().zip(&beziers) {
        let mut d = String::new();
        let mut pen: Option<DVec4> = None;
        for b in segs {
            let joined = pen.is_some_and(|p| joins(p, b[0], size));
            if !joined {
                let _ = write!(d, "M {:?} {:?} ", b[0].x, b[0].y);
            }
            let _ = write!(
                d,
                "C {:?} {:?} {:?} {:?} {:?} {:?} ",
                b[1].x, b[1].y, b[2].x, b[2].y, b[3].x, b[3].y
            );
            pen = Some(b[3]);
        }
        if curve.ends == Ends::Closed && !d.is_empty() {
            d.push('Z');
        }
        let _ = writeln!(s, r#"<path d="{}"/>"#, d.trim_end());
    }
    s.push_str("</g>\n</svg>\n");
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spline::eval::eval;

    /// Found by the strand-file fuzzer: a knot at −3.2e305 gave `height="inf"` (800 · h overflowed).
    #[test]
    fn an_svg_of_huge_coordinates_is_finite() {
        for y in [-3.1958334443036182e305, 1e306, -1.5e306] {
            let knots = vec![
                DVec4::new(14.6, y, 92.5, 1.0),
                DVec4::new(-87.9, 35.8, 93.8, 1.0),
                DVec4::new(3.0, -60.6, -54.5, 1.0),
            ];
            let c = Curve::new(knots, Basis::bspline(), crate::spline::Ends::Closed);
            let Ok(svg) = to_svg(&[c]) else { continue };
            let lower = svg.to_lowercase();
            assert!(!lower.contains("inf") && !lower.contains("nan"), "{svg}");
        }
    }

    #[test]
    fn bezier_of_bezier_is_identity() {
        let c = to_bezier_matrix(&Basis::bezier());
        for (r, row) in c.iter().enumerate() {
            for (k, x) in row.iter().enumerate() {
                assert!((x - (r == k) as u8 as f64).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn controls_reproduce_the_segment() {
        let b = Basis::tspline(0.3, 0.8).unwrap();
        let w = [1.0, -2.0, 4.0, 0.5].map(|x| DVec4::new(x, x * x, -x, 1.0 + x));
        let c = to_bezier_matrix(&b).map(|row| apply(row, &w));
        let bez = Basis::bezier();
        for t in [0.0, 0.2, 0.5, 0.9, 1.0] {
            let d = eval(&b, &w, t) - eval(&bez, &c, t);
            assert!(d.abs().max_element() < 1e-13, "{t}: {d}");
        }
    }
}
