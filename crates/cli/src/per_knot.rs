//! `matrix --knots` and `analyze --knots`: each segment's matrix, and how the curve joins at each knot, for the curves of a knot file.
//!
//! A curve whose knots carry their own parameters has one matrix per segment, built from the
//! conditions of its two inner knots; one of a single basis has that basis's for every segment.
//! Both are printed the same way, so that a file can be checked before it is drawn.

use crate::{Failure, Outcome, bad, io, output};
use matspline::Curve;
use matspline::spline::per_knot;
use serde_json::{Value, json};

/// `matrix --knots FILE [--segment N]`: every segment's matrix (or segment `N`'s) of every curve.
pub fn matrices(curves: &[(Curve, String)], only: Option<usize>, as_json: bool) -> Outcome {
    let mut text = Vec::new();
    let mut objects = Vec::new();
    for (curve, origin) in curves {
        let bases = curve
            .segment_bases()
            .map_err(|e| bad(format!("{origin}: {e}")))?;
        let n = curve
            .segment_count()
            .map_err(|e| bad(format!("{origin}: {e}")))?;
        let segments: Vec<usize> = match only {
            Some(j) if j < n => vec![j],
            Some(_) => continue,
            None => (0..n).collect(),
        };
        let mut list = Vec::new();
        for j in segments {
            let b = bases.get(j);
            text.push(output::matrix_table(&format!("{origin}, segment {j}"), b));
            list.push(json!({"segment": j, "step": b.step(), "matrix": b.matrix()}));
        }
        objects.push(
            json!({"curve": origin, "per_knot": curve.conditions.is_some(), "segments": list}),
        );
    }
    if let Some(j) = only
        && objects.is_empty()
    {
        let most = curves
            .iter()
            .filter_map(|(c, _)| c.segment_count().ok())
            .max()
            .unwrap_or(0);
        return Err(bad(format!(
            "--segment {j}: no curve has it (the longest has {most} segments, numbered from 0)"
        )));
    }
    let out = if as_json {
        json!({"curves": objects}).to_string()
    } else {
        text.join("\n\n")
    };
    io::say(&out)
}

/// `analyze --knots FILE`: at each knot where two segments of a curve meet, whether they are C0,
/// C1 and G1 (and its ratio), and the first knot where each fails.
pub fn joints(curves: &[(Curve, String)], as_json: bool) -> Outcome {
    let (text, objects) = joints_report(curves)?;
    let out = if as_json {
        serde_json::to_string_pretty(&json!({"curves": objects}))
            .map_err(|e| Failure::Other(e.to_string()))?
    } else {
        text.join("\n\n")
    };
    io::say(&out)
}

/// What [`joints`] prints, one curve at a time: each curve's table as text and as JSON (what
/// `matspline edit`'s analysis panel shows, so that it says what `analyze --knots` says).
pub fn joints_report(curves: &[(Curve, String)]) -> Result<(Vec<String>, Vec<Value>), Failure> {
    let mut text = Vec::new();
    let mut objects = Vec::new();
    for (curve, origin) in curves {
        let joints = per_knot::joints(curve).map_err(|e| bad(format!("{origin}: {e}")))?;
        let first =
            |fails: fn(&per_knot::Joint) -> bool| joints.iter().find(|j| fails(j)).map(|j| j.knot);
        let (c0, c1, g1) = (
            first(|j| !j.c0),
            first(|j| !j.c1),
            first(|j| j.g1.is_none()),
        );
        let kind = if curve.conditions.is_some() {
            "knots with their own parameters"
        } else {
            "one basis"
        };
        let mut lines = vec![
            format!(
                "# {origin} ({kind}, {} ends): the segments' joints",
                curve.ends
            ),
            format!(
                "{:>6}  {:<3}  {:<3}  {:<3}  ratio",
                "knot", "C0", "C1", "G1"
            ),
        ];
        let yes = |b: bool| if b { "yes" } else { "no" };
        for j in &joints {
            lines.push(format!(
                "{:>6}  {:<3}  {:<3}  {:<3}  {}",
                j.knot,
                yes(j.c0),
                yes(j.c1),
                yes(j.g1.is_some()),
                j.g1.map_or("-".to_string(), |r| format!("{r:?}"))
            ));
        }
        let verdict = |name: &str, at: Option<usize>| match at {
            None => format!("{name} at every joint"),
            Some(k) => format!("{name} fails first at knot {k}"),
        };
        lines.push(format!(
            "{}; {}; {}",
            verdict("C0", c0),
            verdict("C1", c1),
            verdict("G1", g1)
        ));
        text.push(lines.join("\n"));
        let list: Vec<Value> = joints
            .iter()
            .map(|j| json!({"knot": j.knot, "c0": j.c0, "c1": j.c1, "g1": j.g1.is_some(), "g1_ratio": j.g1}))
            .collect();
        objects.push(json!({
            "curve": origin,
            "per_knot": curve.conditions.is_some(),
            "ends": curve.ends.name(),
            "joints": list,
            "c0": c0.is_none(),
            "c1": c1.is_none(),
            "g1": g1.is_none(),
            "c0_fails_at": c0,
            "c1_fails_at": c1,
            "g1_fails_at": g1,
        }));
    }
    Ok((text, objects))
}
