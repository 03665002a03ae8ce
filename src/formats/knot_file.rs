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
//!
//! ```
//! use matspline::formats::knot_file::{self, Format};
//! use matspline::{Basis, Ends};
//!
//! let text = r#"{"curves": [{"knots": [[0, 0], [1, 2], [3, 2], [4, 0]], "basis": "catmull-rom"},
//!                          {"knots": [[0, 1], [1, 1], [2, 1], [3, 1], [4, 1]]}]}"#;
//! let curves = knot_file::parse(text, Format::Json)?;
//! assert_eq!(curves.len(), 2);
//! assert_eq!(curves[0].basis, Some(Basis::catmull_rom()));
//! // The second curve names no basis: it takes the default (here the B-spline), and its ends.
//! let bspline = matspline::spline::spec::parse_family("bspline")?;
//! let curve = curves[1].clone().into_curve(Some(&bspline), Ends::Open)?;
//! assert_eq!(curve.segment_count()?, 2);
//!
//! // The same first curve as CSV, and an error that says where.
//! let csv = knot_file::parse("0,0\n1,2\n3,2\n4,0\n", Format::Csv)?;
//! assert_eq!(csv[0].knots, curves[0].knots);
//! let bad = knot_file::parse("0,0\n1,two\n", Format::Csv).unwrap_err();
//! assert_eq!(bad.to_string(), "line 2: `two` is not a number");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::options::{READ_LIMIT, UsdOptions};
use super::read::{is_usd, read_text};
use super::stage::usd_file;
use std::path::Path;

pub use super::error::{KnotFileError, Problem};
pub use super::file_curve::{FileCurve, KnotParams};
pub use super::stage::{UsdFile, usd_curves};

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
/// [`READ_LIMIT`] bytes.
pub fn load(path: &Path) -> Result<Vec<FileCurve>, KnotFileError> {
    load_limited(path, READ_LIMIT)
}

/// [`load`], reading at most `limit` bytes.
pub fn load_limited(path: &Path, limit: u64) -> Result<Vec<FileCurve>, KnotFileError> {
    load_with(path, limit, &UsdOptions::default())
}

/// [`load_limited`], and for a USD stage ([`is_usd`]) the prims and time of `usd`.
pub fn load_with(
    path: &Path,
    limit: u64,
    usd: &UsdOptions,
) -> Result<Vec<FileCurve>, KnotFileError> {
    let fail = |problem| KnotFileError {
        path: path.display().to_string(),
        problem,
    };
    if is_usd(path) {
        return usd_file(path, limit, usd, false)
            .map(|u| u.curves)
            .map_err(fail);
    }
    let text = read_text(path, limit).map_err(fail)?;
    parse(&text, Format::guess(path, &text)).map_err(fail)
}

/// Parses the text of a knot file (a leading byte order mark is skipped).
pub fn parse(text: &str, format: Format) -> Result<Vec<FileCurve>, Problem> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let curves = match format {
        Format::Json => super::json::parse_json(text)?,
        Format::Csv => super::csv::parse_csv(text)?,
    };
    if curves.iter().all(|c| c.knots.is_empty()) {
        return Err(Problem::Empty);
    }
    Ok(curves)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spline::spec::{self, Parsed};
    use crate::spline::{Basis, Ends};
    use glam::DVec4;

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
    }

    /// Every fault in per-knot parameters names the knot, in both formats.
    #[test]
    fn per_knot_param_errors_name_the_knot() {
        let default = spec::parse_family("tcb(continuity=0.2)").unwrap();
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
