//! One curve (and its normals' curve) from a prim's world-space points: the knots as they are, or the exact Bézier form where values vary per segment end.

use super::primvar::{Along, at_knot};
use crate::spline::{Basis, Curve, Ends, bezier};
use glam::{DVec3, DVec4};

/// Where a Hermite curve's tangent knots come from.
#[derive(Clone, Copy)]
enum Slopes {
    /// The file's `tangents` (the points' own curve).
    File,
    /// Central differences of the values (a normal's curve of the same shape).
    Central,
}

/// A value at each point: its position (or normal) and its width channel.
type Values<'a> = &'a dyn Fn(usize) -> (DVec3, f64);

/// One curve's shape: what its knots and Bézier segments are built from.
struct Form<'a> {
    points: &'a [DVec3],
    /// A Hermite curve's tangents (empty for any other curve).
    tangents: &'a [DVec3],
    linear: bool,
    basis: Basis,
    ends: Ends,
}

impl Form<'_> {
    /// The knots, with a channel per knot (w: width; a second curve: the normal). A Hermite
    /// curve's are P₀ T₀ P₁ T₁ …: the points' tangents are the file's, and any other value's
    /// slope at a point (the width's, the normal's) is its central difference.
    fn knots(&self, value: Values, slopes: Slopes) -> Vec<DVec4> {
        let m = self.points.len();
        if self.tangents.is_empty() {
            return (0..m)
                .map(|k| {
                    let (p, w) = value(k);
                    p.extend(w)
                })
                .collect();
        }
        let mut out = Vec::with_capacity(2 * m);
        for (k, tangent) in self.tangents.iter().enumerate() {
            let (p, w) = value(k);
            let (pb, before) = value(k.saturating_sub(1));
            let (pa, after) = value((k + 1).min(m - 1));
            let span = (((k + 1).min(m - 1) - k.saturating_sub(1)) as f64).max(1.0);
            let slope = match slopes {
                Slopes::File => *tangent,
                Slopes::Central => (pa - pb) / span,
            };
            out.push(p.extend(w));
            out.push(slope.extend((after - before) / span));
        }
        out
    }

    /// The exact Bézier form, segment by segment: a linear curve's straight pieces, or the
    /// curve's own basis through the values.
    fn segments(&self, value: Values, slopes: Slopes) -> Result<Vec<[DVec4; 4]>, String> {
        let m = self.points.len();
        if !self.linear {
            let curve = Curve::new(self.knots(value, slopes), self.basis, self.ends);
            return bezier::curve_to_beziers(&curve).map_err(|e| e.to_string());
        }
        let n = if self.ends == Ends::Closed { m } else { m - 1 };
        Ok((0..n)
            .map(|i| {
                let (a, wa) = value(i);
                let (b, wb) = value((i + 1) % m);
                let (a, b) = (a.extend(wa), b.extend(wb));
                [a, a + (b - a) / 3.0, a + (b - a) * (2.0 / 3.0), b]
            })
            .collect())
    }

    /// `(start, end)` per segment from USD's varying values (see `Shape::varying`).
    fn ends_values(&self, n_segments: usize, v: &[f64]) -> Result<Vec<(f64, f64)>, String> {
        let pinned_cubic = !self.linear && self.ends == Ends::Pinned;
        let closed_cubic = !self.linear && self.ends == Ends::Closed;
        let pair = |i: usize| -> Option<(f64, f64)> {
            if closed_cubic {
                Some((*v.get(i)?, *v.get((i + 1) % v.len())?))
            } else if pinned_cubic {
                // The pinned end segments hold the first and last value.
                if i == 0 {
                    Some((*v.first()?, *v.first()?))
                } else if i + 1 == n_segments {
                    let last = *v.last()?;
                    Some((last, last))
                } else {
                    Some((*v.get(i - 1)?, *v.get(i)?))
                }
            } else {
                Some((*v.get(i)?, *v.get(i + 1)?))
            }
        };
        (0..n_segments)
            .map(|i| pair(i).ok_or_else(|| "the varying values do not cover its segments".into()))
            .collect()
    }

    /// Sets channel `set` of every Bézier control point from per-segment-end values `v`: linear
    /// across each segment, as USD interpolates varying data.
    fn spread(
        &self,
        segments: &mut [[DVec4; 4]],
        v: &[f64],
        set: impl Fn(&mut DVec4, f64),
    ) -> Result<(), String> {
        let pairs = self.ends_values(segments.len(), v)?;
        for (seg, (a, b)) in segments.iter_mut().zip(pairs) {
            for (j, p) in seg.iter_mut().enumerate() {
                set(p, a + (b - a) * j as f64 / 3.0);
            }
        }
        Ok(())
    }
}

