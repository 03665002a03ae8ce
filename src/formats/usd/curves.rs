//! What a stage gives: the curves of each curve prim ([`UsdCurves`]) and each mesh prim as triangles ([`UsdMesh`]), in world space.

use crate::formats::Colour;
use crate::spline::Curve;
use glam::DVec3;

/// The curves of one USD prim, in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct UsdCurves {
    /// The prim's path, such as `/World/groom/strands`.
    pub path: String,
    /// `BasisCurves` or `HermiteCurves`.
    pub schema: &'static str,
    /// One curve per `curveVertexCounts` entry (but those in [`UsdCurves::empty`]), the width in
    /// each knot's `w`.
    pub curves: Vec<Curve>,
    /// The curves USD counts no segments in (a nonperiodic `bspline` or `catmullRom` curve of
    /// fewer than 4 points): USD draws nothing of them, and they are left out of `curves`.
    pub empty: Vec<usize>,
    /// Where the prim has `normals`: curves of the same knot counts, bases and ends as
    /// [`UsdCurves::curves`], whose knots carry the world-space normals (`w` 0).
    pub normals: Option<Vec<Curve>>,
    /// Where the prim holds matspline's round-trip record ([`super::record`]): each curve's
    /// family spec as the record names it (`None` where it names none); otherwise empty.
    pub families: Vec<Option<String>>,
    /// Where the prim has `primvars:displayColor` or `primvars:displayOpacity`, each curve's
    /// colour (one for the curve where both are `constant` or `uniform`; else one per knot of
    /// [`UsdCurves::curves`]' curve, see [`Colour::Knots`]). Without `displayColor` the colour is
    /// grey ([`crate::formats::NO_COLOUR`]), without `displayOpacity` the opacity 1.
    pub colours: Option<Vec<Colour>>,
}

/// A `Mesh` prim as triangles in world space (each polygon a fan from its first vertex), for
/// drawing what hides a groom, such as its head.
#[derive(Clone, Debug, PartialEq)]
pub struct UsdMesh {
    /// The prim's path.
    pub path: String,
    /// The points, in world space.
    pub points: Vec<DVec3>,
    /// The triangles, as indices into `points`.
    pub triangles: Vec<[u32; 3]>,
}
