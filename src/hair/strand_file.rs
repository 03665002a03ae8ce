//! Strand files ([`StrandFile`]): a USD stage, a `.hair` file, the USD-like JSON layout or a knot file, read into curves and then a [`Groom`].
//!
//! [`load`] reads a USD stage (feature `usd`: [`crate::formats::usd`]), Cem Yuksel's `.hair`
//! ([`crate::formats::hair_file`]), or a strand file in either of two JSON or CSV layouts:
//!
//! - The crate's JSON or CSV knot files, `{"curves": [{"knots": …, "widths": …, "basis": …,
//!   "ends": …}]}` ([`crate::formats::knot_file`]).
//! - A USD-like layout (the arrays of USD's `BasisCurves` schema, as JSON):
//!   `{"curveVertexCounts": [n₀, n₁, …], "points": [[x, y, z], …], "widths": …}` with the optional
//!   keys `normals` (one `[x, y, z]` per point), `basis` (a spec string, or USD's `bspline`,
//!   `catmullRom`, `bezier`) and `wrap` (USD's `nonperiodic`, `pinned`, `periodic`, our `open`,
//!   `pinned`, `closed`). `widths` is a single number or one-element array (USD's `constant`),
//!   one number per curve (`uniform`) or one per point (`vertex`); without it every width is 1, as in
//!   knot files. Points are consumed curve after curve, so the counts must add up to the points.

use super::groom::Groom;
use crate::formats::Triangles;
use crate::formats::error::field;
use crate::formats::json::{json_number, strict_json};
use crate::formats::knot_file::{self, FileCurve, Format, KnotFileError, Problem};
use crate::formats::tokens::{UsdBasis, UsdWrap};
use crate::formats::{Colour, NO_COLOUR};
use crate::spline::spec::Parsed;
use crate::spline::{Basis, Curve, Ends};
use glam::DVec3;
use serde_json::{Map, Value};
use std::path::Path;

/// A strand file as read: curves as knot files give them, and the normals where the file has them.
#[derive(Clone, Debug, PartialEq)]
pub struct StrandFile {
    /// The curves, with whatever basis and ends the file names.
    pub curves: Vec<FileCurve>,
    /// One normal per knot of each curve (USD-like files only).
    pub normals: Option<Vec<Vec<DVec3>>>,
    /// Meshes that hide the strands (USD stages' `Mesh` prims).
    pub meshes: Vec<Triangles>,
}

/// Reads a strand file: a USD stage (`.usd`, `.usda`, `.usdc`, `.usdz`, with the `usd` feature:
/// its curves in world space, [`crate::formats::usd`]), Cem Yuksel's `.hair`
/// ([`crate::formats::hair_file`]: a curve through each strand's points, its thickness as the
/// width), the USD-like JSON layout where the object has `curveVertexCounts`, else a knot file
/// ([`knot_file::parse`]); at most [`crate::formats::READ_LIMIT`] bytes.
pub fn load(path: &Path) -> Result<StrandFile, KnotFileError> {
    load_limited(path, crate::formats::READ_LIMIT)
}

/// [`load`], reading at most `limit` bytes.
pub fn load_limited(path: &Path, limit: u64) -> Result<StrandFile, KnotFileError> {
    load_with(path, limit, &crate::formats::UsdOptions::default())
}

/// [`load_limited`], and for a USD stage the prims and time of `usd`.
pub fn load_with(
    path: &Path,
    limit: u64,
    usd: &crate::formats::UsdOptions,
) -> Result<StrandFile, KnotFileError> {
    let fail = |problem| KnotFileError {
        path: path.display().to_string(),
        problem,
    };
    if crate::formats::is_usd(path) {
        let file = knot_file::usd_curves(path, limit, usd).map_err(fail)?;
        return Ok(StrandFile {
            curves: file.curves,
            normals: file.normals,
            meshes: file.meshes,
        });
    }
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("hair"))
    {
        let file = crate::formats::hair_file::load_limited(path, limit)
            .map_err(|e| fail(Problem::Hair(e)))?;
        let curves = file
            .strands
            .iter()
            .enumerate()
            .map(|(i, s)| FileCurve {
                knots: s.knots(),
                basis: None,
                ends: None,
                origin: format!("strand {i}"),
                ..FileCurve::default()
            })
            .collect();
        return Ok(StrandFile {
            curves,
            normals: None,
            meshes: Vec::new(),
        });
    }
    let text = crate::formats::read_text(path, limit).map_err(fail)?;
    parse(&text, Format::guess(path, &text)).map_err(fail)
}

