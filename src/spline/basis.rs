//! Cubic matrix-spline bases: Duff's 4×4 matrices and every family of his memo, built from their definitions.
//!
//! A [`Basis`] is a 4×4 matrix `M` and a step. Segment `i` of a curve with knots `K` is
//!
//! ```text
//! S_i(t) = [t³ t² t 1] · M · [K_{i·step}, K_{i·step+1}, K_{i·step+2}, K_{i·step+3}]ᵀ,   0 ≤ t ≤ 1
//! ```
//!
//! so row `j` of `M` holds the coefficients of `t^(3−j)` and column `k` the weight of the window's
//! `k`-th knot (Duff 1983, "The Matrix Spline Notation"; the row order is the memo's, the reverse of
//! Bevy's `[1 t t² t³]`).
//!
//! Most families here are defined in the memo by four linear conditions on a segment: its values and
//! derivatives at `t = 0` and `t = 1` as combinations of the knots. [`Basis::hermite`] solves those
//! conditions once, in closed form, and each family's constructor states its conditions (or the
//! `lerp` of simpler members that defines it). The printed matrices of the memo are used only as
//! tests; where they disagree with their own definitions, `docs/ERRATA.md` says so.

use std::fmt;

/// Weights of the four knots of a segment's window in one linear functional of the segment, such as
/// its value or derivative at an end: `[w0, w1, w2, w3]` stands for `w0·K_i + w1·K_{i+1} + w2·K_{i+2} + w3·K_{i+3}`.
pub type Weights = [f64; 4];

/// A 4×4 matrix whose rows multiply `[t³ t² t 1]` and whose columns weigh the window's four knots.
pub type Matrix4 = [[f64; 4]; 4];

/// Why a constructor cannot make a basis: a parameter that is not a finite number, a pole of the
/// family, or a matrix that overflows `f64`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BasisError {
    /// A parameter, weight or matrix entry is NaN or infinite.
    #[error("{what} is not a finite number")]
    NotFinite {
        /// Which parameter or entry.
        what: &'static str,
    },
    /// The parameters are finite but the matrix they make is not: an entry overflows `f64`.
    #[error(
        "{family}'s matrix overflows for these parameters (an entry is not a finite f64); use smaller values"
    )]
    Overflow {
        /// The family, such as `cardinal`.
        family: &'static str,
    },
    /// The Beta-spline normaliser `b2 + 2b1³ + 4b1² + 4b1 + 2` vanishes.
    #[error(
        "the Beta-spline is undefined for b1 = {b1}, b2 = {b2}: its normaliser b2 + 2b1³ + 4b1² + 4b1 + 2 is 0"
    )]
    BetaNormaliser {
        /// The bias.
        b1: f64,
        /// The tension.
        b2: f64,
    },
    /// The substitution `b1 = −g1/(g1 + 1)` has a zero denominator (or rounds onto the pole
    /// `b1 = −1`, as it does for `|g1|` near 1e17 and beyond).
    #[error(
        "beta-gamma is undefined for g1 = {g1}: the substitution b1 = -g1/(g1+1) divides by zero or rounds to the pole b1 = -1"
    )]
    GammaPole {
        /// The parameter.
        g1: f64,
    },
    /// The step of an arbitrary matrix is outside `1..=4`.
    #[error(
        "step must be 1, 2, 3 or 4 (consecutive windows of 4 knots must overlap or touch), got {0}"
    )]
    Step(f64),
    /// [`lerp`] of two bases whose steps differ: their windows would not line up.
    #[error("lerp of bases with different steps ({0} and {1}): their windows would not line up")]
    StepMismatch(usize, usize),
}

/// The five parameters of Duff's M-splines, equation (7) of the memo.
///
/// `i` is how far the curve stays from interpolating, `s` how its ends slew along the knot polygon's
/// diagonals, `g` its "geometricity" (`g = 0.5` is C1, other values give the G1 ratio
/// `b1 = (1 − g)/g`), `t` its speed at the knots (tension), `d` the direction it heads through them.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct MSplineParams {
    /// Interpolation: `S_i(0) = lerp(K_{i+1}, lerp(K_i, K_{i+2}, s), i)`.
    pub i: f64,
    /// Slew of the end points.
    pub s: f64,
    /// Geometricity: the share `g` of the speed `t` taken at `t = 1`, `1 − g` at `t = 0`.
    pub g: f64,
    /// Tension: the speed at the joints.
    pub t: f64,
    /// Direction at the joints, from "left" (`d = 0`) to "right" (`d = 1`).
    pub d: f64,
}

