//! USD out: curves written as `BasisCurves` prims of a new stage, as `.usda` text with openusd's writer.
//!
//! Two kinds of prim: exact cubic Bézier curves ([`bezier_prim`]: any matrix spline, each segment
//! converted to its Bézier control points exactly as `svg` does, the widths too, so that every
//! family of the memo reaches a USD renderer unchanged) and `linear` curves through tessellated
//! vertices ([`linear_prim`]). Points are `point3f` (USD's type for them: `f32`), widths `float`
//! with `vertex` interpolation, normals `normal3f`. Prims go under `/World`, the stage's default
//! prim, with the names given (made valid USD identifiers).
//!
//! Text only: openusd 0.6's binary (`.usdc`) writer makes files that Pixar's own library (usd-core
//! 26.11) refuses to open ("Invalid children found in primChildren field", even for the crate's own
//! example), so a `.usdc` is not written at all; Pixar's `usdcat x.usda -o x.usdc` converts.

mod colour_out;

use super::error::UsdError;
use crate::formats::tokens::{UsdBasis, UsdWrap};
use crate::spline::{Curve, CurveError, bezier};
use glam::{DVec3, DVec4};
use openusd::gf;
use openusd::sdf::{self, ChildrenKey, FieldKey, SpecType, Specifier, Value, Variability};

/// Why a `.usdc` is not written (see the module's documentation).
pub const NO_USDC: &str = "matspline writes USD as .usda text: openusd 0.6's .usdc writer makes \
                           files that Pixar's USD refuses to open (convert with Pixar's `usdcat \
                           x.usda -o x.usdc`)";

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
    /// `primvars:displayColor` and `displayOpacity` ([`PrimOut::with_colours`]).
    colours: Option<colour_out::ColoursOut>,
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
        colours: None,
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

/// A valid USD prim name from `name`: letters, digits and `_`, not starting with a digit.
fn identifier(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, '_');
    }
    s
}

/// A new stage holding `prims` under `/World`, as the text of a `.usda` file.
pub fn stage_usda(prims: &[PrimOut]) -> Result<String, UsdError> {
    let fail = UsdError::Write;
    let names = unique_names(prims);
    let mut data = sdf::Data::new();
    let root = data.create_spec(sdf::Path::abs_root(), SpecType::PseudoRoot);
    root.add(
        ChildrenKey::PrimChildren,
        Value::TokenVec(vec!["World".into()]),
    );
    root.add(FieldKey::DefaultPrim, Value::Token("World".into()));
    root.add(
        FieldKey::Documentation,
        Value::String("Written by matspline".into()),
    );
    let world = sdf::path("/World").map_err(fail)?;
    let spec = data.create_spec(world.clone(), SpecType::Prim);
    spec.add(FieldKey::Specifier, Value::Specifier(Specifier::Def));
    spec.add(FieldKey::TypeName, Value::Token("Xform".into()));
    spec.add(
        ChildrenKey::PrimChildren,
        Value::TokenVec(names.iter().map(|n| n.as_str().into()).collect()),
    );
    for (p, name) in prims.iter().zip(&names) {
        let path = world.append_path(name.as_str()).map_err(fail)?;
        write_prim(&mut data, &path, p)?;
    }
    openusd::usda::TextWriter::write_to_string(&data).map_err(fail)
}

/// The prims' names as valid USD identifiers, a repeated one numbered (`strokes`, `strokes_1`).
fn unique_names(prims: &[PrimOut]) -> Vec<String> {
    let mut names: Vec<String> = Vec::with_capacity(prims.len());
    for p in prims {
        let base = identifier(&p.name);
        let mut name = base.clone();
        let mut k = 1;
        while names.contains(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        names.push(name);
    }
    names
}

/// One `BasisCurves` prim at `path`, its attributes and their values.
fn write_prim(data: &mut sdf::Data, path: &sdf::Path, p: &PrimOut) -> Result<(), UsdError> {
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
    if let Some(c) = &p.colours {
        for (name, ty, value, interpolation) in c.attributes() {
            attribute(name, ty, value, false, Some(interpolation))?;
        }
    }
    Ok(())
}
