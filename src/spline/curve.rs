//! Curves (knots, a basis and an end mode) and the open knot sequence each end mode amounts to.
//!
//! Every end mode is reduced to the memo's open definition, `S_i` acting on the window that starts
//! at knot `i·step`, by adding knots:
//!
//! - `open`: the knots as they are; `m` knots give `(m − 4)/step + 1` segments.
//! - `closed`: the first `4 − step` knots are appended again (indices taken modulo `m`), so a
//!   step-1 curve of `m` knots has `m` segments and its last one runs back into the first.
//! - `pinned`: one phantom knot before the first and one after the last, each a fixed combination
//!   of the three nearest real knots chosen so that the curve starts exactly at the first knot and
//!   ends exactly at the last ([`Pins`]). For the B-spline and Catmull-Rom this is USD's rule,
//!   the reflection `P = 2K₀ − K₁`.
//!
//! A curve may also carry one set of [`KnotConditions`] per knot ([`Curve::per_knot`]): then each
//! segment has its own matrix, built from the conditions of its window's two inner knots
//! ([`crate::spline::per_knot`]), and the end modes work the same way.

use super::basis::{Basis, BasisError};
use super::conditions::{KnotConditions, segment_basis};
use glam::DVec4;
use std::borrow::Cow;
use std::fmt;
use std::str::FromStr;

/// How a curve's ends are treated.
///
/// ```
/// use matspline::{Basis, Curve, Ends};
/// use glam::DVec4;
///
/// let knots: Vec<DVec4> = (0..6).map(|k| DVec4::new(k as f64, (k % 2) as f64, 0.0, 1.0)).collect();
/// let count = |ends| Curve::new(knots.clone(), Basis::bspline(), ends).segment_count();
/// assert_eq!(count(Ends::Open)?, 3); // m − 3 windows of four knots
/// assert_eq!(count(Ends::Pinned)?, 5); // a phantom knot at each end: m − 1
/// assert_eq!(count(Ends::Closed)?, 6); // the knots wrap around: m
/// assert_eq!("pinned".parse::<Ends>(), Ok(Ends::Pinned));
/// assert!("ajar".parse::<Ends>().is_err());
/// # Ok::<(), matspline::CurveError>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Ends {
    /// The memo's definition: segments only where a full window of knots exists.
    #[default]
    Open,
    /// Phantom knots make the curve start at the first knot and end at the last.
    Pinned,
    /// Periodic: the knot sequence wraps around.
    Closed,
}

impl Ends {
    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Ends::Open => "open",
            Ends::Pinned => "pinned",
            Ends::Closed => "closed",
        }
    }
}

impl fmt::Display for Ends {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An end mode that is not `open`, `pinned` or `closed`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown end mode `{0}`: expected open, pinned or closed")]
pub struct UnknownEnds(pub String);

impl FromStr for Ends {
    type Err = UnknownEnds;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "open" => Ok(Ends::Open),
            "pinned" => Ok(Ends::Pinned),
            "closed" => Ok(Ends::Closed),
            other => Err(UnknownEnds(other.into())),
        }
    }
}