impl Default for MSplineParams {
    /// The Catmull-Rom spline: `i = 0, s = 0.5, g = 0.5, t = 2, d = 0.5`.
    fn default() -> Self {
        MSplineParams {
            i: 0.0,
            s: 0.5,
            g: 0.5,
            t: 2.0,
            d: 0.5,
        }
    }
}

/// A cubic matrix-spline basis: the 4×4 matrix `M` and the step between consecutive windows.
///
/// Built by a family's constructor from its definition, from a matrix, or parsed from a spec
/// string ([`crate::spline::spec`]); its weight rows at `t` are `[t³ t² t 1] · M`.
///
/// ```
/// use matspline::Basis;
///
/// // The uniform B-spline: (1/6)·[[-1 3 -3 1] [3 -6 3 0] [-3 0 3 0] [1 4 1 0]], step 1.
/// let b = Basis::bspline();
/// assert_eq!(b.step(), 1);
/// assert_eq!(b.weights(0.0), [1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0]);
/// // Weights sum to 1 at every t: the curve does not move when the knots do not.
/// assert!((b.weights(0.3).iter().sum::<f64>() - 1.0).abs() < 1e-15);
///
/// // The same basis from its spec string, and one that is not a basis.
/// let parsed: Basis = "beta(b1=1, b2=0)".parse()?;
/// assert!(parsed.matrix().iter().flatten().zip(b.matrix().iter().flatten()).all(|(x, y)| (x - y).abs() < 1e-12));
/// assert!("beta(b1=0, b2=-2)".parse::<Basis>().is_err()); // δ = 0
/// # Ok::<(), matspline::SpecError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Basis {
    m: Matrix4,
    step: usize,
}

/// The Hermite matrix: columns weigh `S(0), S(1), S'(0), S'(1)`, rows give the coefficients of `t³ t² t 1`.
const HERMITE: Matrix4 = [
    [2.0, -2.0, 1.0, 1.0],
    [-3.0, 3.0, -2.0, -1.0],
    [0.0, 0.0, 1.0, 0.0],
    [1.0, 0.0, 0.0, 0.0],
];

const fn unit(k: usize) -> Weights {
    let mut w = [0.0; 4];
    w[k] = 1.0;
    w
}

fn sub(a: Weights, b: Weights) -> Weights {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
}

fn scale(a: Weights, s: f64) -> Weights {
    a.map(|x| x * s)
}

/// `lerp(M, N, a) = (1 − a)·M + a·N`, the memo's linear interpolant of two matrices (and so of the
/// curves, and of their derivatives: footnote 2).
///
/// An error where the two bases have different steps (their windows would not line up), `a` is
/// not finite, or the result overflows.
pub fn lerp(m: &Basis, n: &Basis, a: f64) -> Result<Basis, BasisError> {
    if m.step != n.step {
        return Err(BasisError::StepMismatch(m.step, n.step));
    }
    finite(a, "the lerp parameter")?;
    lerp_unchecked(m, n, a).checked("lerp")
}

/// [`lerp`] of two bases known to share their step.
fn lerp_unchecked(m: &Basis, n: &Basis, a: f64) -> Basis {
    let mut out = [[0.0; 4]; 4];
    for (j, row) in out.iter_mut().enumerate() {
        for (k, x) in row.iter_mut().enumerate() {
            *x = (1.0 - a) * m.m[j][k] + a * n.m[j][k] + 0.0;
        }
    }
    Basis {
        m: out,
        step: m.step,
    }
}

