//! The `spline` layer's error: any of its own errors, for a function that can fail more than one way.

use super::analysis::NotMSpline;
use super::basis::BasisError;
use super::curve::{CurveError, UnknownEnds};
use super::spec::SpecError;

/// What can go wrong in the mathematics layer, for a caller that builds a basis from a spec, a
/// curve from it and samples it in one go: each variant is one of the layer's own errors, whose
/// message it keeps.
///
/// ```
/// use matspline::spline::{self, reference};
/// use matspline::{Basis, Curve, Ends};
/// use glam::DVec4;
///
/// fn samples(spec: &str, ends: &str, knots: Vec<DVec4>) -> Result<usize, spline::Error> {
///     let basis: Basis = spec.parse()?; // a SpecError
///     let ends: Ends = ends.parse()?; // an UnknownEnds
///     let curve = Curve::new(knots, basis, ends);
///     Ok(reference::uniform(&curve, 4)?.count()) // a CurveError
/// }
///
/// let knots: Vec<DVec4> = (0..5).map(|k| DVec4::new(k as f64, 0.0, 0.0, 1.0)).collect();
/// assert_eq!(samples("catmull-rom", "open", knots.clone())?, 2 * 4 + 1);
/// assert!(matches!(samples("catmull", "open", knots.clone()), Err(spline::Error::Spec(_))));
/// assert!(matches!(samples("bspline", "ajar", knots.clone()), Err(spline::Error::Ends(_))));
/// let few = knots[..2].to_vec();
/// assert!(matches!(samples("bspline", "open", few), Err(spline::Error::Curve(_))));
/// # Ok::<(), spline::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A basis that cannot be built.
    #[error(transparent)]
    Basis(#[from] BasisError),
    /// A curve that cannot be sampled (too few knots, not finite, no samples…).
    #[error(transparent)]
    Curve(#[from] CurveError),
    /// A basis specification string that does not parse.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// An end mode that is not `open`, `pinned` or `closed`.
    #[error(transparent)]
    Ends(#[from] UnknownEnds),
    /// A basis that is not one of Duff's M-splines ([`super::analysis::m_spline`]).
    #[error("not an M-spline: {0}")]
    NotMSpline(#[from] NotMSpline),
}
