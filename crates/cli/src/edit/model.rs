//! The curves of the document being edited, as the library computes them: exact Bézier segments, matrices, analysis, locality, sweeps.
//!
//! The page draws only what these functions return: it holds no spline mathematics.

use super::api::BadRequest;
use crate::{output, per_knot};
use glam::DVec4;
use matspline::Curve;
use matspline::formats::Colour;
use matspline::formats::knot_file::{self, FileCurve, Format};
use matspline::spline::spec::{self, Parsed};
use matspline::spline::{Ends, analysis, bezier};
use serde_json::{Value, json};

/// The basis of a curve that names none: the one a new curve of the page starts with.
pub const DEFAULT_BASIS: &str = "catmull-rom";

/// How many samples of each basis function the plot gets, over t in [0, 1].
const PLOT_SAMPLES: usize = 64;

/// One curve of the document, built.
pub struct Built {
    /// The curve.
    pub curve: Curve,
    /// Where it is in the document (`curves[1]`).
    pub origin: String,
    /// Its basis as a spec string (its own family and values, or the matrix).
    pub spec: String,
    /// Its family and values, where the basis is a family's.
    pub family: Option<Parsed>,
    /// Its colour, where the document gives one.
    pub colour: Option<Colour>,
}

/// The document's curves, read by the knot-file reader itself (so that what the page edits is
/// exactly what every command reads), each checked to have segments.
pub fn build(document: &Value) -> Result<Vec<Built>, BadRequest> {
    let text = document.to_string();
    let file = knot_file::parse(&text, Format::Json)
        .map_err(|e| BadRequest::new(format!("document: {e}")))?;
    let default = spec::parse_family(DEFAULT_BASIS).map_err(BadRequest::new)?;
    file.into_iter().map(|fc| built(fc, &default)).collect()
}

fn built(fc: FileCurve, default: &Parsed) -> Result<Built, BadRequest> {
    let origin = fc.origin.clone();
    let colour = fc.colour.clone();
    let family = fc.family.clone().or(match fc.basis {
        Some(_) => None,
        None => Some(default.clone()),
    });
    let curve = fc
        .into_curve(Some(default), Ends::Open)
        .map_err(|e| BadRequest::new(format!("document: {e}")))?;
    curve
        .segment_count()
        .map_err(|e| BadRequest::new(format!("document: {origin}: {e}")))?;
    let spec = match &family {
        Some(f) => f.to_spec(),
        None => curve.basis.to_string(),
    };
    Ok(Built {
        curve,
        origin,
        spec,
        family,
        colour,
    })
}

fn point(v: DVec4) -> [f64; 4] {
    [v.x, v.y, v.z, v.w]
}

/// A curve's exact Bézier segments, each four control points `[x, y, z, w]`.
fn segments(c: &Built) -> Result<Vec<[[f64; 4]; 4]>, BadRequest> {
    let b = bezier::curve_to_beziers(&c.curve)
        .map_err(|e| BadRequest::new(format!("{}: {e}", c.origin)))?;
    Ok(b.iter().map(|s| s.map(point)).collect())
}

/// `POST /api/evaluate`: every curve's segments, control polygon, basis, analysis and joints.
pub fn evaluate(document: &Value) -> Result<Value, BadRequest> {
    let curves = build(document)?;
    let mut out = Vec::new();
    for c in &curves {
        out.push(curve_json(c)?);
    }
    Ok(json!({ "curves": out }))
}