impl Basis {
    /// The basis whose segments satisfy `S(0) = p0·K`, `S(1) = p1·K`, `S'(0) = v0·K`, `S'(1) = v1·K`.
    ///
    /// A cubic is fixed by its end values and end derivatives; writing `S(t) = h(t)·[S(0) S(1) S'(0) S'(1)]`
    /// with the Hermite polynomials `h` gives `M = H·G`, where `G`'s rows are the four weight rows.
    /// This is how the memo's defining conditions ("solving these equations for the spline
    /// coefficients") become a matrix. The step is 1. An error where a weight is not finite or
    /// the matrix overflows.
    pub fn hermite(
        p0: Weights,
        p1: Weights,
        v0: Weights,
        v1: Weights,
    ) -> Result<Basis, BasisError> {
        if [p0, p1, v0, v1].iter().flatten().any(|x| !x.is_finite()) {
            return Err(BasisError::NotFinite { what: "a weight" });
        }
        Self::hermite_unchecked(p0, p1, v0, v1).checked("hermite")
    }

    /// [`Basis::hermite`] of weights known to be finite.
    fn hermite_unchecked(p0: Weights, p1: Weights, v0: Weights, v1: Weights) -> Basis {
        let g = [p0, p1, v0, v1];
        let mut m = [[0.0; 4]; 4];
        for (j, row) in m.iter_mut().enumerate() {
            for (k, x) in row.iter_mut().enumerate() {
                // `+ 0.0` keeps a sum of signed zeros from printing as -0.
                *x = (0..4).map(|l| HERMITE[j][l] * g[l][k]).sum::<f64>() + 0.0;
            }
        }
        Basis { m, step: 1 }
    }

    /// Any matrix, with any step from 1 to 4.
    pub fn from_matrix(m: Matrix4, step: usize) -> Result<Basis, BasisError> {
        if !(1..=4).contains(&step) {
            return Err(BasisError::Step(step as f64));
        }
        if m.iter().flatten().any(|x| !x.is_finite()) {
            return Err(BasisError::NotFinite {
                what: "a matrix entry",
            });
        }
        Ok(Basis { m, step })
    }

    /// The matrix `M`: row `j` multiplies `t^(3−j)`, column `k` weighs knot `i·step + k`.
    pub fn matrix(&self) -> Matrix4 {
        self.m
    }

    /// How many knots the window moves from one segment to the next: 1 for every family of the
    /// memo, 3 for cubic Bézier.
    pub fn step(&self) -> usize {
        self.step
    }

    /// The uniform cubic B-spline (Riesenfeld 1973): the Beta-spline with `b1 = 1, b2 = 0`, that is the C2
    /// translation-invariant cubic with a window of four knots.
    pub fn bspline() -> Basis {
        Self::beta_unchecked(1.0, 0.0)
    }

    /// Barsky's Beta-spline with bias `b1` and tension `b2` (memo, "Families of Splines").
    ///
    /// It is defined by C0, `G1: b1·S_i'(1) = S_{i+1}'(0)`, `G2: b1²·S_i''(1) + b2·S_i'(1) = S_{i+1}''(0)`
    /// and translation invariance. C0 and G1 leave `S_i(0) = a·K_i + b·K_{i+1} + c·K_{i+2}` with
    /// `S_i(1)` the same weights one knot later, and `S_i'(1) = e·K_{i+1} + f·K_{i+2} + h·K_{i+3}`
    /// with `S_i'(0) = b1·(e·K_i + f·K_{i+1} + h·K_{i+2})`; translation invariance asks
    /// `a + b + c = 1`, `e + f + h = 0`. The G2 equation has five knot components, of which the first
    /// and last give `e = −3a/b1`, `h = 3c`, and the other three (one of them redundant) solve to
    ///
    /// ```text
    /// δ = b2 + 2b1³ + 4b1² + 4b1 + 2
    /// S_i(0)  = (2b1³·K_i + (4b1² + 4b1 + b2)·K_{i+1} + 2·K_{i+2}) / δ
    /// S_i'(1) = 6(−b1²·K_{i+1} + (b1² − 1)·K_{i+2} + K_{i+3}) / δ
    /// ```
    ///
    /// which [`Basis::hermite`] turns into the matrix. Fails where `δ = 0`.
    pub fn beta(b1: f64, b2: f64) -> Result<Basis, BasisError> {
        finite(b1, "b1")?;
        finite(b2, "b2")?;
        let delta = beta_normaliser(b1, b2);
        let small = delta.abs() <= 1e-12 * (1.0 + b2.abs() + 2.0 * b1.abs().powi(3));
        if small || delta.is_nan() {
            return Err(BasisError::BetaNormaliser { b1, b2 });
        }
        Self::beta_unchecked(b1, b2).checked("beta")
    }

