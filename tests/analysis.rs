//! Property tests of `analysis::analyze` and `analysis::m_spline`.
//!
//! The expectations are derived from the mathematics of Duff's memo, not from running the code:
//!
//! - An M-spline, equation (7), has `S_i(0) = [i(1−s), 1−i, is, 0]`, `S_i(1)` the same weights one knot
//!   later (so it is C0 and its weights sum to 1), `S_i'(0) = (1−g)t·v` and `S_i'(1) = g·t·v` shifted
//!   one knot, with `v = [d−1, 1−2d, d]` never zero. Hence `S_{i+1}'(0) = ((1−g)/g)·S_i'(1)`: G1 iff the
//!   ratio `(1−g)/g` is positive, that is `0 < g < 1` (for `t ≠ 0`), C1 iff `g = 1/2`, interpolating
//!   iff `i = 0`.
//! - The family table (`family_table_*`) is worked out entry by entry in the comments of
//!   `expectations`.

use matspline::spline::analysis::{Analysis, NotMSpline, analyze, m_spline};
use matspline::spline::{Matrix4, Weights};
use matspline::{Basis, MSplineParams};
use proptest::prelude::*;

fn max_diff(a: &Matrix4, b: &Matrix4) -> f64 {
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

fn magnitude(m: &Matrix4) -> f64 {
    m.iter().flatten().fold(0.0, |a, x| a.max(x.abs()))
}

/// The same matrix, to well within analysis's own tolerance.
fn same(a: &Matrix4, b: &Matrix4) -> bool {
    max_diff(a, b) <= 1e-9 * (1.0 + magnitude(a))
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

/// M-spline parameters in sensible ranges: `t` away from 0 (where `g` and `d` do not matter), `g`
/// either exactly one of the special values or clearly away from them.
fn m_params() -> impl Strategy<Value = MSplineParams> {
    let i = prop_oneof![Just(0.0), Just(1.0), -0.5..1.5f64];
    let s = -0.5..1.5f64;
    let g = prop_oneof![
        Just(0.5),
        Just(0.0),
        Just(1.0),
        0.02..0.48f64,
        0.52..0.98f64,
        -1.0..-0.02f64,
        1.02..2.0f64,
    ];
    let t = prop_oneof![0.05..4.0f64, -4.0..-0.05f64];
    let d = -1.0..2.0f64;
    (i, s, g, t, d).prop_map(|(i, s, g, t, d)| MSplineParams { i, s, g, t, d })
}

fn hermite(p0: Weights, p1: Weights, v0: Weights, v1: Weights) -> Basis {
    let mut m = [[0.0; 4]; 4];
    for n in 0..4 {
        m[0][n] = 2.0 * p0[n] - 2.0 * p1[n] + v0[n] + v1[n];
        m[1][n] = -3.0 * p0[n] + 3.0 * p1[n] - 2.0 * v0[n] - v1[n];
        m[2][n] = v0[n];
        m[3][n] = p0[n];
    }
    Basis::from_matrix(m, 1).unwrap()
}

proptest! {
    /// Every M-spline is translation invariant and C0, and `m_spline` finds parameters that rebuild
    /// its matrix (compared as matrices: `s` does not matter when `i = 0`).
    #[test]
    fn msplines_are_c0_invariant_and_recovered(p in m_params()) {
        let b = Basis::mspline(p).unwrap();
        let a = analyze(&b);
        prop_assert!(a.translation_invariant, "{:?}", a);
        prop_assert!(a.c0, "{:?}", a);
        let q = m_spline(&b).map_err(|e| TestCaseError::fail(format!("{p:?}: {e}")))?;
        prop_assert!(same(&Basis::mspline(q).unwrap().matrix(), &b.matrix()), "{:?} rebuilt from {:?}", p, q);
        prop_assert_eq!(a.m_spline, Some(q));
        // Where a parameter matters, it is the one we started from.
        prop_assert!(rel_close(q.i, p.i, 1e-9) && rel_close(q.t, p.t, 1e-9), "{:?} vs {:?}", q, p);
        prop_assert!(rel_close(q.g, p.g, 1e-9) && rel_close(q.d, p.d, 1e-8), "{:?} vs {:?}", q, p);
        if p.i != 0.0 {
            prop_assert!(rel_close(q.s, p.s, 1e-8), "{:?} vs {:?}", q, p);
        }
    }

    /// G1 iff `0 < g < 1`, with `b1 = (1 − g)/g`; C1 iff `g = 1/2`; interpolating iff `i = 0`.
    #[test]
    fn mspline_continuity_follows_g(p in m_params()) {
        let a = analyze(&Basis::mspline(p).unwrap());
        let inside = p.g > 0.0 && p.g < 1.0;
        prop_assert_eq!(a.g1, inside, "{:?}: {:?}", p, a);
        if inside {
            let ratio = (1.0 - p.g) / p.g;
            prop_assert!(rel_close(a.g1_ratio.unwrap(), ratio, 1e-8), "{:?}: {:?}", p, a);
        } else {
            prop_assert!(a.g1_ratio.is_none());
        }
        prop_assert_eq!(a.c1, p.g == 0.5, "{:?}: {:?}", p, a);
        prop_assert_eq!(a.interpolating, p.i == 0.0, "{:?}: {:?}", p, a);
    }

    /// Sixteen random entries are, with probability 1, not translation invariant, so no M-spline.
    #[test]
    fn random_matrices_are_not_msplines(entries in prop::array::uniform16(-10.0..10.0f64)) {
        let mut m = [[0.0; 4]; 4];
        for (n, x) in entries.iter().enumerate() {
            m[n / 4][n % 4] = *x;
        }
        let b = Basis::from_matrix(m, 1).unwrap();
        let a = analyze(&b);
        prop_assert!(!a.translation_invariant);
        prop_assert!(!a.convex_hull);
        prop_assert!(a.m_spline.is_none());
        prop_assert_eq!(m_spline(&b), Err(NotMSpline::NotTranslationInvariant));
    }

    /// Translation invariant (rows summing to 0, 0, 0, 1) but otherwise random: not C0.
    #[test]
    fn random_invariant_matrices_are_not_c0(entries in prop::array::uniform16(-10.0..10.0f64)) {
        let mut m = [[0.0; 4]; 4];
        for (n, x) in entries.iter().enumerate() {
            m[n / 4][n % 4] = *x;
        }
        for (j, row) in m.iter_mut().enumerate() {
            let sum: f64 = row[..3].iter().sum();
            row[3] = if j == 3 { 1.0 } else { 0.0 } - sum;
        }
        let b = Basis::from_matrix(m, 1).unwrap();
        let a = analyze(&b);
        prop_assert!(a.translation_invariant && !a.c0 && !a.c1 && !a.g1, "{:?}", a);
        prop_assert_eq!(m_spline(&b), Err(NotMSpline::NotC0));
    }

    /// C0 and translation invariant, with end derivatives that are random sum-zero combinations of
    /// all four knots: not G1 (a G1 spline's `S_i'(1)` ignores `K_i`), and not an M-spline.
    #[test]
    fn random_c0_splines_are_not_g1(
        a in -1.0..1.0f64,
        c in -1.0..1.0f64,
        v0 in prop::array::uniform3(-2.0..2.0f64),
        v1 in prop::array::uniform3(-2.0..2.0f64),
    ) {
        let b = 1.0 - a - c;
        let close = |v: [f64; 3]| [v[0], v[1], v[2], -(v[0] + v[1] + v[2])];
        let (w0, w1) = (close(v0), close(v1));
        prop_assume!(w1[0].abs() > 1e-3); // S_i'(1) depends on K_i
        let basis = hermite([a, b, c, 0.0], [0.0, a, b, c], w0, w1);
        let an = analyze(&basis);
        prop_assert!(an.translation_invariant && an.c0 && !an.c1 && !an.g1, "{:?}", an);
        prop_assert_eq!(m_spline(&basis), Err(NotMSpline::NoParameters));
    }

    /// The Beta-splines with `b1 > 0`, `b2 ≥ 0`: G2 with `[b1, b2]`, C1 iff `b1 = 1`, C2 iff also
    /// `b2 = 0`, never interpolating (`S_i(0)` weighs `K_i` by `2b1³/δ > 0`), inside the convex hull
    /// (Barsky: the basis functions are non-negative for `b1 > 0, b2 ≥ 0`), an M-spline with
    /// `g = 1/(1 + b1)`.
    #[test]
    fn beta_splines(
        b1 in prop_oneof![Just(1.0), 0.1..0.9f64, 1.1..5.0f64],
        b2 in prop_oneof![Just(0.0), 0.1..30.0f64],
    ) {
        let a = analyze(&Basis::beta(b1, b2).unwrap());
        let mut want = Expect { g1_ratio: Some(b1), beta: Some([b1, b2]), ..BETA };
        want.c1 = b1 == 1.0;
        want.c2 = b1 == 1.0 && b2 == 0.0;
        check(&format!("beta({b1}, {b2})"), &a, &want);
        prop_assert!(rel_close(a.m_spline.unwrap().g, 1.0 / (1.0 + b1), 1e-9));
    }

    /// Tensed B-splines `0 < g2 < 1`: the Beta-spline `b1 = 1`, `b2 = 12(1 − g2)/g2`, so C1 and G2 but
    /// not C2; a convex combination of Ease and B-spline weights, both non-negative, so convex.
    #[test]
    fn tense_bsplines(g2 in 0.05..0.95f64) {
        let a = analyze(&Basis::tense_bspline(g2).unwrap());
        let want = Expect { beta: Some([1.0, 12.0 * (1.0 - g2) / g2]), ..TENSE };
        check(&format!("tense_bspline({g2})"), &a, &want);
    }

    /// Cardinal splines `c > 0`: interpolating, C1 with ratio 1, never C2 nor G2 (the jump of `S''`
    /// has a `K_i` component `−2c`), outside the hull (`K_i` weighs `−c·t(1 − t)²`).
    #[test]
    fn cardinal_splines(c in 0.05..2.0f64) {
        check(&format!("cardinal({c})"), &analyze(&Basis::cardinal(c).unwrap()), &CARDINAL);
    }

    /// t-splines `0 < t1 < 1`, `t2 > 0`: G1 with ratio `t1/(1 − t1)`, C1 iff `t1 = 1/2`, never G2 (the
    /// `S''` jump has a `K_{i+4}` component `−2t2(t1 − 1) ≠ 0`), outside the hull (`K_i` weighs
    /// `−t1·t2·t(1 − t)²`).
    #[test]
    fn tsplines(t1 in prop_oneof![Just(0.5), 0.05..0.95f64], t2 in 0.05..1.0f64) {
        let a = analyze(&Basis::tspline(t1, t2).unwrap());
        let want = Expect { c1: t1 == 0.5, g1_ratio: Some(t1 / (1.0 - t1)), ..TSPLINE };
        check(&format!("tspline({t1}, {t2})"), &a, &want);
    }

    /// d-splines `d2 > 0`: C1 for every bias, never C2 nor G2 (the `S''` jump has components
    /// `2d2(d1 − 1)` on `K_i` and `2d1d2` on `K_{i+4}`, not both zero), outside the hull (`K_i` weighs
    /// `(d1 − 1)d2·t(1 − t)²`, `K_{i+3}` weighs `d1d2·t²(t − 1)`).
    #[test]
    fn dsplines(d1 in 0.0..1.0f64, d2 in 0.05..1.0f64) {
        check(&format!("dspline({d1}, {d2})"), &analyze(&Basis::dspline(d1, d2).unwrap()), &DSPLINE);
    }
}

/// What the mathematics says a family's analysis must be.
#[derive(Clone, Copy, Debug)]
struct Expect {
    translation_invariant: bool,
    c0: bool,
    c1: bool,
    c2: bool,
    g1: bool,
    g2: bool,
    interpolating: bool,
    convex_hull: bool,
    m_spline: bool,
    /// When `Some`, the G1 ratio `b1`.
    g1_ratio: Option<f64>,
    /// When `Some`, the G2 parameters `[b1, b2]`.
    beta: Option<[f64; 2]>,
}

#[track_caller]
fn check(name: &str, a: &Analysis, want: &Expect) {
    let got = [
        a.translation_invariant,
        a.c0,
        a.c1,
        a.c2,
        a.g1,
        a.g2,
        a.interpolating,
        a.convex_hull,
        a.m_spline.is_some(),
    ];
    let exp = [
        want.translation_invariant,
        want.c0,
        want.c1,
        want.c2,
        want.g1,
        want.g2,
        want.interpolating,
        want.convex_hull,
        want.m_spline,
    ];
    let keys = [
        "translation_invariant",
        "c0",
        "c1",
        "c2",
        "g1",
        "g2",
        "interpolating",
        "convex_hull",
        "m_spline",
    ];
    for ((key, g), e) in keys.iter().zip(got).zip(exp) {
        assert_eq!(
            g, e,
            "{name}: {key} is {g}, the mathematics says {e}\n{a:?}"
        );
    }
    assert_eq!(a.g1, a.g1_ratio.is_some(), "{name}: g1 and g1_ratio");
    assert_eq!(a.g2, a.beta.is_some(), "{name}: g2 and beta");
    if let Some(r) = want.g1_ratio {
        let got = a.g1_ratio.unwrap();
        assert!(rel_close(got, r, 1e-8), "{name}: g1_ratio {got}, want {r}");
    }
    if let Some([b1, b2]) = want.beta {
        let [g1, g2] = a.beta.unwrap();
        assert!(
            rel_close(g1, b1, 1e-8) && rel_close(g2, b2, 1e-7),
            "{name}: beta [{g1}, {g2}], want [{b1}, {b2}]"
        );
    }
}

const ALL: Expect = Expect {
    translation_invariant: true,
    c0: true,
    c1: true,
    c2: true,
    g1: true,
    g2: true,
    interpolating: false,
    convex_hull: true,
    m_spline: true,
    g1_ratio: None,
    beta: None,
};

/// B-spline: C2 (so G2 with b1 = 1, b2 = 0), approximating, non-negative weights.
const BSPLINE: Expect = Expect {
    g1_ratio: Some(1.0),
    beta: Some([1.0, 0.0]),
    ..ALL
};

/// Beta-spline with b1 ≠ 1: G1, G2, not C1.
const BETA: Expect = Expect {
    c1: false,
    c2: false,
    ..ALL
};

/// Tensed B-spline, 0 < g2 < 1: b1 = 1 so C1 and G1 with ratio 1; b2 > 0 so not C2.
const TENSE: Expect = Expect {
    c2: false,
    g1_ratio: Some(1.0),
    ..ALL
};

/// Interpolating, C1, ratio 1, no G2, negative weights: Cardinal (c > 0), Catmull-Rom, Left, Right,
/// d-splines.
const CARDINAL: Expect = Expect {
    c2: false,
    g2: false,
    interpolating: true,
    convex_hull: false,
    g1_ratio: Some(1.0),
    ..ALL
};

/// Left and Right, the d-splines at d1 = 0, 1: C1 (`S_i'(1) = K_{i+2} − K_{i+1} = S_{i+1}'(0)` for
/// Left), the `S''` jump has a `K_i` (Left) or `K_{i+4}` (Right) component, so no C2 or G2; the
/// weight of `K_i` (Left) `−t(1−t)²` or of `K_{i+3}` (Right) `t²(t−1)` is negative.
const DSPLINE: Expect = CARDINAL;

/// t-splines with t1 ≠ 1/2: G1 but not C1.
const TSPLINE: Expect = Expect {
    c1: false,
    ..CARDINAL
};

/// Ease: interpolating; `S'` vanishes at both ends, so C1 trivially but not G1 (the derivative is
/// identically zero at the joints); the `S''` jump `[0, 6, 0, −6, 0]` is not zero, so no C2; the
/// weights `2t³ − 3t² + 1` and `3t² − 2t³` are non-negative on [0, 1]: convex.
const EASE: Expect = Expect {
    c2: false,
    g1: false,
    g2: false,
    interpolating: true,
    ..ALL
};

/// SkewLeft (`S_i'(0) = 0`, `S_i'(1) = K_{i+3} − K_{i+1}`) and SkewRight (`S_i'(0) = K_{i+2} − K_i`,
/// `S_i'(1) = 0`): interpolating, the one-sided derivatives at a joint are zero on one side only, so
/// neither C1 nor G1 (`b1` would be 0 or ∞); SkewLeft weighs `K_{i+3}` by `t²(t − 1) ≤ 0`, SkewRight
/// weighs `K_i` by `−t(1 − t)² ≤ 0`: not convex. Both are M-splines (g = 1 and g = 0, t = 2, d = .5).
const SKEW: Expect = Expect {
    c1: false,
    c2: false,
    g1: false,
    g2: false,
    interpolating: true,
    convex_hull: false,
    ..ALL
};

/// Cubic Bézier, step 3: Bernstein weights (non-negative, sum 1), `S_i(1) = K_{3i+3} = S_{i+1}(0)`
/// (C0), but `S_i'(1) = 3(K_{3i+3} − K_{3i+2})` and `S_{i+1}'(0) = 3(K_{3i+4} − K_{3i+3})` are
/// unrelated: no C1, no G1. `S_i(0) = K_{3i}`, not the second knot of the window: not
/// "interpolating" in the memo's sense. Not an M-spline (its step is 3).
const BEZIER: Expect = Expect {
    c1: false,
    c2: false,
    g1: false,
    g2: false,
    interpolating: false,
    convex_hull: true,
    m_spline: false,
    ..ALL
};

/// Every family of the memo (and Bézier), with the properties the mathematics gives; see the
/// comments of each `Expect`.
fn expectations() -> Vec<(String, Basis, Expect)> {
    let b1 = 2.0;
    let b2 = 3.0;
    // beta-gamma g1 = −1/4: b1 = 1/3, b2 = 2(b1³ + 2b1² + 2b1 + 1)(1 − g2)/g2 at g2 = 1/2 is 104/27.
    let bg_b1 = 1.0 / 3.0;
    let bg_b2 = 104.0 / 27.0;
    vec![
        ("bspline".into(), Basis::bspline(), BSPLINE),
        (
            format!("beta({b1}, {b2})"),
            Basis::beta(b1, b2).unwrap(),
            Expect {
                g1_ratio: Some(b1),
                beta: Some([b1, b2]),
                ..BETA
            },
        ),
        (
            "beta(0.5, 0)".into(),
            Basis::beta(0.5, 0.0).unwrap(),
            Expect {
                g1_ratio: Some(0.5),
                beta: Some([0.5, 0.0]),
                ..BETA
            },
        ),
        (
            "beta(1, 5)".into(),
            Basis::beta(1.0, 5.0).unwrap(),
            Expect {
                g1_ratio: Some(1.0),
                beta: Some([1.0, 5.0]),
                ..TENSE
            },
        ),
        (
            "beta_gamma(-0.25, 0.5)".into(),
            Basis::beta_gamma(-0.25, 0.5).unwrap(),
            Expect {
                g1_ratio: Some(bg_b1),
                beta: Some([bg_b1, bg_b2]),
                ..BETA
            },
        ),
        (
            "tense_bspline(0.5)".into(),
            Basis::tense_bspline(0.5).unwrap(),
            Expect {
                beta: Some([1.0, 12.0]),
                ..TENSE
            },
        ),
        (
            "tense_bspline(1)".into(),
            Basis::tense_bspline(1.0).unwrap(),
            BSPLINE,
        ),
        (
            "tense_bspline(0)".into(),
            Basis::tense_bspline(0.0).unwrap(),
            EASE,
        ),
        (
            "cardinal(0.8)".into(),
            Basis::cardinal(0.8).unwrap(),
            CARDINAL,
        ),
        ("cardinal(1)".into(), Basis::cardinal_one(), CARDINAL),
        ("cardinal(0)".into(), Basis::cardinal(0.0).unwrap(), EASE),
        ("catmull_rom".into(), Basis::catmull_rom(), CARDINAL),
        ("ease".into(), Basis::ease(), EASE),
        ("skew_left".into(), Basis::skew_left(), SKEW),
        ("skew_right".into(), Basis::skew_right(), SKEW),
        ("left".into(), Basis::left(), DSPLINE),
        ("right".into(), Basis::right(), DSPLINE),
        (
            "tspline(0.3, 0.8)".into(),
            Basis::tspline(0.3, 0.8).unwrap(),
            Expect {
                g1_ratio: Some(0.3 / 0.7),
                ..TSPLINE
            },
        ),
        (
            "tspline(0.5, 1)".into(),
            Basis::tspline(0.5, 1.0).unwrap(),
            CARDINAL,
        ),
        (
            "dspline(0.3, 0.8)".into(),
            Basis::dspline(0.3, 0.8).unwrap(),
            DSPLINE,
        ),
        (
            "dspline(0.5, 1)".into(),
            Basis::dspline(0.5, 1.0).unwrap(),
            CARDINAL,
        ),
        ("bezier".into(), Basis::bezier(), BEZIER),
    ]
}

#[test]
fn family_table_matches_the_mathematics() {
    for (name, basis, want) in expectations() {
        check(&name, &analyze(&basis), &want);
    }
}

/// The convex-hull property called out on its own: the B-spline and Bézier weights are non-negative,
/// Catmull-Rom weighs `K_i` by `−t(1 − t)²/2 < 0` inside the segment.
#[test]
fn convex_hull_bspline_yes_catmull_rom_no_bezier_yes() {
    assert!(analyze(&Basis::bspline()).convex_hull);
    assert!(!analyze(&Basis::catmull_rom()).convex_hull);
    assert!(analyze(&Basis::bezier()).convex_hull);
    // The Catmull-Rom weight of K_i at t = 1/3 is −(1/3)(2/3)²/2 = −2/27.
    let w = Basis::catmull_rom().weights(1.0 / 3.0);
    assert!((w[0] + 2.0 / 27.0).abs() < 1e-15, "{w:?}");
}

/// `m_spline` gives the reason for each basis that has no parameters.
#[test]
fn m_spline_reasons() {
    assert_eq!(m_spline(&Basis::bezier()), Err(NotMSpline::Step(3)));
    let mut m = Basis::bspline().matrix();
    m[3][0] += 0.5; // S(0) weights sum to 1.5
    let b = Basis::from_matrix(m, 1).unwrap();
    assert_eq!(m_spline(&b), Err(NotMSpline::NotTranslationInvariant));
}

/// Parameters that do not affect the matrix get the Catmull-Rom values (`s` when `i = 0`, `g` and `d`
/// when `t = 0`), as the `Analysis::m_spline` documentation says.
#[test]
fn m_spline_irrelevant_parameters_are_catmull_rom_values() {
    let p = m_spline(&Basis::cardinal(0.7).unwrap()).unwrap();
    assert!(p.i.abs() < 1e-12 && p.s == 0.5 && (p.t - 2.8).abs() < 1e-12);
    let p = m_spline(&Basis::ease()).unwrap();
    assert!(p.t.abs() < 1e-12 && p.g == 0.5 && p.d == 0.5 && p.s == 0.5);
}