/// Parses the text of a strand file (see [`load`]).
///
/// ```
/// use matspline::hair::parse;
/// use matspline::formats::knot_file::Format;
/// use matspline::{Basis, Ends};
///
/// // The USD-like layout: two strands of two and three points, a width per curve.
/// let text = r#"{"curveVertexCounts": [2, 3],
///                "points": [[0,0,0], [0,1,0], [1,0,0], [1,1,0], [1,2,0]],
///                "widths": [0.5, 0.25], "basis": "catmullRom", "wrap": "pinned"}"#;
/// let file = parse(text, Format::Json)?;
/// assert_eq!(file.curves.len(), 2);
/// assert_eq!(file.curves[1].knots[2].w, 0.25);
/// assert_eq!(file.curves[0].basis, Some(Basis::catmull_rom()));
/// assert_eq!(file.curves[0].ends, Some(Ends::Pinned));
/// let default = matspline::spline::spec::parse_family("bspline")?;
/// let groom = file.into_groom(&default, Ends::Open)?;
/// assert_eq!(groom.strands.len(), 2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn parse(text: &str, format: Format) -> Result<StrandFile, Problem> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if format == Format::Json
        && let Value::Object(top) = strict_json(text)?
        && top.contains_key("curveVertexCounts")
    {
        return parse_usd(&top);
    }
    Ok(StrandFile {
        curves: knot_file::parse(text, format)?,
        normals: None,
        meshes: Vec::new(),
    })
}

const USD_KEYS: [&str; 6] = [
    "curveVertexCounts",
    "points",
    "widths",
    "normals",
    "basis",
    "wrap",
];

/// An array of exactly three finite numbers at `at`.
fn vec3(v: &Value, at: &str) -> Result<DVec3, Problem> {
    let Value::Array(xs) = v else {
        return Err(field(
            at,
            "expected a point, an array of 3 numbers (x, y, z)",
        ));
    };
    if xs.len() != 3 {
        return Err(field(
            at,
            format!("a point has 3 numbers (x, y, z), found {}", xs.len()),
        ));
    }
    let mut p = [0.0; 3];
    for (k, x) in xs.iter().enumerate() {
        p[k] = json_number(x, &format!("{at}[{k}]"))?;
    }
    Ok(DVec3::from_array(p))
}

fn array<'a>(top: &'a Map<String, Value>, key: &str) -> Result<Option<&'a Vec<Value>>, Problem> {
    match top.get(key) {
        None => Ok(None),
        Some(Value::Array(a)) => Ok(Some(a)),
        Some(_) => Err(field(key, "expected an array")),
    }
}

/// A width at `at`: finite and not negative.
fn width(v: &Value, at: &str) -> Result<f64, Problem> {
    let w = json_number(v, at)?;
    if w < 0.0 {
        return Err(field(at, format!("a width cannot be negative, found {w}")));
    }
    Ok(w)
}

fn parse_usd(top: &Map<String, Value>) -> Result<StrandFile, Problem> {
    if let Some(k) = top.keys().find(|k| !USD_KEYS.contains(&k.as_str())) {
        return Err(field(
            k.as_str(),
            format!(
                "unknown key; a USD-style strand file has {}",
                USD_KEYS.join(", ")
            ),
        ));
    }
    let counts = usd_counts(top)?;
    let points = array(top, "points")?
        .ok_or_else(|| field("points", "missing; a USD-style strand file needs `points`"))?
        .iter()
        .enumerate()
        .map(|(n, p)| vec3(p, &format!("points[{n}]")))
        .collect::<Result<Vec<DVec3>, _>>()?;
    // Counts come from the file: summed with checks, so that a count near u64::MAX is an error
    // that says so, not a wrapped sum.
    let total = counts.iter().try_fold(0u64, |sum, &c| sum.checked_add(c));
    if total != Some(points.len() as u64) {
        let said = total.map_or("more than 18446744073709551615".into(), |t| t.to_string());
        return Err(field(
            "curveVertexCounts",
            format!(
                "the counts add up to {said} points, but `points` has {}",
                points.len()
            ),
        ));
    }
    let per_point = usd_widths(top, &counts, points.len())?;
    let normals = usd_normals(top, points.len())?;
    let (basis, ends) = usd_basis_and_wrap(top)?;
    if points.is_empty() {
        return Err(Problem::Empty);
    }
    let mut curves = Vec::with_capacity(counts.len());
    let mut curve_normals = normals.as_ref().map(|_| Vec::with_capacity(counts.len()));
    let mut first = 0;
    for (n, &c) in counts.iter().enumerate() {
        let range = first..first + c as usize;
        first = range.end;
        curves.push(FileCurve {
            knots: points[range.clone()]
                .iter()
                .zip(&per_point[range.clone()])
                .map(|(p, &w)| p.extend(w))
                .collect(),
            basis,
            ends,
            origin: format!("curveVertexCounts[{n}]"),
            ..FileCurve::default()
        });
        if let (Some(out), Some(ns)) = (&mut curve_normals, &normals) {
            out.push(ns[range].to_vec());
        }
    }
    Ok(StrandFile {
        curves,
        normals: curve_normals,
        meshes: Vec::new(),
    })
}