    fn beta_unchecked(b1: f64, b2: f64) -> Basis {
        let delta = beta_normaliser(b1, b2);
        let (a, b, c) = (
            2.0 * b1.powi(3) / delta,
            (4.0 * b1 * b1 + 4.0 * b1 + b2) / delta,
            2.0 / delta,
        );
        // e, f, h of the derivation: S'(1) weights over K_{i+1..i+3}.
        let (e, f, h) = (
            -6.0 * b1 * b1 / delta,
            6.0 * (b1 * b1 - 1.0) / delta,
            6.0 / delta,
        );
        Self::hermite_unchecked(
            [a, b, c, 0.0],
            [0.0, a, b, c],
            [b1 * e, b1 * f, b1 * h, 0.0],
            [0.0, e, f, h],
        )
    }

    /// The Beta-spline through the memo's substitution `b1 = −g1/(g1 + 1)`,
    /// `b2 = 2(b1³ + 2b1² + 2b1 + 1)(1 − g2)/g2`.
    ///
    /// Substituting shows the normaliser becomes `2(b1³ + 2b1² + 2b1 + 1)/g2` and the matrix
    /// `lerp(Ease, Beta(b1, 0), g2)`, which is how it is built here: that form is also defined at
    /// `g2 = 0`, where it is the Ease spline, as for [`Basis::tense_bspline`]. Since
    /// `b1³ + 2b1² + 2b1 + 1 = (b1 + 1)(b1² + b1 + 1)` and `b1 = −1` is unreachable, the only pole is `g1 = −1`.
    pub fn beta_gamma(g1: f64, g2: f64) -> Result<Basis, BasisError> {
        finite(g1, "g1")?;
        finite(g2, "g2")?;
        let b1 = -g1 / (g1 + 1.0);
        // Near the pole b1 = −1 the normaliser 2(b1 + 1)(b1² + b1 + 1) of Beta(b1, 0) vanishes: for
        // |g1| ≥ 1e17 or so, −g1/(g1 + 1) rounds to exactly −1.
        let pole = beta_normaliser(b1, 0.0).abs() <= 1e-12 * (1.0 + 2.0 * b1.abs().powi(3));
        if !b1.is_finite() || pole {
            return Err(BasisError::GammaPole { g1 });
        }
        lerp_unchecked(&Self::ease(), &Self::beta_unchecked(b1, 0.0), g2).checked("beta-gamma")
    }

    /// Duff's tensed B-spline, equation (2): `lerp(Ease, B-spline, g2)`. `g2 = 1` is the B-spline,
    /// `g2 = 0` the Ease spline; for `g2 > 0` it is the Beta-spline with `b1 = 1, b2 = 12(1 − g2)/g2`.
    pub fn tense_bspline(g2: f64) -> Result<Basis, BasisError> {
        finite(g2, "g2")?;
        lerp_unchecked(&Self::ease(), &Self::bspline(), g2).checked("tense-bspline")
    }

    /// Clark's Cardinal spline with tension `c`: interpolating, with
    /// `S_i'(0) = c(K_{i+2} − K_i)` and `S_i'(1) = c(K_{i+3} − K_{i+1})`.
    pub fn cardinal(c: f64) -> Result<Basis, BasisError> {
        finite(c, "c")?;
        Self::cardinal_unchecked(c).checked("cardinal")
    }

    fn cardinal_unchecked(c: f64) -> Basis {
        Self::hermite_unchecked(
            unit(1),
            unit(2),
            scale(sub(unit(2), unit(0)), c),
            scale(sub(unit(3), unit(1)), c),
        )
    }

    /// The Catmull-Rom spline: the Cardinal spline with `c = 0.5`.
    pub fn catmull_rom() -> Basis {
        Self::cardinal_unchecked(0.5)
    }

    /// The Ease spline: interpolating with zero derivative at every knot (`c = 0`), so the curve is
    /// the knot polygon traversed with easing in and out (footnote 3).
    pub fn ease() -> Basis {
        Self::cardinal_unchecked(0.0)
    }

