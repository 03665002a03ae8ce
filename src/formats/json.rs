//! The JSON knot file: an array of points, or `{"curves": [{"knots": …, "basis": …}, …]}`, read strictly (a repeated key is an error) with the JSON path of every fault.

use super::colour::Colour;
use super::error::{Problem, field, refused};
use super::file_curve::{FileCurve, KnotParams, point};
use super::read::excerpt;
use crate::spline::Ends;
use crate::spline::spec::{self, Parsed};
use glam::DVec4;
use serde_json::Value;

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

pub(crate) fn parse_json(text: &str) -> Result<Vec<FileCurve>, Problem> {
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
    const KEYS: [&str; 6] = ["knots", "widths", "basis", "ends", "params", "color"];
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
            let bad = |e: spec::SpecError| refused(format!("{at}.basis"), e);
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
    let colour = obj
        .get("color")
        .map(|v| json_colour(v, &format!("{at}.color"), knots.len()))
        .transpose()?;
    let ends = text("ends")?
        .map(|s| {
            s.parse::<Ends>()
                .map_err(|e| refused(format!("{at}.ends"), e))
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
        colour,
        ..FileCurve::default()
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
                    .map_err(|e| refused(format!("{here}.{k}"), e))?;
            }
            knot.push((k.clone(), x));
        }
        params.push(knot);
        origins.push(here);
    }
    Ok((params, origins))
}

/// A curve's `color` at `at`: `[r, g, b]` or `[r, g, b, a]` for the whole curve, or an array of
/// those, one per knot (of `knots`); every component a number from 0 to 1 (the opacity 1 where it
/// is not given).
fn json_colour(v: &Value, at: &str, knots: usize) -> Result<Colour, Problem> {
    const EXPECTED: &str =
        "expected [r, g, b] or [r, g, b, a] for the curve, or one of those per knot";
    let Value::Array(items) = v else {
        return Err(field(at, EXPECTED));
    };
    let one = |xs: &[Value], at: &str| -> Result<DVec4, Problem> {
        if xs.len() != 3 && xs.len() != 4 {
            return Err(field(
                at,
                format!(
                    "a colour has 3 or 4 numbers (r, g, b[, a]), found {}",
                    xs.len()
                ),
            ));
        }
        let mut c = DVec4::ONE;
        for (k, x) in xs.iter().enumerate() {
            let here = format!("{at}[{k}]");
            match json_number(x, &here)? {
                x if (0.0..=1.0).contains(&x) => c[k] = x,
                x => return Err(field(here, format!("{x} is not from 0 to 1"))),
            }
        }
        Ok(c)
    };
    match items.first() {
        Some(Value::Array(_)) => {
            if items.len() != knots {
                return Err(field(
                    at,
                    format!(
                        "{} colours for {knots} knots; give one per knot, or one for the curve",
                        items.len()
                    ),
                ));
            }
            let colours = items
                .iter()
                .enumerate()
                .map(|(n, c)| {
                    let here = format!("{at}[{n}]");
                    match c {
                        Value::Array(xs) => one(xs, &here),
                        _ => Err(field(here, "expected a colour, [r, g, b] or [r, g, b, a]")),
                    }
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok(Colour::Knots(colours))
        }
        _ => one(items, at).map(Colour::Curve),
    }
}

/// A finite JSON number at `at`.
pub(crate) fn json_number(v: &Value, at: &str) -> Result<f64, Problem> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        Some(_) => Err(field(at, "not a finite number")),
        None => Err(field(
            at,
            format!("expected a number, found {}", excerpt(&v.to_string())),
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
