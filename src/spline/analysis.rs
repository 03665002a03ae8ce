//! Properties of a basis proved from its matrix alone: continuity, interpolation, convex hull, M-family membership.
//!
//! The memo's conclusion: "linear conditions on polynomials and their derivatives are equivalent to
//! corresponding conditions on their coefficients", and a matrix spline's coefficients are linear in
//! its knots, so each property that must hold "for every knot sequence" is a linear identity between
//! weight rows. For example C0 asks `S_i(1) = S_{i+1}(0)`: the row `[1 1 1 1]·M` applied to the window
//! of segment `i` must equal the row `[0 0 0 1]·M` applied to the window `step` knots later, knot by
//! knot. Every check below is such an identity, tested entry by entry within [`TOLERANCE`].

use super::basis::{Basis, MSplineParams, Weights};

/// Identities are checked to within `TOLERANCE · (1 + max |M_jk|)` in every entry. Matrices built from
/// the memo's closed forms are exact to a few ulps, so `1e-9` separates "holds" from "fails" with
/// seven orders of magnitude to spare either way.
pub const TOLERANCE: f64 = 1e-9;

/// Everything `matspline analyze` reports, computed from the matrix.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Analysis {
    /// Adding a constant to every knot adds it to the curve: the weights sum to 1 for every `t`,
    /// `M·[1 1 1 1]ᵀ = [0 0 0 1]ᵀ`.
    pub translation_invariant: bool,
    /// `S_i(1) = S_{i+1}(0)` for every knot sequence.
    pub c0: bool,
    /// C0, and `S_i'(1) = S_{i+1}'(0)`.
    pub c1: bool,
    /// C1, and `S_i''(1) = S_{i+1}''(0)`.
    pub c2: bool,
    /// C0, and `b1·S_i'(1) = S_{i+1}'(0)` for one `b1 > 0`, with a derivative that is not identically zero.
    pub g1: bool,
    /// That `b1`, when `g1` holds.
    pub g1_ratio: Option<f64>,
    /// G1, and `b1²·S_i''(1) + b2·S_i'(1) = S_{i+1}''(0)` for one `b2`.
    pub g2: bool,
    /// `[b1, b2]`, when `g2` holds.
    pub beta: Option<[f64; 2]>,
    /// The curve passes through its knots: `S_i(0) = K_{i+1}` and `S_i(1) = K_{i+2}`.
    pub interpolating: bool,
    /// Every blending weight is `≥ 0` on `[0, 1]` and they sum to 1, so each segment lies in the
    /// convex hull of its four knots.
    pub convex_hull: bool,
    /// The M-spline parameters that reproduce the matrix, for a C0, translation-invariant basis of
    /// step 1 whose end derivatives have the memo's G1 form; parameters that do not affect the
    /// matrix (`s` when `i = 0`; `g` and `d` when `t = 0`) are given their Catmull-Rom values.
    pub m_spline: Option<MSplineParams>,
}

/// Why a basis has no M-spline parameters, for `matrix --as-m`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum NotMSpline {
    /// Bézier-like bases whose windows do not move by one knot.
    #[error("its step is {0}: M-splines move their window by one knot")]
    Step(usize),
    /// The weights do not sum to 1.
    #[error("it is not translation invariant: its weights do not sum to 1")]
    NotTranslationInvariant,
    /// The segments do not join.
    #[error("it is not C0: S_i(1) differs from S_(i+1)(0)")]
    NotC0,
    /// Translation invariant and C0, but no `i, s, g, t, d` reproduce the matrix: equation (7)
    /// reaches neither its end values nor its end derivatives (or not both at once).
    #[error(
        "no M-spline parameters reproduce its matrix: equation (7) needs S_i(0) = [i(1-s), 1-i, is, 0], S_i'(0) = (1-g)t[d-1, 1-2d, d, 0] and S_i'(1) = gt[0, d-1, 1-2d, d] over K_i..K_(i+3)"
    )]
    NoParameters,
}

/// The residual, knot by knot, of `left·(window of segment i) = right·(window of segment i+1)`,
/// over the `step + 4` knots the two windows span.
fn joint(left: Weights, right: Weights, step: usize) -> Vec<f64> {
    let mut r = vec![0.0; step + 4];
    for k in 0..4 {
        r[k] += left[k];
        r[k + step] -= right[k];
    }
    r
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, x| a.max(x.abs()))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `left` and `right` spread over the windows of two consecutive segments.
fn spread(left: Weights, right: Weights, step: usize) -> (Vec<f64>, Vec<f64>) {
    let mut l = vec![0.0; step + 4];
    let mut r = vec![0.0; step + 4];
    l[..4].copy_from_slice(&left);
    r[step..].copy_from_slice(&right);
    (l, r)
}

