//! Scene files: a picture described in JSON, so that users can render their own without writing Rust.
//!
//! ```json
//! {
//!   "width": 900, "height": 600,          // pixels; defaults 800 × 600
//!   "background": "#ffffff",              // "#rrggbb", "#rrggbbaa" or [r, g, b(, a)] in 0..1
//!   "samples": 32,                        // samples per segment; default 32
//!   "tolerance": 0.25,                    // or: adaptive sampling within this many pixels
//!   "basis": "catmull-rom",               // default basis of curves that name none
//!   "ends": "open",                       // default end mode
//!   "columns": 2,                         // panels per row; default ⌈√panels⌉
//!   "ui_scale": 1,                        // size of text, dots and legends; default 1
//!   "panels": [{
//!     "title": "Bias",                    // optional
//!     "show": ["knots", "polygon", "frame"],   // any of these; default ["knots"]
//!     "curves": [{
//!       "knots": [[0, 0], [1, 2], [3, 2]],     // or "knot_file": "k.csv", relative to the scene
//!       "widths": [1, 1, 1],                   // optional, as in knot files
//!       "basis": "tspline(t1=0.25)", "ends": "pinned",
//!       "colour": "#2040a0", "line_width": 2.5, "dash": [8, 4],
//!       "label": "t1 = 0.25"                   // a legend entry
//!     }]
//!   }]
//! }
//! ```
//!
//! A scene with a single panel may put `title`, `show` and `curves` at the top level instead of
//! `panels`. A `knot_file` entry adds every curve of that file with the entry's style (and its
//! `basis`/`ends` for curves the file leaves open); an entry without a `colour` draws each curve
//! in the file's own colour where it has one (a knot file's `color`, a USD stage's
//! `displayColor` and `displayOpacity`; one per knot: the colour at the middle of the curve).
//! Unknown and repeated keys are errors, and every error names the field at fault, such as
//! `panels[0].curves[2].colour`.
//!
//! ```
//! use matspline::render::scene;
//! use std::path::Path;
//!
//! let text = r##"{"width": 640, "height": 360, "basis": "catmull-rom", "ends": "pinned",
//!                 "title": "One curve", "curves": [{"knots": [[0, 0], [1, 2], [3, 2], [4, 0]],
//!                                                  "colour": "#2040a0", "label": "CR"}]}"##;
//! let picture = scene::parse(text, Path::new("."))?;
//! assert_eq!((picture.width, picture.height), (640, 360));
//! assert_eq!(picture.panels.len(), 1);
//! assert_eq!(picture.panels[0].curves[0].label.as_deref(), Some("CR"));
//!
//! // Errors name the field at fault.
//! let bad = scene::parse(r#"{"curves": [{"knots": [[0, 0]], "colour": "blue"}]}"#, Path::new("."));
//! assert!(bad.unwrap_err().to_string().starts_with("curves[0].colour"));
//! # Ok::<(), matspline::formats::Problem>(())
//! ```

use crate::formats::error::{field, refused};
use crate::formats::json::{json_curve, json_number, strict_json};
use crate::formats::knot_file::{self, FileCurve, KnotFileError, Problem};
use crate::formats::{Colour, NO_COLOUR};
use crate::render::picture::{LineStyle, Panel, Picture, PlotCurve};
use crate::spline::Ends;
use serde_json::{Map, Value};
use std::path::Path;

/// A default palette for curves without a `colour`, in order.
pub const PALETTE: [[f32; 4]; 6] = [
    [0.12, 0.29, 0.66, 1.0],
    [0.80, 0.20, 0.15, 1.0],
    [0.15, 0.55, 0.30, 1.0],
    [0.85, 0.52, 0.10, 1.0],
    [0.45, 0.25, 0.62, 1.0],
    [0.10, 0.10, 0.10, 1.0],
];

/// Reads a scene file into a picture. Referenced knot files are read relative to its folder. The
/// scene and each knot file are read up to [`crate::formats::READ_LIMIT`] bytes.
pub fn load(path: &Path) -> Result<Picture, KnotFileError> {
    load_limited(path, crate::formats::READ_LIMIT)
}