fn curve_json(c: &Built) -> Result<Value, BadRequest> {
    let fail = |e: &dyn std::fmt::Display| BadRequest::new(format!("{}: {e}", c.origin));
    let polygon: Vec<[f64; 4]> = c
        .curve
        .control_points()
        .map_err(|e| fail(&e))?
        .into_iter()
        .map(point)
        .collect();
    // The spec's own basis, what `matspline analyze SPEC` analyses (a per-knot curve's segments
    // have matrices of their own: its joints say how they meet).
    let basis = match &c.family {
        Some(f) => f.basis().map_err(|e| fail(&e))?,
        None => c.curve.basis,
    };
    let a = analysis::analyze(&basis);
    let functions: Vec<[f64; 5]> = (0..=PLOT_SAMPLES)
        .map(|i| {
            let t = i as f64 / PLOT_SAMPLES as f64;
            let w = basis.weights(t);
            [t, w[0], w[1], w[2], w[3]]
        })
        .collect();
    let pair = [(c.curve.clone(), c.origin.clone())];
    let (text, joints) =
        per_knot::joints_report(&pair).map_err(|e| fail(&super::failure_text(e)))?;
    let params: Vec<Value> = match &c.family {
        Some(Parsed::Family(f)) => f.values().map(|(k, v)| json!([k, v])).collect(),
        _ => Vec::new(),
    };
    Ok(json!({
        "origin": c.origin,
        "spec": c.spec,
        "family": family_name(c),
        "params": params,
        "ends": c.curve.ends.name(),
        "per_knot": c.curve.conditions.is_some(),
        "segments": segments(c)?,
        "polygon": polygon,
        "matrix": basis.matrix(),
        "step": basis.step(),
        "analysis": a,
        "analysis_text": output::analysis_table(&a),
        "joints": joints.first(),
        "joints_text": text.join("\n\n"),
        "functions": functions,
    }))
}

fn family_name(c: &Built) -> &'static str {
    match &c.family {
        Some(Parsed::Family(f)) => f.name(),
        _ => "matrix",
    }
}

/// The document's `curves` array, or the bare array of points as one curve.
fn curve_object(document: &Value, k: usize) -> Result<Value, BadRequest> {
    let list = match document {
        Value::Object(o) => o.get("curves").and_then(Value::as_array).cloned(),
        Value::Array(points) => Some(vec![json!({ "knots": points })]),
        _ => None,
    }
    .ok_or_else(|| BadRequest::new("document: expected {\"curves\": [...]}"))?;
    list.get(k)
        .cloned()
        .ok_or_else(|| BadRequest::new(format!("curve {k}: the document has {}", list.len())))
}

/// `POST /api/locality`: the segments of curve `k` that knot `i` moves. Segments are linear in
/// the knots, so the segments a knot moves are those whose Bézier points weigh it by anything
/// but zero: the curve is converted with that knot at one and every other at zero.
pub fn locality(document: &Value, k: usize, i: usize) -> Result<Value, BadRequest> {
    let one = curve_object(document, k)?;
    let mut probe = build(&json!({ "curves": [one] }))?
        .pop()
        .ok_or_else(|| BadRequest::new(format!("curve {k}: no curve")))?;
    let m = probe.curve.knots.len();
    if i >= m {
        return Err(BadRequest::new(format!(
            "knot {i}: curve {k} has {m} knots, numbered from 0"
        )));
    }
    for (j, knot) in probe.curve.knots.iter_mut().enumerate() {
        *knot = if j == i { DVec4::ONE } else { DVec4::ZERO };
    }
    let moved: Vec<usize> = segments(&probe)?
        .iter()
        .enumerate()
        .filter(|(_, s)| s.iter().flatten().any(|x| x.abs() > 1e-12))
        .map(|(j, _)| j)
        .collect();
    let count = segments(&probe)?.len();
    Ok(json!({ "curve": k, "knot": i, "segments": moved, "of": count }))
}

