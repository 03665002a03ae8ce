//! One test per claim of Tom Duff, "Families of Local Matrix Splines" (Lucasfilm Technical Memo 104,
//! 1983, as re-typed in 1999 and converted to text again).
//!
//! Each test quotes its claim and names the memo's section. The printed matrices are typed in here
//! exactly as the memo prints them (`printed_*`), and are compared with the crate's constructors,
//! which build every family from its defining conditions. Where the memo disagrees with its own
//! definitions the test is called `erratum_<topic>` and `docs/ERRATA.md` explains it.
//!
//! Conditions on a segment are checked two ways: as identities between weight rows computed here
//! from the matrix (`value`, `slope`, `accel`), and numerically on random knots through
//! `matspline::reference`.

use glam::DVec4;
use matspline::spline::analysis::{analyze, m_spline};
use matspline::spline::reference::{eval, eval_d1, eval_d2};
use matspline::spline::{Matrix4, Weights};
use matspline::{Basis, Curve, Ends, MSplineParams, lerp};

/// The first four of `points` as a segment's window.
fn win(points: &[DVec4]) -> &[DVec4; 4] {
    points.first_chunk().expect("a window of four knots")
}

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// SplitMix64: deterministic "random" parameters and knots, the same on every run.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    fn knots(&mut self, n: usize) -> Vec<DVec4> {
        (0..n)
            .map(|_| {
                DVec4::new(
                    self.range(-10.0, 10.0),
                    self.range(-10.0, 10.0),
                    self.range(-10.0, 10.0),
                    self.range(0.5, 3.0),
                )
            })
            .collect()
    }
}

/// Random cases per claim.
const CASES: usize = 64;

fn mat(b: &Basis) -> Matrix4 {
    b.matrix()
}

fn scale(m: Matrix4, s: f64) -> Matrix4 {
    m.map(|r| r.map(|x| x * s))
}

fn mlerp(a: Matrix4, b: Matrix4, x: f64) -> Matrix4 {
    let mut out = [[0.0; 4]; 4];
    for j in 0..4 {
        for k in 0..4 {
            out[j][k] = (1.0 - x) * a[j][k] + x * b[j][k];
        }
    }
    out
}

fn magnitude(m: &Matrix4) -> f64 {
    m.iter().flatten().fold(0.0, |a, x| a.max(x.abs()))
}

fn max_diff(a: &Matrix4, b: &Matrix4) -> f64 {
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

fn same(a: &Matrix4, b: &Matrix4) -> bool {
    max_diff(a, b) <= 1e-12 * (1.0 + magnitude(a).max(magnitude(b)))
}

#[track_caller]
fn assert_same(got: &Matrix4, want: &Matrix4, what: &str) {
    assert!(
        same(got, want),
        "{what}: matrices differ by {}\n got  {got:?}\n want {want:?}",
        max_diff(got, want)
    );
}

/// `p · M` for a row `p` over the powers `t³ t² t 1`: the weights of the window's knots.
fn combine(m: &Matrix4, p: [f64; 4]) -> Weights {
    let mut w = [0.0; 4];
    for j in 0..4 {
        for k in 0..4 {
            w[k] += p[j] * m[j][k];
        }
    }
    w
}

/// Weights of `S(t)`.
fn value(m: &Matrix4, t: f64) -> Weights {
    combine(m, [t * t * t, t * t, t, 1.0])
}

/// Weights of `S'(t)`.
fn slope(m: &Matrix4, t: f64) -> Weights {
    combine(m, [3.0 * t * t, 2.0 * t, 1.0, 0.0])
}

/// Weights of `S''(t)`.
fn accel(m: &Matrix4, t: f64) -> Weights {
    combine(m, [6.0 * t, 2.0, 0.0, 0.0])
}

fn wclose(a: Weights, b: Weights) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= 1e-12)
}

#[track_caller]
fn assert_weights(got: Weights, want: Weights, what: &str) {
    assert!(wclose(got, want), "{what}: got {got:?}, want {want:?}");
}

fn wlerp(a: Weights, b: Weights, x: f64) -> Weights {
    [0, 1, 2, 3].map(|k| (1.0 - x) * a[k] + x * b[k])
}

fn wscale(a: Weights, s: f64) -> Weights {
    a.map(|x| x * s)
}

/// `K_{i+k}` as weights.
fn k(n: usize) -> Weights {
    let mut w = [0.0; 4];
    w[n] = 1.0;
    w
}

fn wsub(a: Weights, b: Weights) -> Weights {
    [0, 1, 2, 3].map(|n| a[n] - b[n])
}

/// The cubic with `S(0) = p0·K`, `S(1) = p1·K`, `S'(0) = v0·K`, `S'(1) = v1·K`, solved here
/// independently of the crate: `a = 2p0 − 2p1 + v0 + v1`, `b = −3p0 + 3p1 − 2v0 − v1`, `c = v0`, `d = p0`.
fn hermite(p0: Weights, p1: Weights, v0: Weights, v1: Weights) -> Matrix4 {
    let mut m = [[0.0; 4]; 4];
    for n in 0..4 {
        m[0][n] = 2.0 * p0[n] - 2.0 * p1[n] + v0[n] + v1[n];
        m[1][n] = -3.0 * p0[n] + 3.0 * p1[n] - 2.0 * v0[n] - v1[n];
        m[2][n] = v0[n];
        m[3][n] = p0[n];
    }
    m
}

fn row_sums(m: &Matrix4) -> [f64; 4] {
    m.map(|r| r.iter().sum())
}

fn translation_invariant(m: &Matrix4) -> bool {
    let s = row_sums(m);
    s[0].abs() < 1e-12 && s[1].abs() < 1e-12 && s[2].abs() < 1e-12 && (s[3] - 1.0).abs() < 1e-12
}

/// `S_i(1) = S_{i+1}(0)` as a weight identity over the five knots `K_i … K_{i+4}`.
fn c0(m: &Matrix4) -> bool {
    let (l, r) = (value(m, 1.0), value(m, 0.0));
    let mut d = [l[0], l[1], l[2], l[3], 0.0];
    for n in 0..4 {
        d[n + 1] -= r[n];
    }
    d.iter().all(|x| x.abs() < 1e-12)
}

fn basis(m: Matrix4) -> Basis {
    Basis::from_matrix(m, 1).unwrap()
}

fn near(a: DVec4, b: DVec4, scale: f64) -> bool {
    (a - b).abs().max_element() <= 1e-10 * (1.0 + scale)
}

#[track_caller]
fn assert_near(a: DVec4, b: DVec4, scale: f64, what: &str) {
    assert!(near(a, b, scale), "{what}: {a} vs {b}");
}

fn params(i: f64, s: f64, g: f64, t: f64, d: f64) -> MSplineParams {
    MSplineParams { i, s, g, t, d }
}

// ---------------------------------------------------------------------------------------------
// The printed matrices, exactly as the memo prints them
// ---------------------------------------------------------------------------------------------

/// `M_Bspline`, "The Matrix Spline Notation".
fn printed_bspline() -> Matrix4 {
    scale(
        [
            [-1.0, 3.0, -3.0, 1.0],
            [3.0, -6.0, 3.0, 0.0],
            [-3.0, 0.0, 3.0, 0.0],
            [1.0, 4.0, 1.0, 0.0],
        ],
        1.0 / 6.0,
    )
}

/// The Beta-spline normaliser `b2 + 2b1³ + 4b1² + 4b1 + 2`.
fn delta(b1: f64, b2: f64) -> f64 {
    b2 + 2.0 * b1.powi(3) + 4.0 * b1 * b1 + 4.0 * b1 + 2.0
}

/// `M_Beta` as typeset: rows 3 and 4 have five cells, the second of them empty.
fn printed_beta_cells(b1: f64, b2: f64) -> [Vec<Option<f64>>; 4] {
    let c = b1.powi(3);
    let q = b1 * b1;
    [
        vec![
            Some(-2.0 * c),
            Some(2.0 * (b2 + c + q + b1)),
            Some(-2.0 * (b2 + q + b1 + 1.0)),
            Some(2.0),
        ],
        vec![
            Some(6.0 * c),
            Some(-3.0 * (b2 + 2.0 * c + 2.0 * q)),
            Some(3.0 * b2 + 6.0 * q),
            Some(0.0),
        ],
        vec![
            Some(-6.0 * c),
            None,
            Some(6.0 * (c - b1)),
            Some(6.0 * b1),
            Some(0.0),
        ],
        vec![
            Some(2.0 * c),
            None,
            Some(b2 + 4.0 * q + 4.0 * b1),
            Some(2.0),
            Some(0.0),
        ],
    ]
}

/// `M_Beta` read with the empty cells dropped (the reading we use).
fn printed_beta(b1: f64, b2: f64) -> Matrix4 {
    let cells = printed_beta_cells(b1, b2);
    let mut m = [[0.0; 4]; 4];
    for (j, row) in cells.iter().enumerate() {
        let entries: Vec<f64> = row.iter().flatten().copied().collect();
        assert_eq!(entries.len(), 4);
        m[j].copy_from_slice(&entries);
    }
    scale(m, 1.0 / delta(b1, b2))
}

/// The Cardinal matrix.
fn printed_cardinal(c: f64) -> Matrix4 {
    [
        [-c, 2.0 - c, c - 2.0, c],
        [2.0 * c, c - 3.0, 3.0 - 2.0 * c, -c],
        [-c, 0.0, c, 0.0],
        [0.0, 1.0, 0.0, 0.0],
    ]
}

/// `M_Ease`, equation (1).
const PRINTED_EASE: Matrix4 = [
    [0.0, 2.0, -2.0, 0.0],
    [0.0, -3.0, 3.0, 0.0],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
];

