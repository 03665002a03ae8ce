//! Knot files in the crate's two formats (`docs/file-formats.md`), JSON and CSV, read into curves with precise error locations.
//!
//! JSON is either an array of points (one curve), `[[x, y], [x, y, z], …]`, or an object
//! `{"curves": [{"knots": […], "widths": […], "basis": "SPEC", "ends": "open"}, …]}` where `widths`,
//! `basis` and `ends` are optional. A point has 2 or 3 numbers, or 4 with the width inline; `z`
//! defaults to 0 and the width to 1.
//!
//! CSV has one knot a line, `x,y` or `x,y,z` or `x,y,z,w`; a blank line starts a new curve and `#`
//! starts a comment (a line holding only a comment is skipped, it does not end a curve).
//!
//! Knots may carry their own parameters ([`crate::spline::per_knot`]): in JSON a curve's `params`
//! array beside `knots`, one object per knot with the family's own keys; in CSV a header line
//! naming the columns, `x,y,tension,bias`. A knot's missing key takes the curve's spec value
//! ([`FileCurve::into_curve`]).

use crate::spline::spec::{self, Parsed};
use crate::spline::{Basis, Curve, Ends};
use glam::DVec4;
use serde_json::Value;
use std::path::Path;

/// One knot's own parameters as a file gives them: keys of the curve's family and their values.
pub type KnotParams = Vec<(String, f64)>;

/// One curve as a file gives it: the knots and whatever the file says of its basis and ends.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FileCurve {
    /// The knots, `(x, y, z, w)`.
    pub knots: Vec<DVec4>,
    /// The curve's own basis, if the file names one.
    pub basis: Option<Basis>,
    /// The curve's own end mode, if the file names one.
    pub ends: Option<Ends>,
    /// Where the curve is in the file, for messages: `curves[2]` or `line 14`.
    pub origin: String,
    /// The family and values of the curve's own basis, where the file names it by a spec.
    pub family: Option<Parsed>,
    /// Each knot's own parameters, one set per knot, where the file gives them.
    pub params: Option<Vec<KnotParams>>,
    /// Where each knot's parameters are, for messages (`curves[0].params[3]`, `line 7`).
    pub param_origins: Vec<String>,
}