/// Why a curve has no segments, or no vertices.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CurveError {
    /// A knot has a NaN or infinite coordinate.
    #[error("knot {knot} is not finite: {value}")]
    NotFinite {
        /// The knot's index in the curve.
        knot: usize,
        /// The knot, as given.
        value: DVec4,
    },
    /// The knots are finite but a pinned end's phantom knot, a combination of them, is not: the
    /// knots are too large (near the limits of `f64`) for this basis.
    #[error(
        "the {end} phantom knot is not finite: the knots near that end are too large for this basis's pinned end"
    )]
    PhantomNotFinite {
        /// `start` or `end`.
        end: &'static str,
    },
    /// The knots and phantoms are finite, but a point or derivative of the curve could overflow
    /// `f64`: the knots are within a few orders of magnitude of its limit (about ±1.8e308).
    #[error(
        "its values would overflow f64: knots up to {reach:e} through a matrix of total weight {weight:e}"
    )]
    Overflow {
        /// The largest coordinate of a control point.
        reach: f64,
        /// The sum of the matrix's absolute entries.
        weight: f64,
    },
    /// A tolerance that is not [`crate::spline::Tolerance::is_valid`] (zero, negative, not
    /// finite, or beyond what `f32` counts with), in world units.
    #[error(
        "a tolerance of {0:e} world units is not one this library counts with (from about 1.4e-20 to 2.2e12)"
    )]
    Tolerance(f64),
    /// Zero samples per segment (or more vertices than a `u64` counts).
    #[error("a curve needs at least one sample per segment")]
    NoSamples,
    /// More vertices than 32-bit GPU indices address (a picture's curves at its samples).
    #[error("{count} {what}, more than the 4 294 967 295 that 32-bit GPU indices address")]
    TooManyVertices {
        /// What is counted.
        what: String,
        /// How many.
        count: u64,
    },
    /// Per-segment sample counts that are not one per segment.
    #[error("{counts} sample counts for {segments} segments; give one per segment")]
    CountMismatch {
        /// How many counts were given.
        counts: usize,
        /// How many segments the curve has.
        segments: usize,
    },
    /// Not enough knots for one segment.
    #[error("{ends} curves need at least {need} knots for this basis, found {found}")]
    TooFewKnots {
        /// The end mode.
        ends: Ends,
        /// The minimum.
        need: usize,
        /// What there is.
        found: usize,
    },
    /// The windows do not tile the knots (a step-3 Bézier needs `3n + 1` open knots).
    #[error("{ends} curves of a basis with step {step} need {rule} knots, found {found}")]
    KnotCount {
        /// The end mode.
        ends: Ends,
        /// The basis's step.
        step: usize,
        /// The rule, such as `3n + 1`.
        rule: String,
        /// What there is.
        found: usize,
    },
    /// No phantom knot can pin this basis's end.
    #[error(
        "this basis cannot be pinned: its {end} value {weights:?} neither ignores the phantom knot nor depends on it"
    )]
    CannotPin {
        /// `start` or `end`.
        end: &'static str,
        /// The weights of the end value.
        weights: [f64; 4],
    },
    /// Per-knot conditions that are not one per knot.
    #[error("{conditions} knot conditions for {knots} knots: give one per knot")]
    ConditionCount {
        /// The knots.
        knots: usize,
        /// The conditions.
        conditions: usize,
    },
    /// A knot's conditions hold a NaN or infinite number.
    #[error("the conditions of knot {knot} are not finite: {conditions:?}")]
    ConditionNotFinite {
        /// The knot's index in the curve.
        knot: usize,
        /// Its conditions, as given.
        conditions: KnotConditions,
    },
    /// The matrix one segment's knot conditions make overflows `f64`.
    #[error("segment {segment}'s matrix, from its knots' conditions: {source}")]
    SegmentBasis {
        /// The segment.
        segment: usize,
        /// Why.
        source: BasisError,
    },
}

/// The phantom knots of `pinned` ends, as weights of real knots.
///
/// `start = [w0, w1, w2]` adds `P = w0·K₀ + w1·K₁ + w2·K₂` before the first knot; `end` adds
/// `P = w0·K_{m−1} + w1·K_{m−2} + w2·K_{m−3}` after the last one; `None` where the basis already
/// starts (ends) at its first (last) window knot, as cubic Bézier does.
///
/// With `r = [r0 r1 r2 r3]` the weights of `S_0(0)` over the window `[P, K₀, K₁, K₂]`,
/// `S_0(0) = K₀` asks `r0·P = (1 − r1)K₀ − r2·K₁ − r3·K₂`. Where `r0 ≠ 0` that is the phantom; where
/// `r0 = 0` and `r = [0 1 0 0]` (interpolating bases) the start is pinned whatever `P` is, and `P`
/// is the reflection `2K₀ − K₁`, which gives Catmull-Rom the end tangent `K₁ − K₀`. The end is the
/// mirror image with the weights of `S(1)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pins {
    /// The phantom before the first knot.
    pub start: Option<[f64; 3]>,
    /// The phantom after the last knot.
    pub end: Option<[f64; 3]>,
}