/// The smallest value of the cubic `a t³ + b t² + c t + d` on `[0, 1]`, exactly: the ends or the
/// roots of the derivative inside the interval.
fn cubic_min(a: f64, b: f64, c: f64, d: f64) -> f64 {
    let f = |t: f64| ((a * t + b) * t + c) * t + d;
    let mut m = f(0.0).min(f(1.0));
    // f'(t) = 3a t² + 2b t + c
    let (qa, qb, qc) = (3.0 * a, 2.0 * b, c);
    let mut roots = Vec::new();
    if qa.abs() > f64::EPSILON * (qb.abs() + qc.abs()) {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let s = disc.sqrt();
            roots.push((-qb + s) / (2.0 * qa));
            roots.push((-qb - s) / (2.0 * qa));
        }
    } else if qb != 0.0 {
        roots.push(-qc / qb);
    }
    for t in roots {
        if (0.0..=1.0).contains(&t) {
            m = m.min(f(t));
        }
    }
    m
}

/// The matrix properties of `basis`; see [`Analysis`] for what each means.
///
/// ```
/// use matspline::Basis;
/// use matspline::spline::analysis::analyze;
///
/// let b = analyze(&Basis::bspline());
/// assert!(b.c2 && b.convex_hull && !b.interpolating);
/// let cr = analyze(&Basis::catmull_rom());
/// assert!(cr.interpolating && cr.c1 && !cr.c2 && !cr.convex_hull);
/// // Catmull-Rom is an M-spline that passes through its knots: interpolation i = 0.
/// assert_eq!(cr.m_spline.map(|p| p.i), Some(0.0));
/// ```
pub fn analyze(basis: &Basis) -> Analysis {
    let m = basis.matrix();
    let step = basis.step();
    let tol = TOLERANCE * (1.0 + basis.magnitude());
    let zero = |v: &[f64]| max_abs(v) <= tol;

    let (translation_invariant, c0) = invariant_and_c0(basis);
    let (p0, p1) = (basis.weights(0.0), basis.weights(1.0));
    let (v0, v1) = (basis.d1_weights(0.0), basis.d1_weights(1.0));
    let (a0, a1) = (basis.d2_weights(0.0), basis.d2_weights(1.0));
    let c1 = c0 && zero(&joint(v1, v0, step));
    let c2 = c1 && zero(&joint(a1, a0, step));

    // G1: the best b1 in the least-squares sense, then the identity checked with it.
    let (l1, r1) = spread(v1, v0, step);
    let g1_ratio = (c0 && max_abs(&l1) > tol)
        .then(|| dot(&l1, &r1) / dot(&l1, &l1))
        .filter(|&b1| b1 > tol)
        .filter(|&b1| zero(&joint(v1.map(|x| b1 * x), v0, step)));
    let g1 = g1_ratio.is_some();

    let beta = g1_ratio.and_then(|b1| {
        let (l2, r2) = spread(a1, a0, step);
        let rest: Vec<f64> = r2.iter().zip(&l2).map(|(r, l)| r - b1 * b1 * l).collect();
        let b2 = dot(&rest, &l1) / dot(&l1, &l1);
        let residual: Vec<f64> = rest.iter().zip(&l1).map(|(r, l)| r - b2 * l).collect();
        zero(&residual).then_some([b1, b2])
    });

    let interpolating =
        zero(&joint(p0, [0.0, 1.0, 0.0, 0.0], 0)) && zero(&joint(p1, [0.0, 0.0, 1.0, 0.0], 0));

    let convex_hull = translation_invariant
        && (0..4).all(|k| cubic_min(m[0][k], m[1][k], m[2][k], m[3][k]) >= -tol);

    Analysis {
        translation_invariant,
        c0,
        c1,
        c2,
        g1,
        g1_ratio,
        g2: beta.is_some(),
        beta,
        interpolating,
        convex_hull,
        m_spline: m_spline(basis).ok(),
    }
}