    /// The memo's `M_{c=1}`: the Cardinal spline with `c = 1`, `S'(0) = K_{i+2} − K_i`.
    pub fn cardinal_one() -> Basis {
        Self::cardinal_unchecked(1.0)
    }

    /// `M_SkewLeft`: interpolating, zero derivative at `t = 0`, the `c = 1` derivative at `t = 1`.
    pub fn skew_left() -> Basis {
        Self::hermite_unchecked(unit(1), unit(2), [0.0; 4], sub(unit(3), unit(1)))
    }

    /// `M_SkewRight`: interpolating, the `c = 1` derivative at `t = 0`, zero derivative at `t = 1`.
    pub fn skew_right() -> Basis {
        Self::hermite_unchecked(unit(1), unit(2), sub(unit(2), unit(0)), [0.0; 4])
    }

    /// `M_Left`: equation (5) with bias 0, `S_i'(0) = K_{i+1} − K_i`, `S_i'(1) = K_{i+2} − K_{i+1}`.
    pub fn left() -> Basis {
        Self::hermite_unchecked(
            unit(1),
            unit(2),
            sub(unit(1), unit(0)),
            sub(unit(2), unit(1)),
        )
    }

    /// `M_Right`: equation (5) with bias 1, `S_i'(0) = K_{i+2} − K_{i+1}`, `S_i'(1) = K_{i+3} − K_{i+2}`.
    pub fn right() -> Basis {
        Self::hermite_unchecked(
            unit(1),
            unit(2),
            sub(unit(2), unit(1)),
            sub(unit(3), unit(2)),
        )
    }

    /// Duff's t-splines, equation (4): `lerp(Ease, lerp(SkewLeft, SkewRight, t1), t2)`, G1 interpolating
    /// splines with bias `t1` (G1 ratio `t1/(1 − t1)`) and tension `t2`. `t1 = 0.5, t2 = 1` is Catmull-Rom.
    pub fn tspline(t1: f64, t2: f64) -> Result<Basis, BasisError> {
        finite(t1, "t1")?;
        finite(t2, "t2")?;
        let biased = lerp_unchecked(&Self::skew_left(), &Self::skew_right(), t1);
        lerp_unchecked(&Self::ease(), &biased, t2).checked("tspline")
    }

    /// Duff's d-splines, equation (6): `lerp(Ease, lerp(Left, Right, d1), d2)`, C1 interpolating
    /// splines with bias `d1` and tension `d2`. `d1 = 0.5, d2 = 1` is Catmull-Rom.
    pub fn dspline(d1: f64, d2: f64) -> Result<Basis, BasisError> {
        finite(d1, "d1")?;
        finite(d2, "d2")?;
        let biased = lerp_unchecked(&Self::left(), &Self::right(), d1);
        lerp_unchecked(&Self::ease(), &biased, d2).checked("dspline")
    }

    /// Duff's M-splines, equation (7): every C0, G1, translation-invariant cubic matrix spline.
    ///
    /// ```text
    /// S_i(0)  = lerp(K_{i+1}, lerp(K_i, K_{i+2}, s), i)
    /// S_i(1)  = lerp(K_{i+2}, lerp(K_{i+1}, K_{i+3}, s), i)
    /// S_i'(0) = (1 − g)·lerp(0, lerp(K_{i+1} − K_i, K_{i+2} − K_{i+1}, d), t)
    /// S_i'(1) = g·lerp(0, lerp(K_{i+2} − K_{i+1}, K_{i+3} − K_{i+2}, d), t)
    /// ```
    pub fn mspline(p: MSplineParams) -> Result<Basis, BasisError> {
        let MSplineParams { i, s, g, t, d } = p;
        for (x, what) in [(i, "i"), (s, "s"), (g, "g"), (t, "t"), (d, "d")] {
            finite(x, what)?;
        }
        let value = [i * (1.0 - s), 1.0 - i, i * s, 0.0];
        let slope = [d - 1.0, 1.0 - 2.0 * d, d, 0.0]; // lerp(K1 − K0, K2 − K1, d)
        Self::hermite_unchecked(
            value,
            shift(value),
            scale(slope, (1.0 - g) * t),
            scale(shift(slope), g * t),
        )
        .checked("mspline")
    }

