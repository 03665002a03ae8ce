//! A curve's colour as a file gives it ([`Colour`]): one for the whole curve, or one per knot that the curve's basis interpolates as it does the knots.

use crate::spline::{Curve, bezier};
use glam::DVec4;

/// A curve's colour, linear RGB and opacity in `x, y, z, w`, as a file gives it: a USD stage's
/// `primvars:displayColor` and `primvars:displayOpacity`, or a knot file's `color`.
///
/// Values are any finite numbers: the exact Bézier form of a colour that lies in `[0, 1]` at its
/// knots can step outside it between them (as a Catmull-Rom width can dip below zero), and a
/// reader that refused those would refuse the stages matspline writes. A picture clamps every
/// channel to `[0, 1]` where it draws it, after interpolation. Without `displayOpacity` (or a
/// fourth number) the opacity is 1.
#[derive(Clone, Debug, PartialEq)]
pub enum Colour {
    /// One colour for the whole curve (USD's `constant` and `uniform`).
    Curve(DVec4),
    /// One colour per knot of the curve, interpolated by the curve's own basis and ends as the
    /// knots' positions are (USD's `vertex`; `varying`, whose curve is read as its exact Bézier
    /// form, one colour per Bézier control point). For a Hermite curve, whose knots are
    /// `P₀ T₀ P₁ T₁ …`, every second value is the colour's slope.
    Knots(Vec<DVec4>),
}

/// The colour of a curve that has none where others of its file do: grey, opaque (USD viewers
/// draw a gprim without `displayColor` in grey).
pub const NO_COLOUR: DVec4 = DVec4::new(0.5, 0.5, 0.5, 1.0);

impl Colour {
    /// The colour as a curve of `curve`'s shape (its knot count, basis, ends and per-knot
    /// conditions) whose knots carry the colour in `x, y, z, w`: tessellated like `curve`, it
    /// gives the colour at every vertex. `None` where a per-knot colour has not one value per knot
    /// of `curve`.
    pub fn curve_like(&self, curve: &Curve) -> Option<Curve> {
        let knots = match self {
            Colour::Knots(k) if k.len() == curve.knots.len() => k.clone(),
            Colour::Knots(_) => return None,
            Colour::Curve(c) => constant_knots(curve, *c),
        };
        Some(Curve {
            knots,
            basis: curve.basis,
            ends: curve.ends,
            conditions: curve.conditions.clone(),
        })
    }
}

/// Knots that make `curve`'s shape the constant `value`: `value` at every knot where the basis
/// reproduces constants (every family matspline names, and USD's bases), else, for a step-2 basis
/// such as Hermite's (`P₀ T₀ P₁ T₁ …`), `value` at the value knots and zero slopes, whichever of
/// the two its exact Bézier form shows to be constant.
fn constant_knots(curve: &Curve, value: DVec4) -> Vec<DVec4> {
    let n = curve.knots.len();
    let same = vec![value; n];
    let slopes: Vec<DVec4> = (0..n)
        .map(|k| if k % 2 == 0 { value } else { DVec4::ZERO })
        .collect();
    let constant = |knots: &[DVec4]| {
        let probe = Curve {
            knots: knots.to_vec(),
            basis: curve.basis,
            ends: curve.ends,
            conditions: curve.conditions.clone(),
        };
        bezier::curve_to_beziers(&probe).is_ok_and(|segments| {
            segments.iter().flatten().all(|p| {
                (*p - value).abs().max_element() <= 1e-9 * (1.0 + value.abs().max_element())
            })
        })
    };
    if constant(&same) || curve.basis.step() != 2 || !constant(&slopes) {
        same
    } else {
        slopes
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spline::{Basis, Ends};

    #[test]
    fn a_curve_colour_is_constant_along_every_basis() {
        let hermite = Basis::from_matrix(
            [
                [2.0, 1.0, -2.0, 1.0],
                [-3.0, -2.0, 3.0, -1.0],
                [0.0, 1.0, 0.0, 0.0],
                [1.0, 0.0, 0.0, 0.0],
            ],
            2,
        )
        .unwrap();
        let c = DVec4::new(0.9, 0.2, 0.1, 0.75);
        for (basis, ends) in [
            (Basis::catmull_rom(), Ends::Pinned),
            (Basis::bspline(), Ends::Closed),
            (Basis::bezier(), Ends::Open),
            (hermite, Ends::Open),
        ] {
            let n = if basis.step() == 2 { 8 } else { 7 };
            let knots = (0..n)
                .map(|k| DVec4::new(k as f64, 0.0, 0.0, 1.0))
                .collect();
            let curve = Curve::new(knots, basis, ends);
            let colour = Colour::Curve(c).curve_like(&curve).unwrap();
            for p in bezier::curve_to_beziers(&colour).unwrap().iter().flatten() {
                assert!((*p - c).length() < 1e-12, "{basis:?} {ends:?}: {p}");
            }
        }
        let curve = Curve::new(vec![DVec4::ZERO; 4], Basis::bezier(), Ends::Open);
        assert!(Colour::Knots(vec![c; 3]).curve_like(&curve).is_none());
    }
}