const REFLECTION: [f64; 3] = [2.0, -1.0, 0.0];

fn pin(r: [f64; 4], tol: f64, end: &'static str) -> Result<Option<[f64; 3]>, CurveError> {
    let near = |a: [f64; 4], b: [f64; 4]| a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol);
    if near(r, [1.0, 0.0, 0.0, 0.0]) {
        Ok(None)
    } else if r[0].abs() > tol {
        // Rounding residue (a weight of 1e-17 where the algebra gives 0) would make a 2-knot
        // curve seem to need a third knot: snap it.
        let snap = |x: f64| if x.abs() <= tol { 0.0 } else { x };
        Ok(Some(
            [(1.0 - r[1]) / r[0], -r[2] / r[0], -r[3] / r[0]].map(snap),
        ))
    } else if near(r, [0.0, 1.0, 0.0, 0.0]) {
        Ok(Some(REFLECTION))
    } else {
        Err(CurveError::CannotPin { end, weights: r })
    }
}

impl Pins {
    /// The phantom-knot rules of `basis`; an error for a basis (necessarily not one of the memo's)
    /// whose end value does not involve the phantom knot and is not already the end knot.
    pub fn of(basis: &Basis) -> Result<Pins, CurveError> {
        let tol = 1e-12 * (1.0 + basis.magnitude());
        let mut at1 = basis.weights(1.0);
        at1.reverse(); // the end, read from the last knot backwards
        Ok(Pins {
            start: pin(basis.weights(0.0), tol, "start")?,
            end: pin(at1, tol, "end")?,
        })
    }

    fn count(&self) -> usize {
        self.start.is_some() as usize + self.end.is_some() as usize
    }

    fn needs_third_knot(&self) -> bool {
        [self.start, self.end].iter().flatten().any(|w| w[2] != 0.0)
    }
}

/// One curve: its knots `(x, y, z, w)`, its basis and its end mode.
///
/// Nothing is checked when it is made: every use ([`Curve::segment_count`],
/// [`Curve::control_points`], the reference, the GPU) checks the knots and says what is wrong.
///
/// ```
/// use matspline::{Basis, Curve, CurveError, Ends};
/// use matspline::spline::reference;
/// use glam::DVec4;
///
/// let knots = [(0.0, 0.0), (1.0, 2.0), (3.0, 2.0), (4.0, 0.0)].map(|(x, y)| DVec4::new(x, y, 0.0, 1.0));
/// let curve = Curve::new(knots.to_vec(), Basis::catmull_rom(), Ends::Open);
/// // Catmull-Rom interpolates: its one open segment runs from the second knot to the third.
/// let v: Vec<_> = reference::uniform(&curve, 4)?.collect();
/// assert!((v[0].position - knots[1]).length() < 1e-12);
/// assert!((v[4].position - knots[2]).length() < 1e-12);
///
/// let bad = Curve::new(vec![DVec4::new(f64::NAN, 0.0, 0.0, 1.0); 4], Basis::bspline(), Ends::Open);
/// assert!(matches!(bad.segment_count(), Err(CurveError::NotFinite { knot: 0, .. })));
/// # Ok::<(), CurveError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The knots; `z` is 0 for 2D curves and `w` is the width (1 by default).
    pub knots: Vec<DVec4>,
    /// The basis: every segment's matrix, unless the knots carry their own `conditions`.
    pub basis: Basis,
    /// The end mode.
    pub ends: Ends,
    /// Each knot's own conditions ([`crate::spline::per_knot`]), one per knot, or `None` for the
    /// uniform curve of `basis`. Where given, segment `j`'s matrix is [`segment_basis`] of the
    /// conditions of its control points `j + 1` and `j + 2`, the step is 1 and the pinned phantom
    /// knots are those of [`Curve::end_basis`]; `basis` is then not used (and [`Curve::per_knot`]
    /// sets it to the end basis, so that code which only reads a curve's basis sees the right step
    /// and phantoms).
    pub conditions: Option<Vec<KnotConditions>>,
}