impl FileCurve {
    /// The curve: its own basis and ends, or `default` (a parsed spec) and `ends`. Where its knots
    /// carry parameters, each knot's conditions are the family's (the curve's own, else
    /// `default`'s) with that knot's keys set, and a key the family does not have, a value that
    /// is not finite or a family that cannot vary per knot is an error naming the knot. The
    /// curve is not yet checked for segments ([`Curve::segment_count`]).
    pub fn into_curve(self, default: Option<&Parsed>, ends: Ends) -> Result<Curve, Problem> {
        let ends = self.ends.unwrap_or(ends);
        let family = self
            .family
            .as_ref()
            .or(if self.basis.is_some() { None } else { default });
        let Some(params) = self.params else {
            let basis = match (self.basis, default) {
                (Some(b), _) => b,
                (None, Some(d)) => d.basis().map_err(|e| field(&self.origin, e.to_string()))?,
                (None, None) => {
                    return Err(field(
                        &self.origin,
                        "names no basis and no default basis is given",
                    ));
                }
            };
            return Ok(Curve::new(self.knots, basis, ends));
        };
        let values = match family {
            Some(Parsed::Family(f)) => f,
            Some(Parsed::Matrix(_)) => {
                return Err(field(
                    &self.origin,
                    "its knots carry parameters, but a `matrix(…)` basis has none to vary",
                ));
            }
            None => {
                return Err(field(
                    &self.origin,
                    "its knots carry parameters, but no family names them: give it a basis such as `tcb` or `cardinal(c=0.5)`",
                ));
            }
        };
        let conditions = params
            .iter()
            .enumerate()
            .map(|(k, knot)| {
                let at = || {
                    self.param_origins
                        .get(k)
                        .cloned()
                        .unwrap_or_else(|| format!("{}, knot {k}", self.origin))
                };
                knot.iter()
                    .try_fold(values.clone(), |v, (key, x)| v.with(key, *x))
                    .and_then(|v| v.conditions())
                    .map_err(|e| field(at(), e.to_string()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Curve::per_knot(self.knots, conditions, ends)
            .map_err(|e| field(&self.origin, e.to_string()))
    }
}

/// A knot file that cannot be read, with the file and the place in it.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {problem}")]
pub struct KnotFileError {
    /// The file as named.
    pub path: String,
    /// What is wrong and where.
    pub problem: Problem,
}

/// What is wrong with a knot file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Problem {
    /// The file cannot be read.
    #[error("cannot read it: {0}")]
    Io(#[from] std::io::Error),
    /// Not valid JSON.
    #[error("line {line}, column {column}: {message}")]
    Json {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// serde_json's description.
        message: String,
    },
    /// Valid JSON, but not a knot file.
    #[error("{at}: {message}")]
    Field {
        /// The JSON path, such as `curves[1].knots[3]`.
        at: String,
        /// What is wrong.
        message: String,
    },
    /// A bad CSV line.
    #[error("line {line}: {message}")]
    Csv {
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// No knots at all.
    #[error("it holds no knots")]
    Empty,
    /// A USD stage that cannot be read, or a prim in it that is wrong (the message names the prim
    /// and attribute).
    #[error("{0}")]
    Usd(String),
    /// A `.hair` file that cannot be read (the message names the field).
    #[error("{0}")]
    Hair(String),
    /// The file is larger than the loader may read.
    #[error("it is larger than the {limit} bytes it may be (is it a knot file?)")]
    TooLarge {
        /// The most that was read.
        limit: u64,
    },
}

/// The two formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// The JSON knot file.
    Json,
    /// The CSV knot file.
    Csv,
}

impl Format {
    /// `.json` and `.csv` by extension; otherwise JSON if the text starts with `[` or `{`.
    pub fn guess(path: &Path, text: &str) -> Format {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("json") => Format::Json,
            Some(e) if e.eq_ignore_ascii_case("csv") => Format::Csv,
            _ if text.trim_start().starts_with(['[', '{']) => Format::Json,
            _ => Format::Csv,
        }
    }
}

/// Reads and parses a knot file, guessing its format with [`Format::guess`], reading at most
/// [`super::READ_LIMIT`] bytes.
pub fn load(path: &Path) -> Result<Vec<FileCurve>, KnotFileError> {
    load_limited(path, super::READ_LIMIT)
}

/// [`load`], reading at most `limit` bytes.
pub fn load_limited(path: &Path, limit: u64) -> Result<Vec<FileCurve>, KnotFileError> {
    load_with(path, limit, &super::UsdOptions::default())
}

/// [`load_limited`], and for a USD stage ([`super::is_usd`]) the prims and time of `usd`.
pub fn load_with(
    path: &Path,
    limit: u64,
    usd: &super::UsdOptions,
) -> Result<Vec<FileCurve>, KnotFileError> {
    let fail = |problem| KnotFileError {
        path: path.display().to_string(),
        problem,
    };
    if super::is_usd(path) {
        return usd_file(path, limit, usd, false)
            .map(|u| u.curves)
            .map_err(fail);
    }
    let text = super::read_text(path, limit).map_err(fail)?;
    parse(&text, Format::guess(path, &text)).map_err(fail)
}

/// What a USD stage gives the crate's loaders ([`usd_curves`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UsdFile {
    /// The curves in world space, each with its basis and ends; its origin is its prim and curve,
    /// `/World/groom, curve 3`.
    pub curves: Vec<FileCurve>,
    /// Where every curve prim has normals, the normal at each knot of each curve.
    pub normals: Option<Vec<Vec<glam::DVec3>>>,
    /// The stage's drawable `Mesh` prims, as triangles in world space.
    pub meshes: Vec<super::Triangles>,
}

/// A USD stage's curves and meshes ([`UsdFile`]). The file (its root layer) may be at most
/// `limit` bytes.
pub fn usd_curves(
    path: &Path,
    limit: u64,
    options: &super::UsdOptions,
) -> Result<UsdFile, Problem> {
    usd_file(path, limit, options, true)
}

/// [`usd_curves`], with the meshes only where `meshes` (a bad mesh is then no error).
#[cfg(feature = "usd")]
fn usd_file(
    path: &Path,
    limit: u64,
    options: &super::UsdOptions,
    meshes: bool,
) -> Result<UsdFile, Problem> {
    let size = std::fs::metadata(path)?.len();
    if size > limit {
        return Err(Problem::TooLarge { limit });
    }
    let (prims, meshes) = match meshes {
        true => super::usd::read_with_meshes(path, options),
        false => super::usd::read(path, options).map(|p| (p, Vec::new())),
    }
    .map_err(|e| Problem::Usd(e.to_string()))?;
    let every_normal = !prims.is_empty() && prims.iter().all(|p| p.normals.is_some());
    let mut curves = Vec::new();
    let mut normals = every_normal.then(Vec::new);
    for p in prims {
        if let (Some(all), Some(ns)) = (normals.as_mut(), &p.normals) {
            all.extend(
                ns.iter()
                    .map(|n| n.knots.iter().map(|k| k.truncate()).collect()),
            );
        }
        // Curves are named by their `curveVertexCounts` entry: those USD draws nothing of are
        // left out of `p.curves`, not out of the numbering.
        let mut entries = (0..).filter(|e| p.empty.binary_search(e).is_err());
        for c in p.curves {
            let i = entries.next().expect("an entry for every curve");
            curves.push(FileCurve {
                knots: c.knots,
                basis: Some(c.basis),
                ends: Some(c.ends),
                origin: format!("{}, curve {i}", p.path),
                ..FileCurve::default()
            });
        }
    }
    if curves.is_empty() {
        return Err(Problem::Usd(match &options.prim {
            Some(root) => {
                format!("no BasisCurves or HermiteCurves prim to draw at or below {root}")
            }
            None => "it holds no BasisCurves or HermiteCurves prim to draw".into(),
        }));
    }
    let meshes = meshes
        .into_iter()
        .map(|m| super::Triangles {
            points: m.points,
            triangles: m.triangles,
        })
        .collect();
    Ok(UsdFile {
        curves,
        normals,
        meshes,
    })
}

/// Without the `usd` feature: an error that says so.
#[cfg(not(feature = "usd"))]
fn usd_file(
    _path: &Path,
    _limit: u64,
    _options: &super::UsdOptions,
    _meshes: bool,
) -> Result<UsdFile, Problem> {
    Err(Problem::Usd(
        "this build of matspline reads no USD (build it with the `usd` feature)".into(),
    ))
}

/// Parses the text of a knot file (a leading byte order mark is skipped).
pub fn parse(text: &str, format: Format) -> Result<Vec<FileCurve>, Problem> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let curves = match format {
        Format::Json => parse_json(text)?,
        Format::Csv => parse_csv(text)?,
    };
    if curves.iter().all(|c| c.knots.is_empty()) {
        return Err(Problem::Empty);
    }
    Ok(curves)
}

/// A [`Problem::Field`].
pub(crate) fn field(at: impl Into<String>, message: impl Into<String>) -> Problem {
    Problem::Field {
        at: at.into(),
        message: message.into(),
    }
}

/// A JSON value read with one rule more than serde_json's: a key repeated within an object is an
/// error (serde_json keeps the last one, which would silently drop a curve's first `knots`).
struct Strict(Value);

impl<'de> serde::Deserialize<'de> for Strict {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(StrictVisitor).map(Strict)
    }
}

