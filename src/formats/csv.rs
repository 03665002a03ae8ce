//! The CSV knot file: one knot a line, a blank line between curves, `#` comments, and an optional header naming per-knot parameters.
//!
//! A large file is read on every core: its text is cut at line ends into one part a thread, each
//! part is read on its own into pieces of curves ([`Part`]), and the parts are joined in order, a
//! piece that begins before any blank line of its part continuing the curve the part before left
//! open. Numbers are read by `fast-float2`, which reads exactly what `str::parse::<f64>` reads
//! (the same grammar, the same correctly rounded value; checked by a property test), faster. The
//! curves, their origins and the first error are those of reading the file line by line.

use super::error::Problem;
use super::file_curve::{FileCurve, KnotParams, point};
use super::read::excerpt;
use glam::DVec4;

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

/// Text below this is read on one thread (a thread costs more than it saves).
const PARALLEL_FROM: usize = 1 << 20;

/// One number of a line, as `str::parse::<f64>` reads it (leading and trailing whitespace
/// trimmed), and finite.
fn number(field: &str) -> Result<f64, String> {
    let f = field.trim();
    match fast_float2::parse::<f64, _>(f) {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(format!("`{}` is not a finite number", excerpt(f))),
        Err(_) => Err(format!("`{}` is not a number", excerpt(f))),
    }
}

/// Knots of one curve as a part read them: where the curve starts, its knots, and each knot's
/// parameters and line where the header names parameters. Lines count from the part's first.
#[derive(Default)]
struct Piece {
    /// Whether the piece began before any blank line of its part: it continues the curve the
    /// part before left open, if that one did.
    continues: bool,
    line: usize,
    knots: Vec<DVec4>,
    params: Option<Vec<KnotParams>>,
    param_lines: Vec<usize>,
}

/// Whether a curve is open at the end of a part: a knot came after the last blank line, a blank
/// line came after the last knot, or the part had neither (only comments): as before it.
#[derive(Clone, Copy, PartialEq)]
enum End {
    Open,
    Closed,
    AsBefore,
}

/// One part of the text, read.
struct Part {
    pieces: Vec<Piece>,
    end: End,
    /// The part's lines, so that the parts after it can number theirs.
    lines: usize,
}

/// What one line of knots holds.
#[derive(Debug, PartialEq)]
enum Line {
    /// Blank: it ends the curve before it.
    Blank,
    /// Only a comment: skipped.
    Comment,
    /// Numbers, in the reader's buffer.
    Numbers,
}

/// ASCII whitespace as `str::trim` sees it (its other whitespace is not ASCII).
fn ascii_space(b: u8) -> bool {
    matches!(b, b'\t' | b'\n' | 0x0B | 0x0C | b'\r' | b' ')
}

/// The line read in one pass over its bytes, numbers straight from the text into `xs`: `None`
/// where it holds anything this pass does not take (a byte that is not ASCII, a field that is not
/// a finite number, anything after a number but a comma or a comment), for [`slow_line`] to read
/// and say what is wrong. Where it answers, it answers as `slow_line` does.
fn fast_line(raw: &[u8], xs: &mut Vec<f64>) -> Option<Line> {
    let n = raw.len();
    let skip = |mut i: usize| {
        while i < n && ascii_space(raw[i]) {
            i += 1;
        }
        i
    };
    let mut i = skip(0);
    if i == n {
        return Some(Line::Blank);
    }
    if raw[i] == b'#' {
        return Some(Line::Comment);
    }
    loop {
        let (x, used) = fast_float2::parse_partial::<f64, _>(&raw[i..]).ok()?;
        if used == 0 || !x.is_finite() {
            return None;
        }
        xs.push(x);
        i = skip(i + used);
        if i == n || raw[i] == b'#' {
            return Some(Line::Numbers);
        }
        if raw[i] != b',' {
            return None;
        }
        i = skip(i + 1);
    }
}

