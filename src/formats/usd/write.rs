//! USD out: curves as `BasisCurves` prims ([`PrimOut`]) for a new stage (written by [`stage`](super::stage)).
//!
//! Two kinds of prim: exact cubic Bézier curves ([`bezier_prim`]: any matrix spline, each segment
//! converted to its Bézier control points exactly as `svg` does, the widths too, so that every
//! family of the memo reaches a USD renderer unchanged) and `linear` curves through tessellated
//! vertices ([`linear_prim`]). Points are `point3f` (USD's type for them: `f32`), widths `float`
//! with `vertex` interpolation, normals `normal3f`. Prims go under `/World`, the stage's default
//! prim, with the names given (made valid USD identifiers).

use super::error::UsdError;
use crate::formats::tokens::{UsdBasis, UsdWrap};
use crate::spline::{Curve, CurveError, bezier};
use glam::{DVec3, DVec4};
use openusd::gf;
use openusd::sdf::{self, ChildrenKey, FieldKey, SpecType, Specifier, Value, Variability};

/// One `BasisCurves` prim to write.
#[derive(Clone, Debug, PartialEq)]
pub struct PrimOut {
    /// The prim's name under `/World`.
    pub name: String,
    /// `cubic` (Bézier) or `linear`.
    linear: bool,
    counts: Vec<i32>,
    points: Vec<gf::Vec3f>,
    widths: Vec<f32>,
    normals: Option<Vec<gf::Vec3f>>,
}

fn f3(p: DVec3) -> gf::Vec3f {
    gf::Vec3f {
        x: p.x as f32,
        y: p.y as f32,
        z: p.z as f32,
    }
}

fn count(n: usize, name: &str) -> Result<i32, UsdError> {
    i32::try_from(n).map_err(|_| UsdError::Prim {
        at: format!("/World/{name}.curveVertexCounts"),
        problem: format!("a curve of {n} points is more than USD counts (an int)"),
    })
}

/// `curves` as exact cubic Bézier curves: each segment's four control points (the width too), the
/// end of one segment the start of the next, `3n + 1` points a curve of `n` segments.
/// Errors name the curve.
pub fn bezier_prim(name: &str, curves: &[Curve]) -> Result<PrimOut, UsdError> {
    let mut out = PrimOut {
        name: name.to_string(),
        linear: false,
        counts: Vec::with_capacity(curves.len()),
        points: Vec::new(),
        widths: Vec::new(),
        normals: None,
    };
    for (index, c) in curves.iter().enumerate() {
        let segments = bezier::curve_to_beziers(c).map_err(|e: CurveError| UsdError::Prim {
            at: format!("/World/{name}"),
            problem: format!("curve {index}: {e}"),
        })?;
        // One USD curve per run of segments that join: a basis that is not C0 leaves gaps, which
        // one Bézier curve would bridge with a segment of its own.
        for run in bezier::c0_runs(&segments) {
            let points = bezier::join(run);
            out.counts.push(count(points.len(), name)?);
            for p in points {
                out.points.push(f3(p.truncate()));
                out.widths.push(p.w as f32);
            }
        }
    }
    Ok(out)
}

/// Polylines as `linear` curves: each curve's vertices `(x, y, z, width)` in order, and optionally
/// a normal at each.
pub fn linear_prim(
    name: &str,
    curves: &[Vec<DVec4>],
    normals: Option<&[Vec<DVec3>]>,
) -> Result<PrimOut, UsdError> {
    let mut out = PrimOut {
        name: name.to_string(),
        linear: true,
        counts: Vec::with_capacity(curves.len()),
        points: Vec::new(),
        widths: Vec::new(),
        normals: normals.map(|_| Vec::new()),
    };
    for (c, v) in curves.iter().enumerate() {
        out.counts.push(count(v.len(), name)?);
        out.points.extend(v.iter().map(|p| f3(p.truncate())));
        out.widths.extend(v.iter().map(|p| p.w as f32));
        if let (Some(all), Some(ns)) = (out.normals.as_mut(), normals) {
            let n = ns
                .get(c)
                .filter(|n| n.len() == v.len())
                .ok_or_else(|| UsdError::Prim {
                    at: format!("/World/{name}.normals"),
                    problem: format!("curve {c}: not one normal per vertex"),
                })?;
            all.extend(n.iter().map(|&n| f3(n)));
        }
    }
    Ok(out)
}

/// One `BasisCurves` prim at `path`, its attributes and their values.
pub(super) fn write_prim(
    data: &mut sdf::Data,
    path: &sdf::Path,
    p: &PrimOut,
) -> Result<(), UsdError> {
    let mut properties = vec![
        "type",
        "basis",
        "wrap",
        "curveVertexCounts",
        "points",
        "widths",
    ];
    if p.normals.is_some() {
        properties.push("normals");
    }
    let spec = data.create_spec(path.clone(), SpecType::Prim);
    spec.add(FieldKey::Specifier, Value::Specifier(Specifier::Def));
    spec.add(FieldKey::TypeName, Value::Token("BasisCurves".into()));
    spec.add(
        ChildrenKey::PropertyChildren,
        Value::TokenVec(properties.iter().map(|&n| n.into()).collect()),
    );
    let mut attribute =
        |name: &str, ty: &str, value: Value, uniform: bool, interpolation: Option<&str>| {
            let at = path.append_property(name).map_err(UsdError::Write)?;
            let spec = data.create_spec(at, SpecType::Attribute);
            spec.add(FieldKey::TypeName, Value::Token(ty.into()));
            spec.add(FieldKey::Default, value);
            if uniform {
                spec.add(
                    FieldKey::Variability,
                    Value::Variability(Variability::Uniform),
                );
            }
            if let Some(i) = interpolation {
                spec.add("interpolation", Value::Token(i.into()));
            }
            Ok::<(), UsdError>(())
        };
    let ty = if p.linear { "linear" } else { "cubic" };
    attribute("type", "token", Value::Token(ty.into()), true, None)?;
    // Every curve is written in its exact Bézier form (a linear one ignores its basis), open.
    let basis = UsdBasis::Bezier.token();
    attribute("basis", "token", Value::Token(basis.into()), true, None)?;
    let wrap = UsdWrap::of(crate::spline::Ends::Open).token();
    attribute("wrap", "token", Value::Token(wrap.into()), true, None)?;
    let counts = Value::IntVec(p.counts.clone());
    attribute("curveVertexCounts", "int[]", counts, false, None)?;
    let points = Value::Vec3fVec(p.points.clone());
    attribute("points", "point3f[]", points, false, None)?;
    let widths = Value::FloatVec(p.widths.clone());
    attribute("widths", "float[]", widths, false, Some("vertex"))?;
    if let Some(n) = &p.normals {
        let normals = Value::Vec3fVec(n.clone());
        attribute("normals", "normal3f[]", normals, false, Some("vertex"))?;
    }
    Ok(())
}