struct StrictVisitor;

impl<'de> serde::de::Visitor<'de> for StrictVisitor {
    type Value = Value;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, b: bool) -> Result<Value, E> {
        Ok(Value::Bool(b))
    }
    fn visit_i64<E>(self, x: i64) -> Result<Value, E> {
        Ok(x.into())
    }
    fn visit_u64<E>(self, x: u64) -> Result<Value, E> {
        Ok(x.into())
    }
    fn visit_f64<E>(self, x: f64) -> Result<Value, E> {
        Ok(serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number))
    }
    fn visit_str<E>(self, s: &str) -> Result<Value, E> {
        Ok(Value::String(s.into()))
    }
    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut items = Vec::new();
        while let Some(Strict(v)) = seq.next_element()? {
            items.push(v);
        }
        Ok(Value::Array(items))
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut obj = serde_json::Map::new();
        while let Some(key) = map.next_key::<String>()? {
            if obj.contains_key(&key) {
                return Err(serde::de::Error::custom(format!(
                    "key `{key}` appears twice"
                )));
            }
            let Strict(v) = map.next_value()?;
            obj.insert(key, v);
        }
        Ok(Value::Object(obj))
    }
}

/// Parses JSON text with [`Strict`]'s rule, reporting faults with their line and column.
pub(crate) fn strict_json(text: &str) -> Result<Value, Problem> {
    let Strict(value) = serde_json::from_str(text).map_err(|e| {
        // serde_json's message ends with its own " at line L column C", which Problem::Json gives already.
        let message = e.to_string();
        let message = match message.rfind(" at line ") {
            Some(at) => message[..at].to_string(),
            None => message,
        };
        Problem::Json {
            line: e.line(),
            column: e.column(),
            message,
        }
    })?;
    Ok(value)
}