/// [`load`], reading the scene and each knot file it names up to `limit` bytes.
pub fn load_limited(path: &Path, limit: u64) -> Result<Picture, KnotFileError> {
    let fail = |problem| KnotFileError {
        path: path.display().to_string(),
        problem,
    };
    let text = crate::formats::read_text(path, limit).map_err(fail)?;
    parse_limited(&text, path.parent().unwrap_or(Path::new(".")), limit).map_err(fail)
}

fn object<'a>(v: &'a Value, at: &str) -> Result<&'a Map<String, Value>, Problem> {
    v.as_object().ok_or_else(|| field(at, "expected an object"))
}

fn check_keys(obj: &Map<String, Value>, at: &str, allowed: &[&str]) -> Result<(), Problem> {
    match obj.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(k) => Err(field(
            join(at, k),
            format!("unknown key; expected one of {}", allowed.join(", ")),
        )),
        None => Ok(()),
    }
}

fn join(at: &str, key: &str) -> String {
    if at.is_empty() {
        key.to_string()
    } else {
        format!("{at}.{key}")
    }
}

fn string<'a>(
    obj: &'a Map<String, Value>,
    key: &str,
    at: &str,
) -> Result<Option<&'a str>, Problem> {
    match obj.get(key) {
        None => Ok(None),
        Some(Value::String(s)) => Ok(Some(s)),
        Some(_) => Err(field(join(at, key), "expected a string")),
    }
}

fn number(obj: &Map<String, Value>, key: &str, at: &str) -> Result<Option<f64>, Problem> {
    obj.get(key)
        .map(|v| json_number(v, &join(at, key)))
        .transpose()
}

fn size(
    obj: &Map<String, Value>,
    key: &str,
    at: &str,
    default: u32,
    range: (u32, u32),
) -> Result<u32, Problem> {
    match number(obj, key, at)? {
        None => Ok(default),
        Some(x) if x.fract() == 0.0 && x >= range.0 as f64 && x <= range.1 as f64 => Ok(x as u32),
        Some(x) => Err(field(
            join(at, key),
            format!("{x} is not a whole number from {} to {}", range.0, range.1),
        )),
    }
}

/// `"#rrggbb"`, `"#rrggbbaa"` or `[r, g, b]` / `[r, g, b, a]` in `[0, 1]`.
fn colour(v: &Value, at: &str) -> Result<[f32; 4], Problem> {
    let bad = || {
        field(
            at,
            r##"expected a colour: "#rrggbb", "#rrggbbaa" or [r, g, b(, a)] with components in 0..1"##,
        )
    };
    match v {
        Value::String(s) => {
            let hex = s.strip_prefix('#').ok_or_else(bad)?;
            if !(hex.len() == 6 || hex.len() == 8) || !hex.chars().all(|c| c.is_ascii_hexdigit()) {
                return Err(bad());
            }
            let byte = |i: usize| {
                u8::from_str_radix(&hex[i..i + 2], 16).expect("hex digits") as f32 / 255.0
            };
            Ok([
                byte(0),
                byte(2),
                byte(4),
                if hex.len() == 8 { byte(6) } else { 1.0 },
            ])
        }
        Value::Array(xs) if xs.len() == 3 || xs.len() == 4 => {
            let mut c = [1.0f32; 4];
            for (n, x) in xs.iter().enumerate() {
                let x = json_number(x, &format!("{at}[{n}]"))?;
                if !(0.0..=1.0).contains(&x) {
                    return Err(field(format!("{at}[{n}]"), "colour components lie in 0..1"));
                }
                c[n] = x as f32;
            }
            Ok(c)
        }
        _ => Err(bad()),
    }
}

struct Defaults {
    basis: Option<crate::spline::spec::Parsed>,
    ends: Ends,
    /// The most a referenced knot file is read.
    limit: u64,
}

const CURVE_STYLE_KEYS: [&str; 5] = ["colour", "line_width", "dash", "label", "knot_file"];