/// The line read as the format defines it: blank where it trims to nothing, a comment where
/// nothing is before its `#`, else comma-separated numbers ([`number`]) into `xs`, or what is
/// wrong with the first that is not one.
fn slow_line(raw: &str, xs: &mut Vec<f64>, line: usize) -> Result<Line, Problem> {
    if raw.trim().is_empty() {
        return Ok(Line::Blank);
    }
    let body = raw.split('#').next().unwrap_or("").trim();
    if body.is_empty() {
        return Ok(Line::Comment);
    }
    for f in body.split(',') {
        xs.push(number(f).map_err(|message| Problem::Csv { line, message })?);
    }
    Ok(Line::Numbers)
}

/// The lines of `text` as `str::lines` gives them (a trailing `\r` of a `\r\n` dropped), found
/// with `memchr`.
fn lines(text: &str) -> impl Iterator<Item = &str> {
    let mut rest = text;
    std::iter::from_fn(move || {
        if rest.is_empty() {
            return None;
        }
        let (line, after) = match memchr::memchr(b'\n', rest.as_bytes()) {
            Some(at) => (&rest[..at], &rest[at + 1..]),
            None => (rest, ""),
        };
        rest = after;
        Some(line.strip_suffix('\r').unwrap_or(line))
    })
}

/// Reads `text`, whose first line is line 1 of the part, as knot lines under `header`: the part's
/// pieces, or the first error with its line in the part.
fn read_part(text: &str, header: Option<&Header>) -> Result<Part, Problem> {
    let mut pieces: Vec<Piece> = Vec::new();
    let mut end = End::AsBefore;
    let mut xs: Vec<f64> = Vec::with_capacity(8);
    let mut lines_read = 0;
    // At most a knot a line: room for them all at once in the part's first curve (most files
    // with many knots have one long curve, or its part of one), so that they are never moved.
    let room = memchr::memchr_iter(b'\n', text.as_bytes()).count() + 1;
    for (n, raw) in lines(text).enumerate() {
        let line = n + 1;
        lines_read = line;
        xs.clear();
        let kind = match fast_line(raw.as_bytes(), &mut xs) {
            Some(kind) => kind,
            None => {
                xs.clear();
                slow_line(raw, &mut xs, line)?
            }
        };
        match kind {
            Line::Blank => {
                end = End::Closed;
                continue;
            }
            Line::Comment => continue,
            Line::Numbers => {}
        }
        let (coordinates, params) = match header {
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
        if end != End::Open {
            let mut knots = Vec::new();
            if pieces.is_empty() {
                // Room is only asked for, not touched: where the memory cannot even be
                // reserved, the knots grow as they come instead.
                let _ = knots.try_reserve(room.saturating_sub(line));
            }
            pieces.push(Piece {
                continues: end == End::AsBefore,
                line,
                knots,
                params: params.as_ref().map(|_| Vec::new()),
                ..Piece::default()
            });
            end = End::Open;
        }
        let piece = pieces.last_mut().expect("a piece is open");
        piece.knots.push(knot);
        if let (Some(all), Some(p)) = (piece.params.as_mut(), params) {
            all.push(p);
            piece.param_lines.push(line);
        }
    }
    Ok(Part {
        pieces,
        end,
        lines: lines_read,
    })
}

/// `text` cut at line ends into at most `parts` parts of about equal size.
fn cut(text: &str, parts: usize) -> Vec<&str> {
    let mut out = Vec::with_capacity(parts);
    let mut rest = text;
    for k in (1..=parts).rev() {
        if k == 1 || rest.is_empty() {
            out.push(rest);
            break;
        }
        let at = (rest.len() / k).max(1);
        let end = rest.as_bytes()[at..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(rest.len(), |p| at + p + 1);
        let (part, after) = rest.split_at(end);
        out.push(part);
        rest = after;
    }
    out
}

/// The first line that is neither blank nor only a comment: its number and the text from it on,
/// or `None` where there is none.
fn first_body(text: &str) -> Option<(usize, &str, &str)> {
    let mut at = 0;
    for (n, raw) in text.split_inclusive('\n').enumerate() {
        let line = raw.strip_suffix('\n').unwrap_or(raw);
        let line = line.strip_suffix('\r').unwrap_or(line);
        let body = line.split('#').next().unwrap_or("").trim();
        if !line.trim().is_empty() && !body.is_empty() {
            return Some((n + 1, body, &text[at..]));
        }
        at += raw.len();
    }
    None
}

/// A CSV text's knot lines: after the header where there is one, else from the first body line.
struct KnotLines<'a> {
    header: Option<Header>,
    text: &'a str,
    /// The number of its first line in the file.
    first: usize,
}

/// `text`'s knot lines; `None` for a text with no body line.
fn knot_lines(text: &str) -> Result<Option<KnotLines<'_>>, Problem> {
    let Some((first_line, body, from)) = first_body(text) else {
        return Ok(None);
    };
    let header = csv_header(body, first_line)?;
    Ok(Some(match header {
        Some(_) => KnotLines {
            header,
            text: from.split_once('\n').map_or("", |(_, rest)| rest),
            first: first_line + 1,
        },
        None => KnotLines {
            header,
            text: from,
            first: first_line,
        },
    }))
}