/// `M_{c=1}`, equation (1).
const PRINTED_C1: Matrix4 = [
    [-1.0, 1.0, -1.0, 1.0],
    [2.0, -2.0, 1.0, -1.0],
    [-1.0, 0.0, 1.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
];

/// `M_TenseBspline`, equation (2).
fn printed_tense(g2: f64) -> Matrix4 {
    scale(
        [
            [-g2, 12.0 - 9.0 * g2, 9.0 * g2 - 12.0, g2],
            [3.0 * g2, 12.0 * g2 - 18.0, 18.0 - 15.0 * g2, 0.0],
            [-3.0 * g2, 0.0, 3.0 * g2, 0.0],
            [g2, 6.0 - 2.0 * g2, g2, 0.0],
        ],
        1.0 / 6.0,
    )
}

/// The matrix printed inside `lerp(M_Ease, …, g2)` after the beta-gamma substitution.
fn printed_beta_gamma_inner(g1: f64) -> Matrix4 {
    let c = g1.powi(3);
    let p = (g1 + 1.0).powi(3);
    scale(
        [
            [c, 1.0 - p, 1.0 - c, p],
            [-3.0 * c, 3.0 * g1, 3.0 * (c - g1 - 1.0), 1.0],
            [
                3.0 * c,
                3.0 * (2.0 * g1 * g1 + g1 + 1.0),
                -3.0 * g1 * (g1 + 1.0).powi(2),
                0.0,
            ],
            [-c, -3.0 * g1 * g1 - 3.0 * g1 - 1.0, p, 0.0],
        ],
        1.0 / 6.0,
    )
}

/// What the substitution really gives for `Beta(b1, 0)`, `b1 = −g1/(g1+1)` (derived with sympy;
/// `docs/ERRATA.md`): `1/(g1² + g1 + 1)` times the matrix below.
fn corrected_beta_gamma_inner(g1: f64) -> Matrix4 {
    let q = g1 * g1 + g1 + 1.0;
    let c = g1.powi(3);
    let p = (g1 + 1.0).powi(3);
    scale(
        [
            [c, -g1 * q, -(g1 + 1.0) * q, p],
            [-3.0 * c, -3.0 * g1 * g1, 3.0 * g1 * g1 * (g1 + 1.0), 0.0],
            [
                3.0 * c,
                3.0 * g1 * (2.0 * g1 + 1.0),
                -3.0 * g1 * (g1 + 1.0).powi(2),
                0.0,
            ],
            [-c, -2.0 * g1 * (g1 + 1.0), p, 0.0],
        ],
        1.0 / q,
    )
}

const PRINTED_SKEW_LEFT: Matrix4 = [
    [0.0, 1.0, -2.0, 1.0],
    [0.0, -2.0, 3.0, -1.0],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
];

const PRINTED_SKEW_RIGHT: Matrix4 = [
    [-1.0, 2.0, -1.0, 0.0],
    [2.0, -3.0, 1.0, 0.0],
    [-1.0, 0.0, 1.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
];

/// Equation (4), the t-splines.
fn printed_tspline(t1: f64, t2: f64) -> Matrix4 {
    [
        [
            -t1 * t2,
            (t1 - 1.0) * t2 + 2.0,
            t1 * t2 - 2.0,
            (1.0 - t1) * t2,
        ],
        [
            2.0 * t1 * t2,
            (1.0 - t1) * t2 - 3.0,
            3.0 - 2.0 * t1 * t2,
            (t1 - 1.0) * t2,
        ],
        [-t1 * t2, 0.0, t1 * t2, 0.0],
        [0.0, 1.0, 0.0, 0.0],
    ]
}

const PRINTED_LEFT: Matrix4 = [
    [-1.0, 2.0, -1.0, 0.0],
    [2.0, -4.0, 2.0, 0.0],
    [-1.0, 1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
];

const PRINTED_RIGHT: Matrix4 = [
    [0.0, 1.0, -2.0, 1.0],
    [0.0, -1.0, 2.0, -1.0],
    [0.0, -1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
];

/// Equation (6), the d-splines.
fn printed_dspline(d1: f64, d2: f64) -> Matrix4 {
    [
        [
            (d1 - 1.0) * d2,
            2.0 - d1 * d2,
            (1.0 - d1) * d2 - 2.0,
            d1 * d2,
        ],
        [
            2.0 * (1.0 - d1) * d2,
            (3.0 * d1 - 1.0) * d2 - 3.0,
            3.0 - d2,
            -d1 * d2,
        ],
        [(d1 - 1.0) * d2, (1.0 - 2.0 * d1) * d2, d1 * d2, 0.0],
        [0.0, 1.0, 0.0, 0.0],
    ]
}

/// The M-spline matrix printed after (7).
fn printed_mspline(p: MSplineParams) -> Matrix4 {
    let MSplineParams { i, s, g, t, d } = p;
    [
        [
            -d * g * t + d * t + g * t - 2.0 * i * s + 2.0 * i - t,
            3.0 * d * g * t - 2.0 * d * t - 2.0 * g * t + 2.0 * i * s - 4.0 * i + t + 2.0,
            -3.0 * d * g * t + d * t + g * t + 2.0 * i * s + 2.0 * i - 2.0,
            d * g * t - 2.0 * i * s,
        ],
        [
            2.0 * d * g * t - 2.0 * d * t - 2.0 * g * t + 3.0 * i * s - 3.0 * i + 2.0 * t,
            -5.0 * d * g * t + 4.0 * d * t + 3.0 * g * t - 3.0 * i * s + 6.0 * i - 2.0 * t - 3.0,
            4.0 * d * g * t - 2.0 * d * t - g * t - 3.0 * i * s - 3.0 * i + 3.0,
            3.0 * i * s - d * g * t,
        ],
        [
            t * (-d * g + d + g - 1.0),
            t * (2.0 * d * g - 2.0 * d - g + 1.0),
            d * t * (1.0 - g),
            0.0,
        ],
        [i * (1.0 - s), 1.0 - i, i * s, 0.0],
    ]
}

/// Equation (7) typed in as conditions: the M-spline built from its four end conditions.
fn eq7(p: MSplineParams) -> Matrix4 {
    let MSplineParams { i, s, g, t, d } = p;
    let s0 = wlerp(k(1), wlerp(k(0), k(2), s), i);
    let s1 = wlerp(k(2), wlerp(k(1), k(3), s), i);
    let v0 = wscale(
        wlerp([0.0; 4], wlerp(wsub(k(1), k(0)), wsub(k(2), k(1)), d), t),
        1.0 - g,
    );
    let v1 = wscale(
        wlerp([0.0; 4], wlerp(wsub(k(2), k(1)), wsub(k(3), k(2)), d), t),
        g,
    );
    hermite(s0, s1, v0, v1)
}

/// Random M-spline parameters in the ranges the memo has in mind.
fn random_params(rng: &mut Rng) -> MSplineParams {
    params(
        rng.range(0.0, 1.0),
        rng.range(0.0, 1.0),
        rng.range(0.05, 0.95),
        rng.range(0.1, 4.0),
        rng.range(0.0, 1.0),
    )
}

// ---------------------------------------------------------------------------------------------
// The Matrix Spline Notation
// ---------------------------------------------------------------------------------------------

/// "S_M(t+i) = Σ_{j=0}^{n} Σ_{k=0}^{s−1} t^{n−j} M_jk K_{i+k},  0 ≤ t < 1, 0 ≤ i < m−s+1", and for
/// n = 3, s = 4, "S_M(t+i) = [t³ t² t 1] M [K_i K_{i+1} K_{i+2} K_{i+3}]ᵀ, 0 ≤ i < m−3"
/// (section "The Matrix Spline Notation").
#[test]
fn matrix_spline_is_the_double_sum_over_its_window() {
    let mut rng = Rng::new(1);
    let knots = rng.knots(9);
    let b = Basis::tspline(0.3, 0.7).unwrap();
    let m = mat(&b);
    let curve = Curve::new(knots.clone(), b, Ends::Open);
    // 0 ≤ i < m − 3 segments.
    assert_eq!(curve.segment_count().unwrap(), knots.len() - 3);
    for i in 0..knots.len() - 3 {
        for t in [0.0f64, 0.25, 0.6, 0.999] {
            let mut sum = DVec4::ZERO;
            for (j, row) in m.iter().enumerate() {
                for (kk, mjk) in row.iter().enumerate() {
                    sum += t.powi(3 - j as i32) * mjk * knots[i + kk];
                }
            }
            assert_near(eval(&b, win(&knots[i..i + 4]), t), sum, 10.0, "S_i(t)");
        }
    }
}

/// "the uniform cubic B-spline [Riesenfeld] is represented by M_Bspline = 1/6 [−1 3 −3 1; 3 −6 3 0;
/// −3 0 3 0; 1 4 1 0]" (section "The Matrix Spline Notation").
#[test]
fn bspline_is_the_printed_matrix() {
    assert_same(&mat(&Basis::bspline()), &printed_bspline(), "B-spline");
    // And it is the Beta-spline with b1 = 1, b2 = 0 (section "Families of Splines").
    assert_same(
        &mat(&Basis::beta(1.0, 0.0).unwrap()),
        &printed_bspline(),
        "Beta(1, 0)",
    );
}

/// Footnote 2: "lerp'ing two spline matrices is equivalent to lerp'ing the coefficients of the
/// polynomials they generate, which in turn is equivalent to lerp'ing the points on the spline
/// curves and their derivatives" (section "Families of Splines").
#[test]
fn lerp_of_matrices_is_lerp_of_points_and_derivatives() {
    let mut rng = Rng::new(2);
    for _ in 0..CASES {
        let m = basis(std::array::from_fn(|_| {
            std::array::from_fn(|_| rng.range(-3.0, 3.0))
        }));
        let n = Basis::beta(rng.range(0.2, 3.0), rng.range(0.0, 10.0)).unwrap();
        let a = rng.range(-0.5, 1.5);
        let l = lerp(&m, &n, a).unwrap();
        assert_same(&mat(&l), &mlerp(mat(&m), mat(&n), a), "lerp");
        let w = rng.knots(4);
        let t = rng.unit();
        let lp = |f: fn(&Basis, &[DVec4; 4], f64) -> DVec4| {
            (1.0 - a) * f(&m, win(&w), t) + a * f(&n, win(&w), t)
        };
        assert_near(eval(&l, win(&w), t), lp(eval), 100.0, "point");
        assert_near(eval_d1(&l, win(&w), t), lp(eval_d1), 100.0, "derivative");
        assert_near(
            eval_d2(&l, win(&w), t),
            lp(eval_d2),
            100.0,
            "second derivative",
        );
    }
}

/// Footnote 4: "Note that *all* matrix splines are invariant under scales and rotations about the
/// origin" (section "A Five-Parameter Family of G1 Local Splines").
#[test]
fn every_matrix_spline_commutes_with_scales_and_rotations() {
    let mut rng = Rng::new(3);
    for _ in 0..CASES {
        let b = basis(std::array::from_fn(|_| {
            std::array::from_fn(|_| rng.range(-3.0, 3.0))
        }));
        let (angle, s) = (rng.range(0.0, 6.3), rng.range(0.1, 5.0));
        let map = |p: DVec4| {
            let (sn, cs) = angle.sin_cos();
            DVec4::new(
                s * (cs * p.x - sn * p.y),
                s * (sn * p.x + cs * p.y),
                s * p.z,
                p.w,
            )
        };
        let w = rng.knots(4);
        let mapped: Vec<DVec4> = w.iter().copied().map(map).collect();
        let t = rng.unit();
        let (a, b2) = (map(eval(&b, win(&w), t)), eval(&b, win(&mapped), t));
        assert!(
            (a - b2).truncate().abs().max_element() < 1e-9 * (1.0 + a.abs().max_element()),
            "{a} vs {b2}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Families of Splines: the Beta-splines
// ---------------------------------------------------------------------------------------------

/// "The b-spline matrix is M_Beta = 1/(b2 + 2b1³ + 4b1² + 4b1 + 2) [−2b1³, 2(b2 + b1³ + b1² + b1),
/// −2(b2 + b1² + b1 + 1), 2; 6b1³, −3(b2 + 2b1³ + 2b1²), 3b2 + 6b1², 0; −6b1³, ⌷, 6(b1³ − b1), 6b1, 0;
/// 2b1³, ⌷, b2 + 4b1² + 4b1, 2, 0]" (section "Families of Splines"). Rows 3 and 4 are typeset with
/// five cells, the second one empty (⌷): a typesetting artefact. Dropping the empty cell gives a
/// matrix equal to `Basis::beta` (built from C0, G1, G2 and translation invariance); reading the empty
/// cell as a 0 and the fifth cell as spurious gives a matrix that is not C0 and is not the B-spline at
/// b1 = 1, b2 = 0.
#[test]
fn erratum_beta_matrix_empty_cells() {
    let mut rng = Rng::new(4);
    for _ in 0..CASES {
        let (b1, b2) = (rng.range(0.05, 5.0), rng.range(0.0, 30.0));
        assert_same(
            &mat(&Basis::beta(b1, b2).unwrap()),
            &printed_beta(b1, b2),
            "Beta(b1, b2)",
        );
        // The other reading: the empty cell is 0 and the row is cut at four cells.
        let cells = printed_beta_cells(b1, b2);
        let mut other = [[0.0; 4]; 4];
        for (j, row) in cells.iter().enumerate() {
            for n in 0..4 {
                other[j][n] = row[n].unwrap_or(0.0) / delta(b1, b2);
            }
        }
        assert!(!c0(&other), "the empty-cell-as-zero reading is not C0");
    }
    let cells = printed_beta_cells(1.0, 0.0);
    let mut other = [[0.0; 4]; 4];
    for (j, row) in cells.iter().enumerate() {
        for n in 0..4 {
            other[j][n] = row[n].unwrap_or(0.0) / 12.0;
        }
    }
    assert!(!same(&other, &printed_bspline()));
}

/// "the b-splines satisfy S_i(1) = S_{i+1}(0), b1 S_i'(1) = S_{i+1}'(0),
/// b1² S_i''(1) + b2 S_i'(1) = S_{i+1}''(0)" (section "Families of Splines"), checked numerically on
/// two consecutive segments of random knot sequences.
#[test]
fn beta_spline_is_c0_g1_g2() {
    let mut rng = Rng::new(5);
    for _ in 0..CASES {
        let (b1, b2) = (rng.range(0.05, 5.0), rng.range(0.0, 30.0));
        let b = Basis::beta(b1, b2).unwrap();
        let knots = rng.knots(5);
        let (w0, w1) = (&knots[0..4], &knots[1..5]);
        let scale = 10.0 * (1.0 + b1 * b1 + b2);
        assert_near(eval(&b, win(w0), 1.0), eval(&b, win(w1), 0.0), scale, "C0");
        assert_near(
            b1 * eval_d1(&b, win(w0), 1.0),
            eval_d1(&b, win(w1), 0.0),
            scale,
            "G1",
        );
        assert_near(
            b1 * b1 * eval_d2(&b, win(w0), 1.0) + b2 * eval_d1(&b, win(w0), 1.0),
            eval_d2(&b, win(w1), 0.0),
            scale,
            "G2",
        );
        // The same three conditions as identities between weight rows over K_i … K_{i+4}, and
        // translation invariance, which the constructor also assumes.
        let m = mat(&b);
        let spread = |l: Weights, r: Weights| {
            let mut d = [l[0], l[1], l[2], l[3], 0.0];
            for n in 0..4 {
                d[n + 1] -= r[n];
            }
            d
        };
        let g1 = spread(wscale(slope(&m, 1.0), b1), slope(&m, 0.0));
        let lhs = [0, 1, 2, 3].map(|n| b1 * b1 * accel(&m, 1.0)[n] + b2 * slope(&m, 1.0)[n]);
        let g2 = spread(lhs, accel(&m, 0.0));
        assert!(c0(&m));
        assert!(
            g1.iter().chain(&g2).all(|x| x.abs() < 1e-11),
            "{g1:?} {g2:?}"
        );
        assert!(translation_invariant(&m));
    }
}

/// "The b-splines are continuous and have continuous unit tangent and curvature vectors" (section
/// "Families of Splines"): the unit tangent `S'/|S'|` and the curvature vector
/// `(S'' − (S''·T)T)/|S'|²` agree on both sides of every joint.
#[test]
fn beta_spline_has_continuous_unit_tangent_and_curvature_vector() {
    let mut rng = Rng::new(6);
    for _ in 0..CASES {
        let (b1, b2) = (rng.range(0.2, 4.0), rng.range(0.0, 20.0));
        let b = Basis::beta(b1, b2).unwrap();
        let knots: Vec<DVec4> = rng
            .knots(5)
            .into_iter()
            .map(|p| DVec4::new(p.x, p.y, p.z, 0.0))
            .collect();
        let side = |w: &[DVec4], t: f64| {
            let (d1, d2) = (eval_d1(&b, win(w), t), eval_d2(&b, win(w), t));
            let tangent = d1 / d1.length();
            let kappa = (d2 - d2.dot(tangent) * tangent) / d1.length_squared();
            (tangent, kappa)
        };
        let (t0, k0) = side(&knots[0..4], 1.0);
        let (t1, k1) = side(&knots[1..5], 0.0);
        assert!((t0 - t1).length() < 1e-9, "unit tangent {t0} vs {t1}");
        assert!(
            (k0 - k1).length() < 1e-7 * (1.0 + k0.length()),
            "curvature {k0} vs {k1}"
        );
    }
}

/// The G1 and G2 conditions of the Beta-spline, "b1 S_i'(1) = S_{i+1}'(0)" and
/// "b1² S_i''(1) + b2 S_i'(1) = S_{i+1}''(0)" (section "Families of Splines"), recovered from the
/// matrix alone by `analysis::analyze`: `beta = [b1, b2]`.
#[test]
fn analyze_recovers_beta_parameters() {
    let mut rng = Rng::new(7);
    for _ in 0..CASES {
        let (b1, b2) = (rng.range(0.05, 5.0), rng.range(0.0, 30.0));
        let a = analyze(&Basis::beta(b1, b2).unwrap());
        assert!(a.translation_invariant && a.c0 && a.g1 && a.g2, "{a:?}");
        let [r1, r2] = a.beta.unwrap();
        assert!((r1 - b1).abs() < 1e-8 * (1.0 + b1), "b1 {r1} vs {b1}");
        assert!((r2 - b2).abs() < 1e-7 * (1.0 + b2), "b2 {r2} vs {b2}");
        assert!((a.g1_ratio.unwrap() - b1).abs() < 1e-8 * (1.0 + b1));
    }
}

/// "As b2 increases, the curve becomes more tense and more closely approximates its knots"
/// (section "Families of Splines"): `S_i(0) − K_{i+1} = (2b1³(K_i − K_{i+1}) + 2(K_{i+2} − K_{i+1}))/δ`
/// shrinks like `1/δ` as `b2` grows.
#[test]
fn beta_tension_pulls_the_curve_to_its_knots() {
    let mut rng = Rng::new(8);
    for _ in 0..CASES {
        let b1 = rng.range(0.1, 4.0);
        let knots = rng.knots(4);
        let mut last = f64::INFINITY;
        for b2 in [0.0, 0.5, 2.0, 10.0, 100.0, 1e4, 1e8] {
            let dist = (eval(&Basis::beta(b1, b2).unwrap(), win(&knots), 0.0) - knots[1]).length();
            assert!(dist < last, "b2 = {b2}: {dist} ≥ {last}");
            last = dist;
        }
        assert!(last < 1e-2);
    }
}

// ---------------------------------------------------------------------------------------------
// Families of Splines: the Cardinal splines
// ---------------------------------------------------------------------------------------------

/// "They are defined by the constraints S_i(0) = K_{i+1}, S_i(1) = K_{i+2}, S_i'(0) = c(K_{i+2} − K_i),
/// S_i'(1) = c(K_{i+3} − K_{i+1}). Solving these equations for the spline coefficients yields the
/// matrix [−c 2−c c−2 c; 2c c−3 3−2c −c; −c 0 c 0; 0 1 0 0]" (section "Families of Splines").
#[test]
fn cardinal_matrix_solves_its_constraints() {
    let mut rng = Rng::new(9);
    for n in 0..CASES {
        let c = if n == 0 { 0.5 } else { rng.range(-1.0, 3.0) };
        let m = mat(&Basis::cardinal(c).unwrap());
        assert_same(&m, &printed_cardinal(c), "Cardinal");
        assert_weights(value(&m, 0.0), k(1), "S(0)");
        assert_weights(value(&m, 1.0), k(2), "S(1)");
        assert_weights(slope(&m, 0.0), wscale(wsub(k(2), k(0)), c), "S'(0)");
        assert_weights(slope(&m, 1.0), wscale(wsub(k(3), k(1)), c), "S'(1)");
    }
}

/// "we can rewrite this as lerp(M_Ease, M_{c=1}, c) where M_Ease = [0 2 −2 0; 0 −3 3 0; 0 0 0 0;
/// 0 1 0 0], M_{c=1} = [−1 1 −1 1; 2 −2 1 −1; −1 0 1 0; 0 1 0 0]. (1)" and "the c=1 spline, which has
/// S_i'(0) = K_{i+2} − K_i and S_i'(1) = K_{i+3} − K_{i+1}, and the Ease spline, which has
/// S_i'(0) = S_i'(1) = 0" (section "Families of Splines").
#[test]
fn cardinal_is_lerp_of_ease_and_c_one() {
    assert_same(&mat(&Basis::ease()), &PRINTED_EASE, "Ease");
    assert_same(&mat(&Basis::cardinal_one()), &PRINTED_C1, "M_{c=1}");
    assert_weights(slope(&PRINTED_C1, 0.0), wsub(k(2), k(0)), "c=1 S'(0)");
    assert_weights(slope(&PRINTED_C1, 1.0), wsub(k(3), k(1)), "c=1 S'(1)");
    assert_weights(slope(&PRINTED_EASE, 0.0), [0.0; 4], "Ease S'(0)");
    assert_weights(slope(&PRINTED_EASE, 1.0), [0.0; 4], "Ease S'(1)");
    for c in [-0.5, 0.0, 0.1, 0.25, 0.5, 0.75, 1.0, 1.7] {
        let want = mat(&Basis::cardinal(c).unwrap());
        assert_same(&mlerp(PRINTED_EASE, PRINTED_C1, c), &want, "lerp");
        assert_same(
            &mat(&lerp(&Basis::ease(), &Basis::cardinal_one(), c).unwrap()),
            &want,
            "crate lerp",
        );
    }
}

/// "The Cardinal splines are interpolating splines with first derivative continuity" (section
/// "Families of Splines"), numerically on random knots and by `analyze`.
#[test]
fn cardinal_splines_are_interpolating_and_c1() {
    let mut rng = Rng::new(10);
    for _ in 0..CASES {
        let c = rng.range(0.05, 2.0);
        let b = Basis::cardinal(c).unwrap();
        let knots = rng.knots(5);
        assert_near(
            eval(&b, win(&knots[0..4]), 0.0),
            knots[1],
            10.0,
            "S(0) = K1",
        );
        assert_near(
            eval(&b, win(&knots[0..4]), 1.0),
            knots[2],
            10.0,
            "S(1) = K2",
        );
        assert_near(
            eval_d1(&b, win(&knots[0..4]), 1.0),
            eval_d1(&b, win(&knots[1..5]), 0.0),
            10.0,
            "C1",
        );
        let a = analyze(&b);
        assert!(a.interpolating && a.c0 && a.c1, "{a:?}");
    }
}

/// Footnote 3: "The Ease spline curve is the polygon that interpolates its knots. Its velocity
/// decelerates to zero as it passes through each knot" (section "Families of Splines"): every point
/// of segment `i` lies on the edge `K_{i+1} K_{i+2}`.
#[test]
fn ease_is_the_knot_polygon() {
    let mut rng = Rng::new(11);
    let b = Basis::ease();
    for _ in 0..CASES {
        let w = rng.knots(4);
        assert!(eval_d1(&b, win(&w), 0.0).length() < 1e-12);
        assert!(eval_d1(&b, win(&w), 1.0).length() < 1e-12);
        for j in 0..=10 {
            let t = j as f64 / 10.0;
            let h = 3.0 * t * t - 2.0 * t * t * t; // ∈ [0, 1]
            assert!((0.0..=1.0).contains(&h));
            assert_near(
                eval(&b, win(&w), t),
                w[1] + h * (w[2] - w[1]),
                10.0,
                "on the edge",
            );
        }
    }
}

/// "An interesting member of the Cardinal spline family has c = .5. This is the Catmull-Rom cubic
/// spline" (section "Families of Splines").
#[test]
fn catmull_rom_is_cardinal_one_half() {
    assert_same(
        &mat(&Basis::catmull_rom()),
        &printed_cardinal(0.5),
        "Catmull-Rom",
    );
}

// ---------------------------------------------------------------------------------------------
// Families of Splines: the tensed B-splines and the beta-gamma substitution
// ---------------------------------------------------------------------------------------------

/// "M_TenseBspline = lerp(M_Ease, M_Bspline, g2) = 1/6 [−g2, 12−9g2, 9g2−12, g2; 3g2, 12g2−18,
/// 18−15g2, 0; −3g2, 0, 3g2, 0; g2, 6−2g2, g2, 0]. (2)" (section "Families of Splines").
#[test]
fn tense_bspline_is_the_printed_matrix_2() {
    let mut rng = Rng::new(12);
    for n in 0..CASES {
        let g2 = match n {
            0 => 0.0,
            1 => 1.0,
            _ => rng.range(-0.5, 1.5),
        };
        let m = mat(&Basis::tense_bspline(g2).unwrap());
        assert_same(&m, &printed_tense(g2), "equation (2)");
        assert_same(
            &m,
            &mlerp(PRINTED_EASE, printed_bspline(), g2),
            "lerp(Ease, B, g2).unwrap()",
        );
    }
}

/// "it is the subfamily of the b-splines with b1 = 1 and b2 = 12(1−g2)/g2. … In particular
/// 0 ≤ b2 < ∞ corresponds to 1 ≥ g2 > 0" (section "Families of Splines").
#[test]
fn tense_bspline_is_beta_with_b1_one() {
    let mut rng = Rng::new(13);
    for n in 0..CASES {
        let g2 = if n == 0 { 1.0 } else { rng.range(1e-3, 1.0) };
        let b2 = 12.0 * (1.0 - g2) / g2;
        assert!(b2 >= 0.0);
        assert_same(
            &mat(&Basis::tense_bspline(g2).unwrap()),
            &mat(&Basis::beta(1.0, b2).unwrap()),
            "Beta(1, 12(1−g2)/g2)",
        );
    }
    // The correspondence is one to one and decreasing: g2 = 1 is b2 = 0, g2 ↓ 0 sends b2 to ∞.
    let b2_of = |g2: f64| 12.0 * (1.0 - g2) / g2;
    let mut last = f64::INFINITY;
    for n in 1..=1000 {
        let b2 = b2_of(n as f64 / 1000.0);
        assert!((0.0..last).contains(&b2), "g2 = {n}/1000");
        last = b2;
    }
    assert!(b2_of(1.0) == 0.0 && b2_of(1e-9) > 1e9);
}

/// "The case g2 = 0, which yields the Ease spline (the only interpolating spline of the family) is
/// unattainable in the b-splines" (section "Families of Splines"). Every Beta-spline has
/// `S_i(0) = (2b1³K_i + (b2 + 4b1² + 4b1)K_{i+1} + 2K_{i+2})/δ`, whose `K_{i+2}` weight `2/δ` never
/// vanishes, while Ease has `S_i(0) = K_{i+1}`.
#[test]
fn tense_bspline_g2_zero_is_ease_and_not_a_beta_spline() {
    assert_same(
        &mat(&Basis::tense_bspline(0.0).unwrap()),
        &PRINTED_EASE,
        "g2 = 0",
    );
    let mut rng = Rng::new(14);
    for _ in 0..CASES {
        let (b1, b2) = (rng.range(-5.0, 5.0), rng.range(0.0, 1e6));
        if let Ok(b) = Basis::beta(b1, b2) {
            let w = value(&mat(&b), 0.0);
            assert!(w[2].abs() > 0.0 && !wclose(w, k(1)));
        }
    }
    // Nor does analysis find Beta parameters for Ease: its derivative vanishes at every knot.
    let a = analyze(&Basis::ease());
    assert!(!a.g1 && a.beta.is_none());
}

/// "(the only interpolating spline of the family)" (section "Families of Splines"): `S_i(0)` of the
/// tensed B-spline is `(g2/6)K_i + (1 − g2/3)K_{i+1} + (g2/6)K_{i+2}`, which is `K_{i+1}` only at g2 = 0.
#[test]
fn ease_is_the_only_interpolating_tense_bspline() {
    for n in 0..=100 {
        let g2 = n as f64 / 100.0;
        let b = Basis::tense_bspline(g2).unwrap();
        let w = value(&mat(&b), 0.0);
        assert_weights(w, [g2 / 6.0, 1.0 - g2 / 3.0, g2 / 6.0, 0.0], "S(0)");
        assert_eq!(analyze(&b).interpolating, n == 0, "g2 = {g2}");
    }
}

/// "If we substitute b2 = 2(b1³ + 2b1² + 2b1 + 1)(1 − g2)/g2 and b1 = −g1/(g1+1) into the b-spline
/// matrix, we get: lerp(M_Ease, …, g2)" (section "Families of Splines"): `Basis::beta_gamma` is that
/// Beta-spline for g2 ≠ 0, and equals `lerp(Ease, Beta(b1, 0), g2)`.
#[test]
fn beta_gamma_is_the_beta_spline_through_the_substitution() {
    let mut rng = Rng::new(15);
    for _ in 0..CASES {
        let g1 = rng.range(-0.95, -0.05); // b1 ∈ (0.05, 19)
        let g2 = rng.range(0.02, 1.0);
        let b1 = -g1 / (g1 + 1.0);
        let b2 = 2.0 * (b1.powi(3) + 2.0 * b1 * b1 + 2.0 * b1 + 1.0) * (1.0 - g2) / g2;
        let bg = mat(&Basis::beta_gamma(g1, g2).unwrap());
        assert_same(&bg, &mat(&Basis::beta(b1, b2).unwrap()), "Beta(b1, b2)");
        assert_same(
            &bg,
            &mlerp(PRINTED_EASE, mat(&Basis::beta(b1, 0.0).unwrap()), g2),
            "lerp(Ease, Beta(b1, 0), g2).unwrap()",
        );
        assert_same(
            &bg,
            &mlerp(PRINTED_EASE, corrected_beta_gamma_inner(g1), g2),
            "corrected closed form",
        );
    }
    // g2 = 0 is Ease for every g1, like the tensed B-splines; g1 = −1/2 is b1 = 1.
    assert_same(
        &mat(&Basis::beta_gamma(0.3, 0.0).unwrap()),
        &PRINTED_EASE,
        "g2 = 0",
    );
    assert_same(
        &mat(&Basis::beta_gamma(-0.5, 1.0).unwrap()),
        &printed_bspline(),
        "g1 = −1/2, g2 = 1",
    );
}

/// "Thus, we see that for any fixed b1 (equivalently g1), b2 (eqv. g2) has the effect of picking a
/// matrix (and therefore a curve) that is some weighted average of the Ease spline and the b2 = 0
/// (eqv. g2 = 1) spline" (section "Families of Splines"): `Beta(b1, b2) = lerp(Ease, Beta(b1, 0), g2)`
/// with `g2 = 2P/(b2 + 2P)`, `P = b1³ + 2b1² + 2b1 + 1`.
#[test]
fn beta_tension_is_a_weighted_average_of_ease_and_b2_zero() {
    let mut rng = Rng::new(16);
    for _ in 0..CASES {
        let (b1, b2) = (rng.range(0.05, 5.0), rng.range(0.0, 50.0));
        let p = b1.powi(3) + 2.0 * b1 * b1 + 2.0 * b1 + 1.0;
        let g2 = 2.0 * p / (b2 + 2.0 * p);
        assert!((0.0..=1.0).contains(&g2));
        assert_same(
            &mat(&Basis::beta(b1, b2).unwrap()),
            &mlerp(PRINTED_EASE, mat(&Basis::beta(b1, 0.0).unwrap()), g2),
            "weighted average",
        );
    }
}

/// The matrix the memo prints inside `lerp(M_Ease, 1/6[g1³, 1−(g1+1)³, 1−g1³, (g1+1)³; −3g1³, 3g1,
/// 3(g1³−g1−1), 1; 3g1³, 3(2g1²+g1+1), −3g1(g1+1)², 0; −g1³, −3g1²−3g1−1, (g1+1)³, 0], g2)`
/// (section "Families of Splines") is wrong: its rows sum to 1/3, −1/3, 1/2, 0 instead of 0, 0, 0, 1
/// (so it is not translation invariant: in particular its last row, the weights of `S_i(0)`, sums to
/// 0), it is not C0, and at g1 = −1/2 (b1 = 1) it is not the B-spline. The substitution really gives
/// `corrected_beta_gamma_inner`, with denominator `g1² + g1 + 1`, which passes every check.
#[test]
fn erratum_beta_gamma_printed_matrix() {
    let mut rng = Rng::new(17);
    for _ in 0..CASES {
        let g1 = rng.range(-0.95, 0.95);
        let printed = printed_beta_gamma_inner(g1);
        let sums = row_sums(&printed);
        for (got, want) in sums.iter().zip([1.0 / 3.0, -1.0 / 3.0, 0.5, 0.0]) {
            assert!((got - want).abs() < 1e-12, "row sums {sums:?}");
        }
        assert!(!translation_invariant(&printed));
        assert!(!c0(&printed));
        let corrected = corrected_beta_gamma_inner(g1);
        assert!(translation_invariant(&corrected) && c0(&corrected));
        let ours = mat(&Basis::beta_gamma(g1, 1.0).unwrap());
        assert_same(&ours, &corrected, "beta_gamma(g1, 1)");
        assert!(translation_invariant(&ours) && c0(&ours));
    }
    let printed = printed_beta_gamma_inner(-0.5);
    assert!(max_diff(&printed, &printed_bspline()) > 0.1);
    assert_same(
        &mat(&Basis::beta_gamma(-0.5, 1.0).unwrap()),
        &printed_bspline(),
        "ours at g1 = −1/2",
    );
    // The printed matrix is not a Beta-spline for any g1: analysis finds no translation invariance.
    let a = analyze(&basis(printed));
    assert!(!a.translation_invariant && a.m_spline.is_none());
}

// ---------------------------------------------------------------------------------------------
// Interpolating Splines with Tension Control: the t-splines
// ---------------------------------------------------------------------------------------------

/// "let us consider the two interpolating splines whose first derivatives match the c=1 spline's at
/// one end, and are zero at the other end. These have the matrices M_SkewLeft = [0 1 −2 1; 0 −2 3 −1;
/// 0 0 0 0; 0 1 0 0] and M_SkewRight = [−1 2 −1 0; 2 −3 1 0; −1 0 1 0; 0 1 0 0]. M_SkewLeft has zero
/// derivative at the left end, while M_SkewRight has zero derivative at the right end" (section
/// "Interpolating Splines with Tension Control").
#[test]
fn skew_matrices_are_the_printed_ones() {
    let (l, r) = (mat(&Basis::skew_left()), mat(&Basis::skew_right()));
    assert_same(&l, &PRINTED_SKEW_LEFT, "SkewLeft");
    assert_same(&r, &PRINTED_SKEW_RIGHT, "SkewRight");
    for m in [&l, &r] {
        assert_weights(value(m, 0.0), k(1), "interpolates K_{i+1}");
        assert_weights(value(m, 1.0), k(2), "interpolates K_{i+2}");
    }
    let c1 = PRINTED_C1;
    assert_weights(slope(&l, 0.0), [0.0; 4], "SkewLeft S'(0) = 0");
    assert_weights(slope(&l, 1.0), slope(&c1, 1.0), "SkewLeft S'(1) is c=1's");
    assert_weights(slope(&r, 1.0), [0.0; 4], "SkewRight S'(1) = 0");
    assert_weights(slope(&r, 0.0), slope(&c1, 0.0), "SkewRight S'(0) is c=1's");
}

/// "When t1 = .5, formula (3) yields M_CatmullRom" (section "Interpolating Splines with Tension Control").
#[test]
fn catmull_rom_is_lerp_of_skews() {
    assert_same(
        &mlerp(PRINTED_SKEW_LEFT, PRINTED_SKEW_RIGHT, 0.5),
        &mat(&Basis::catmull_rom()),
        "lerp(SkewLeft, SkewRight, .5).unwrap()",
    );
    assert_same(
        &mat(&Basis::tspline(0.5, 1.0).unwrap()),
        &mat(&Basis::catmull_rom()),
        "tspline(.5, 1)",
    );
}

/// "Thus, lerp(M_SkewLeft, M_SkewRight, t1) (3) is a G1 family of interpolating splines" (section
/// "Interpolating Splines with Tension Control"): `S_i'(0) = t1(K_{i+2} − K_i)`,
/// `S_i'(1) = (1 − t1)(K_{i+3} − K_{i+1})`, so `b1 = t1/(1 − t1)`.
#[test]
fn skew_lerp_is_a_g1_interpolating_family() {
    let mut rng = Rng::new(18);
    for _ in 0..CASES {
        let t1 = rng.range(0.02, 0.98);
        let b = lerp(&Basis::skew_left(), &Basis::skew_right(), t1).unwrap();
        let ratio = t1 / (1.0 - t1);
        let knots = rng.knots(5);
        let (w0, w1) = (&knots[0..4], &knots[1..5]);
        assert_near(eval(&b, win(w0), 0.0), knots[1], 10.0, "interpolating");
        assert_near(eval(&b, win(w0), 1.0), eval(&b, win(w1), 0.0), 10.0, "C0");
        assert_near(
            ratio * eval_d1(&b, win(w0), 1.0),
            eval_d1(&b, win(w1), 0.0),
            10.0 * (1.0 + ratio),
            "G1",
        );
        let a = analyze(&b);
        assert!(a.interpolating && a.g1, "{a:?}");
        assert!((a.g1_ratio.unwrap() - ratio).abs() < 1e-8 * (1.0 + ratio));
        assert!(!a.c1, "t1 ≠ 1/2 is G1, not C1");
    }
}

/// "lerp(M_Ease, lerp(M_SkewLeft, M_SkewRight, t1), t2) = [−t1t2, (t1−1)t2+2, t1t2−2, (1−t1)t2;
/// 2t1t2, (1−t1)t2−3, 3−2t1t2, (t1−1)t2; −t1t2, 0, t1t2, 0; 0, 1, 0, 0]. (4)" (section
/// "Interpolating Splines with Tension Control").
#[test]
fn tspline_is_the_printed_matrix_4() {
    let mut rng = Rng::new(19);
    for _ in 0..CASES {
        let (t1, t2) = (rng.range(-0.5, 1.5), rng.range(-0.5, 1.5));
        let m = mat(&Basis::tspline(t1, t2).unwrap());
        assert_same(&m, &printed_tspline(t1, t2), "equation (4)");
        assert_same(
            &m,
            &mlerp(
                PRINTED_EASE,
                mlerp(PRINTED_SKEW_LEFT, PRINTED_SKEW_RIGHT, t1),
                t2,
            ),
            "the lerps",
        );
    }
}

/// "This is a two parameter family of G1 interpolating splines with variable tension and bias, which
/// we will call the t-splines" (section "Interpolating Splines with Tension Control").
#[test]
fn tsplines_are_g1_interpolating() {
    let mut rng = Rng::new(20);
    for _ in 0..CASES {
        let (t1, t2) = (rng.range(0.02, 0.98), rng.range(0.02, 1.0));
        let a = analyze(&Basis::tspline(t1, t2).unwrap());
        assert!(a.interpolating && a.g1 && a.translation_invariant, "{a:?}");
        let ratio = t1 / (1.0 - t1);
        assert!((a.g1_ratio.unwrap() - ratio).abs() < 1e-8 * (1.0 + ratio));
    }
}

// ---------------------------------------------------------------------------------------------
// Interpolating Splines with Tension Control: equation (5) and the d-splines
// ---------------------------------------------------------------------------------------------

/// Equation (5) as conditions: `S_i(0) = K_{i+1}`, `S_i(1) = K_{i+2}`,
/// `S_i'(0) = lerp(K_{i+1} − K_i, K_{i+2} − K_{i+1}, bias)`, `S_i'(1) = lerp(K_{i+2} − K_{i+1}, K_{i+3} − K_{i+2}, bias)`.
fn eq5(bias: f64) -> Matrix4 {
    hermite(
        k(1),
        k(2),
        wlerp(wsub(k(1), k(0)), wsub(k(2), k(1)), bias),
        wlerp(wsub(k(2), k(1)), wsub(k(3), k(2)), bias),
    )
}

/// "the Catmull-Rom cubic spline is defined by S_i(0) = K_{i+1}, S_i(1) = K_{i+2},
/// S_i'(0) = lerp(K_{i+1} − K_i, K_{i+2} − K_{i+1}, d2), S_i'(1) = lerp(K_{i+2} − K_{i+1},
/// K_{i+3} − K_{i+2}, d2) (5) where d2 = .5" (section "Interpolating Splines with Tension Control").
#[test]
fn catmull_rom_satisfies_5_with_bias_one_half() {
    assert_same(&eq5(0.5), &mat(&Basis::catmull_rom()), "(5) at .5");
}

/// "When d2 = 0 and d2 = 1 the matrices satisfying (5) are M_Left = [−1 2 −1 0; 2 −4 2 0; −1 1 0 0;
/// 0 1 0 0] and M_Right = [0 1 −2 1; 0 −1 2 −1; 0 −1 1 0; 0 1 0 0] respectively" (section
/// "Interpolating Splines with Tension Control").
#[test]
fn left_and_right_are_the_printed_solutions_of_5() {
    assert_same(&eq5(0.0), &PRINTED_LEFT, "(5) at 0");
    assert_same(&eq5(1.0), &PRINTED_RIGHT, "(5) at 1");
    assert_same(&mat(&Basis::left()), &PRINTED_LEFT, "Basis::left");
    assert_same(&mat(&Basis::right()), &PRINTED_RIGHT, "Basis::right");
    // (5) is linear in its bias, so its solutions are lerp(Left, Right, bias).
    for bias in [-0.3, 0.2, 0.5, 0.9, 1.4] {
        assert_same(
            &eq5(bias),
            &mlerp(PRINTED_LEFT, PRINTED_RIGHT, bias),
            "lerp",
        );
    }
}

/// "The bias that d2 causes is C1 rather than G1" (section "Interpolating Splines with Tension
/// Control"): every solution of (5) is C1.
#[test]
fn bias_of_5_is_c1() {
    let mut rng = Rng::new(21);
    for _ in 0..CASES {
        let bias = rng.range(-0.5, 1.5);
        let b = basis(eq5(bias));
        let knots = rng.knots(5);
        assert_near(
            eval_d1(&b, win(&knots[0..4]), 1.0),
            eval_d1(&b, win(&knots[1..5]), 0.0),
            10.0,
            "C1",
        );
        assert!(analyze(&b).c1);
    }
}

/// Equation (5) calls its bias `d2` ("When d2 = 0 and d2 = 1 …", "Varying d2 from 0 to 1 …", "The
/// bias that d2 causes"), but (6), "lerp(M_Ease, lerp(M_Left, M_Right, d1), d2)", makes the bias `d1`
/// and uses `d2` for the tension, as do "The d-splines have i = 0, g = .5, d = d1, and t = 2d2" and
/// Figure 1 ("d-splines with d1 = 0(.25)1 and d2 = .5") (section "Interpolating Splines with Tension
/// Control"). So (5)'s bias is (6)'s `d1`: the solutions of (5) are `dspline(bias, 1)`, and
/// `dspline(x, d2)` with `d2 ≠ 1` solves (5) for no bias (its derivatives are scaled by `d2`).
#[test]
fn erratum_bias_of_5_is_d1_of_6() {
    for x in [0.0, 0.25, 0.5, 0.8, 1.0] {
        assert_same(
            &eq5(x),
            &mat(&Basis::dspline(x, 1.0).unwrap()),
            "dspline(bias, 1)",
        );
        // Reading (5)'s d2 as (6)'s d2 fails: every solution of (5) has S_i'(0)₂ − S_i'(0)₀ = 1
        // (the weights of lerp(K_{i+1} − K_i, K_{i+2} − K_{i+1}, bias)), but dspline(·, x) has x.
        for d1 in [0.0, 0.5, 1.0] {
            let v0 = slope(&mat(&Basis::dspline(d1, x).unwrap()), 0.0);
            assert!((v0[2] - v0[0] - x).abs() < 1e-12);
            assert_eq!(x == 1.0, (v0[2] - v0[0] - 1.0).abs() < 1e-12);
        }
    }
}

/// "Varying d2 from 0 to 1 causes the spline's derivative at K_i to vary from K_{i+1} − K_i to
/// K_{i+2} − K_{i+1}" (section "Interpolating Splines with Tension Control"): the derivative that
/// varies so is `S_i'(0)`, taken at `S_i(0) = K_{i+1}`; at `K_i` (`S_{i−1}(0)`) the derivative varies
/// from `K_i − K_{i−1}` to `K_{i+1} − K_i`. The text should say "at K_{i+1}".
#[test]
fn erratum_derivative_at_k_i_plus_1() {
    let mut rng = Rng::new(22);
    let knots = rng.knots(6);
    let i = 1;
    for bias in [0.0, 1.0] {
        let b = basis(eq5(bias));
        // Segment i starts at K_{i+1}, with the derivative the text describes.
        assert_near(
            eval(&b, win(&knots[i..i + 4]), 0.0),
            knots[i + 1],
            10.0,
            "S_i(0)",
        );
        let want = if bias == 0.0 {
            knots[i + 1] - knots[i]
        } else {
            knots[i + 2] - knots[i + 1]
        };
        assert_near(
            eval_d1(&b, win(&knots[i..i + 4]), 0.0),
            want,
            10.0,
            "S_i'(0)",
        );
        // At K_i (the start of segment i − 1) the derivative is one knot earlier.
        assert_near(
            eval(&b, win(&knots[i - 1..i + 3]), 0.0),
            knots[i],
            10.0,
            "S_{i−1}(0)",
        );
        let at_ki = eval_d1(&b, win(&knots[i - 1..i + 3]), 0.0);
        assert!(
            !near(at_ki, want, 10.0),
            "the derivative at K_i is not {want}"
        );
    }
}

/// "lerp(M_Ease, lerp(M_Left, M_Right, d1), d2) = [(d1−1)d2, 2−d1d2, (1−d1)d2−2, d1d2;
/// 2(1−d1)d2, (3d1−1)d2−3, 3−d2, −d1d2; (d1−1)d2, (1−2d1)d2, d1d2, 0; 0, 1, 0, 0]. (6)" (section
/// "Interpolating Splines with Tension Control").
#[test]
fn dspline_is_the_printed_matrix_6() {
    let mut rng = Rng::new(23);
    for _ in 0..CASES {
        let (d1, d2) = (rng.range(-0.5, 1.5), rng.range(-0.5, 1.5));
        let m = mat(&Basis::dspline(d1, d2).unwrap());
        assert_same(&m, &printed_dspline(d1, d2), "equation (6)");
        assert_same(
            &m,
            &mlerp(PRINTED_EASE, mlerp(PRINTED_LEFT, PRINTED_RIGHT, d1), d2),
            "the lerps",
        );
    }
}

/// "Lerp'ing the d2 family of splines with the Ease spline produces a two parameter family of C1
/// interpolating splines with variable tension and bias" (section "Interpolating Splines with Tension
/// Control"); the abstract: "two such families with different continuity properties (one is G1, the
/// other C1)".
#[test]
fn dsplines_are_c1_interpolating() {
    let mut rng = Rng::new(24);
    for _ in 0..CASES {
        let (d1, d2) = (rng.range(0.0, 1.0), rng.range(0.02, 1.0));
        let b = Basis::dspline(d1, d2).unwrap();
        let knots = rng.knots(5);
        assert_near(eval(&b, win(&knots[0..4]), 0.0), knots[1], 10.0, "S(0)");
        assert_near(eval(&b, win(&knots[0..4]), 1.0), knots[2], 10.0, "S(1)");
        assert_near(
            eval_d1(&b, win(&knots[0..4]), 1.0),
            eval_d1(&b, win(&knots[1..5]), 0.0),
            10.0,
            "C1",
        );
        let a = analyze(&b);
        assert!(a.interpolating && a.c1, "{a:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// A Five-Parameter Family of G1 Local Splines
// ---------------------------------------------------------------------------------------------

/// "The matrix for this family of splines, which we will call the M-splines, is
/// [−dgt + dt + gt − 2is + 2i − t, …; …; t(−dg + d + g − 1), t(2dg − 2d − g + 1), dt(1 − g), 0; i(1 − s), 1 − i, is, 0]"
/// (section "A Five-Parameter Family of G1 Local Splines"), for random parameters.
#[test]
fn mspline_is_the_printed_matrix() {
    let mut rng = Rng::new(25);
    for _ in 0..CASES {
        let p = params(
            rng.range(-1.0, 2.0),
            rng.range(-1.0, 2.0),
            rng.range(-1.0, 2.0),
            rng.range(-4.0, 4.0),
            rng.range(-1.0, 2.0),
        );
        let m = mat(&Basis::mspline(p).unwrap());
        assert_same(&m, &printed_mspline(p), "printed M");
        assert_same(&m, &eq7(p), "equation (7)");
    }
}

/// "S_i(0) = lerp(K_{i+1}, lerp(K_i, K_{i+2}, s), i), S_i(1) = lerp(K_{i+2}, lerp(K_{i+1}, K_{i+3}, s), i),
/// S_i'(0) = (1 − g) lerp(0, lerp(K_{i+1} − K_i, K_{i+2} − K_{i+1}, d), t),
/// S_i'(1) = g lerp(0, lerp(K_{i+2} − K_{i+1}, K_{i+3} − K_{i+2}, d), t) (7)" (section "A Five-Parameter
/// Family of G1 Local Splines"): `Basis::mspline` satisfies the four conditions, checked on its matrix
/// and on random knots.
#[test]
fn mspline_satisfies_7() {
    let mut rng = Rng::new(26);
    for _ in 0..CASES {
        let p = random_params(&mut rng);
        let MSplineParams { i, s, g, t, d } = p;
        let b = Basis::mspline(p).unwrap();
        let m = mat(&b);
        assert_weights(value(&m, 0.0), [i * (1.0 - s), 1.0 - i, i * s, 0.0], "S(0)");
        assert_weights(value(&m, 1.0), [0.0, i * (1.0 - s), 1.0 - i, i * s], "S(1)");
        let v = [d - 1.0, 1.0 - 2.0 * d, d];
        assert_weights(
            slope(&m, 0.0),
            [v[0], v[1], v[2], 0.0].map(|x| (1.0 - g) * t * x),
            "S'(0)",
        );
        assert_weights(
            slope(&m, 1.0),
            [0.0, v[0], v[1], v[2]].map(|x| g * t * x),
            "S'(1)",
        );
        let w = rng.knots(4);
        let lp = |a: DVec4, b: DVec4, x: f64| (1.0 - x) * a + x * b;
        assert_near(
            eval(&b, win(&w), 0.0),
            lp(w[1], lp(w[0], w[2], s), i),
            10.0,
            "S(0)",
        );
        assert_near(
            eval(&b, win(&w), 1.0),
            lp(w[2], lp(w[1], w[3], s), i),
            10.0,
            "S(1)",
        );
        assert_near(
            eval_d1(&b, win(&w), 0.0),
            (1.0 - g) * lp(DVec4::ZERO, lp(w[1] - w[0], w[2] - w[1], d), t),
            40.0,
            "S'(0)",
        );
        assert_near(
            eval_d1(&b, win(&w), 1.0),
            g * lp(DVec4::ZERO, lp(w[2] - w[1], w[3] - w[2], d), t),
            40.0,
            "S'(1)",
        );
    }
}

/// "Therefore, we can substitute a = i(1 − s), b = is, c = 1 − a − b = 1 − i, d = t(d − 1),
/// e = t(1 − 2d), f = −d − e = td to yield (7)" (section "A Five-Parameter Family of G1 Local
/// Splines"), where `S_i(0) = aK_i + bK_{i+1} + cK_{i+2}`. But (7), the printed M matrix (last row
/// `i(1−s), 1−i, is, 0`) and the text "When i = 0, S_i(0) = K_{i+1}" all have `b = 1 − i` and `c = is`:
/// the list swaps b and c. As printed, i = 0 would give `S_i(0) = K_{i+2}`.
#[test]
fn erratum_substitution_list_b_and_c_swapped() {
    let mut rng = Rng::new(27);
    let slope_of = |p: &MSplineParams| {
        let MSplineParams { g, t, d, .. } = *p;
        let v = [t * (d - 1.0), t * (1.0 - 2.0 * d), t * d];
        (
            [v[0], v[1], v[2], 0.0].map(|x| (1.0 - g) * x),
            [0.0, v[0], v[1], v[2]].map(|x| g * x),
        )
    };
    let shift = |w: Weights| [0.0, w[0], w[1], w[2]];
    for _ in 0..CASES {
        let p = random_params(&mut rng);
        let (i, s) = (p.i, p.s);
        let (v0, v1) = slope_of(&p);
        let as_printed = [i * (1.0 - s), i * s, 1.0 - i, 0.0]; // a, b, c as listed
        let swapped = [i * (1.0 - s), 1.0 - i, i * s, 0.0]; // b and c exchanged
        let printed_m = printed_mspline(p);
        assert_same(
            &hermite(swapped, shift(swapped), v0, v1),
            &printed_m,
            "swapped list gives the printed M",
        );
        assert_same(
            &hermite(swapped, shift(swapped), v0, v1),
            &eq7(p),
            "and (7)",
        );
        assert_same(
            &mat(&Basis::mspline(p).unwrap()),
            &printed_m,
            "Basis::mspline",
        );
        assert!(!same(
            &hermite(as_printed, shift(as_printed), v0, v1),
            &printed_m
        ));
    }
    // "When i = 0, S_i(0) = K_{i+1}": the list as printed gives K_{i+2} instead.
    let i = 0.0;
    let s = 0.3;
    let as_printed = [i * (1.0 - s), i * s, 1.0 - i, 0.0];
    assert_weights(as_printed, k(2), "as printed, i = 0");
    let m = mat(&Basis::mspline(params(0.0, s, 0.5, 2.0, 0.5)).unwrap());
    assert_weights(value(&m, 0.0), k(1), "ours, i = 0");
    // The d, e, f part of the list is consistent with (7): d + e + f = 0 and f − d = t.
    let (t, d) = (1.7f64, 0.3f64);
    let (dd, e, f) = (t * (d - 1.0), t * (1.0 - 2.0 * d), t * d);
    assert!((dd + e + f).abs() < 1e-15 && (f - dd - t).abs() < 1e-15);
}

/// "i controls how close S_i(t) comes to interpolating K_{i+1} and K_{i+2}. When i = 0, S_i(0) = K_{i+1},
/// and S_i(1) = K_{i+2}. When i = 1, S_i(0) and S_i(1) are independent of K_{i+1} and K_{i+2},
/// respectively" (section "A Five-Parameter Family of G1 Local Splines").
#[test]
fn mspline_i_controls_interpolation() {
    let mut rng = Rng::new(28);
    for _ in 0..CASES {
        let mut p = random_params(&mut rng);
        p.i = 0.0;
        let m = mat(&Basis::mspline(p).unwrap());
        assert_weights(value(&m, 0.0), k(1), "i = 0: S(0)");
        assert_weights(value(&m, 1.0), k(2), "i = 0: S(1)");
        assert!(analyze(&Basis::mspline(p).unwrap()).interpolating);
        p.i = 1.0;
        let m = mat(&Basis::mspline(p).unwrap());
        assert!(
            value(&m, 0.0)[1].abs() < 1e-12,
            "i = 1: S(0) ignores K_{{i+1}}"
        );
        assert!(
            value(&m, 1.0)[2].abs() < 1e-12,
            "i = 1: S(1) ignores K_{{i+2}}"
        );
    }
}

/// "s controls how much S_i(0) and S_i(1) slew parallel to the lines (K_i, K_{i+2}) and
/// (K_{i+1}, K_{i+3}). When s = .5, S_i(0) will lie symmetrically between K_i and K_{i+2}, as will S_i(1)
/// between K_{i+1} and K_{i+3}" (section "A Five-Parameter Family of G1 Local Splines"): at s = .5 the
/// outer knots have equal weights, and changing s moves `S_i(0)` along `K_{i+2} − K_i`.
#[test]
fn mspline_s_slews_along_the_diagonals() {
    let mut rng = Rng::new(29);
    for _ in 0..CASES {
        let mut p = random_params(&mut rng);
        p.s = 0.5;
        let m = mat(&Basis::mspline(p).unwrap());
        let (w0, w1) = (value(&m, 0.0), value(&m, 1.0));
        assert!((w0[0] - w0[2]).abs() < 1e-12 && (w1[1] - w1[3]).abs() < 1e-12);
        let w = rng.knots(4);
        let ds = rng.range(-1.0, 1.0);
        let q = MSplineParams { s: 0.5 + ds, ..p };
        let moved = eval(&Basis::mspline(q).unwrap(), win(&w), 0.0)
            - eval(&Basis::mspline(p).unwrap(), win(&w), 0.0);
        assert_near(
            moved,
            p.i * ds * (w[2] - w[0]),
            10.0,
            "slew along K_i K_{i+2}",
        );
    }
}

/// "g controls the "geometricity" of the spline. When g = .5, the spline will be C1. For other values
/// of g, the spline will be given a "kick" in the direction of its tangent" (section "A Five-Parameter
/// Family of G1 Local Splines"), with `S_{i+1}'(0) = ((1 − g)/g) S_i'(1)`: G1 with `b1 = (1 − g)/g`.
#[test]
fn mspline_g_is_the_geometricity() {
    let mut rng = Rng::new(30);
    for _ in 0..CASES {
        let mut p = random_params(&mut rng);
        p.g = 0.5;
        assert!(analyze(&Basis::mspline(p).unwrap()).c1);
        p.g = rng.range(0.05, 0.45);
        let b = Basis::mspline(p).unwrap();
        let a = analyze(&b);
        let ratio = (1.0 - p.g) / p.g;
        assert!(!a.c1 && a.g1, "{a:?}");
        assert!((a.g1_ratio.unwrap() - ratio).abs() < 1e-8 * ratio);
        let knots = rng.knots(5);
        // The kick: the two one-sided tangents are parallel, of different lengths.
        assert_near(
            ratio * eval_d1(&b, win(&knots[0..4]), 1.0),
            eval_d1(&b, win(&knots[1..5]), 0.0),
            100.0,
            "kick along the tangent",
        );
    }
}

/// "t controls the tension on the spline. When t = 0, S'_i(t) goes to zero as the curve passes each
/// knot. As t get larger, the curve gets less tense, passing its knots at greater speed" (section "A
/// Five-Parameter Family of G1 Local Splines").
#[test]
fn mspline_t_is_the_speed_at_the_joints() {
    let mut rng = Rng::new(31);
    for _ in 0..CASES {
        let mut p = random_params(&mut rng);
        let w = rng.knots(4);
        p.t = 0.0;
        let b = Basis::mspline(p).unwrap();
        assert!(
            eval_d1(&b, win(&w), 0.0).length() < 1e-12
                && eval_d1(&b, win(&w), 1.0).length() < 1e-12
        );
        let speed = |t: f64| {
            eval_d1(
                &Basis::mspline(MSplineParams { t, ..p }).unwrap(),
                win(&w),
                0.0,
            )
            .length()
        };
        assert!(speed(0.5) < speed(1.0) && speed(1.0) < speed(3.0));
    }
}

/// "d controls the direction the curve heads as it passes each knot. When d = 0, S'_i(0) heads "left",
/// parallel to the line (K_i, K_{i+1}). When d = 1, S'_i(0) heads "right", parallel to (K_{i+1}, K_{i+2})"
/// (section "A Five-Parameter Family of G1 Local Splines").
#[test]
fn mspline_d_is_the_direction() {
    let mut rng = Rng::new(32);
    for _ in 0..CASES {
        let mut p = random_params(&mut rng);
        let scale = (1.0 - p.g) * p.t;
        p.d = 0.0;
        let m = mat(&Basis::mspline(p).unwrap());
        assert_weights(slope(&m, 0.0), wscale(wsub(k(1), k(0)), scale), "d = 0");
        p.d = 1.0;
        let m = mat(&Basis::mspline(p).unwrap());
        assert_weights(slope(&m, 0.0), wscale(wsub(k(2), k(1)), scale), "d = 1");
    }
}

/// "It should be clear from the derivation that this family includes all the C0, G1, translation
/// invariant cubic matrix splines" (section "A Five-Parameter Family of G1 Local Splines"): a C0, G1,
/// translation-invariant basis built from the derivation's general form (`S_i(0) = aK_i + bK_{i+1} +
/// cK_{i+2}` with `a + b + c = 1`, `S_i'(0) = α(dK_i + eK_{i+1} + fK_{i+2})`, `S_i'(1) = β(dK_{i+1} + …)`
/// with `d + e + f = 0`, `α, β > 0`) is recovered by `analysis::m_spline`, away from the two limit
/// cases of `erratum_m_splines_do_not_include_every_g1_spline`.
#[test]
fn generic_c0_g1_translation_invariant_splines_are_msplines() {
    let mut rng = Rng::new(33);
    for _ in 0..CASES {
        let (a, c) = (rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        let b = 1.0 - a - c;
        let (dd, f) = (rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
        let e = -dd - f;
        let (alpha, beta) = (rng.range(0.1, 3.0), rng.range(0.1, 3.0));
        if (a + c).abs() < 0.05 || (f - dd).abs() < 0.05 {
            continue; // the limit cases
        }
        let p0 = [a, b, c, 0.0];
        let m = hermite(
            p0,
            [0.0, a, b, c],
            [dd, e, f, 0.0].map(|x| alpha * x),
            [0.0, dd, e, f].map(|x| beta * x),
        );
        let basis = basis(m);
        let an = analyze(&basis);
        assert!(an.translation_invariant && an.c0 && an.g1, "{an:?}");
        let p = m_spline(&basis).expect("an M-spline");
        assert_same(&mat(&Basis::mspline(p).unwrap()), &m, "rebuilt");
        assert!((p.g - beta / (alpha + beta)).abs() < 1e-9);
    }
}

/// The same claim, "this family includes all the C0, G1, translation invariant cubic matrix splines"
/// (section "A Five-Parameter Family of G1 Local Splines"), fails at the boundary of the
/// parametrisation. `(i, s) ↦ (a, c) = (i(1−s), is)` misses `a + c = 0, a ≠ 0` (i = 0 forces
/// a = c = 0), and `(t, d) ↦ (d, f) = (t(d−1), td)` misses `f = d ≠ 0`, the second difference
/// `K_i − 2K_{i+1} + K_{i+2}` (t = f − d = 0 forces d = f = 0). Two C0, G1 (even C1), translation
/// invariant splines that no M-spline parameters reproduce:
/// `S_i(0) = K_i + K_{i+1} − K_{i+2}` with the Catmull-Rom derivatives, and the interpolating spline
/// with `S_i'(0) = K_i − 2K_{i+1} + K_{i+2}`. They are limits of M-splines (`s → ∞` with `is` fixed,
/// `d → ∞` with `td` fixed), so the family's closure, not the family, is exhaustive. Conversely, members
/// with `g ∉ (0, 1)` or `t = 0` are C0 but not G1.
#[test]
fn erratum_m_splines_do_not_include_every_g1_spline() {
    let cr_v0 = [-0.5, 0.0, 0.5, 0.0];
    let cr_v1 = [0.0, -0.5, 0.0, 0.5];
    let odd_value = hermite([1.0, 1.0, -1.0, 0.0], [0.0, 1.0, 1.0, -1.0], cr_v0, cr_v1);
    let second_difference = hermite(k(1), k(2), [1.0, -2.0, 1.0, 0.0], [0.0, 1.0, -2.0, 1.0]);
    for m in [odd_value, second_difference] {
        let b = basis(m);
        let a = analyze(&b);
        assert!(a.translation_invariant && a.c0 && a.c1 && a.g1, "{a:?}");
        assert!(m_spline(&b).is_err() && a.m_spline.is_none());
        // No parameters exist: every M-spline has S(0)₀ + S(0)₂ = i = 1 − S(0)₁ and, from
        // S'(0) = (1−g)t[d−1, 1−2d, d], S'(0)₂ − S'(0)₀ = (1−g)t, which vanishes only with S'(0).
        let (p0, v0) = (value(&m, 0.0), slope(&m, 0.0));
        let i = 1.0 - p0[1];
        let ti_zero_but_value_moves = i.abs() < 1e-12 && (p0[0].abs() > 0.0);
        let speed_zero_but_moving =
            (v0[2] - v0[0]).abs() < 1e-12 && v0.iter().any(|x| x.abs() > 0.0);
        assert!(ti_zero_but_value_moves || speed_zero_but_moving);
    }
    // Conversely the family is not all G1, though the section is titled "A Five-Parameter Family of
    // G1 Local Splines": the ratio (1 − g)/g is positive only for 0 < g < 1, and t = 0 has no tangent.
    for p in [
        params(0.2, 0.5, 1.5, 2.0, 0.5),
        params(0.2, 0.5, -0.5, 2.0, 0.5),
        params(0.2, 0.5, 0.0, 2.0, 0.5),
        params(0.2, 0.5, 1.0, 2.0, 0.5),
        params(0.2, 0.5, 0.5, 0.0, 0.5),
    ] {
        let a = analyze(&Basis::mspline(p).unwrap());
        assert!(a.c0 && !a.g1, "{p:?}: {a:?}");
    }
    // Both are limits of M-splines.
    let near_odd = Basis::mspline(params(1e-6, -1e6, 0.5, 2.0, 0.5)).unwrap();
    assert!(max_diff(&mat(&near_odd), &odd_value) < 1e-5);
    let near_second = Basis::mspline(params(0.0, 0.5, 0.5, 2e-6, 1e6)).unwrap();
    assert!(max_diff(&mat(&near_second), &second_difference) < 1e-5);
}

/// "Our tense B-spline family has s = .5, i = g2/3, g = .5, d = .5, and t = 2g2" (section "A
/// Five-Parameter Family of G1 Local Splines").
#[test]
fn tense_bspline_m_parameters() {
    for n in 0..=20 {
        let g2 = n as f64 / 20.0;
        assert_same(
            &mat(&Basis::mspline(params(g2 / 3.0, 0.5, 0.5, 2.0 * g2, 0.5)).unwrap()),
            &mat(&Basis::tense_bspline(g2).unwrap()),
            "tense B-spline",
        );
    }
}

/// "The Cardinal splines are the subfamily with i = 0, g = .5, d = .5, and t = 4c. (The value of s is
/// irrelevant when i = 0.)" (section "A Five-Parameter Family of G1 Local Splines").
#[test]
fn cardinal_m_parameters() {
    let mut rng = Rng::new(34);
    for _ in 0..CASES {
        let (c, s) = (rng.range(-1.0, 2.0), rng.range(-3.0, 3.0));
        assert_same(
            &mat(&Basis::mspline(params(0.0, s, 0.5, 4.0 * c, 0.5)).unwrap()),
            &mat(&Basis::cardinal(c).unwrap()),
            "Cardinal",
        );
    }
}

/// "The t-splines are the class with i = 0, g = 1 − t1, g = .5, and t = 2t2" (section "A
/// Five-Parameter Family of G1 Local Splines"): the second "g" must be "d". With d = .5 the parameters
/// rebuild every t-spline; reading "g = .5" instead (whatever d) gives a different matrix unless
/// t1 = .5, and d = .5 is the only direction that works.
#[test]
fn erratum_tspline_m_parameters_d_not_g() {
    let mut rng = Rng::new(35);
    for _ in 0..CASES {
        let (t1, t2) = (rng.range(0.05, 0.95), rng.range(0.05, 1.0));
        let ts = mat(&Basis::tspline(t1, t2).unwrap());
        assert_same(
            &mat(&Basis::mspline(params(0.0, 0.5, 1.0 - t1, 2.0 * t2, 0.5)).unwrap()),
            &ts,
            "i = 0, g = 1 − t1, d = .5, t = 2t2",
        );
        for n in 0..=40 {
            let d = -1.0 + n as f64 / 10.0;
            if (t1 - 0.5).abs() > 0.01 {
                let g_half = mat(&Basis::mspline(params(0.0, 0.5, 0.5, 2.0 * t2, d)).unwrap());
                assert!(!same(&g_half, &ts), "g = .5, d = {d}");
            }
            if (d - 0.5).abs() > 1e-9 {
                let other_d =
                    mat(&Basis::mspline(params(0.0, 0.5, 1.0 - t1, 2.0 * t2, d)).unwrap());
                assert!(!same(&other_d, &ts), "g = 1 − t1, d = {d}");
            }
        }
        let p = m_spline(&Basis::tspline(t1, t2).unwrap()).unwrap();
        assert!(
            (p.d - 0.5).abs() < 1e-9 && (p.g - (1.0 - t1)).abs() < 1e-9,
            "{p:?}"
        );
    }
}

/// "The d-splines have i = 0, g = .5, d = d1, and t = 2d2" (section "A Five-Parameter Family of G1
/// Local Splines").
#[test]
fn dspline_m_parameters() {
    let mut rng = Rng::new(36);
    for _ in 0..CASES {
        let (d1, d2) = (rng.range(-0.5, 1.5), rng.range(-0.5, 1.5));
        assert_same(
            &mat(&Basis::mspline(params(0.0, 0.5, 0.5, 2.0 * d2, d1)).unwrap()),
            &mat(&Basis::dspline(d1, d2).unwrap()),
            "d-spline",
        );
    }
}

/// "All the spline families we have discussed above are subfamilies of the M-splines" (section "A
/// Five-Parameter Family of G1 Local Splines"), for the Beta-splines: `g = 1/(1 + b1)` (so that the G1
/// ratio `(1 − g)/g` is `b1`), and, from `S_i(0)` and the derivatives of the Beta matrix,
/// `i = 2(b1³ + 1)/δ`, `s = 1/(b1³ + 1)`, `t = 6(b1 + 1)(b1² + 1)/δ`, `d = 1/(b1² + 1)`.
#[test]
fn beta_spline_m_parameters() {
    let mut rng = Rng::new(37);
    for _ in 0..CASES {
        let (b1, b2) = (rng.range(0.05, 5.0), rng.range(0.0, 30.0));
        let beta = Basis::beta(b1, b2).unwrap();
        let dl = delta(b1, b2);
        let want = params(
            2.0 * (b1.powi(3) + 1.0) / dl,
            1.0 / (b1.powi(3) + 1.0),
            1.0 / (1.0 + b1),
            6.0 * (b1 + 1.0) * (b1 * b1 + 1.0) / dl,
            1.0 / (b1 * b1 + 1.0),
        );
        let p = m_spline(&beta).unwrap();
        for (got, want) in [
            (p.i, want.i),
            (p.s, want.s),
            (p.g, want.g),
            (p.t, want.t),
            (p.d, want.d),
        ] {
            assert!((got - want).abs() < 1e-9, "{p:?} vs {want:?}");
        }
        assert_same(
            &mat(&Basis::mspline(want).unwrap()),
            &mat(&beta),
            "rebuilt Beta",
        );
    }
}

/// "All the spline families we have discussed above are subfamilies of the M-splines" and the
/// conclusion's "a five-parameter G1 family which subsumes the b-, c-, t-, and d-splines" (sections "A
/// Five-Parameter Family of G1 Local Splines", "Conclusions"): every named matrix of the memo has
/// M-spline parameters that rebuild it.
#[test]
fn every_family_of_the_memo_is_an_mspline() {
    let members = [
        Basis::bspline(),
        Basis::beta(0.4, 7.0).unwrap(),
        Basis::beta_gamma(-0.3, 0.6).unwrap(),
        Basis::tense_bspline(0.35).unwrap(),
        Basis::cardinal(0.8).unwrap(),
        Basis::catmull_rom(),
        Basis::ease(),
        Basis::cardinal_one(),
        Basis::skew_left(),
        Basis::skew_right(),
        Basis::left(),
        Basis::right(),
        Basis::tspline(0.2, 0.7).unwrap(),
        Basis::dspline(0.9, 0.4).unwrap(),
    ];
    for b in members {
        let p = m_spline(&b).unwrap_or_else(|e| panic!("{b}: {e}"));
        assert_same(&mat(&Basis::mspline(p).unwrap()), &mat(&b), &b.to_string());
    }
}

// ---------------------------------------------------------------------------------------------
// Examples (Figure 1)
// ---------------------------------------------------------------------------------------------

/// "As g2 or c approaches zero, the curves more closely approach the polygon connecting the knots"
/// (section "Examples"): both families are `lerp(Ease, X, p)`, so every point is `p` of the way from
/// the polygon (the Ease curve) to the `p = 1` member.
#[test]
fn tension_to_zero_approaches_the_polygon() {
    let mut rng = Rng::new(38);
    let w = rng.knots(4);
    let families: [fn(f64) -> Result<Basis, matspline::BasisError>; 2] =
        [Basis::tense_bspline, Basis::cardinal];
    for family in families {
        for p in [0.0, 0.25, 0.5, 0.75, 1.0] {
            for j in 0..=8 {
                let t = j as f64 / 8.0;
                let ease = eval(&Basis::ease(), win(&w), t);
                let off = eval(&family(p).unwrap(), win(&w), t) - ease;
                let full = eval(&family(1.0).unwrap(), win(&w), t) - ease;
                assert_near(off, p * full, 10.0, "p of the way");
            }
        }
    }
}

/// "As t1 or g1 varies from zero to one, the curves slew from left to right" (section "Examples"): the
/// figure varies g2 (tensed B-splines), c (Cardinal), t1 (t-splines, t2 = .5) and d1 (d-splines,
/// d2 = .5); "g1" is a typo for "d1". `d1: 0 → 1` takes the d-splines from `lerp(Ease, Left, .5)` to
/// `lerp(Ease, Right, .5)`, as `t1: 0 → 1` takes the t-splines from SkewLeft to SkewRight, while the
/// beta-gamma `g1 ∈ [0, 1]` gives `b1 = −g1/(g1 + 1) ∈ [−1/2, 0]`: no G1 spline at all.
#[test]
fn erratum_slew_parameters_are_t1_and_d1() {
    for (bias, end) in [(0.0, Basis::left()), (1.0, Basis::right())] {
        assert_same(
            &mat(&Basis::dspline(bias, 0.5).unwrap()),
            &mat(&lerp(&Basis::ease(), &end, 0.5).unwrap()),
            "d-spline ends",
        );
    }
    for (bias, end) in [(0.0, Basis::skew_left()), (1.0, Basis::skew_right())] {
        assert_same(
            &mat(&Basis::tspline(bias, 0.5).unwrap()),
            &mat(&lerp(&Basis::ease(), &end, 0.5).unwrap()),
            "t-spline ends",
        );
    }
    // The direction of S_i'(0) turns from K_{i+1} − K_i (left) to K_{i+2} − K_{i+1} (right) with d1.
    let m0 = mat(&Basis::dspline(0.0, 0.5).unwrap());
    let m1 = mat(&Basis::dspline(1.0, 0.5).unwrap());
    assert_weights(slope(&m0, 0.0), wscale(wsub(k(1), k(0)), 0.5), "d1 = 0");
    assert_weights(slope(&m1, 0.0), wscale(wsub(k(2), k(1)), 0.5), "d1 = 1");
    for g1 in [0.0, 0.25, 0.5, 0.75, 1.0] {
        let b1 = -g1 / (g1 + 1.0);
        assert!((-0.5..=0.0).contains(&b1));
        let a = analyze(&Basis::beta_gamma(g1, 0.5).unwrap());
        assert!(!a.g1, "g1 = {g1} gives b1 = {b1}: {a:?}");
    }
}
