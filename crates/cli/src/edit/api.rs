//! The JSON the page and the server exchange (`docs/editor.md`): requests read strictly, one clear message for a bad one.

use serde::Deserialize;
use serde::de::DeserializeOwned;
use serde_json::Value;

/// `POST /api/evaluate`, `/api/save`, `/api/export/svg`, `/api/export/usd`: the knot file being
/// edited, in the knot-file JSON format.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DocumentRequest {
    /// The knot file: `{"curves": [...]}` (or a bare array of points).
    pub document: Value,
}

/// `POST /api/locality`: which segments of curve `curve` knot `knot` moves.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocalityRequest {
    /// The knot file.
    pub document: Value,
    /// The curve's index in `curves`.
    pub curve: usize,
    /// The knot's index in the curve.
    pub knot: usize,
}

/// `POST /api/sweep`: curve `curve` drawn with its family's parameter `param` at `steps` values
/// evenly from `from` to `to`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepRequest {
    /// The knot file.
    pub document: Value,
    /// The curve's index in `curves`.
    pub curve: usize,
    /// The parameter, by the family's name for it (`c`, `t1`, `tension`, …).
    pub param: String,
    /// The first value (default 0).
    #[serde(default)]
    pub from: Option<f64>,
    /// The last value (default 1).
    #[serde(default)]
    pub to: Option<f64>,
    /// How many curves, 2 to 64 (default 5, as in the memo's Figure 1).
    #[serde(default)]
    pub steps: Option<usize>,
}

/// Why a request was refused: HTTP status 400, and one line.
#[derive(Debug)]
pub struct BadRequest(pub String);

impl BadRequest {
    /// A refusal saying `why`.
    pub fn new(why: impl ToString) -> BadRequest {
        BadRequest(why.to_string())
    }
}

/// Parses a request body as `T`, strictly: JSON that does not parse, a field that is missing or
/// unknown, and a number too large for `f64` (`1e999`: JSON has no NaN nor infinity) are one
/// message each, with where in the body.
pub fn parse<T: DeserializeOwned>(body: &[u8]) -> Result<T, BadRequest> {
    let text = std::str::from_utf8(body)
        .map_err(|e| BadRequest::new(format!("the request body is not UTF-8: {e}")))?;
    serde_json::from_str(text).map_err(|e| BadRequest::new(format!("bad request JSON: {e}")))
}

/// `x` if it is finite, else a refusal naming `what`.
pub fn finite(x: f64, what: &str) -> Result<f64, BadRequest> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(BadRequest::new(format!(
            "{what}: {x} is not a finite number"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_bodies_are_one_message() {
        let e = parse::<DocumentRequest>(b"{\"document\": ").err().unwrap();
        assert!(e.0.starts_with("bad request JSON: EOF"), "{}", e.0);
        let e = parse::<DocumentRequest>(b"{\"document\": [[1e999, 0]]}")
            .err()
            .unwrap();
        assert!(e.0.contains("out of range"), "{}", e.0);
        let e = parse::<DocumentRequest>(b"{\"document\": 1, \"x\": 2}")
            .err()
            .unwrap();
        assert!(e.0.contains("unknown field `x`"), "{}", e.0);
        assert!(parse::<DocumentRequest>(b"{\"document\": [[0, 0]]}").is_ok());
        assert!(finite(f64::NAN, "from").is_err());
    }
}