/// `curveVertexCounts`: whole numbers of points, at least 1 each.
fn usd_counts(top: &Map<String, Value>) -> Result<Vec<u64>, Problem> {
    array(top, "curveVertexCounts")?
        .ok_or_else(|| field("curveVertexCounts", "expected an array"))?
        .iter()
        .enumerate()
        .map(|(n, c)| match c.as_u64() {
            Some(c) if c >= 1 => Ok(c),
            _ => Err(field(
                format!("curveVertexCounts[{n}]"),
                format!("expected a whole number of points, at least 1, found {c}"),
            )),
        })
        .collect()
}

/// One width per point from `widths`: one per point (USD's `vertex`), per curve (`uniform`) or
/// for all (`constant`); 1 where there is none.
fn usd_widths(
    top: &Map<String, Value>,
    counts: &[u64],
    points: usize,
) -> Result<Vec<f64>, Problem> {
    Ok(match top.get("widths") {
        None => vec![1.0; points],
        Some(Value::Array(ws)) => {
            let ws = ws
                .iter()
                .enumerate()
                .map(|(n, w)| width(w, &format!("widths[{n}]")))
                .collect::<Result<Vec<f64>, _>>()?;
            if ws.len() == points {
                ws
            } else if ws.len() == 1 {
                vec![ws[0]; points]
            } else if ws.len() == counts.len() {
                counts
                    .iter()
                    .zip(&ws)
                    .flat_map(|(&c, &w)| std::iter::repeat_n(w, c as usize))
                    .collect()
            } else {
                return Err(field(
                    "widths",
                    format!(
                        "{} widths for {} curves of {points} points; give one per point, one per curve or one for all",
                        ws.len(),
                        counts.len(),
                    ),
                ));
            }
        }
        Some(v @ Value::Number(_)) => vec![width(v, "widths")?; points],
        Some(_) => {
            return Err(field("widths", "expected a number or an array of numbers"));
        }
    })
}

/// `normals`, one per point, where the file has them.
fn usd_normals(top: &Map<String, Value>, points: usize) -> Result<Option<Vec<DVec3>>, Problem> {
    array(top, "normals")?
        .map(|ns| {
            if ns.len() != points {
                return Err(field(
                    "normals",
                    format!(
                        "{} normals for {points} points; give one per point",
                        ns.len()
                    ),
                ));
            }
            ns.iter()
                .enumerate()
                .map(|(n, v)| vec3(v, &format!("normals[{n}]")))
                .collect::<Result<Vec<DVec3>, _>>()
        })
        .transpose()
}