fn style(
    obj: &Map<String, Value>,
    at: &str,
    index: usize,
) -> Result<(LineStyle, Option<String>), Problem> {
    let colour = match obj.get("colour") {
        Some(v) => colour(v, &join(at, "colour"))?,
        None => PALETTE[index % PALETTE.len()],
    };
    let width = match number(obj, "line_width", at)? {
        None => 2.0,
        Some(w) if w > 0.0 && w <= 100.0 => w as f32,
        Some(w) => {
            return Err(field(
                join(at, "line_width"),
                format!("{w} is not a width from 0 to 100 pixels"),
            ));
        }
    };
    let dash = match obj.get("dash") {
        None => Vec::new(),
        Some(Value::Array(xs)) if xs.len() == 2 || xs.len() == 4 => {
            let d = xs
                .iter()
                .enumerate()
                .map(|(n, x)| {
                    let at = format!("{}[{n}]", join(at, "dash"));
                    match json_number(x, &at)? {
                        x if x >= 0.0 => Ok(x as f32),
                        _ => Err(field(at, "dash lengths are not negative")),
                    }
                })
                .collect::<Result<Vec<f32>, _>>()?;
            if d[0] <= 0.0 {
                return Err(field(
                    join(at, "dash"),
                    "the first dash must be longer than 0",
                ));
            }
            d
        }
        Some(_) => {
            return Err(field(
                join(at, "dash"),
                "expected [on, off] or [on, off, on, off] in pixels",
            ));
        }
    };
    let label = string(obj, "label", at)?.map(str::to_string);
    Ok((
        LineStyle {
            colour,
            width,
            dash,
        },
        label,
    ))
}

fn curves(
    value: &Value,
    at: &str,
    dir: &Path,
    defaults: &Defaults,
    count: &mut usize,
) -> Result<Vec<PlotCurve>, Problem> {
    let Value::Array(items) = value else {
        return Err(field(at, "expected an array of curves"));
    };
    let mut out = Vec::new();
    for (n, item) in items.iter().enumerate() {
        let at = format!("{at}[{n}]");
        let obj = object(item, &at)?;
        let (style, label) = style(obj, &at, *count)?;
        *count += 1;
        let file_curves: Vec<FileCurve> = match string(obj, "knot_file", &at)? {
            Some(file) => {
                check_keys(
                    obj,
                    &at,
                    &[
                        "knot_file",
                        "basis",
                        "ends",
                        "colour",
                        "line_width",
                        "dash",
                        "label",
                    ],
                )?;
                let own = json_curve(
                    &Value::Object(
                        obj.iter()
                            .filter(|(k, _)| *k == "basis" || *k == "ends")
                            .map(|(k, v)| (k.clone(), v.clone()))
                            .chain([("knots".to_string(), Value::Array(Vec::new()))])
                            .collect(),
                    ),
                    &at,
                    &[],
                )?;
                let mut loaded = knot_file::load_limited(&dir.join(file), defaults.limit)
                    .map_err(|e| field(join(&at, "knot_file"), e.to_string()))?;
                for c in &mut loaded {
                    if c.basis.is_none() {
                        c.basis = own.basis;
                        c.family = own.family.clone();
                    }
                    c.ends = c.ends.or(own.ends);
                }
                loaded
            }
            None => {
                if obj.contains_key("color") {
                    return Err(field(
                        join(&at, "color"),
                        "unknown key; a scene's curve is coloured by `colour`",
                    ));
                }
                vec![json_curve(item, &at, &CURVE_STYLE_KEYS)?]
            }
        };
        let own_colour = obj.contains_key("colour");
        for fc in file_curves {
            if fc.basis.is_none() && defaults.basis.is_none() {
                return Err(field(
                    &at,
                    "no basis: give the curve a `basis` or the scene a default `basis`",
                ));
            }
            let origin = fc.origin.clone();
            let file_colour = fc.colour.clone();
            let curve = fc.into_curve(defaults.basis.as_ref(), defaults.ends)?;
            // A knot file's own colour, where the scene gives the entry none.
            let mut style = style.clone();
            if let (false, Some(c)) = (own_colour, file_colour) {
                style.colour = line_colour(&c, &curve);
            }
            // A curve of the scene's own is named by its place; one of a knot file by its place there.
            curve.segment_count().map_err(|e| match origin == at {
                true => refused(&at, e),
                false => refused(format!("{at}: {origin}"), e),
            })?;
            out.push(PlotCurve {
                curve,
                style,
                label: label.clone(),
            });
        }
    }
    Ok(out)
}