fn parse_json(text: &str) -> Result<Vec<FileCurve>, Problem> {
    let value = strict_json(text)?;
    match &value {
        Value::Array(points) => Ok(vec![FileCurve {
            knots: json_points(points, "", None)?,
            origin: "the curve".into(),
            ..FileCurve::default()
        }]),
        Value::Object(top) => {
            if let Some(k) = top.keys().find(|k| *k != "curves") {
                return Err(field(
                    k.as_str(),
                    "unknown key; a knot file object has only `curves`",
                ));
            }
            let Some(Value::Array(curves)) = top.get("curves") else {
                return Err(field("curves", "expected an array of curves"));
            };
            curves
                .iter()
                .enumerate()
                .map(|(n, c)| json_curve(c, &format!("curves[{n}]"), &[]))
                .collect()
        }
        _ => Err(field(
            "the top level",
            "expected an array of points or an object with `curves`",
        )),
    }
}

/// A curve object at JSON path `at`; keys in `extra` are left for the caller (scene files add
/// styles), any other unknown key is an error.
pub(crate) fn json_curve(value: &Value, at: &str, extra: &[&str]) -> Result<FileCurve, Problem> {
    let Value::Object(obj) = value else {
        return Err(field(at, "expected an object with `knots`"));
    };
    const KEYS: [&str; 5] = ["knots", "widths", "basis", "ends", "params"];
    for k in obj.keys() {
        if !KEYS.contains(&k.as_str()) && !extra.contains(&k.as_str()) {
            let mut keys = KEYS.to_vec();
            keys.extend_from_slice(extra);
            return Err(field(
                format!("{at}.{k}"),
                format!("unknown key; a curve has {}", keys.join(", ")),
            ));
        }
    }
    let widths = match obj.get("widths") {
        None => None,
        Some(Value::Array(ws)) => Some(
            ws.iter()
                .enumerate()
                .map(|(n, w)| json_number(w, &format!("{at}.widths[{n}]")))
                .collect::<Result<Vec<f64>, _>>()?,
        ),
        Some(_) => {
            return Err(field(
                format!("{at}.widths"),
                "expected an array of numbers",
            ));
        }
    };
    let knots = match obj.get("knots") {
        Some(Value::Array(points)) => {
            json_points(points, &format!("{at}.knots"), widths.as_deref())?
        }
        Some(_) => return Err(field(format!("{at}.knots"), "expected an array of points")),
        None => return Err(field(at, "missing `knots`")),
    };
    if let Some(ws) = &widths
        && ws.len() != knots.len()
    {
        return Err(field(
            format!("{at}.widths"),
            format!(
                "{} widths for {} knots; give one width per knot",
                ws.len(),
                knots.len()
            ),
        ));
    }
    let text = |key: &str| -> Result<Option<&str>, Problem> {
        match obj.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.as_str())),
            Some(_) => Err(field(format!("{at}.{key}"), "expected a string")),
        }
    };
    let (family, basis) = match text("basis")? {
        None => (None, None),
        Some(s) => {
            let bad = |e: spec::SpecError| field(format!("{at}.basis"), e.to_string());
            let parsed = spec::parse_family(s).map_err(bad)?;
            let basis = parsed.basis().map_err(bad)?;
            (Some(parsed), Some(basis))
        }
    };
    let (params, param_origins) = match obj.get("params") {
        None => (None, Vec::new()),
        Some(value) => {
            let (p, o) = json_params(value, &format!("{at}.params"), knots.len(), family.as_ref())?;
            (Some(p), o)
        }
    };
    let ends = text("ends")?
        .map(|s| {
            s.parse::<Ends>()
                .map_err(|e| field(format!("{at}.ends"), e.to_string()))
        })
        .transpose()?;
    Ok(FileCurve {
        knots,
        basis,
        ends,
        origin: at.into(),
        family,
        params,
        param_origins,
    })
}