    /// Kochanek and Bartels' spline (SIGGRAPH 1984) with the same tension `t`, continuity `c`
    /// and bias `b` at every key: interpolating, leaving key `K₁` with
    /// `(1−t)/2·((1+c)(1+b)(K₁ − K₀) + (1−c)(1−b)(K₂ − K₁))` and arriving at `K₂` with
    /// `(1−t)/2·((1−c)(1+b)(K₂ − K₁) + (1+c)(1−b)(K₃ − K₂))`. All zero is Catmull-Rom; `c ≠ 0`
    /// makes a corner at every key (not an M-spline). Keys with their own values are
    /// [`crate::spline::per_knot::KnotConditions::kochanek_bartels`].
    pub fn kochanek_bartels(tension: f64, continuity: f64, bias: f64) -> Result<Basis, BasisError> {
        for (x, what) in [
            (tension, "tension"),
            (continuity, "continuity"),
            (bias, "bias"),
        ] {
            finite(x, what)?;
        }
        let (t, c, b) = (tension, continuity, bias);
        let h = (1.0 - t) / 2.0;
        let (lk0, lk1) = (h * (1.0 + c) * (1.0 + b), h * (1.0 - c) * (1.0 - b));
        let (ak0, ak1) = (h * (1.0 - c) * (1.0 + b), h * (1.0 + c) * (1.0 - b));
        Self::hermite_unchecked(
            unit(1),
            unit(2),
            [-lk0, lk0 - lk1, lk1, 0.0],
            [0.0, -ak0, ak0 - ak1, ak1],
        )
        .checked("kochanek-bartels")
    }

    /// Cubic Bézier with step 3: `S(0) = K_0`, `S(1) = K_3`, `S'(0) = 3(K_1 − K_0)`, `S'(1) = 3(K_3 − K_2)`.
    pub fn bezier() -> Basis {
        let mut b = Self::hermite_unchecked(
            unit(0),
            unit(3),
            scale(sub(unit(1), unit(0)), 3.0),
            scale(sub(unit(3), unit(2)), 3.0),
        );
        b.step = 3;
        b
    }

    /// `[t³ t² t 1] · M`: the weights of the window's knots in `S(t)`.
    pub fn weights(&self, t: f64) -> Weights {
        self.combine([t * t * t, t * t, t, 1.0])
    }

    /// `[3t² 2t 1 0] · M`: the weights of the knots in `S'(t)`.
    pub fn d1_weights(&self, t: f64) -> Weights {
        self.combine([3.0 * t * t, 2.0 * t, 1.0, 0.0])
    }

    /// `[6t 2 0 0] · M`: the weights of the knots in `S''(t)`.
    pub fn d2_weights(&self, t: f64) -> Weights {
        self.combine([6.0 * t, 2.0, 0.0, 0.0])
    }

    /// `row · M` for a row vector over the powers `t³ t² t 1`.
    fn combine(&self, row: [f64; 4]) -> Weights {
        let mut w = [0.0; 4];
        for (j, r) in row.iter().enumerate() {
            for (k, x) in w.iter_mut().enumerate() {
                *x += r * self.m[j][k];
            }
        }
        w
    }

    /// `self` where every entry is finite, else [`BasisError::Overflow`] naming `family`.
    fn checked(self, family: &'static str) -> Result<Basis, BasisError> {
        if self.m.iter().flatten().all(|x| x.is_finite()) {
            Ok(self)
        } else {
            Err(BasisError::Overflow { family })
        }
    }

    /// The largest absolute entry of `M`: the scale that the exact checks' tolerances are relative to.
    pub fn magnitude(&self) -> f64 {
        self.m.iter().flatten().fold(0.0, |a, x| a.max(x.abs()))
    }
}

/// The weights one knot later: `[w0 w1 w2 0] → [0 w0 w1 w2]`.
fn shift(w: Weights) -> Weights {
    [0.0, w[0], w[1], w[2]]
}

fn beta_normaliser(b1: f64, b2: f64) -> f64 {
    b2 + 2.0 * b1.powi(3) + 4.0 * b1 * b1 + 4.0 * b1 + 2.0
}

fn finite(x: f64, what: &'static str) -> Result<(), BasisError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(BasisError::NotFinite { what })
    }
}