/// The one colour a line is drawn in from a file's colour: the curve's, or for a colour per knot
/// the colour at the middle of the curve (the middle of its middle segment), clamped to `[0, 1]`.
fn line_colour(colour: &Colour, curve: &crate::spline::Curve) -> [f32; 4] {
    let c = match colour {
        Colour::Curve(c) => *c,
        Colour::Knots(_) => colour
            .curve_like(curve)
            .and_then(|cc| crate::spline::bezier::curve_to_beziers(&cc).ok())
            .and_then(|segments| {
                let [a, b, c, d] = *segments.get(segments.len() / 2)?;
                Some((a + 3.0 * b + 3.0 * c + d) / 8.0)
            })
            .unwrap_or(NO_COLOUR),
    };
    c.clamp(glam::DVec4::ZERO, glam::DVec4::ONE)
        .as_vec4()
        .to_array()
}

const SHOW: [&str; 3] = ["knots", "polygon", "frame"];

fn panel(
    obj: &Map<String, Value>,
    at: &str,
    dir: &Path,
    defaults: &Defaults,
    count: &mut usize,
) -> Result<Panel, Problem> {
    let show: Vec<&str> = match obj.get("show") {
        None => vec!["knots"],
        Some(Value::Array(xs)) => xs
            .iter()
            .enumerate()
            .map(|(n, x)| match x.as_str() {
                Some(s) if SHOW.contains(&s) => Ok(s),
                _ => Err(field(
                    format!("{}[{n}]", join(at, "show")),
                    format!("expected one of {}", SHOW.join(", ")),
                )),
            })
            .collect::<Result<_, _>>()?,
        Some(_) => {
            return Err(field(
                join(at, "show"),
                "expected an array such as [\"knots\", \"polygon\"]",
            ));
        }
    };
    let curves = match obj.get("curves") {
        Some(v) => curves(v, &join(at, "curves"), dir, defaults, count)?,
        None => return Err(field(at, "missing `curves`")),
    };
    Ok(Panel {
        rect: [0.0; 4],
        title: string(obj, "title", at)?.map(str::to_string),
        curves,
        show_knots: show.contains(&"knots"),
        show_polygon: show.contains(&"polygon"),
        frame: show.contains(&"frame"),
        ui_scale: 1.0,
    })
}

/// Parses the text of a scene file; `dir` is where its `knot_file`s are looked for.
pub fn parse(text: &str, dir: &Path) -> Result<Picture, Problem> {
    parse_limited(text, dir, crate::formats::READ_LIMIT)
}

/// [`parse`], reading each knot file it names up to `limit` bytes.
pub fn parse_limited(text: &str, dir: &Path, limit: u64) -> Result<Picture, Problem> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let value = strict_json(text)?;
    let top = object(&value, "the top level")?;
    const SCENE: [&str; 9] = [
        "width",
        "height",
        "background",
        "samples",
        "tolerance",
        "basis",
        "ends",
        "columns",
        "ui_scale",
    ];
    let single = !top.contains_key("panels");
    let mut allowed = SCENE.to_vec();
    allowed.extend(if single {
        ["title", "show", "curves"].as_slice()
    } else {
        ["panels"].as_slice()
    });
    check_keys(top, "", &allowed)?;
    let width = size(top, "width", "", 800, (16, 16384))?;
    let height = size(top, "height", "", 600, (16, 16384))?;
    let (samples, tolerance) = sampling(top)?;
    let background = match top.get("background") {
        Some(v) => colour(v, "background")?,
        None => [1.0; 4],
    };
    let defaults = defaults(top, limit)?;
    let mut panels = panels(top, single, dir, &defaults)?;
    grid(top, &mut panels, width, height)?;
    Ok(Picture {
        width,
        height,
        background,
        samples,
        tolerance,
        panels,
    })
}

