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
///     colours: None,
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
    /// One colour per knot, as curves of the same shape as the strands (linear RGB in `x, y, z`,
    /// opacity in `w`, [`crate::formats::Colour::curve_like`]): where given, the strands are
    /// drawn in the colour they interpolate (clamped to `[0, 1]`) instead of the
    /// [`super::HairStyle`]'s root-to-tip colours.
    pub colours: Option<Vec<Curve>>,
    /// The head the strands grow from, `(centre, radius)`, if there is one to draw.
    pub head: Option<(DVec3, f64)>,
    /// Meshes that hide strands behind them (a USD stage's `Mesh` prims, such as a head), drawn
    /// opaque and simply shaded.
    pub meshes: Vec<Triangles>,
}

impl Groom {
    /// All knots' bounding box, `(min, max)`; the head's and the meshes' points too.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in self.framed_points() {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        if !lo.is_finite() {
            (lo, hi) = (DVec3::ZERO, DVec3::ONE);
        }
        (lo, hi)
    }

    /// The points a camera keeps in view to frame the groom: every strand's knots, the meshes'
    /// points, and the head's extremes along each axis.
    pub fn framed_points(&self) -> impl Iterator<Item = DVec3> + '_ {
        let knots = self
            .strands
            .iter()
            .flat_map(|c| &c.knots)
            .map(|k| k.truncate());
        let meshes = self.meshes.iter().flat_map(|m| m.points.iter().copied());
        let head = self.head.into_iter().flat_map(|(c, r)| {
            [DVec3::X, DVec3::Y, DVec3::Z]
                .into_iter()
                .flat_map(move |a| [c + a * r, c - a * r])
        });
        knots.chain(meshes).chain(head)
    }

    /// The total number of knots.
    pub fn knot_count(&self) -> usize {
        self.strands.iter().map(|c| c.knots.len()).sum()
    }
}
