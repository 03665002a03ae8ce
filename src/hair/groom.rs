//! A groom ([`Groom`]): a batch's worth of strands, each knot's `w` the strand's width, with their normals and what hides them.
//!
//! Strands are curves whose knots carry the strand's width in `w` (interpolated by the spline like
//! the position: `docs/conventions.md`), each with its own basis and ends (`pinned`, the usual
//! choice for hair, so that a strand starts exactly at its root), and optionally one normal per
//! knot for ribbons oriented by them ([`crate::gpu::ribbons`]). [`super::procedural`] grows one
//! from a seed; [`super::load`] reads one from a strand file ([`super::StrandFile`]).
//!
//! ```
//! use matspline::hair::{GroomOptions, procedural};
//!
//! let groom = procedural(&GroomOptions { strands: 50, seed: 7, ..Default::default() });
//! assert_eq!(groom.strands.len(), 50);
//! // The same seed grows the same groom.
//! assert_eq!(groom, procedural(&GroomOptions { strands: 50, seed: 7, ..Default::default() }));
//! let (lo, hi) = groom.bounds();
//! assert!(lo.cmplt(hi).all());
//! assert!(groom.knot_count() >= 4 * 50);
//! ```

use crate::formats::Triangles;
use crate::spline::Curve;
use glam::DVec3;

/// Strands ready to batch.
///
/// ```
/// use matspline::hair::Groom;
/// use matspline::{Basis, Curve, Ends};
/// use glam::{DVec3, DVec4};
///
/// // A groom of one strand of your own: four knots, the width in w, tapering to the tip.
/// let knots = (0..4).map(|k| DVec4::new(0.0, k as f64, 0.0, 0.1 - 0.02 * k as f64)).collect();
/// let groom = Groom {
///     strands: vec![Curve::new(knots, Basis::catmull_rom(), Ends::Pinned)],
///     normals: None,
///     head: None,
///     meshes: Vec::new(),
/// };
/// assert_eq!(groom.knot_count(), 4);
/// assert_eq!(groom.bounds(), (DVec3::ZERO, DVec3::new(0.0, 3.0, 0.0)));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Groom {
    /// The strands; each knot's `w` is the strand's width there.
    pub strands: Vec<Curve>,
    /// One normal per knot, as curves of the same knot counts, bases and ends as the strands
    /// (normal in `x, y, z`, `w = 0`): tessellated like them, they give the spline-interpolated
    /// normal at every vertex (the spline is linear in its knots).
    pub normals: Option<Vec<Curve>>,
    /// The head the strands grow from, `(centre, radius)`, if there is one to draw.
    pub head: Option<(DVec3, f64)>,
    /// Meshes that hide strands behind them (a USD stage's `Mesh` prims, such as a head), drawn
    /// opaque and simply shaded.
    pub meshes: Vec<Triangles>,
}

impl Groom {
    /// All knots' bounding box, `(min, max)`; the head's too where there is one.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for k in self.strands.iter().flat_map(|c| &c.knots) {
            lo = lo.min(k.truncate());
            hi = hi.max(k.truncate());
        }
        if let Some((c, r)) = self.head {
            lo = lo.min(c - r);
            hi = hi.max(c + r);
        }
        if !lo.is_finite() {
            (lo, hi) = (DVec3::ZERO, DVec3::ONE);
        }
        (lo, hi)
    }

    /// The total number of knots.
    pub fn knot_count(&self) -> usize {
        self.strands.iter().map(|c| c.knots.len()).sum()
    }
}