/// A curve's `params` at `at`: one object per knot of finite numbers, checked against the curve's
/// own family where it names one (else when the curve is made, [`FileCurve::into_curve`]).
fn json_params(
    value: &Value,
    at: &str,
    knots: usize,
    family: Option<&Parsed>,
) -> Result<(Vec<KnotParams>, Vec<String>), Problem> {
    let Value::Array(items) = value else {
        return Err(field(at, "expected an array of objects, one per knot"));
    };
    if items.len() != knots {
        return Err(field(
            at,
            format!(
                "{} parameter sets for {knots} knots; give one per knot (`{{}}` for a knot that keeps the curve's)",
                items.len()
            ),
        ));
    }
    let mut params = Vec::with_capacity(knots);
    let mut origins = Vec::with_capacity(knots);
    for (n, item) in items.iter().enumerate() {
        let here = format!("{at}[{n}]");
        let Value::Object(keys) = item else {
            return Err(field(
                here,
                "expected an object of the family's parameters, such as {\"tension\": 0.5}",
            ));
        };
        let mut knot = Vec::with_capacity(keys.len());
        for (k, v) in keys {
            let x = json_number(v, &format!("{here}.{k}"))?;
            if let Some(Parsed::Family(f)) = family {
                f.with(k, x)
                    .map_err(|e| field(format!("{here}.{k}"), e.to_string()))?;
            }
            knot.push((k.clone(), x));
        }
        params.push(knot);
        origins.push(here);
    }
    Ok((params, origins))
}

/// A finite JSON number at `at`.
pub(crate) fn json_number(v: &Value, at: &str) -> Result<f64, Problem> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        Some(_) => Err(field(at, "not a finite number")),
        None => Err(field(
            at,
            format!(
                "expected a number, found {}",
                super::excerpt(&v.to_string())
            ),
        )),
    }
}

fn json_points(points: &[Value], at: &str, widths: Option<&[f64]>) -> Result<Vec<DVec4>, Problem> {
    points
        .iter()
        .enumerate()
        .map(|(n, p)| {
            let here = &format!("{at}[{n}]");
            let Value::Array(xs) = p else {
                return Err(field(here, "expected a point, an array of 2 to 4 numbers"));
            };
            let xs = xs
                .iter()
                .enumerate()
                .map(|(k, x)| json_number(x, &format!("{here}[{k}]")))
                .collect::<Result<Vec<f64>, _>>()?;
            if xs.len() == 4 && widths.is_some() {
                return Err(field(
                    here,
                    "the width is given both inline and in `widths`",
                ));
            }
            let knot = point(&xs).map_err(|m| field(here, m))?;
            Ok(match widths.and_then(|w| w.get(n)) {
                Some(&w) => knot.with_w(w),
                None => knot,
            })
        })
        .collect()
}

/// `(x, y)`, `(x, y, z)` or `(x, y, z, w)` as a knot.
fn point(xs: &[f64]) -> Result<DVec4, String> {
    match *xs {
        [x, y] => Ok(DVec4::new(x, y, 0.0, 1.0)),
        [x, y, z] => Ok(DVec4::new(x, y, z, 1.0)),
        [x, y, z, w] => Ok(DVec4::new(x, y, z, w)),
        _ => Err(format!(
            "a point has 2, 3 or 4 numbers (x, y[, z[, w]]), found {}",
            xs.len()
        )),
    }
}

/// A CSV header: `x,y` and optionally `z` and `w`, then the names of per-knot parameters.
struct Header {
    /// The coordinates each line has (2 to 4).
    coordinates: usize,
    /// The parameters' names, in column order after the coordinates.
    params: Vec<String>,
}