/// The M-spline parameters `i, s, g, t, d` of `basis`, read off its matrix and checked by rebuilding it.
///
/// From equation (7): `S(0) = [i(1−s), 1−i, is, 0]`, so `i = 1 − S(0)₁` and `s = S(0)₂ / i`;
/// `S'(0) = (1−g)t·[d−1, 1−2d, d, 0]` and `S'(1) = gt·[0, d−1, 1−2d, d]`, so the speeds
/// `(1−g)t = S'(0)₂ − S'(0)₀` and `gt = S'(1)₃ − S'(1)₁` give `t` and `g`, and either end gives `d`.
pub fn m_spline(basis: &Basis) -> Result<MSplineParams, NotMSpline> {
    if basis.step() != 1 {
        return Err(NotMSpline::Step(basis.step()));
    }
    let (translation_invariant, c0) = invariant_and_c0(basis);
    if !translation_invariant {
        return Err(NotMSpline::NotTranslationInvariant);
    }
    if !c0 {
        return Err(NotMSpline::NotC0);
    }
    let tol = TOLERANCE * (1.0 + basis.magnitude());
    let p0 = basis.weights(0.0);
    let (v0, v1) = (basis.d1_weights(0.0), basis.d1_weights(1.0));
    let i = 1.0 - p0[1];
    let s = if i.abs() > tol { p0[2] / i } else { 0.5 };
    let (u, v) = (v0[2] - v0[0], v1[3] - v1[1]);
    let t = u + v;
    let (g, d) = if t.abs() <= tol {
        (0.5, 0.5)
    } else if u.abs() >= v.abs() {
        (v / t, v0[2] / u)
    } else {
        (v / t, v1[3] / v)
    };
    let p = MSplineParams { i, s, g, t, d };
    let m = basis.matrix();
    // How far the matrix rebuilt from `p` is from the basis's, entry by entry.
    let error = |p: MSplineParams| {
        Basis::mspline(p).map_or(f64::INFINITY, |b| {
            b.matrix()
                .iter()
                .flatten()
                .zip(m.iter().flatten())
                .fold(0.0, |e: f64, (x, y)| e.max((x - y).abs()))
        })
    };
    let e = error(p);
    if e.is_nan() || e > tol {
        return Err(NotMSpline::NoParameters);
    }
    Ok(shortest(p, basis.magnitude(), error))
}

/// `p` with each parameter replaced by the shortest decimal (fewest significant digits) that
/// rebuilds the matrix as closely as the recovered value does, to a few units in the last place:
/// the recovery's arithmetic leaves residues such as `s = 0.4999999999999998` where the family's
/// own parameter is `0.5`.
fn shortest(
    mut p: MSplineParams,
    magnitude: f64,
    error: impl Fn(MSplineParams) -> f64,
) -> MSplineParams {
    let bound = error(p) + f64::EPSILON * (1.0 + magnitude);
    let fields: [fn(&mut MSplineParams) -> &mut f64; 5] = [
        |p| &mut p.i,
        |p| &mut p.s,
        |p| &mut p.g,
        |p| &mut p.t,
        |p| &mut p.d,
    ];
    for field in fields {
        let x = *field(&mut p);
        for digits in 1..=17 {
            // `{:.*e}` rounds to `digits` significant digits; parsing it back is exact.
            let rounded: f64 = format!("{:.*e}", digits - 1, x)
                .parse()
                .expect("a formatted number parses");
            let mut q = p;
            *field(&mut q) = rounded;
            if error(q) <= bound {
                p = q;
                break;
            }
        }
    }
    p
}

/// Translation invariance and C0, shared by [`analyze`] and [`m_spline`].
fn invariant_and_c0(basis: &Basis) -> (bool, bool) {
    let tol = TOLERANCE * (1.0 + basis.magnitude());
    let m = basis.matrix();
    let sums: Vec<f64> = m.iter().map(|r| r.iter().sum()).collect();
    let ti = max_abs(&[sums[0], sums[1], sums[2], sums[3] - 1.0]) <= tol;
    let c0 = max_abs(&joint(basis.weights(1.0), basis.weights(0.0), basis.step())) <= tol;
    (ti, c0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubic_min_finds_interior_minimum() {
        // (t − 0.5)² − 0.25 = t² − t, minimum −0.25 at 0.5.
        assert!((cubic_min(0.0, 1.0, -1.0, 0.0) + 0.25).abs() < 1e-15);
        // t³ − t: minimum at 1/√3.
        let t = 1.0 / 3f64.sqrt();
        assert!((cubic_min(1.0, 0.0, -1.0, 0.0) - (t * t * t - t)).abs() < 1e-15);
        assert_eq!(cubic_min(0.0, 0.0, 0.0, 2.0), 2.0);
    }

    #[test]
    fn bspline_properties() {
        let a = analyze(&Basis::bspline());
        assert!(a.translation_invariant && a.c0 && a.c1 && a.c2 && a.g1 && a.g2);
        assert!(a.convex_hull && !a.interpolating);
        assert_eq!(
            a.beta.map(|b| b.map(|x| (x * 1e9).round() / 1e9)),
            Some([1.0, 0.0])
        );
    }

    #[test]
    fn ease_has_vanishing_derivative_so_no_g1() {
        let a = analyze(&Basis::ease());
        assert!(a.c1 && !a.g1 && a.g1_ratio.is_none() && a.interpolating);
        assert_eq!(a.m_spline.map(|p| p.t), Some(0.0));
    }

    #[test]
    fn bezier_is_c0_convex_but_not_an_m_spline() {
        let a = analyze(&Basis::bezier());
        assert!(a.c0 && !a.c1 && a.convex_hull && a.translation_invariant);
        assert_eq!(m_spline(&Basis::bezier()), Err(NotMSpline::Step(3)));
    }
}
