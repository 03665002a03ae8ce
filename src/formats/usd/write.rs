//! USD out: curves as `BasisCurves` prims ([`PrimOut`]) for a new stage (written by [`stage`](super::stage)).
//!
//! Two kinds of prim: exact cubic Bézier curves ([`bezier_prim`]: any matrix spline, each segment
//! converted to its Bézier control points exactly as `svg` does, the widths too, so that every
//! family of the memo reaches a USD renderer unchanged) and `linear` curves through tessellated
//! vertices ([`linear_prim`]). Points are `point3f` (USD's type for them: `f32`), widths `float`
//! with `vertex` interpolation, normals `normal3f`. Prims go under `/World`, the stage's default
//! prim, with the names given (made valid USD identifiers).
//!
//! Widths are never negative: a Bézier control width, or a tessellated vertex's width, below 0 is
//! written as 0. (A family that overshoots, such as Catmull-Rom through widths
//! `[0.1, 0.1, 0.05, 1.0]`, has control widths below 0 where its own width stays above, and even
//! its own width can dip below 0; USD forbids negative widths, so the stage gets 0 there.) A
//! Bézier prim also carries matspline's round-trip record (`matspline:` custom attributes, see
//! [`super::record`]) of the curves exactly as given, unclamped: matspline reads them back from it,
//! other readers draw the Bézier. A `linear` prim has no `basis` (USD ignores it there, and
//! Pixar's own writer leaves it out).

mod colour_out;

use super::error::UsdError;
use super::record::{self, Record};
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
    /// matspline's record of the curves (Bézier prims only).
    record: Option<Record>,
    /// `primvars:displayColor` and `displayOpacity` ([`PrimOut::with_colours`]).
    colours: Option<colour_out::ColoursOut>,
}

impl PrimOut {
    /// The same prim without matspline's round-trip record: the exact Bézier alone, as another
    /// tool would write it (matspline then reads it as any USD reader does).
    pub fn without_record(self) -> PrimOut {
        PrimOut {
            record: None,
            ..self
        }
    }
}

impl PrimOut {
    pub(super) fn counts(&self) -> &[i32] {
        &self.counts
    }
    pub(super) fn points(&self) -> &[gf::Vec3f] {
        &self.points
    }
    pub(super) fn widths(&self) -> &[f32] {
        &self.widths
    }
}

/// A width as USD may have it: not negative (see the module's documentation).
fn width(w: f64) -> f32 {
    w.max(0.0) as f32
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

/// `curves` as exact cubic Bézier curves: each segment's four control points (the width too, 0
/// where it would be negative), the end of one segment the start of the next, `3n + 1` points a
/// curve of `n` segments; and matspline's round-trip record of `curves`. Errors name the curve.
pub fn bezier_prim(name: &str, curves: &[Curve]) -> Result<PrimOut, UsdError> {
    bezier_prim_with(name, curves, &[])
}

/// [`bezier_prim`], the record naming each curve's family by `families` (one spec per curve, as
/// knot files spell it: [`Parsed::to_spec`](crate::spline::spec::Parsed::to_spec); `None` where
/// it has none), or by none where `families` is empty.
pub fn bezier_prim_with(
    name: &str,
    curves: &[Curve],
    families: &[Option<String>],
) -> Result<PrimOut, UsdError> {
    let mut out = bezier_geometry(name, curves)?;
    out.record = Some(Record::of(&format!("/World/{name}"), curves, families)?);
    Ok(out)
}

/// The exact Bézier of `curves`, without a record: what a reader checks a record against.
pub(super) fn bezier_geometry(name: &str, curves: &[Curve]) -> Result<PrimOut, UsdError> {
    let mut out = PrimOut {
        name: name.to_string(),
        linear: false,
        counts: Vec::with_capacity(curves.len()),
        points: Vec::new(),
        widths: Vec::new(),
        normals: None,
        record: None,
        colours: None,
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
                out.widths.push(width(p.w));
            }
        }
    }
    Ok(out)
}

/// Polylines as `linear` curves: each curve's vertices `(x, y, z, width)` in order (a width below
/// 0 written as 0), and optionally a normal at each.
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
        record: None,
        colours: None,
    };
    for (c, v) in curves.iter().enumerate() {
        out.counts.push(count(v.len(), name)?);
        out.points.extend(v.iter().map(|p| f3(p.truncate())));
        out.widths.extend(v.iter().map(|p| width(p.w)));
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
    let mut properties = vec!["type"];
    if !p.linear {
        properties.push("basis");
    }
    properties.extend(["wrap", "curveVertexCounts", "points", "widths"]);
    if p.normals.is_some() {
        properties.push("normals");
    }
    if p.record.is_some() {
        properties.extend(record::NAMES);
    }
    if let Some(c) = &p.colours {
        properties.extend(c.properties());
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
            // matspline's own attributes are not the schema's: `custom`, as USD asks.
            if name.starts_with("matspline:") {
                spec.add(FieldKey::Custom, Value::Bool(true));
            }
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
    // Every cubic curve is written in its exact Bézier form, open; a linear one has no basis.
    if !p.linear {
        let basis = UsdBasis::Bezier.token();
        attribute("basis", "token", Value::Token(basis.into()), true, None)?;
    }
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
    if let Some(r) = &p.record {
        for (name, ty, value, uniform) in r.attributes() {
            attribute(name, ty, value, uniform, None)?;
        }
    }
    if let Some(c) = &p.colours {
        for (name, ty, value, interpolation) in c.attributes() {
            attribute(name, ty, value, false, Some(interpolation))?;
        }
    }
    Ok(())
}