/// A per-knot value of three channels and a fourth (a normal and 0, a colour and its opacity),
/// each by its own interpolation.
pub(super) struct Channels {
    pub(super) xyz: Along<DVec3>,
    pub(super) w: Along<f64>,
}

impl Channels {
    fn varying(&self) -> bool {
        matches!(self.xyz, Along::Ends(_)) || matches!(self.w, Along::Ends(_))
    }

    fn at(&self, k: usize) -> (DVec3, f64) {
        (
            at_knot(&self.xyz, k).unwrap_or(DVec3::ZERO),
            at_knot(&self.w, k).unwrap_or(0.0),
        )
    }
}

/// What [`build`] makes: the curve, and where asked for, its normals' and its colour's curves of
/// the same shape.
pub(super) struct Built {
    pub(super) curve: Curve,
    pub(super) normals: Option<Curve>,
    pub(super) colour: Option<Curve>,
}

/// One curve, its normals' curve and its colour's curve from world-space points (and Hermite
/// tangents).
#[allow(clippy::too_many_arguments)]
pub(super) fn build(
    points: &[DVec3],
    tangents: &[DVec3],
    width: Along<f64>,
    normal: Option<Along<DVec3>>,
    colour: Option<Channels>,
    linear: bool,
    basis: Basis,
    ends: Ends,
) -> Result<Built, String> {
    let form = Form {
        points,
        tangents,
        linear,
        basis,
        ends,
    };
    let normal = normal.map(|xyz| Channels {
        xyz,
        w: Along::Constant(0.0),
    });
    let varying = matches!(width, Along::Ends(_))
        || normal.as_ref().is_some_and(Channels::varying)
        || colour.as_ref().is_some_and(Channels::varying);
    if !linear && !varying {
        let w = |k| (points[k], at_knot(&width, k).unwrap_or(1.0));
        let curve = Curve::new(form.knots(&w, Slopes::File), basis, ends);
        let channel = |c: Channels| {
            let knots = form.knots(&|k| c.at(k), Slopes::Central);
            Curve::new(knots, basis, ends)
        };
        return Ok(Built {
            curve,
            normals: normal.map(channel),
            colour: colour.map(channel),
        });
    }
    // The exact Bézier form, segment by segment; values per segment end are then linear across
    // each segment, and values per point go through the curve's own basis.
    let mut bez = form.segments(
        &|k| (points[k], at_knot(&width, k).unwrap_or(1.0)),
        Slopes::File,
    )?;
    if let Along::Ends(v) = &width {
        form.spread(&mut bez, v, |p, x| p.w = x)?;
    }
    let channel = |c: Channels| -> Result<Curve, String> {
        let mut nb = form.segments(&|k| c.at(k), Slopes::Central)?;
        if let Along::Ends(v) = &c.xyz {
            for axis in 0..3 {
                let comp: Vec<f64> = v.iter().map(|d| d[axis]).collect();
                form.spread(&mut nb, &comp, |p, x| p[axis] = x)?;
            }
        }
        if let Along::Ends(v) = &c.w {
            form.spread(&mut nb, v, |p, x| p.w = x)?;
        }
        Ok(Curve::new(bezier::join(&nb), Basis::bezier(), Ends::Open))
    };
    Ok(Built {
        curve: Curve::new(bezier::join(&bez), Basis::bezier(), Ends::Open),
        normals: normal.map(channel).transpose()?,
        colour: colour.map(channel).transpose()?,
    })
}