/// `samples` per segment, or adaptive sampling within `tolerance` pixels (not both).
fn sampling(top: &Map<String, Value>) -> Result<(u32, Option<f32>), Problem> {
    let samples = size(top, "samples", "", 32, (1, 4096))?;
    let tolerance = match number(top, "tolerance", "")? {
        None => None,
        Some(t) if t > 0.0 && t <= 100.0 => Some(t as f32),
        Some(t) => {
            return Err(field(
                "tolerance",
                format!("{t} is not a tolerance from 0 to 100 pixels"),
            ));
        }
    };
    if tolerance.is_some() && top.contains_key("samples") {
        return Err(field(
            "tolerance",
            "give `samples` or `tolerance`, not both",
        ));
    }
    Ok((samples, tolerance))
}

/// The scene's default basis and ends, for curves that name none.
fn defaults(top: &Map<String, Value>, limit: u64) -> Result<Defaults, Problem> {
    Ok(Defaults {
        basis: string(top, "basis", "")?
            .map(|s| {
                let parsed =
                    crate::spline::spec::parse_family(s).map_err(|e| refused("basis", e))?;
                parsed.basis().map_err(|e| refused("basis", e))?;
                Ok::<_, Problem>(parsed)
            })
            .transpose()?,
        ends: string(top, "ends", "")?
            .map(|s| s.parse::<Ends>().map_err(|e| refused("ends", e)))
            .transpose()?
            .unwrap_or_default(),
        limit,
    })
}

/// The panels: the top level itself where the scene has one panel, else each of `panels`.
fn panels(
    top: &Map<String, Value>,
    single: bool,
    dir: &Path,
    defaults: &Defaults,
) -> Result<Vec<Panel>, Problem> {
    let mut count = 0;
    if single {
        return Ok(vec![panel(top, "", dir, defaults, &mut count)?]);
    }
    let Some(Value::Array(items)) = top.get("panels") else {
        return Err(field("panels", "expected an array of panels"));
    };
    if items.is_empty() {
        return Err(field("panels", "a scene needs at least one panel"));
    }
    items
        .iter()
        .enumerate()
        .map(|(n, p)| {
            let at = format!("panels[{n}]");
            let obj = object(p, &at)?;
            check_keys(obj, &at, &["title", "show", "curves"])?;
            panel(obj, &at, dir, defaults, &mut count)
        })
        .collect()
}