/// The matrices of a curve's segments ([`Curve::segment_bases`]): one for a uniform curve, one per
/// segment for a curve with per-knot conditions.
#[derive(Clone, Debug, PartialEq)]
pub enum SegmentBases<'a> {
    /// Every segment's.
    Uniform(&'a Basis),
    /// Segment `j`'s is entry `j`.
    PerSegment(Vec<Basis>),
}

impl SegmentBases<'_> {
    /// Segment `j`'s matrix (`j` is less than the curve's segment count).
    pub fn get(&self, j: usize) -> &Basis {
        match self {
            SegmentBases::Uniform(b) => b,
            SegmentBases::PerSegment(v) => &v[j],
        }
    }

    /// Every distinct matrix, in segment order.
    pub fn iter(&self) -> impl Iterator<Item = &Basis> {
        let all: &[Basis] = match self {
            SegmentBases::Uniform(b) => std::slice::from_ref(*b),
            SegmentBases::PerSegment(v) => v,
        };
        all.iter()
    }
}

impl Curve {
    /// A curve of `knots` with the given basis and ends.
    pub fn new(knots: Vec<DVec4>, basis: Basis, ends: Ends) -> Curve {
        Curve {
            knots,
            basis,
            ends,
            conditions: None,
        }
    }

    /// A curve whose knots carry their own conditions, one each. An error where they are not one
    /// per knot, one is not finite, or the first and last knots' make no basis.
    pub fn per_knot(
        knots: Vec<DVec4>,
        conditions: Vec<KnotConditions>,
        ends: Ends,
    ) -> Result<Curve, CurveError> {
        let mut c = Curve {
            knots,
            basis: Basis::catmull_rom(),
            ends,
            conditions: Some(conditions),
        };
        c.basis = c.end_basis()?.into_owned();
        Ok(c)
    }