impl fmt::Display for Basis {
    /// The matrix as `matrix(m00, …, m33, step=N)`, a spec string that parses back to the same basis.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "matrix(")?;
        for (n, x) in self.m.iter().flatten().enumerate() {
            if n > 0 {
                write!(f, ", ")?;
            }
            write!(f, "{x:?}")?;
        }
        write!(f, ", step={})", self.step)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Basis, b: &Matrix4, tol: f64) -> bool {
        a.m.iter()
            .flatten()
            .zip(b.iter().flatten())
            .all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn bspline_is_the_printed_matrix() {
        let b = [
            [-1.0, 3.0, -3.0, 1.0],
            [3.0, -6.0, 3.0, 0.0],
            [-3.0, 0.0, 3.0, 0.0],
            [1.0, 4.0, 1.0, 0.0],
        ]
        .map(|r| r.map(|x| x / 6.0));
        assert!(close(&Basis::bspline(), &b, 1e-15));
    }

    #[test]
    fn weights_are_the_rows_at_zero_and_sum_of_rows_at_one() {
        let m = Basis::catmull_rom();
        assert_eq!(m.weights(0.0), m.matrix()[3]);
        assert_eq!(m.d1_weights(0.0), m.matrix()[2]);
        let at1 = m.weights(1.0);
        assert!((at1[2] - 1.0).abs() < 1e-15 && at1[0].abs() < 1e-15);
    }

    #[test]
    fn beta_pole_is_an_error() {
        // δ = b2 + 12 at b1 = 1.
        assert!(matches!(
            Basis::beta(1.0, -12.0),
            Err(BasisError::BetaNormaliser { .. })
        ));
        assert!(matches!(
            Basis::beta_gamma(-1.0, 1.0),
            Err(BasisError::GammaPole { .. })
        ));
        assert!(Basis::beta(f64::NAN, 0.0).is_err());
    }

    /// Parameters that are finite but make a matrix that is not: errors, never inf or NaN entries.
    #[test]
    fn overflowing_parameters_are_errors() {
        use BasisError::*;
        assert!(matches!(
            Basis::cardinal(1e308),
            Err(Overflow { family: "cardinal" })
        ));
        assert!(matches!(Basis::tspline(1e308, 1e308), Err(Overflow { .. })));
        assert!(matches!(Basis::dspline(1e308, 1e308), Err(Overflow { .. })));
        assert!(matches!(Basis::tense_bspline(1e308), Err(Overflow { .. })));
        // b1 = −1e17/(1e17 + 1) rounds to exactly −1, the pole.
        assert!(matches!(
            Basis::beta_gamma(1e17, 1.0),
            Err(GammaPole { .. })
        ));
        assert!(matches!(
            Basis::beta_gamma(-1e17, 1.0),
            Err(GammaPole { .. })
        ));
        assert!(matches!(
            Basis::beta(1e103, 0.0),
            Err(Overflow { .. }) | Err(BetaNormaliser { .. })
        ));
        let p = MSplineParams {
            t: 1e308,
            g: -1e308,
            ..Default::default()
        };
        assert!(matches!(Basis::mspline(p), Err(Overflow { .. })));
        for f in [Basis::cardinal, Basis::tense_bspline] {
            assert!(matches!(f(f64::NAN), Err(NotFinite { .. })));
            assert!(matches!(f(f64::INFINITY), Err(NotFinite { .. })));
        }
        assert!(matches!(
            Basis::tspline(0.5, f64::NAN),
            Err(NotFinite { what: "t2" })
        ));
        assert!(matches!(
            Basis::hermite([f64::NAN; 4], [0.0; 4], [0.0; 4], [0.0; 4]),
            Err(NotFinite { .. })
        ));
        assert!(matches!(
            lerp(&Basis::bspline(), &Basis::bezier(), 0.5),
            Err(StepMismatch(1, 3))
        ));
        assert!(matches!(
            lerp(&Basis::bspline(), &Basis::ease(), f64::NAN),
            Err(NotFinite { .. })
        ));
    }

    #[test]
    fn display_round_trips_through_from_matrix() {
        let b = Basis::bezier();
        assert_eq!(
            b.to_string(),
            "matrix(-1.0, 3.0, -3.0, 1.0, 3.0, -6.0, 3.0, 0.0, -3.0, 3.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, step=3)"
        );
    }
}