/// The header line `body` (the first line that is not blank or a comment), or `None` where it
/// is a knot: a line whose first field is not a number is a header.
fn csv_header(body: &str, line: usize) -> Result<Option<Header>, Problem> {
    let names: Vec<&str> = body.split(',').map(str::trim).collect();
    if names[0].parse::<f64>().is_ok() {
        return Ok(None);
    }
    let bad = |message: String| Problem::Csv { line, message };
    let coordinates = ["x", "y", "z", "w"]
        .iter()
        .zip(&names)
        .take_while(|(a, b)| a == b)
        .count();
    if coordinates < 2 {
        return Err(bad(format!(
            "a header starts with `x,y` (then optionally `z`, `w` and the names of knot parameters), found `{}`",
            super::excerpt(body)
        )));
    }
    let params: Vec<String> = names[coordinates..].iter().map(|s| s.to_string()).collect();
    for (k, name) in params.iter().enumerate() {
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(bad(format!(
                "column {}: `{}` is not a parameter name",
                coordinates + k + 1,
                super::excerpt(name)
            )));
        }
        if params[..k].contains(name) || ["x", "y", "z", "w"].contains(&name.as_str()) {
            return Err(bad(format!(
                "column {}: `{name}` is named twice",
                coordinates + k + 1
            )));
        }
    }
    Ok(Some(Header {
        coordinates,
        params,
    }))
}