    /// The basis whose step and pinned phantom rules the curve has: `basis`, or for a curve with
    /// per-knot conditions [`segment_basis`] of its first and last knots' (its `S(0)` is the first
    /// knot's start condition and its `S(1)` the last knot's end condition, which is what a
    /// pinned end asks of the phantoms). Checks the conditions: one per knot, all finite.
    pub fn end_basis(&self) -> Result<Cow<'_, Basis>, CurveError> {
        let Some(cs) = &self.conditions else {
            return Ok(Cow::Borrowed(&self.basis));
        };
        let m = self.knots.len();
        if cs.len() != m {
            return Err(CurveError::ConditionCount {
                knots: m,
                conditions: cs.len(),
            });
        }
        if let Some(knot) = cs.iter().position(|c| !c.is_finite()) {
            return Err(CurveError::ConditionNotFinite {
                knot,
                conditions: cs[knot],
            });
        }
        if m == 0 {
            return Err(CurveError::TooFewKnots {
                ends: self.ends,
                need: 2,
                found: 0,
            });
        }
        segment_basis(&cs[0], &cs[m - 1])
            .map(Cow::Owned)
            .map_err(|source| CurveError::SegmentBasis { segment: 0, source })
    }

    /// The knot whose conditions control point `p` of [`Curve::control_points`] carries: a
    /// phantom carries its end knot's, a closed curve's repeated points their knots'.
    pub fn knot_of_point(&self, p: usize) -> Result<usize, CurveError> {
        Ok(self.point_knots()?(p))
    }

    /// [`Curve::knot_of_point`] for every point, with the pinned start's phantom counted once.
    pub(crate) fn point_knots(&self) -> Result<impl Fn(usize) -> usize + use<>, CurveError> {
        let (m, ends) = (self.knots.len(), self.ends);
        let before = match ends {
            Ends::Pinned => usize::from(Pins::of(self.end_basis()?.as_ref())?.start.is_some()),
            _ => 0,
        };
        Ok(move |p: usize| match ends {
            Ends::Pinned => p.saturating_sub(before).min(m.saturating_sub(1)),
            _ => p % m.max(1),
        })
    }

    /// Each segment's matrix: `basis` for every segment, or for a curve with per-knot conditions
    /// segment `j`'s [`segment_basis`] from its control points `j + 1` and `j + 2`.
    pub fn segment_bases(&self) -> Result<SegmentBases<'_>, CurveError> {
        let Some(cs) = &self.conditions else {
            return Ok(SegmentBases::Uniform(&self.basis));
        };
        let n = self.segment_count()?;
        let knot = self.point_knots()?;
        (0..n)
            .map(|j| {
                segment_basis(&cs[knot(j + 1)], &cs[knot(j + 2)])
                    .map_err(|source| CurveError::SegmentBasis { segment: j, source })
            })
            .collect::<Result<Vec<_>, _>>()
            .map(SegmentBases::PerSegment)
    }

    /// How many segments the curve has; an error where its knots cannot make one.
    pub fn segment_count(&self) -> Result<usize, CurveError> {
        let (len, _) = self.extended()?;
        Ok((len - 4) / self.end_basis()?.step() + 1)
    }

    /// The length of the open knot sequence the end mode amounts to, and the pins it uses; an
    /// error where a knot, or a pinned end's phantom, is not finite.
    fn extended(&self) -> Result<(usize, Option<Pins>), CurveError> {
        if let Some(knot) = self.knots.iter().position(|k| !k.is_finite()) {
            return Err(CurveError::NotFinite {
                knot,
                value: self.knots[knot],
            });
        }
        let (len, pins) = self.shape()?;
        let mut reach = self
            .knots
            .iter()
            .map(|k| k.abs().max_element())
            .fold(0.0, f64::max);
        if let Some(p) = &pins {
            let [start, end] = self.phantoms(p);
            for (phantom, which) in [(start, "start"), (end, "end")] {
                if let Some(k) = phantom {
                    if !k.is_finite() {
                        return Err(CurveError::PhantomNotFinite { end: which });
                    }
                    reach = reach.max(k.abs().max_element());
                }
            }
        }
        // |S(t)| ≤ Σ|M|·max|P| on [0, 1], |S'(t)| ≤ 3× that, |S''(t)| ≤ 6×: every value the
        // evaluators write stays finite with room to spare.
        let weight = match &self.conditions {
            None => total_weight(&self.basis),
            // Every segment's matrix is a combination of its two knots' weights: bound them all
            // by the largest any pair of conditions makes (knot k's start with k+1's end is the
            // only pairing, but the pinned and closed ends wrap, so take the largest of each).
            Some(cs) => {
                let most = |f: fn(&KnotConditions) -> (f64, f64)| {
                    cs.iter().map(f).fold((0.0, 0.0), |(a, b), (x, y)| {
                        (f64::max(a, x), f64::max(b, y))
                    })
                };
                let (start, end) = (most(start_weight), most(end_weight));
                // M = H·[S(0); S(1); S'(0); S'(1)] with Hermite's H, whose columns have absolute
                // sums 6, 5, 4 and 2: 6·|S(0)| + 5·|S(1)| + 4·|S'(0)| + 2·|S'(1)| bounds M's.
                6.0 * (start.0 + end.0) + 4.0 * (start.1 + end.1)
            }
        };
        if 6.0 * weight * reach > f64::MAX / 16.0 {
            return Err(CurveError::Overflow { reach, weight });
        }
        Ok((len, pins))
    }

    /// The phantom knots of pinned ends (for a curve with enough knots).
    fn phantoms(&self, pins: &Pins) -> [Option<DVec4>; 2] {
        let k = &self.knots;
        let m = k.len();
        let third = |a: usize| k.get(a).copied().unwrap_or(DVec4::ZERO);
        [
            pins.start
                .map(|w| w[0] * k[0] + w[1] * k[1] + w[2] * third(2)),
            pins.end
                .map(|w| w[0] * k[m - 1] + w[1] * k[m - 2] + w[2] * third(m.wrapping_sub(3))),
        ]
    }

    /// [`Curve::extended`] without the finite checks.
    fn shape(&self) -> Result<(usize, Option<Pins>), CurveError> {
        let frame = self.end_basis()?;
        let (m, step, ends) = (self.knots.len(), frame.step(), self.ends);
        let too_few = |need| CurveError::TooFewKnots {
            ends,
            need,
            found: m,
        };
        let tiling = |rule: String| CurveError::KnotCount {
            ends,
            step,
            rule,
            found: m,
        };
        match ends {
            Ends::Open => {
                if m < 4 {
                    return Err(too_few(4));
                }
                if (m - 4) % step != 0 {
                    return Err(tiling(format!("{step}n + 1")));
                }
                Ok((m, None))
            }
            Ends::Closed => {
                if m < 3 {
                    return Err(too_few(3));
                }
                if m % step != 0 {
                    return Err(tiling(format!("{step}n")));
                }
                Ok((m + 4 - step, None))
            }
            Ends::Pinned => {
                let pins = Pins::of(&frame)?;
                let extra = pins.count();
                let third = if pins.needs_third_knot() { 3 } else { 2 };
                let need = (4 - extra).max(third);
                if m < need {
                    return Err(too_few(need));
                }
                if (m + extra - 4) % step != 0 {
                    return Err(tiling(format!("{step}n + {}", (4 - extra) % step)));
                }
                Ok((m + extra, Some(pins)))
            }
        }
    }

    /// The knots of the equivalent open curve: phantoms added for `pinned`, the first knots repeated
    /// for `closed`. Segment `i` is the basis applied to `control_points()[i·step .. i·step + 4]`.
    pub fn control_points(&self) -> Result<Vec<DVec4>, CurveError> {
        let (len, pins) = self.extended()?;
        let k = &self.knots;
        let m = k.len();
        let mut out = Vec::with_capacity(len);
        match self.ends {
            Ends::Open => out.extend_from_slice(k),
            Ends::Closed => {
                out.extend_from_slice(k);
                out.extend((0..len - m).map(|j| k[j % m]));
            }
            Ends::Pinned => {
                let [start, end] = match &pins {
                    Some(p) => self.phantoms(p),
                    None => [None, None],
                };
                out.extend(start);
                out.extend_from_slice(k);
                out.extend(end);
            }
        }
        debug_assert_eq!(out.len(), len);
        Ok(out)
    }
}