/// `basis` (USD's tokens, or a spec string) and `wrap` (USD's tokens, or our end modes), read
/// with the USD reader's table: a pinned Bézier curve is a nonperiodic one, as USD defines it.
fn usd_basis_and_wrap(top: &Map<String, Value>) -> Result<(Option<Basis>, Option<Ends>), Problem> {
    let text = |key: &str| -> Result<Option<&str>, Problem> {
        match top.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.as_str())),
            Some(_) => Err(field(key, "expected a string")),
        }
    };
    let basis = text("basis")?
        .map(|s| match UsdBasis::from_token(s) {
            Some(b) => Ok(b.basis()),
            None => s.parse::<Basis>().map_err(|e| knot_file::Problem::Spline {
                at: "basis".into(),
                source: e.into(),
            }),
        })
        .transpose()?;
    let ends = text("wrap")?
        .map(|s| match (UsdWrap::from_token(s), s) {
            // The basis USD's `pinned` is read against: the file's, where it is one of USD's.
            // Pinned is read against the file's basis; without one, the groom's default is
            // given later, and pinned stays pinned (a Bézier default pins its ends anyway).
            (Some(w), _) => Ok(match &basis {
                Some(b) => w.ends_for(b),
                None => w.ends_for(&Basis::bspline()),
            }),
            (None, "open") => Ok(Ends::Open),
            (None, "closed") => Ok(Ends::Closed),
            (None, other) => Err(field(
                "wrap",
                format!(
                    "unknown wrap `{other}`: expected nonperiodic, pinned or periodic (or open, pinned, closed)"
                ),
            )),
        })
        .transpose()?;
    Ok((basis, ends))
}