pub(crate) fn parse_csv(text: &str) -> Result<Vec<FileCurve>, Problem> {
    let Some(KnotLines {
        header,
        text: knot_text,
        first,
    }) = knot_lines(text)?
    else {
        return Ok(Vec::new());
    };
    let threads = if knot_text.len() < PARALLEL_FROM {
        1
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get().min(16))
    };
    let texts = cut(knot_text, threads);
    let header = header.as_ref();
    let parts: Vec<Result<Part, Problem>> = if texts.len() == 1 {
        vec![read_part(texts[0], header)]
    } else {
        std::thread::scope(|scope| {
            let handles: Vec<_> = texts
                .iter()
                .map(|t| scope.spawn(move || read_part(t, header)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
                .collect()
        })
    };
    join(parts, first)
}

/// The parts, read in order, as curves: lines numbered from `first`, the first error in the file
/// the error.
fn join(parts: Vec<Result<Part, Problem>>, first: usize) -> Result<Vec<FileCurve>, Problem> {
    let mut curves: Vec<FileCurve> = Vec::new();
    let mut open = false;
    let mut before = first - 1;
    for part in parts {
        let part = part.map_err(|p| match p {
            Problem::Csv { line, message } => Problem::Csv {
                line: line + before,
                message,
            },
            other => other,
        })?;
        for piece in part.pieces {
            let lines = piece
                .param_lines
                .iter()
                .map(|l| format!("line {}", l + before));
            match curves.last_mut() {
                Some(curve) if piece.continues && open => {
                    curve.knots.extend_from_slice(&piece.knots);
                    if let (Some(all), Some(p)) = (curve.params.as_mut(), piece.params) {
                        all.extend(p);
                    }
                    curve.param_origins.extend(lines);
                }
                _ => curves.push(FileCurve {
                    origin: format!("the curve at line {}", piece.line + before),
                    knots: piece.knots,
                    params: piece.params,
                    param_origins: lines.collect(),
                    ..FileCurve::default()
                }),
            }
            open = true;
        }
        open = match part.end {
            End::Open => true,
            End::Closed => false,
            End::AsBefore => open,
        };
        before += part.lines;
    }
    Ok(curves)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The file read on one thread, line by line, as every part reads it.
    fn one_thread(text: &str) -> Result<Vec<FileCurve>, Problem> {
        in_parts(text, 1)
    }

    /// The same text cut into `parts` parts at every line end it may fall on.
    fn in_parts(text: &str, parts: usize) -> Result<Vec<FileCurve>, Problem> {
        let Some(lines) = knot_lines(text)? else {
            return Ok(Vec::new());
        };
        let read = cut(lines.text, parts)
            .into_iter()
            .map(|t| read_part(t, lines.header.as_ref()))
            .collect();
        join(read, lines.first)
    }

    fn same(a: &Result<Vec<FileCurve>, Problem>, b: &Result<Vec<FileCurve>, Problem>) -> bool {
        match (a, b) {
            (Ok(a), Ok(b)) => a == b,
            (Err(a), Err(b)) => a.to_string() == b.to_string(),
            _ => false,
        }
    }

    /// A line of a knot file: knots, blank lines, comments, stray text and numbers of every
    /// shape, so that parts begin and end everywhere: in a curve, between curves, on comments.
    fn a_line() -> impl Strategy<Value = String> {
        prop_oneof![
            4 => (-1e3f64..1e3, -1e3f64..1e3).prop_map(|(x, y)| format!("{x},{y}")),
            2 => (-1e3f64..1e3, -1e3f64..1e3, 0.0f64..2.0).prop_map(|(x, y, w)| format!("{x}, {y},0,{w}")),
            2 => Just(String::new()),
            1 => Just("   \t".to_string()),
            1 => Just("# a comment".to_string()),
            1 => Just("1,2 # after".to_string()),
            1 => Just("1,2\r".to_string()),
            1 => Just("1,two".to_string()),
            1 => Just("1,2,3,4,5".to_string()),
        ]
    }

    proptest! {
        /// Cut into parts anywhere, a file reads as it reads line by line: the same curves, the
        /// same origins, the same first error at the same line.
        #[test]
        fn parts_read_what_one_thread_reads(
            lines in proptest::collection::vec(a_line(), 0..40),
            header in prop_oneof![Just(None), Just(Some("x,y")), Just(Some("x,y,z,w,tension"))],
            parts in 1usize..6,
        ) {
            let mut text = header.map(|h| format!("# head\n{h}\n")).unwrap_or_default();
            text.push_str(&lines.join("\n"));
            let want = one_thread(&text);
            let got = in_parts(&text, parts);
            prop_assert!(same(&want, &got), "{text:?} in {parts} parts:\n{want:?}\n{got:?}");
        }

        /// The one-pass reading of a line, where it answers, answers as the format's definition
        /// does: the same kind of line and the same numbers, bit for bit.
        #[test]
        fn the_fast_line_reads_as_the_slow(s in "[ \t]{0,2}([-+]?[0-9]{0,4}(\\.[0-9]{0,4})?([eE][-+]?[0-9]{0,3})?|inf|NaN)[ \t]{0,2}([,#;x \u{a0}\r][ \t]{0,2}[-+]?[0-9]{0,4}(\\.[0-9]{0,3})?){0,4}[ \t#a]{0,2}") {
            let mut fast = Vec::new();
            let mut slow = Vec::new();
            if let Some(kind) = fast_line(s.as_bytes(), &mut fast) {
                let want = slow_line(&s, &mut slow, 1);
                prop_assert!(matches!(&want, Ok(k) if *k == kind), "{:?}: {:?} vs {:?}", s, kind, want);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                prop_assert_eq!(bits(&fast), bits(&slow), "{:?}", s);
            }
        }

        /// `fast-float2` reads what `str::parse::<f64>` reads: the same values, the same refusals.
        #[test]
        fn numbers_are_read_as_std_reads_them(s in "[-+]?[0-9]{0,20}(\\.[0-9]{0,20})?([eE][-+]?[0-9]{0,4})?|[-+]?(inf|infinity|nan|NaN|INF)|[0-9a-z.+eE_ -]{0,12}") {
            let std = s.trim().parse::<f64>().ok().filter(|x| x.is_finite());
            let ours = number(&s).ok();
            prop_assert_eq!(std.map(f64::to_bits), ours.map(f64::to_bits), "{:?}", s);
        }
    }

    #[test]
    fn a_large_file_reads_on_every_core_as_on_one() {
        let mut text = String::from("x,y,z\n");
        for k in 0..120_000 {
            if k % 7_919 == 0 {
                text.push('\n');
            }
            if k % 5_003 == 0 {
                text.push_str("# a comment\n");
            }
            text.push_str(&format!("{},{},{}\n", k as f64 * 0.1, (k as f64).sin(), k));
        }
        assert!(text.len() > PARALLEL_FROM);
        let want = one_thread(&text).unwrap();
        assert_eq!(parse_csv(&text).unwrap(), want);
        assert!(want.len() > 10);
        // Knot 117 000's line, its last field made bad: an error in the last part, numbered as
        // the file numbers it.
        let bad = text.replace(",117000\n", ",117000x\n");
        assert_ne!(bad, text);
        let line = bad.lines().position(|l| l.ends_with(",117000x")).unwrap() + 1;
        let err = parse_csv(&bad).unwrap_err().to_string();
        assert!(err.starts_with(&format!("line {line}: ")), "{err}");
    }
}
