//! The CSV knot file: one knot a line, a blank line between curves, `#` comments, and an optional header naming per-knot parameters.

use super::error::Problem;
use super::file_curve::{FileCurve, KnotParams, point};
use super::read::excerpt;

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
            excerpt(body)
        )));
    }
    let params: Vec<String> = names[coordinates..].iter().map(|s| s.to_string()).collect();
    for (k, name) in params.iter().enumerate() {
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(bad(format!(
                "column {}: `{}` is not a parameter name",
                coordinates + k + 1,
                excerpt(name)
            )));
        }
        let column = coordinates + k + 1;
        let axes = ["x", "y", "z", "w"];
        if params[..k].contains(name) || axes[..coordinates].contains(&name.as_str()) {
            return Err(bad(format!("column {column}: `{name}` is named twice")));
        }
        // A coordinate the header skipped to: coordinates are positional (a line of three
        // numbers is `x,y,z`), so `w` needs `z` before it.
        if let Some(a) = axes.iter().position(|a| *a == name.as_str()) {
            let wanted = axes[..=a].join(",");
            return Err(bad(format!(
                "column {column}: `{name}` is out of place: the coordinates come first, in the \
                 order x,y,z,w, so `{name}` needs the ones before it (`{wanted}`, then the \
                 parameters; a `z` of 0 is a flat curve)"
            )));
        }
    }
    Ok(Some(Header {
        coordinates,
        params,
    }))
}

pub(crate) fn parse_csv(text: &str) -> Result<Vec<FileCurve>, Problem> {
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
                    Ok(_) => Err(format!("`{}` is not a finite number", excerpt(f))),
                    Err(_) => Err(format!("`{}` is not a number", excerpt(f))),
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