fn parse_csv(text: &str) -> Result<Vec<FileCurve>, Problem> {
    let mut curves: Vec<FileCurve> = Vec::new();
    let mut open = false;
    let mut header: Option<Header> = None;
    let mut first = true;
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        if raw.trim().is_empty() {
            open = false;
            continue;
        }
        let body = raw.split('#').next().unwrap_or("").trim();
        if body.is_empty() {
            continue;
        }
        if std::mem::replace(&mut first, false) {
            header = csv_header(body, line)?;
            if header.is_some() {
                continue;
            }
        }
        let xs = body
            .split(',')
            .map(|f| {
                let f = f.trim();
                match f.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    Ok(_) => Err(format!("`{}` is not a finite number", super::excerpt(f))),
                    Err(_) => Err(format!("`{}` is not a number", super::excerpt(f))),
                }
            })
            .collect::<Result<Vec<f64>, String>>()
            .map_err(|message| Problem::Csv { line, message })?;
        let (coordinates, params) = match &header {
            Some(h) => {
                let columns = h.coordinates + h.params.len();
                if xs.len() != columns {
                    return Err(Problem::Csv {
                        line,
                        message: format!(
                            "{} numbers where the header names {columns} columns",
                            xs.len()
                        ),
                    });
                }
                let (c, p) = xs.split_at(h.coordinates);
                let named: KnotParams = h.params.iter().cloned().zip(p.iter().copied()).collect();
                (c, (!h.params.is_empty()).then_some(named))
            }
            None => (&xs[..], None),
        };
        let knot = point(coordinates).map_err(|message| Problem::Csv { line, message })?;
        if !open {
            curves.push(FileCurve {
                origin: format!("the curve at line {line}"),
                params: params.as_ref().map(|_| Vec::new()),
                ..FileCurve::default()
            });
            open = true;
        }
        let curve = curves.last_mut().expect("a curve is open");
        curve.knots.push(knot);
        if let (Some(all), Some(p)) = (curve.params.as_mut(), params) {
            all.push(p);
            curve.param_origins.push(format!("line {line}"));
        }
    }
    Ok(curves)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_array_is_one_curve() {
        let c = parse("[[0, 1], [2, 3, 4], [5, 6, 7, 8]]", Format::Json).unwrap();
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].knots[0], DVec4::new(0.0, 1.0, 0.0, 1.0));
        assert_eq!(c[0].knots[2], DVec4::new(5.0, 6.0, 7.0, 8.0));
    }

    #[test]
    fn json_object_with_widths_basis_ends() {
        let text = r#"{"curves": [
            {"knots": [[0,0],[1,0],[1,1],[0,1]], "widths": [1,2,3,4], "basis": "bezier", "ends": "pinned"},
            {"knots": [[0,0,1],[1,0,1],[1,1,1],[0,1,1]]}]}"#;
        let c = parse(text, Format::Json).unwrap();
        assert_eq!(c[0].knots[3].w, 4.0);
        assert_eq!(c[0].basis, Some(Basis::bezier()));
        assert_eq!(c[0].ends, Some(Ends::Pinned));
        assert_eq!(c[1].basis, None);
        assert_eq!(c[1].knots[0].z, 1.0);
    }

    #[test]
    fn json_errors_name_the_field() {
        let bad = |t: &str| parse(t, Format::Json).unwrap_err().to_string();
        assert!(bad("[[0, 1], [2]]").contains("[1]"));
        assert!(bad(r#"{"curves": [{"knots": [[0, "x"]]}]}"#).contains("curves[0].knots[0][1]"));
        assert!(
            bad(r#"{"curves": [{"knots": [[0,0]], "basis": "nurbs"}]}"#)
                .contains("curves[0].basis")
        );
        assert!(
            bad(r#"{"curves": [{"knots": [[0,0]], "ends": "loop"}]}"#).contains("curves[0].ends")
        );
        assert!(bad(r#"{"curves": [{"knots": [[0,0]], "widths": [1, 2]}]}"#).contains("widths"));
        assert!(bad(r#"{"curves": [{"knots": [[0,0]], "colour": 1}]}"#).contains("colour"));
        assert!(bad("[[0, 1e999]]").contains("line 1"));
        assert!(bad("[[0, 1],").contains("line 1"));
        let twice = bad(r#"{"curves": [{"knots": [[0,0]], "knots": [[1,1]]}]}"#);
        assert!(
            twice.contains("`knots` appears twice") && twice.contains("line 1"),
            "{twice}"
        );
        assert!(matches!(parse("[]", Format::Json), Err(Problem::Empty)));
    }

    /// Per-knot parameters in both formats make the curve whose knots carry the family's
    /// conditions with each knot's keys over the curve's spec values; every fault names the knot.
    #[test]
    fn per_knot_params_in_json_and_csv() {
        use crate::spline::per_knot::KnotConditions;
        let json = r#"{"curves": [{"knots": [[0,0],[1,1],[2,0],[3,1],[4,0]], "basis": "tcb(bias=0.5)",
            "params": [{}, {"tension": 0.5}, {"continuity": -0.3, "bias": 0}, {}, {}]}]}"#;
        let c = parse(json, Format::Json).unwrap().remove(0);
        let curve = c.into_curve(None, Ends::Open).unwrap();
        let kb = KnotConditions::kochanek_bartels;
        assert_eq!(
            curve.conditions.as_deref().unwrap(),
            &[
                kb(0.0, 0.0, 0.5),
                kb(0.5, 0.0, 0.5),
                kb(0.0, -0.3, 0.0),
                kb(0.0, 0.0, 0.5),
                kb(0.0, 0.0, 0.5)
            ]
        );
        // CSV: the header names the columns; the family comes from the default (`--basis`).
        let csv =
            "# keys\nx,y,tension\n0,0,0\n1,1,0.5\n2,0,0\n3,1,-0.5\n\n5,5,1\n6,6,0\n7,7,0\n8,8,0\n";
        let cs = parse(csv, Format::Csv).unwrap();
        assert_eq!(cs.len(), 2);
        assert_eq!(
            cs[0].params.as_ref().unwrap()[3],
            vec![("tension".to_string(), -0.5)]
        );
        let default = spec::parse_family("tcb(continuity=0.2)").unwrap();
        let c0 = cs[0]
            .clone()
            .into_curve(Some(&default), Ends::Pinned)
            .unwrap();
        assert_eq!(c0.conditions.as_ref().unwrap()[1], kb(0.5, 0.2, 0.0));
        assert_eq!(c0.ends, Ends::Pinned);
        // An M-spline family by its own name: cardinal's c at each knot.
        let card = spec::parse_family("cardinal").unwrap();
        let c1 = parse("x,y,c\n0,0,0.5\n1,1,0.1\n2,0,0.5\n3,1,0.5\n", Format::Csv)
            .unwrap()
            .remove(0)
            .into_curve(Some(&card), Ends::Open)
            .unwrap();
        let Parsed::Family(f) = spec::parse_family("cardinal(c=0.1)").unwrap() else {
            panic!()
        };
        assert_eq!(c1.conditions.as_ref().unwrap()[1], f.conditions().unwrap());
        // A header without parameters is plain knots; a file without one is as before.
        let plain = parse("x,y,z\n0,0,1\n1,1,1\n", Format::Csv).unwrap();
        assert_eq!(plain[0].params, None);
        assert_eq!(plain[0].knots[1], DVec4::new(1.0, 1.0, 1.0, 1.0));

        let bad_json = |t: &str| match parse(t, Format::Json) {
            Err(e) => e.to_string(),
            Ok(mut cs) => cs
                .remove(0)
                .into_curve(Some(&default), Ends::Open)
                .unwrap_err()
                .to_string(),
        };
        let knots = "[[0,0],[1,1],[2,0],[3,1]]";
        let e = bad_json(&format!(
            r#"{{"curves": [{{"knots": {knots}, "basis": "tcb", "params": [{{}}, {{"tenson": 1}}, {{}}, {{}}]}}]}}"#
        ));
        assert!(
            e.contains("curves[0].params[1].tenson") && e.contains("tension"),
            "{e}"
        );
        let e = bad_json(&format!(
            r#"{{"curves": [{{"knots": {knots}, "basis": "tcb", "params": [{{}}, {{}}]}}]}}"#
        ));
        assert!(
            e.contains("curves[0].params") && e.contains("2 parameter sets for 4 knots"),
            "{e}"
        );
        let e = bad_json(&format!(
            r#"{{"curves": [{{"knots": {knots}, "params": [{{}}, {{}}, {{"bias": 1e999}}, {{}}]}}]}}"#
        ));
        assert!(e.contains("line 1"), "{e}");
        let e = bad_json(&format!(
            r#"{{"curves": [{{"knots": {knots}, "params": [{{}}, {{}}, {{"bias": "x"}}, {{}}]}}]}}"#
        ));
        assert!(e.contains("curves[0].params[2].bias"), "{e}");
        // Without its own basis the keys are checked against the default's family.
        let e = bad_json(&format!(
            r#"{{"curves": [{{"knots": {knots}, "params": [{{}}, {{}}, {{"c": 1}}, {{}}]}}]}}"#
        ));
        assert!(
            e.contains("curves[0].params[2]") && e.contains("no parameter `c`"),
            "{e}"
        );
        let e = bad_json(&format!(
            r#"{{"curves": [{{"knots": {knots}, "basis": "bezier", "params": [{{}}, {{}}, {{}}, {{}}]}}]}}"#
        ));
        assert!(e.contains("cannot vary per knot"), "{e}");
        let bad_csv = |t: &str| parse(t, Format::Csv).unwrap_err().to_string();
        assert!(
            bad_csv("x,y,bias\n0,0\n")
                .contains("line 2: 2 numbers where the header names 3 columns")
        );
        assert!(bad_csv("y,x\n0,0\n").contains("a header starts with `x,y`"));
        assert!(bad_csv("x,y,t,t\n0,0,0,0\n").contains("`t` is named twice"));
        assert!(bad_csv("x,y,bias\n0,0,inf\n").contains("line 2"));
        let e = parse("x,y,tension\n0,0,0\n1,1,0\n2,0,0\n3,1,0\n", Format::Csv)
            .unwrap()
            .remove(0)
            .into_curve(Some(&spec::parse_family("bspline").unwrap()), Ends::Open)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 2") && e.contains("`bspline` has no parameter `tension`"),
            "{e}"
        );
    }

    #[test]
    fn csv_curves_comments_and_errors() {
        let text = "# a header comment\n0,0\n1,0 # trailing\n\n\n2,2,2\n# not a break\n3,3,3,0.5\n";
        let c = parse(text, Format::Csv).unwrap();
        assert_eq!(c.len(), 2);
        assert_eq!(c[0].knots.len(), 2);
        assert_eq!(c[1].knots[1], DVec4::new(3.0, 3.0, 3.0, 0.5));
        let bad = |t: &str| parse(t, Format::Csv).unwrap_err().to_string();
        assert_eq!(bad("0,0\n1,nan\n"), "line 2: `nan` is not a finite number");
        assert!(bad("0,0\n1\n").starts_with("line 2:"));
        // A header is only the first line; later, words are bad numbers.
        assert!(bad("0,0\nx,y\n").contains("line 2: `x` is not a number"));
        assert!(bad("x,y\n").contains("holds no knots"));
    }
}