impl StrandFile {
    /// The groom: every curve gets its own basis and ends or else `basis` (a parsed spec, whose
    /// family per-knot parameters vary: [`FileCurve::into_curve`]) and `ends`; a curve without
    /// segments is an error naming it (`curves[3]`, `curveVertexCounts[3]`).
    pub fn into_groom(self, basis: &Parsed, ends: Ends) -> Result<Groom, Problem> {
        let mut strands = Vec::with_capacity(self.curves.len());
        let coloured = self.curves.iter().any(|c| c.colour.is_some());
        let mut colours = Vec::with_capacity(if coloured { self.curves.len() } else { 0 });
        for fc in self.curves {
            let origin = fc.origin.clone();
            let colour = fc.colour.clone();
            let curve = fc.into_curve(Some(basis), ends)?;
            curve
                .segment_count()
                .map_err(|e| crate::formats::error::refused(origin.as_str(), e))?;
            if coloured {
                // A strand without a colour among coloured ones is grey, as USD viewers draw it.
                let colour = colour.unwrap_or(Colour::Curve(NO_COLOUR));
                colours.push(colour.curve_like(&curve).ok_or_else(|| {
                    crate::formats::error::field(
                        origin.as_str(),
                        format!(
                            "its colour has not one value per knot ({} knots)",
                            curve.knots.len()
                        ),
                    )
                })?);
            }
            strands.push(curve);
        }
        let normals = self.normals.map(|ns| {
            strands
                .iter()
                .zip(ns)
                .map(|(c, n)| Curve {
                    knots: n.into_iter().map(|v| v.extend(0.0)).collect(),
                    basis: c.basis,
                    ends: c.ends,
                    conditions: c.conditions.clone(),
                })
                .collect()
        });
        Ok(Groom {
            strands,
            normals,
            colours: coloured.then_some(colours),
            head: None,
            meshes: self.meshes,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec4;

    #[test]
    fn usd_layout_with_widths_per_point_curve_or_constant() {
        let text = r#"{"curveVertexCounts": [2, 3], "points": [[0,0,0],[0,1,0],[1,0,0],[1,1,0],[1,2,0]],
            "widths": [0.5, 0.25], "basis": "catmullRom", "wrap": "pinned"}"#;
        let f = parse(text, Format::Json).unwrap();
        assert_eq!(f.curves.len(), 2);
        assert_eq!(f.curves[1].knots[2], DVec4::new(1.0, 2.0, 0.0, 0.25));
        assert_eq!(f.curves[0].knots[1].w, 0.5);
        assert_eq!(f.curves[0].basis, Some(Basis::catmull_rom()));
        assert_eq!(f.curves[0].ends, Some(Ends::Pinned));
        let constant = r#"{"curveVertexCounts": [2], "points": [[0,0,0],[0,1,0]], "widths": 0.1}"#;
        assert!(
            parse(constant, Format::Json).unwrap().curves[0]
                .knots
                .iter()
                .all(|k| k.w == 0.1)
        );
        let vertex = r#"{"curveVertexCounts": [2], "points": [[0,0,0],[0,1,0]], "widths": [3, 4],
            "normals": [[0,0,1],[0,0,1]]}"#;
        let f = parse(vertex, Format::Json).unwrap();
        assert_eq!(f.curves[0].knots[1].w, 4.0);
        assert_eq!(f.normals.unwrap()[0][1], DVec3::Z);
        let g = parse(vertex, Format::Json)
            .unwrap()
            .into_groom(
                &crate::spline::spec::parse_family("bspline").unwrap(),
                Ends::Pinned,
            )
            .unwrap();
        assert_eq!(
            g.normals.unwrap()[0].knots[0],
            DVec4::new(0.0, 0.0, 1.0, 0.0)
        );
    }

    #[test]
    fn knot_files_are_strand_files_too() {
        let f = parse(
            r#"{"curves": [{"knots": [[0,0,0],[1,1,1]], "widths": [2, 1]}]}"#,
            Format::Json,
        )
        .unwrap();
        assert_eq!(f.curves[0].knots[0].w, 2.0);
        assert!(f.normals.is_none());
        assert_eq!(
            parse("0,0,0,1\n1,1,1,0.5\n", Format::Csv).unwrap().curves[0].knots[1].w,
            0.5
        );
    }

    #[test]
    fn usd_errors_name_the_field_and_index() {
        let bad = |t: &str| parse(t, Format::Json).unwrap_err().to_string();
        let p2 = r#""points": [[0,0,0],[0,1,0]]"#;
        assert!(
            bad(&format!(r#"{{"curveVertexCounts": [2, 1], {p2}}}"#))
                .contains("curveVertexCounts: the counts add up to 3 points, but `points` has 2")
        );
        assert!(
            bad(&format!(r#"{{"curveVertexCounts": [2.5], {p2}}}"#))
                .starts_with("curveVertexCounts[0]: expected a whole number")
        );
        assert!(bad(&format!(r#"{{"curveVertexCounts": [-2], {p2}}}"#)).contains("[0]"));
        assert!(
            bad(r#"{"curveVertexCounts": [2], "points": [[0,0,0],[0,1]]}"#)
                .starts_with("points[1]: a point has 3 numbers")
        );
        assert!(
            bad(r#"{"curveVertexCounts": [2], "points": [[0,0,0],[0,"y",0]]}"#)
                .starts_with("points[1][1]: expected a number")
        );
        assert!(
            bad(&format!(
                r#"{{"curveVertexCounts": [2], {p2}, "widths": [1, 2, 3]}}"#
            ))
            .starts_with("widths: 3 widths for 1 curves of 2 points")
        );
        assert!(
            bad(&format!(
                r#"{{"curveVertexCounts": [2], {p2}, "widths": [1, -2]}}"#
            ))
            .starts_with("widths[1]: a width cannot be negative")
        );
        assert!(
            bad(&format!(
                r#"{{"curveVertexCounts": [2], {p2}, "normals": [[0,0,1]]}}"#
            ))
            .starts_with("normals: 1 normals for 2 points")
        );
        assert!(
            bad(&format!(
                r#"{{"curveVertexCounts": [2], {p2}, "wrap": "loop"}}"#
            ))
            .starts_with("wrap: unknown wrap `loop`")
        );
        assert!(
            bad(&format!(
                r#"{{"curveVertexCounts": [2], {p2}, "basis": "nurbs"}}"#
            ))
            .starts_with("basis:")
        );
        assert!(
            bad(&format!(
                r#"{{"curveVertexCounts": [2], {p2}, "type": "cubic"}}"#
            ))
            .starts_with("type: unknown key")
        );
        assert!(bad(r#"{"curveVertexCounts": [2]}"#).starts_with("points: missing"));
        assert!(
            bad(r#"{"curveVertexCounts": [2], "points": [[0,0,0],[0,1,1e999]]}"#)
                .contains("line 1")
        );
        let twice = bad(&format!(
            r#"{{"curveVertexCounts": [2], {p2}, "widths": 1, "widths": 2}}"#
        ));
        assert!(twice.contains("`widths` appears twice"), "{twice}");
        assert!(matches!(
            parse(r#"{"curveVertexCounts": [], "points": []}"#, Format::Json),
            Err(Problem::Empty)
        ));
        // A curve too short for its ends is named by its index.
        let short = parse(
            r#"{"curveVertexCounts": [2, 1], "points": [[0,0,0],[0,1,0],[1,1,1]]}"#,
            Format::Json,
        )
        .unwrap()
        .into_groom(
            &crate::spline::spec::parse_family("catmull-rom").unwrap(),
            Ends::Pinned,
        )
        .unwrap_err()
        .to_string();
        assert!(
            short.starts_with("curveVertexCounts[1]: pinned curves need at least 2 knots"),
            "{short}"
        );
    }
}
