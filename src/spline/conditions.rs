//! One knot's conditions on the segments meeting there ([`KnotConditions`]) and the matrix of the segment between two knots ([`segment_basis`]), in `f64` and as the GPU's `f32`.
//!
//! The mathematics is in [`super::per_knot`]'s documentation; these are its building blocks, kept
//! apart from whole curves so that [`Curve`](super::Curve) can build on them.
//!
//! ```
//! use matspline::spline::per_knot::{KnotConditions, segment_basis};
//! use matspline::Basis;
//!
//! // Kochanek–Bartels with tension, continuity and bias all zero is Catmull-Rom.
//! let k = KnotConditions::kochanek_bartels(0.0, 0.0, 0.0);
//! let b = segment_basis(&k, &k)?;
//! let cr = Basis::catmull_rom();
//! for (row, want) in b.matrix().iter().zip(cr.matrix()) {
//!     for (x, y) in row.iter().zip(want) {
//!         assert!((x - y).abs() < 1e-12);
//!     }
//! }
//! # Ok::<(), matspline::BasisError>(())
//! ```

use super::basis::{Basis, BasisError, MSplineParams, Weights};

/// One knot's conditions on the segments meeting there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KnotConditions {
    /// Interpolation: how far the curve passes from the knot (0: through it).
    pub i: f64,
    /// Slew: where between the neighbouring knots the point it passes is pulled.
    pub s: f64,
    /// The leaving segment's `S'(0)`: the weights of `K_k − K_{k−1}` and `K_{k+1} − K_k`.
    pub leaving: [f64; 2],
    /// The arriving segment's `S'(1)`: the weights of `K_k − K_{k−1}` and `K_{k+1} − K_k`.
    pub arriving: [f64; 2],
}

impl KnotConditions {
    /// Equation (7) of the memo at one knot: Duff's M-spline parameters `i, s, g, t, d`.
    pub fn mspline(p: MSplineParams) -> KnotConditions {
        let chord = [p.t * (1.0 - p.d), p.t * p.d];
        KnotConditions {
            i: p.i,
            s: p.s,
            leaving: chord.map(|w| (1.0 - p.g) * w),
            arriving: chord.map(|w| p.g * w),
        }
    }

    /// Kochanek and Bartels' key with tension `t`, continuity `c` and bias `b` (SIGGRAPH 1984,
    /// equations 8 and 9): the curve passes through the key; all zero is Catmull-Rom.
    pub fn kochanek_bartels(tension: f64, continuity: f64, bias: f64) -> KnotConditions {
        let (t, c, b) = (tension, continuity, bias);
        let h = (1.0 - t) / 2.0;
        KnotConditions {
            i: 0.0,
            s: 0.0,
            leaving: [h * (1.0 + c) * (1.0 + b), h * (1.0 - c) * (1.0 - b)],
            arriving: [h * (1.0 - c) * (1.0 + b), h * (1.0 + c) * (1.0 - b)],
        }
    }

    /// [`KnotConditions::kochanek_bartels`] for a key `before` time units after the previous key
    /// and `after` before the next: the paper's adjustment for uneven spacing scales the leaving
    /// tangent by `2·after/(before + after)` and the arriving one by `2·before/(before + after)`,
    /// so that the speed in time is continuous where the parameter's is not.
    pub fn kochanek_bartels_timed(
        tension: f64,
        continuity: f64,
        bias: f64,
        before: f64,
        after: f64,
    ) -> KnotConditions {
        let k = Self::kochanek_bartels(tension, continuity, bias);
        let sum = before + after;
        KnotConditions {
            leaving: k.leaving.map(|w| w * 2.0 * after / sum),
            arriving: k.arriving.map(|w| w * 2.0 * before / sum),
            ..k
        }
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        [self.i, self.s]
            .iter()
            .chain(&self.leaving)
            .chain(&self.arriving)
            .all(|x| x.is_finite())
    }
}

/// The matrix of the segment that leaves knot conditions `start` (its window's `K₁`) and arrives at
/// `end` (its `K₂`): [`Basis::hermite`] of
///
/// ```text
/// S(0)  = [i₁(1 − s₁), 1 − i₁, i₁s₁, 0]·K
/// S(1)  = [0, i₂(1 − s₂), 1 − i₂, i₂s₂]·K
/// S'(0) = [−a₁, a₁ − b₁, b₁, 0]·K
/// S'(1) = [0, −c₂, c₂ − e₂, e₂]·K
/// ```
///
/// with `(a₁, b₁)` `start`'s leaving weights and `(c₂, e₂)` `end`'s arriving ones. An error where a
/// number is not finite or the matrix overflows.
pub fn segment_basis(start: &KnotConditions, end: &KnotConditions) -> Result<Basis, BasisError> {
    if !start.is_finite() || !end.is_finite() {
        return Err(BasisError::NotFinite {
            what: "a knot's conditions",
        });
    }
    let p0: Weights = [
        start.i * (1.0 - start.s),
        1.0 - start.i,
        start.i * start.s,
        0.0,
    ];
    let p1: Weights = [0.0, end.i * (1.0 - end.s), 1.0 - end.i, end.i * end.s];
    let [a, b] = start.leaving;
    let v0: Weights = [-a, a - b, b, 0.0];
    let [c, e] = end.arriving;
    let v1: Weights = [0.0, -c, c - e, e];
    Basis::hermite(p0, p1, v0, v1)
}

/// Knot conditions as the GPU holds them, `f32` `[i, s, a, b]` and `[c, e, 0, 0]` (the leaving
/// weights `a, b`, the arriving `c, e`): the record of the knot conditions buffer.
pub fn record_f32(c: &KnotConditions) -> [[f32; 4]; 2] {
    [
        [c.i, c.s, c.leaving[0], c.leaving[1]].map(|x| x as f32),
        [c.arriving[0] as f32, c.arriving[1] as f32, 0.0, 0.0],
    ]
}

/// The `f32` rows of the segment from `start` to `end`, exactly as the GPU builds them from two
/// [`record_f32`]s (`per_knot_rows` in the tessellation shader): the CPU twin that adaptive
/// counting uses, so that both count alike. Every product is of one rounded operand pair and
/// every sum is written as additions, so that no compiler can fuse a multiply into an add on one
/// side and not the other:
///
/// ```text
/// t³: 2(P₀ − P₁) + V₀ + V₁      t²: 3(P₁ − P₀) − 2V₀ − V₁      t: V₀      1: P₀
/// ```
pub fn rows_f32(start: &KnotConditions, end: &KnotConditions) -> [[f32; 4]; 4] {
    let [[i1, s1, a, b], _] = record_f32(start);
    let [[i2, s2, ..], [c, e, ..]] = record_f32(end);
    let p0 = [i1 * (1.0 - s1), 1.0 - i1, i1 * s1, 0.0];
    let p1 = [0.0, i2 * (1.0 - s2), 1.0 - i2, i2 * s2];
    let v0 = [-a, a - b, b, 0.0];
    let v1 = [0.0, -c, c - e, e];
    let mut rows = [[0.0f32; 4]; 4];
    for k in 0..4 {
        let down = p0[k] - p1[k];
        let up = p1[k] - p0[k];
        rows[0][k] = ((down + down) + v0[k]) + v1[k];
        rows[1][k] = (((up + up) + up) - (v0[k] + v0[k])) - v1[k];
        rows[2][k] = v0[k];
        rows[3][k] = p0[k];
    }
    rows
}