/// Lays the panels out in `columns` (default ⌈√panels⌉) on a `width` × `height` canvas, each with
/// the scene's `ui_scale`.
fn grid(
    top: &Map<String, Value>,
    panels: &mut [Panel],
    width: u32,
    height: u32,
) -> Result<(), Problem> {
    let ui_scale = match number(top, "ui_scale", "")? {
        None => 1.0,
        Some(x) if (0.25..=8.0).contains(&x) => x as f32,
        Some(x) => {
            return Err(field(
                "ui_scale",
                format!("{x} is not a scale from 0.25 to 8"),
            ));
        }
    };
    let auto = (panels.len() as f64).sqrt().ceil() as u32;
    let columns = size(top, "columns", "", auto, (1, 64))?
        .min(panels.len() as u32)
        .max(1);
    let rows = (panels.len() as u32).div_ceil(columns);
    let (w, h) = (width as f32 / columns as f32, height as f32 / rows as f32);
    for (n, p) in panels.iter_mut().enumerate() {
        let (c, r) = (n as u32 % columns, n as u32 / columns);
        p.rect = [c as f32 * w, r as f32 * h, w, h];
        p.ui_scale = ui_scale;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Basis;

    fn err(text: &str) -> String {
        parse(text, Path::new(".")).unwrap_err().to_string()
    }

    #[test]
    fn single_panel_scene() {
        let p = parse(
            r##"{"width": 400, "height": 300, "basis": "bspline", "show": ["knots", "polygon"],
                "curves": [{"knots": [[0,0],[1,1],[2,0],[3,1]], "colour": "#ff000080", "dash": [4, 2], "label": "a"},
                           {"knots": [[0,1],[1,2],[2,1],[3,2]], "basis": "catmull-rom", "ends": "pinned", "colour": [0, 0.5, 1]}]}"##,
            Path::new("."),
        )
        .unwrap();
        assert_eq!((p.width, p.height, p.samples), (400, 300, 32));
        let panel = &p.panels[0];
        assert!(panel.show_polygon && panel.show_knots && !panel.frame);
        assert_eq!(panel.curves[0].style.colour[3], 128.0 / 255.0);
        assert_eq!(panel.curves[0].curve.basis, Basis::bspline());
        assert_eq!(panel.curves[1].curve.ends, Ends::Pinned);
        assert_eq!(panel.curves[1].style.colour, [0.0, 0.5, 1.0, 1.0]);
        assert_eq!(panel.rect, [0.0, 0.0, 400.0, 300.0]);
    }

    #[test]
    fn panels_tile_the_canvas() {
        let curve = r#"{"knots": [[0,0],[1,1],[2,0],[3,1]]}"#;
        let text = format!(
            r#"{{"basis": "bspline", "panels": [{{"curves": [{curve}]}}, {{"curves": [{curve}]}}, {{"curves": [{curve}]}}]}}"#
        );
        let p = parse(&text, Path::new(".")).unwrap();
        assert_eq!(p.panels.len(), 3);
        assert_eq!(p.panels[2].rect, [0.0, 300.0, 400.0, 300.0]);
    }

    #[test]
    fn errors_name_the_field() {
        let curve = r#"[[0,0],[1,1],[2,0],[3,1]]"#;
        let cases = [
            (
                format!(r#"{{"curves": [{{"knots": {curve}}}]}}"#),
                "curves[0]: no basis",
            ),
            (
                format!(
                    r#"{{"basis": "bspline", "curves": [{{"knots": {curve}, "colour": "red"}}]}}"#
                ),
                "curves[0].colour",
            ),
            (
                format!(r#"{{"basis": "bspline", "curves": [{{"knots": {curve}, "dash": [1]}}]}}"#),
                "curves[0].dash",
            ),
            (
                format!(
                    r#"{{"basis": "bspline", "curves": [{{"knots": {curve}, "line_width": -1}}]}}"#
                ),
                "curves[0].line_width",
            ),
            (
                format!(
                    r##"{{"basis": "bspline", "curves": [{{"knots": {curve}, "color": "#000000"}}]}}"##
                ),
                "curves[0].color",
            ),
            (
                format!(r#"{{"basis": "nurbs", "curves": [{{"knots": {curve}}}]}}"#),
                "basis",
            ),
            (
                format!(r#"{{"basis": "bspline", "width": 10, "curves": [{{"knots": {curve}}}]}}"#),
                "width",
            ),
            (
                r#"{"basis": "bspline", "panels": [{"curves": [{"knots": [[0,0]]}]}]}"#.to_string(),
                "panels[0].curves[0]",
            ),
            (
                r#"{"basis": "bspline", "panels": [{"show": ["axes"], "curves": []}]}"#.to_string(),
                "panels[0].show[0]",
            ),
            (
                r#"{"basis": "bspline", "curves": [{"knot_file": "no-such-file.csv"}]}"#
                    .to_string(),
                "curves[0].knot_file",
            ),
            (r#"{"panels": []}"#.to_string(), "panels"),
            (
                format!(
                    r#"{{"basis": "bspline", "tolerance": 0, "curves": [{{"knots": {curve}}}]}}"#
                ),
                "tolerance",
            ),
            (
                format!(
                    r#"{{"basis": "bspline", "tolerance": 0.5, "samples": 8, "curves": [{{"knots": {curve}}}]}}"#
                ),
                "tolerance",
            ),
            (r#"[1, 2]"#.to_string(), "the top level"),
        ];
        for (text, want) in cases {
            let e = err(&text);
            assert!(e.starts_with(want), "{text}\n  gave: {e}\n  want: {want}…");
        }
    }
}