/// The sum of a matrix's absolute entries.
fn total_weight(b: &Basis) -> f64 {
    b.matrix().iter().flatten().map(|x| x.abs()).sum()
}

/// The absolute sums of a knot's start weights: `S(0)`'s and `S'(0)`'s ([`segment_basis`]).
fn start_weight(c: &KnotConditions) -> (f64, f64) {
    let value = (c.i * (1.0 - c.s)).abs() + (1.0 - c.i).abs() + (c.i * c.s).abs();
    let [a, b] = c.leaving;
    (value, a.abs() + (a - b).abs() + b.abs())
}

/// The absolute sums of a knot's end weights: `S(1)`'s and `S'(1)`'s.
fn end_weight(c: &KnotConditions) -> (f64, f64) {
    let [a, b] = c.arriving;
    (start_weight(c).0, a.abs() + (a - b).abs() + b.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn knots(n: usize) -> Vec<DVec4> {
        (0..n)
            .map(|i| DVec4::new(i as f64, (i * i) as f64, 0.0, 1.0))
            .collect()
    }

    #[test]
    fn segment_counts() {
        let cr = Basis::catmull_rom();
        assert_eq!(Curve::new(knots(6), cr, Ends::Open).segment_count(), Ok(3));
        assert_eq!(
            Curve::new(knots(6), cr, Ends::Pinned).segment_count(),
            Ok(5)
        );
        assert_eq!(
            Curve::new(knots(6), cr, Ends::Closed).segment_count(),
            Ok(6)
        );
        let bz = Basis::bezier();
        assert_eq!(Curve::new(knots(7), bz, Ends::Open).segment_count(), Ok(2));
        assert_eq!(
            Curve::new(knots(7), bz, Ends::Pinned).segment_count(),
            Ok(2)
        );
        assert_eq!(
            Curve::new(knots(6), bz, Ends::Closed).segment_count(),
            Ok(2)
        );
        assert!(matches!(
            Curve::new(knots(6), bz, Ends::Open).segment_count(),
            Err(CurveError::KnotCount { .. })
        ));
        assert!(matches!(
            Curve::new(knots(3), cr, Ends::Open).segment_count(),
            Err(CurveError::TooFewKnots { need: 4, .. })
        ));
        assert_eq!(
            Curve::new(knots(2), cr, Ends::Pinned).segment_count(),
            Ok(1)
        );
    }

    #[test]
    fn pins_are_usd_reflections_for_bspline_and_catmull_rom() {
        for b in [Basis::bspline(), Basis::catmull_rom()] {
            let p = Pins::of(&b).unwrap();
            for w in [p.start.unwrap(), p.end.unwrap()] {
                assert!(
                    (w[0] - 2.0).abs() < 1e-12 && (w[1] + 1.0).abs() < 1e-12 && w[2].abs() < 1e-12
                );
            }
        }
        assert_eq!(
            Pins::of(&Basis::bezier()).unwrap(),
            Pins {
                start: None,
                end: None
            }
        );
    }

    #[test]
    fn closed_wraps() {
        let k = knots(4);
        let c = Curve::new(k.clone(), Basis::bspline(), Ends::Closed);
        let p = c.control_points().unwrap();
        assert_eq!(&p[4..], &[k[0], k[1], k[2]]);
    }

    #[test]
    fn non_finite_knots_and_phantoms_are_errors() {
        let mut k = knots(5);
        k[3].y = f64::NAN;
        let c = Curve::new(k, Basis::catmull_rom(), Ends::Open);
        assert!(matches!(
            c.segment_count(),
            Err(CurveError::NotFinite { knot: 3, .. })
        ));
        // Finite knots whose reflection 2K₀ − K₁ overflows.
        let k = vec![
            DVec4::new(1.5e308, 0.0, 0.0, 1.0),
            DVec4::new(-1.5e308, 0.0, 0.0, 1.0),
            DVec4::new(0.0, 0.0, 0.0, 1.0),
        ];
        let c = Curve::new(k, Basis::bspline(), Ends::Pinned);
        assert!(matches!(
            c.control_points(),
            Err(CurveError::PhantomNotFinite { end: "start" })
        ));
        assert!(c.segment_count().is_err());
        // Finite phantoms, but values that would overflow f64.
        let k = vec![
            DVec4::new(1.0e307, 0.0, 0.0, 1.0),
            DVec4::new(-1.0e307, 0.0, 0.0, 1.0),
            DVec4::new(1.0e307, 0.0, 0.0, 1.0),
            DVec4::new(-1.0e307, 0.0, 0.0, 1.0),
        ];
        let c = Curve::new(k, Basis::bspline(), Ends::Open);
        assert!(matches!(
            c.segment_count(),
            Err(CurveError::Overflow { .. })
        ));
    }

    #[test]
    fn ends_parse() {
        assert_eq!("pinned".parse::<Ends>(), Ok(Ends::Pinned));
        assert!("periodic".parse::<Ends>().is_err());
    }
}