/// `POST /api/sweep`: curve `k` with its family's `param` at `steps` values from `from` to `to`.
pub fn sweep(
    document: &Value,
    k: usize,
    param: &str,
    (from, to, steps): (f64, f64, usize),
) -> Result<Value, BadRequest> {
    if !(2..=64).contains(&steps) {
        return Err(BadRequest::new(format!(
            "steps: {steps} is not from 2 to 64"
        )));
    }
    let one = curve_object(document, k)?;
    let base = build(&json!({ "curves": [one.clone()] }))?
        .pop()
        .ok_or_else(|| BadRequest::new(format!("curve {k}: no curve")))?;
    let Some(Parsed::Family(family)) = &base.family else {
        return Err(BadRequest::new(format!(
            "curve {k}: a `matrix(…)` basis has no parameters to sweep"
        )));
    };
    let mut values = Vec::new();
    let mut curves = Vec::new();
    for s in 0..steps {
        let v = from + (to - from) * s as f64 / (steps - 1) as f64;
        let at = family
            .with(param, v)
            .map_err(|e| BadRequest::new(format!("param: {e}")))?;
        let mut c = one.clone();
        c["basis"] = json!(Parsed::Family(at).to_spec());
        let built = build(&json!({ "curves": [c] }))?;
        let b = built.first().ok_or_else(|| BadRequest::new("no curve"))?;
        values.push(v);
        curves.push(json!({ "value": v, "spec": b.spec, "segments": segments(b)? }));
    }
    Ok(json!({ "curve": k, "param": param, "values": values, "curves": curves }))
}

/// `GET /api/families`: every family of the spec table, its parameters, defaults and the range
/// of the page's slider for each, and the end modes.
pub fn families() -> Value {
    let list: Vec<Value> = spec::NAMES
        .iter()
        .filter_map(|name| match spec::parse_family(name) {
            Ok(Parsed::Family(f)) => Some(json!({
                "name": f.name(),
                "params": f.values().map(|(k, v)| {
                    let (lo, hi) = range(k);
                    json!({ "name": k, "default": v, "min": lo, "max": hi })
                }).collect::<Vec<_>>(),
            })),
            _ => None,
        })
        .collect();
    json!({ "families": list, "ends": ["open", "pinned", "closed"] })
}

/// The slider's range for a parameter: the memo's figures' values and a little beyond.
fn range(key: &str) -> (f64, f64) {
    match key {
        "tension" | "continuity" | "bias" | "g1" => (-1.0, 1.0),
        "b1" => (0.1, 4.0),
        "b2" | "g2" | "t" => (0.0, 4.0),
        "t1" | "t2" | "d1" | "d2" => (0.0, 2.0),
        "c" => (-0.5, 1.5),
        _ => (0.0, 1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(basis: &str) -> Value {
        json!({"curves": [{"knots": [[0,0],[1,2],[3,2],[4,0],[6,1],[7,3]], "basis": basis}]})
    }

    #[test]
    fn bspline_knot_moves_four_segments_at_most() {
        let l = locality(&doc("bspline"), 0, 3).unwrap();
        assert_eq!(l["segments"], json!([0, 1, 2]));
        let l = locality(&doc("bspline"), 0, 0).unwrap();
        assert_eq!(l["segments"], json!([0]));
        assert!(locality(&doc("bspline"), 0, 6).is_err());
    }

    #[test]
    fn evaluate_gives_what_analyze_gives() {
        let v = evaluate(&doc("cardinal(c=0.25)")).unwrap();
        let c = &v["curves"][0];
        assert_eq!(c["segments"].as_array().unwrap().len(), 3);
        let a = analysis::analyze(&spec::parse("cardinal(c=0.25)").unwrap());
        assert_eq!(c["analysis_text"], json!(output::analysis_table(&a)));
        assert_eq!(c["family"], "cardinal");
    }

    #[test]
    fn sweep_steps_the_parameter() {
        let s = sweep(&doc("cardinal"), 0, "c", (0.0, 1.0, 5)).unwrap();
        assert_eq!(s["values"], json!([0.0, 0.25, 0.5, 0.75, 1.0]));
        assert!(sweep(&doc("cardinal"), 0, "zz", (0.0, 1.0, 5)).is_err());
        assert!(sweep(&doc("cardinal"), 0, "c", (0.0, 1.0, 1)).is_err());
    }
}
