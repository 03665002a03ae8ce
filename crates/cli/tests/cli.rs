//! The command-line contract of `docs/cli.md` (commands, knot files, basis specification
//! strings", "Uniform sampling"), checked by running the built `matspline` binary.
//!
//! Only the commands that exist without a GPU are covered: `matrix`, `analyze`, `tessellate --cpu`
//! and `svg`. Numbers written by the binary are parsed back and compared with the library's f64
//! reference ([`matspline::spline::reference::uniform`]) bit for bit, since `docs/cli.md` promises shortest
//! round-trip output.

use glam::DVec4;
use matspline::spline::reference;
use matspline::{Basis, Curve, Ends};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

// ---------------------------------------------------------------------------------------------
// Running the binary
// ---------------------------------------------------------------------------------------------

/// What one run of the binary gave.
struct Run {
    what: String,
    code: Option<i32>,
    stdout: Vec<u8>,
    stderr: String,
}

impl Run {
    fn text(&self) -> String {
        String::from_utf8(self.stdout.clone())
            .unwrap_or_else(|e| panic!("{}: stdout is not UTF-8: {e}", self.what))
    }

    /// Asserts exit status 0 and a clean stderr, and returns stdout as text.
    fn ok(&self) -> String {
        assert_eq!(
            self.code,
            Some(0),
            "{}: expected success, stderr:\n{}",
            self.what,
            self.stderr
        );
        assert!(
            !self.stderr.contains("panicked"),
            "{}: {}",
            self.what,
            self.stderr
        );
        self.text()
    }
}

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_matspline")
}

fn run<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Run {
    let out = Command::new(bin())
        .args(args)
        .output()
        .expect("the matspline binary runs");
    let what = format!(
        "matspline {}",
        args.iter()
            .map(|a| a.as_ref().to_string_lossy().into_owned())
            .collect::<Vec<_>>()
            .join(" ")
    );
    Run {
        what,
        code: out.status.code(),
        stdout: out.stdout,
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// A fresh, empty directory for one test.
fn tmpdir(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("cli")
        .join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn write(dir: &Path, name: &str, contents: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, contents).expect("write temp file");
    p
}

fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 temp path")
}

/// An input error, as `docs/cli.md` defines it: exit status 2, nothing on stdout, no panic, a message on stderr that
/// names each of `mentions`, in one paragraph.
#[track_caller]
fn assert_input_error(r: &Run, mentions: &[&str]) {
    assert!(
        !r.stderr.contains("panicked"),
        "{}: panicked:\n{}",
        r.what,
        r.stderr
    );
    assert_eq!(
        r.code,
        Some(2),
        "{}: expected exit status 2, stderr:\n{}",
        r.what,
        r.stderr
    );
    assert!(
        r.stdout.is_empty(),
        "{}: expected nothing on stdout, got {:?}",
        r.what,
        String::from_utf8_lossy(&r.stdout)
    );
    let msg = r.stderr.trim();
    assert!(!msg.is_empty(), "{}: no message on stderr", r.what);
    for m in mentions {
        assert!(
            msg.contains(m),
            "{}: the message should name `{m}`:\n{msg}",
            r.what
        );
    }
    assert!(
        msg.lines().all(|l| !l.trim().is_empty()),
        "{}: the message is not one paragraph:\n{msg}",
        r.what
    );
}

// ---------------------------------------------------------------------------------------------
// Parsing the outputs
// ---------------------------------------------------------------------------------------------

const HEADER: &str = "curve,segment,t,x,y,z,w,dx,dy,dz,u";
const FIELDS: [&str; 11] = [
    "curve", "segment", "t", "x", "y", "z", "w", "dx", "dy", "dz", "u",
];

/// One vertex line of the csv or json output.
#[derive(Clone, Debug, PartialEq)]
struct Row {
    curve: usize,
    segment: usize,
    /// `t, x, y, z, w, dx, dy, dz, u`.
    v: [f64; 9],
}

impl Row {
    fn t(&self) -> f64 {
        self.v[0]
    }
    fn pos(&self) -> DVec4 {
        DVec4::new(self.v[1], self.v[2], self.v[3], self.v[4])
    }
    fn u(&self) -> f64 {
        self.v[8]
    }
}

fn num(text: &str, ctx: &str) -> f64 {
    text.parse::<f64>()
        .unwrap_or_else(|_| panic!("{ctx}: `{text}` is not a number"))
}

fn parse_csv(out: &str) -> Vec<Row> {
    let mut lines = out.lines();
    assert_eq!(lines.next(), Some(HEADER), "csv header");
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 11, "csv line `{l}`");
            let mut v = [0.0; 9];
            for (k, x) in v.iter_mut().enumerate() {
                *x = num(f[k + 2], l);
            }
            Row {
                curve: f[0].parse().unwrap_or_else(|_| panic!("curve in `{l}`")),
                segment: f[1].parse().unwrap_or_else(|_| panic!("segment in `{l}`")),
                v,
            }
        })
        .collect()
}

/// The json output, checked with serde_json for its shape and read textually for its numbers, so
/// that they are compared exactly (serde_json's default float parsing is not round-trip exact).
fn parse_json_rows(out: &str) -> Vec<Row> {
    let doc: Value = serde_json::from_str(out).expect("tessellate --format json is valid JSON");
    let arr = doc.as_array().expect("an array of objects");
    for obj in arr {
        let obj = obj.as_object().expect("each vertex is an object");
        let keys: Vec<&str> = obj.keys().map(String::as_str).collect();
        let mut want = FIELDS.to_vec();
        want.sort_unstable();
        let mut got = keys.clone();
        got.sort_unstable();
        assert_eq!(got, want, "vertex keys");
        assert!(obj["curve"].is_u64() && obj["segment"].is_u64(), "{obj:?}");
        for k in &FIELDS[2..] {
            assert!(obj[*k].is_number(), "`{k}` is a number in {obj:?}");
        }
    }
    // Exact numbers: scan `"key":value` pairs in the text of each object.
    let mut rows = Vec::new();
    let mut rest = out;
    while let Some(open) = rest.find('{') {
        let close = rest[open..].find('}').expect("closing brace") + open;
        let body = &rest[open + 1..close];
        rest = &rest[close + 1..];
        let mut map = std::collections::HashMap::new();
        for pair in body.split(',') {
            let (k, v) = pair.split_once(':').expect("key:value");
            map.insert(k.trim().trim_matches('"').to_string(), v.trim().to_string());
        }
        let mut v = [0.0; 9];
        for (k, x) in v.iter_mut().enumerate() {
            *x = num(&map[FIELDS[k + 2]], body);
        }
        rows.push(Row {
            curve: map["curve"].parse().expect("curve"),
            segment: map["segment"].parse().expect("segment"),
            v,
        });
    }
    assert_eq!(rows.len(), arr.len(), "objects found in the text");
    rows
}

/// The `bin` output as `[position, tangent]` f32 quadruples.
fn parse_bin(bytes: &[u8]) -> Vec<[f32; 8]> {
    assert_eq!(bytes.len() % 32, 0, "bin is 32 bytes per vertex");
    bytes
        .chunks_exact(32)
        .map(|c| {
            let mut v = [0f32; 8];
            for (k, x) in v.iter_mut().enumerate() {
                *x = f32::from_le_bytes(c[4 * k..4 * k + 4].try_into().unwrap());
            }
            v
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// The reference
// ---------------------------------------------------------------------------------------------

fn basis(spec: &str) -> Basis {
    spec.parse()
        .unwrap_or_else(|e| panic!("spec `{spec}`: {e}"))
}

fn k2(pts: &[[f64; 2]]) -> Vec<DVec4> {
    pts.iter()
        .map(|p| DVec4::new(p[0], p[1], 0.0, 1.0))
        .collect()
}

fn json_points(k: &[DVec4], dims: usize) -> String {
    let pts: Vec<String> = k
        .iter()
        .map(|p| {
            let a = p.to_array();
            let xs: Vec<String> = a[..dims].iter().map(|x| format!("{x:?}")).collect();
            format!("[{}]", xs.join(", "))
        })
        .collect();
    format!("[{}]", pts.join(", "))
}

/// The rows the reference gives for `curves`, in input order.
fn reference_rows(curves: &[Curve], samples: usize) -> Vec<Row> {
    let mut rows = Vec::new();
    for (n, c) in curves.iter().enumerate() {
        for v in reference::uniform(c, samples as u32).expect("reference curve") {
            let (p, d) = (v.position, v.tangent);
            rows.push(Row {
                curve: n,
                segment: v.segment,
                v: [v.t, p.x, p.y, p.z, p.w, d.x, d.y, d.z, v.u],
            });
        }
    }
    rows
}

/// Bit-for-bit equality of output and reference.
#[track_caller]
fn assert_rows_exact(got: &[Row], want: &[Row], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: vertex count");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(
            (g.curve, g.segment),
            (w.curve, w.segment),
            "{what}: vertex {k}"
        );
        for f in 0..9 {
            assert_eq!(
                g.v[f].to_bits(),
                w.v[f].to_bits(),
                "{what}: vertex {k} field `{}`: got {:?}, reference {:?}",
                FIELDS[f + 2],
                g.v[f],
                w.v[f]
            );
        }
    }
}

/// The uniform numbering of `docs/conventions.md` for each curve of `rows`: `n_c·S + 1` vertices, vertex `k` on
/// segment `min(⌊k/S⌋, n − 1)` at `t = (k − i·S)/S`, `u = (i + t)/n` from 0 to 1.
#[track_caller]
fn assert_numbering(rows: &[Row], segments: &[usize], samples: usize) {
    let total: usize = segments.iter().map(|n| n * samples + 1).sum();
    assert_eq!(rows.len(), total, "vertex count for segments {segments:?}");
    let mut at = 0;
    for (c, &n) in segments.iter().enumerate() {
        let count = n * samples + 1;
        let curve = &rows[at..at + count];
        at += count;
        for (k, r) in curve.iter().enumerate() {
            let i = (k / samples).min(n - 1);
            assert_eq!(r.curve, c, "curve of vertex {k}");
            assert_eq!(r.segment, i, "curve {c} vertex {k}: segment");
            let t = (k - i * samples) as f64 / samples as f64;
            assert_eq!(r.t(), t, "curve {c} vertex {k}: t");
            let u = (i as f64 + t) / n as f64;
            assert!(
                (r.u() - u).abs() <= 1e-15,
                "curve {c} vertex {k}: u = {} instead of {u}",
                r.u()
            );
        }
        assert_eq!(curve[0].u(), 0.0, "curve {c}: u starts at 0");
        let last = curve.last().unwrap();
        assert_eq!(
            (last.segment, last.t(), last.u()),
            (n - 1, 1.0, 1.0),
            "curve {c}: the last vertex is t = 1 of the last segment"
        );
    }
}

#[track_caller]
fn assert_near(a: DVec4, b: DVec4, what: &str) {
    let tol = 1e-12 * (1.0 + b.abs().max_element());
    assert!((a - b).abs().max_element() <= tol, "{what}: {a} is not {b}");
}

/// Six 2D knots with inexact decimal coordinates.
fn six_knots() -> Vec<DVec4> {
    k2(&[
        [0.3, 0.7],
        [1.0, 2.0],
        [3.1, 2.2],
        [4.0, 0.0],
        [6.0, 1.0],
        [7.5, -2.25],
    ])
}

fn tess(knots: &Path, basis: &str, extra: &[&str]) -> Run {
    let mut args = vec!["tessellate", "--cpu", "--basis", basis, "--knots", s(knots)];
    args.extend_from_slice(extra);
    run(&args)
}

// ---------------------------------------------------------------------------------------------
// --help
// ---------------------------------------------------------------------------------------------

#[test]
fn help_exits_zero() {
    for args in [
        &["--help"][..],
        &["tessellate", "--help"],
        &["matrix", "--help"],
        &["analyze", "--help"],
        &["svg", "--help"],
    ] {
        let r = run(args);
        let out = r.ok();
        assert!(out.contains("Usage"), "{}: {out}", r.what);
    }
}

// ---------------------------------------------------------------------------------------------
// matrix
// ---------------------------------------------------------------------------------------------

fn table_rows(out: &str) -> Vec<Vec<f64>> {
    out.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| l.split_whitespace().map(|x| num(x, l)).collect())
        .collect()
}

#[test]
fn matrix_prints_four_rows_of_four() {
    let bspline = [
        [-1.0, 3.0, -3.0, 1.0],
        [3.0, -6.0, 3.0, 0.0],
        [-3.0, 0.0, 3.0, 0.0],
        [1.0, 4.0, 1.0, 0.0],
    ];
    let rows = table_rows(&run(&["matrix", "bspline"]).ok());
    assert_eq!(rows.len(), 4, "{rows:?}");
    for (r, want) in rows.iter().zip(bspline) {
        assert_eq!(r.len(), 4, "{rows:?}");
        for (x, w) in r.iter().zip(want) {
            assert!((x - w / 6.0).abs() < 1e-15, "{rows:?}");
        }
    }
    // Shortest round-trip: the printed numbers are the library's matrix exactly.
    for spec in [
        "bspline",
        "cardinal(c=0.3)",
        "tspline(t1=0.25, t2=0.7)",
        "bezier",
    ] {
        let rows = table_rows(&run(&["matrix", spec]).ok());
        let m = basis(spec).matrix();
        assert_eq!(rows, m.map(|r| r.to_vec()).to_vec(), "{spec}");
    }
}

#[test]
fn matrix_json() {
    for (spec, step) in [
        ("bspline", 1),
        ("bezier", 3),
        ("catmull-rom", 1),
        ("beta(b1=2, b2=3)", 1),
        (
            "matrix(1,2,3,4, 5,6,7,8, 9,10,11,12, 13,14,15,16, step=2)",
            2,
        ),
    ] {
        let out = run(&["matrix", spec, "--json"]).ok();
        let v: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{spec}: {e}: {out}"));
        let obj = v.as_object().expect("an object");
        let mut keys: Vec<&str> = obj.keys().map(String::as_str).collect();
        keys.sort_unstable();
        assert_eq!(keys, ["basis", "matrix", "step"], "{spec}");
        assert_eq!(obj["basis"], Value::from(spec));
        assert_eq!(obj["step"], Value::from(step), "{spec}");
        let m = obj["matrix"].as_array().expect("matrix is an array");
        assert_eq!(m.len(), 4);
        let want = basis(spec).matrix();
        for (row, w) in m.iter().zip(want) {
            let row = row.as_array().expect("a row is an array");
            assert_eq!(row.len(), 4);
            for (x, w) in row.iter().zip(w) {
                let x = x.as_f64().expect("a number");
                assert!(
                    (x - w).abs() <= 1e-15 * (1.0 + w.abs()),
                    "{spec}: {x} vs {w}"
                );
            }
        }
    }
    let out = run(&["matrix", "bspline", "--json"]).ok();
    let m: Value = serde_json::from_str(&out).unwrap();
    assert!((m["matrix"][3][1].as_f64().unwrap() - 2.0 / 3.0).abs() < 1e-15);
    assert!((m["matrix"][0][0].as_f64().unwrap() + 1.0 / 6.0).abs() < 1e-15);
}

fn as_m_json(spec: &str) -> [f64; 5] {
    let out = run(&["matrix", spec, "--as-m", "--json"]).ok();
    let v: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{spec}: {e}: {out}"));
    let obj = v.as_object().expect("an object");
    let mut keys: Vec<&str> = obj.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(keys, ["d", "g", "i", "s", "t"], "{spec}");
    ["i", "s", "g", "t", "d"].map(|k| obj[k].as_f64().expect("a number"))
}

#[test]
fn matrix_as_m() {
    let near = |a: [f64; 5], b: [f64; 5]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
    let cr = as_m_json("catmull-rom");
    assert!(near(cr, [0.0, 0.5, 0.5, 2.0, 0.5]), "{cr:?}");
    let b = as_m_json("bspline");
    assert!(near(b, [1.0 / 3.0, 0.5, 0.5, 2.0, 0.5]), "{b:?}");
    let m = as_m_json("mspline(i=0.2, s=0.3, g=0.4, t=1.5, d=0.6)");
    assert!(near(m, [0.2, 0.3, 0.4, 1.5, 0.6]), "{m:?}");
    // The text form gives the same parameters, named `i s g t d` as in the memo.
    for spec in ["catmull-rom", "bspline", "cardinal(c=0.3)"] {
        let text = run(&["matrix", spec, "--as-m"]).ok();
        let text = text.trim();
        for key in ["i", "s", "g", "t", "d"] {
            assert!(text.contains(key), "{spec}: {text}");
        }
        // It is printed as an `mspline(…)` spec that gives back the basis.
        if let Ok(back) = text.parse::<Basis>() {
            let (a, b) = (back.matrix(), basis(spec).matrix());
            for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
                assert!((x - y).abs() < 1e-12, "{spec}: {text}");
            }
        }
    }
}

#[test]
fn matrix_as_m_of_bezier_fails_with_a_reason() {
    for extra in [&[][..], &["--json"]] {
        let mut args = vec!["matrix", "bezier", "--as-m"];
        args.extend_from_slice(extra);
        let r = run(&args);
        assert_input_error(&r, &["bezier"]);
        assert!(r.stderr.contains("step"), "the reason: {}", r.stderr);
    }
    // A basis that is not translation invariant has no M-spline parameters either.
    let r = run(&[
        "matrix",
        "matrix(1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1)",
        "--as-m",
    ]);
    assert_input_error(&r, &["translation"]);
}

// ---------------------------------------------------------------------------------------------
// analyze
// ---------------------------------------------------------------------------------------------

const ANALYSIS_KEYS: [&str; 11] = [
    "translation_invariant",
    "c0",
    "c1",
    "c2",
    "g1",
    "g1_ratio",
    "g2",
    "beta",
    "interpolating",
    "convex_hull",
    "m_spline",
];

/// The analysis of `spec`, checked for the documented keys and their JSON types.
fn analysis(spec: &str) -> serde_json::Map<String, Value> {
    let out = run(&["analyze", spec, "--json"]).ok();
    let v: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{spec}: {e}: {out}"));
    let obj = v.as_object().expect("one object").clone();
    let mut keys: Vec<&str> = obj.keys().map(String::as_str).collect();
    keys.sort_unstable();
    let mut want = ANALYSIS_KEYS.to_vec();
    want.sort_unstable();
    assert_eq!(keys, want, "{spec}: keys");
    for k in [
        "translation_invariant",
        "c0",
        "c1",
        "c2",
        "g1",
        "g2",
        "interpolating",
        "convex_hull",
    ] {
        assert!(
            obj[k].is_boolean(),
            "{spec}: `{k}` is a bool, got {}",
            obj[k]
        );
    }
    // g1_ratio: a number exactly when g1.
    assert_eq!(
        obj["g1_ratio"].is_number(),
        obj["g1"] == true,
        "{spec}: g1_ratio"
    );
    if !obj["g1_ratio"].is_number() {
        assert!(obj["g1_ratio"].is_null(), "{spec}: g1_ratio");
    }
    // beta: [b1, b2] exactly when g2.
    match &obj["beta"] {
        Value::Null => assert_eq!(obj["g2"], false, "{spec}: beta is null only without g2"),
        Value::Array(b) => {
            assert_eq!(obj["g2"], true, "{spec}");
            assert_eq!(b.len(), 2, "{spec}: beta");
            assert!(b.iter().all(Value::is_number), "{spec}: beta");
        }
        other => panic!("{spec}: beta is {other}"),
    }
    match &obj["m_spline"] {
        Value::Null => {}
        Value::Object(m) => {
            let mut keys: Vec<&str> = m.keys().map(String::as_str).collect();
            keys.sort_unstable();
            assert_eq!(keys, ["d", "g", "i", "s", "t"], "{spec}: m_spline");
            assert!(m.values().all(Value::is_number), "{spec}: m_spline");
        }
        other => panic!("{spec}: m_spline is {other}"),
    }
    obj
}

fn flags(a: &serde_json::Map<String, Value>) -> [bool; 8] {
    [
        "translation_invariant",
        "c0",
        "c1",
        "c2",
        "g1",
        "g2",
        "interpolating",
        "convex_hull",
    ]
    .map(|k| a[k].as_bool().unwrap())
}

fn close(v: &Value, want: f64) -> bool {
    v.as_f64().is_some_and(|x| (x - want).abs() < 1e-9)
}

#[test]
fn analyze_json_keys_types_and_values() {
    //                          ti    c0    c1     c2     g1     g2     interp convex
    let b = analysis("bspline");
    assert_eq!(flags(&b), [true, true, true, true, true, true, false, true]);
    assert!(close(&b["g1_ratio"], 1.0));
    assert!(close(&b["beta"][0], 1.0) && close(&b["beta"][1], 0.0));
    assert!(close(&b["m_spline"]["i"], 1.0 / 3.0), "{}", b["m_spline"]);

    let cr = analysis("catmull-rom");
    assert_eq!(
        flags(&cr),
        [true, true, true, false, true, false, true, false]
    );
    assert!(close(&cr["g1_ratio"], 1.0));
    assert!(cr["beta"].is_null());
    for (k, v) in [("i", 0.0), ("s", 0.5), ("g", 0.5), ("t", 2.0), ("d", 0.5)] {
        assert!(close(&cr["m_spline"][k], v), "catmull-rom m_spline.{k}");
    }

    let beta = analysis("beta(b1=2,b2=3)");
    assert_eq!(
        flags(&beta),
        [true, true, false, false, true, true, false, true]
    );
    assert!(close(&beta["g1_ratio"], 2.0), "{}", beta["g1_ratio"]);
    assert!(
        close(&beta["beta"][0], 2.0) && close(&beta["beta"][1], 3.0),
        "{}",
        beta["beta"]
    );
    assert!(beta["m_spline"].is_object());

    // Ease: zero derivative at the joints, so C1 but not G1 (which asks a non-vanishing derivative).
    let ease = analysis("ease");
    assert_eq!(
        flags(&ease),
        [true, true, true, false, false, false, true, true]
    );
    assert!(ease["g1_ratio"].is_null() && ease["beta"].is_null());

    let bz = analysis("bezier");
    assert_eq!(
        flags(&bz),
        [true, true, false, false, false, false, false, true]
    );
    assert!(bz["g1_ratio"].is_null() && bz["beta"].is_null() && bz["m_spline"].is_null());
}

#[test]
fn analyze_text_names_every_key() {
    for spec in ["bspline", "bezier"] {
        let out = run(&["analyze", spec]).ok();
        for k in ANALYSIS_KEYS {
            assert!(out.contains(k), "{spec}: `{k}` missing from\n{out}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// tessellate --cpu
// ---------------------------------------------------------------------------------------------

#[test]
fn csv_numbering_and_exact_reference() {
    let dir = tmpdir("csv_numbering_and_exact_reference");
    let knots = six_knots();
    let file = write(&dir, "k.json", &json_points(&knots, 2));
    for (spec, samples, segments) in [
        ("bspline", 5, 3),
        ("catmull-rom", 1, 3),
        ("beta(b1=2, b2=3)", 7, 3),
        ("tspline(t1=0.25, t2=0.7)", 3, 3),
    ] {
        let out = tess(&file, spec, &["--samples", &samples.to_string()]).ok();
        assert!(out.ends_with('\n'));
        let rows = parse_csv(&out);
        assert_numbering(&rows, &[segments], samples);
        let curve = Curve::new(knots.clone(), basis(spec), Ends::Open);
        assert_rows_exact(&rows, &reference_rows(&[curve], samples), spec);
        // z = 0 for 2D knots, and the default width is 1, interpolated.
        for r in &rows {
            assert_eq!(r.v[3], 0.0);
            assert_eq!(r.v[7], 0.0, "dz");
            assert!((r.v[4] - 1.0).abs() < 1e-14, "{spec}: w = {}", r.v[4]);
        }
    }
    // Bézier: step 3, 7 knots give 2 segments.
    let bz = file_with(&dir, "bz.json", 7);
    let rows = parse_csv(&tess(&bz.0, "bezier", &["--samples", "4"]).ok());
    assert_numbering(&rows, &[2], 4);
    let curve = Curve::new(bz.1, Basis::bezier(), Ends::Open);
    assert_rows_exact(&rows, &reference_rows(&[curve], 4), "bezier");
}

/// A JSON knot file of `m` 2D knots on a wiggly line.
fn file_with(dir: &Path, name: &str, m: usize) -> (PathBuf, Vec<DVec4>) {
    let knots: Vec<DVec4> = (0..m)
        .map(|i| {
            let x = i as f64 * 1.1;
            DVec4::new(x, (x * 0.7).sin() * 3.0, 0.0, 1.0)
        })
        .collect();
    (write(dir, name, &json_points(&knots, 2)), knots)
}

#[test]
fn default_samples_is_16() {
    let dir = tmpdir("default_samples_is_16");
    let file = write(&dir, "k.json", &json_points(&six_knots(), 2));
    let rows = parse_csv(&tess(&file, "bspline", &[]).ok());
    assert_numbering(&rows, &[3], 16);
}

#[test]
fn json_format_has_the_csv_fields() {
    let dir = tmpdir("json_format_has_the_csv_fields");
    let text = "0.3,0.7\n1,2\n3.1,2.2\n4,0\n6,1\n\n0,0,0.5\n1,1,1.5,2\n2,0,2.5\n3,1,3.5,0.25\n";
    let file = write(&dir, "k.csv", text);
    let csv = parse_csv(&tess(&file, "catmull-rom", &["--samples", "3"]).ok());
    let json_out = tess(
        &file,
        "catmull-rom",
        &["--samples", "3", "--format", "json"],
    )
    .ok();
    let json = parse_json_rows(&json_out);
    assert_numbering(&json, &[2, 1], 3);
    assert_rows_exact(&json, &csv, "json vs csv");
}

#[test]
fn bin_is_32_byte_f32_records_agreeing_with_csv() {
    let dir = tmpdir("bin_is_32_byte_f32_records_agreeing_with_csv");
    let text =
        "0.3,0.7,0.1,2\n1,2,0.2,1.5\n3.1,2.2,-1,3\n4,0,0.5,0.5\n6,1,2,1\n\n0,0\n1,1\n2,0\n3,1\n";
    let file = write(&dir, "k.csv", text);
    let csv = parse_csv(&tess(&file, "bspline", &["--samples", "4"]).ok());
    let r = tess(&file, "bspline", &["--samples", "4", "--format", "bin"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert_eq!(
        r.stdout.len(),
        32 * csv.len(),
        "32 bytes × vertices, nothing else"
    );
    let records = parse_bin(&r.stdout);
    for (k, (b, c)) in records.iter().zip(&csv).enumerate() {
        // position x y z w, tangent dx dy dz, then u.
        let want = [
            c.v[1], c.v[2], c.v[3], c.v[4], c.v[5], c.v[6], c.v[7], c.v[8],
        ];
        for (f, (&x, w)) in b.iter().zip(want).enumerate() {
            let tol = f64::from(f32::EPSILON) * w.abs().max(1e-30);
            assert!(
                (f64::from(x) - w).abs() <= tol,
                "vertex {k} field {f}: bin {x} vs csv {w}"
            );
        }
    }
    assert_eq!(records[0][7], 0.0, "u of the first vertex");
    assert_eq!(records.last().unwrap()[7], 1.0, "u of the last vertex");
}

#[test]
fn output_file_with_o() {
    let dir = tmpdir("output_file_with_o");
    let file = write(&dir, "k.json", &json_points(&six_knots(), 2));
    let want = tess(&file, "bspline", &["--samples", "2"]).ok();
    let out = dir.join("out.csv");
    let r = tess(&file, "bspline", &["--samples", "2", "-o", s(&out)]);
    assert_eq!(r.ok(), "", "nothing on stdout with -o");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), want);
    let bin = dir.join("out.bin");
    let r = tess(
        &file,
        "bspline",
        &["--samples", "2", "--format", "bin", "--output", s(&bin)],
    );
    assert_eq!(r.ok(), "");
    assert_eq!(std::fs::read(&bin).unwrap().len(), 32 * (3 * 2 + 1));
}

#[test]
fn pinned_ends_start_and_end_on_the_knots() {
    let dir = tmpdir("pinned_ends_start_and_end_on_the_knots");
    let knots = six_knots();
    let file = write(&dir, "k.json", &json_points(&knots, 2));
    for spec in [
        "bspline",
        "catmull-rom",
        "beta(b1=2, b2=3)",
        "cardinal(c=0.3)",
        "mspline(i=0.4, s=0.1, g=0.3, t=1.5, d=0.2)",
        "tense-bspline(g2=0.5)",
    ] {
        let rows = parse_csv(&tess(&file, spec, &["--samples", "3", "--ends", "pinned"]).ok());
        let curve = Curve::new(knots.clone(), basis(spec), Ends::Pinned);
        let n = curve.segment_count().unwrap();
        assert_numbering(&rows, &[n], 3);
        assert_rows_exact(&rows, &reference_rows(&[curve], 3), spec);
        assert_near(rows[0].pos(), knots[0], &format!("{spec}: start"));
        assert_near(
            rows.last().unwrap().pos(),
            knots[5],
            &format!("{spec}: end"),
        );
    }
    // Interpolating bases start exactly on the first knot, bit for bit.
    let rows = parse_csv(&tess(&file, "catmull-rom", &["--ends", "pinned"]).ok());
    assert_eq!(rows[0].pos(), knots[0]);
    assert_eq!(rows.last().unwrap().pos(), knots[5]);
    // Bézier is already pinned: 7 knots, 2 segments either way.
    let (bz, bk) = file_with(&dir, "bz.json", 7);
    let rows = parse_csv(&tess(&bz, "bezier", &["--samples", "2", "--ends", "pinned"]).ok());
    assert_numbering(&rows, &[2], 2);
    assert_eq!(rows[0].pos(), bk[0]);
    assert_eq!(rows.last().unwrap().pos(), bk[6]);
}

#[test]
fn closed_ends_have_one_segment_per_knot() {
    let dir = tmpdir("closed_ends_have_one_segment_per_knot");
    let knots = six_knots();
    let file = write(&dir, "k.json", &json_points(&knots, 2));
    for spec in ["bspline", "catmull-rom", "beta(b1=2, b2=3)"] {
        let rows = parse_csv(&tess(&file, spec, &["--samples", "4", "--ends", "closed"]).ok());
        assert_numbering(&rows, &[6], 4);
        let curve = Curve::new(knots.clone(), basis(spec), Ends::Closed);
        assert_rows_exact(&rows, &reference_rows(&[curve], 4), spec);
        // Periodic: the curve ends where it starts.
        assert_near(rows.last().unwrap().pos(), rows[0].pos(), spec);
    }
    // Three knots are enough for a closed step-1 curve.
    let three = write(&dir, "three.json", "[[0,0],[1,0],[0,1]]");
    let rows = parse_csv(&tess(&three, "bspline", &["--samples", "2", "--ends", "closed"]).ok());
    assert_numbering(&rows, &[3], 2);
    // Bézier, step 3: six knots close into two segments.
    let (bz, _) = file_with(&dir, "bz.json", 6);
    let rows = parse_csv(&tess(&bz, "bezier", &["--samples", "2", "--ends", "closed"]).ok());
    assert_numbering(&rows, &[2], 2);
}

#[test]
fn per_curve_basis_and_ends_override_the_flags() {
    let dir = tmpdir("per_curve_basis_and_ends_override_the_flags");
    let a = six_knots();
    let (_, b) = file_with(&dir, "unused.json", 7);
    let c = k2(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
    let d = k2(&[[5.0, 5.0], [6.0, 7.0], [8.0, 6.5], [9.0, 9.0], [10.0, 8.0]]);
    let text = format!(
        r#"{{"curves": [
            {{"knots": {}, "basis": "bezier"}},
            {{"knots": {}}},
            {{"knots": {}, "ends": "closed"}},
            {{"knots": {}, "basis": "catmull-rom", "ends": "open"}}
        ]}}"#,
        json_points(&b, 2),
        json_points(&a, 2),
        json_points(&c, 2),
        json_points(&d, 2),
    );
    let file = write(&dir, "k.json", &text);
    let rows = parse_csv(&tess(&file, "bspline", &["--samples", "3", "--ends", "pinned"]).ok());
    let curves = [
        Curve::new(b, Basis::bezier(), Ends::Pinned),
        Curve::new(a, Basis::bspline(), Ends::Pinned),
        Curve::new(c, Basis::bspline(), Ends::Closed),
        Curve::new(d, Basis::catmull_rom(), Ends::Open),
    ];
    let segments: Vec<usize> = curves.iter().map(|c| c.segment_count().unwrap()).collect();
    assert_eq!(segments, [2, 5, 4, 2]);
    assert_numbering(&rows, &segments, 3);
    assert_rows_exact(&rows, &reference_rows(&curves, 3), "overrides");
    // A file whose curves all name their basis needs no --basis.
    let own = write(
        &dir,
        "own.json",
        r#"{"curves": [{"knots": [[0,0],[1,1],[2,0],[3,1]], "basis": "bezier"}]}"#,
    );
    let rows = parse_csv(&run(&["tessellate", "--cpu", "--knots", s(&own), "--samples", "2"]).ok());
    assert_numbering(&rows, &[1], 2);
}

#[test]
fn csv_knot_files_blank_lines_and_comments() {
    let dir = tmpdir("csv_knot_files_blank_lines_and_comments");
    let text = "# a header comment\n\
                0.3,0.7\n\
                1,2   # a trailing comment\n\
                # a comment line does not end the curve\n\
                3.1, 2.2\n\
                4,0\n\
                \n\
                \n\
                0,0,1\n\
                1,0,2\n\
                \n\
                # the third curve\n\
                1,1,1\n\
                2,2,2\n\
                3,1,3\n\
                4,2,4\n\
                5,1,5\n";
    let file = write(&dir, "k.csv", text);
    let rows = parse_csv(
        &tess(
            &file,
            "catmull-rom",
            &["--samples", "2", "--ends", "pinned"],
        )
        .ok(),
    );
    let curves = [
        Curve::new(
            k2(&[[0.3, 0.7], [1.0, 2.0], [3.1, 2.2], [4.0, 0.0]]),
            Basis::catmull_rom(),
            Ends::Pinned,
        ),
        Curve::new(
            vec![
                DVec4::new(0.0, 0.0, 1.0, 1.0),
                DVec4::new(1.0, 0.0, 2.0, 1.0),
            ],
            Basis::catmull_rom(),
            Ends::Pinned,
        ),
        Curve::new(
            (1..=5)
                .map(|i| DVec4::new(i as f64, (2 - i % 2) as f64, i as f64, 1.0))
                .collect(),
            Basis::catmull_rom(),
            Ends::Pinned,
        ),
    ];
    assert_numbering(&rows, &[3, 1, 4], 2);
    assert_rows_exact(&rows, &reference_rows(&curves, 2), "csv knot file");
    // CRLF line ends read the same.
    let crlf = write(&dir, "crlf.csv", &text.replace('\n', "\r\n"));
    let again = parse_csv(
        &tess(
            &crlf,
            "catmull-rom",
            &["--samples", "2", "--ends", "pinned"],
        )
        .ok(),
    );
    assert_eq!(again, rows);
}

#[test]
fn three_d_points_and_widths() {
    let dir = tmpdir("three_d_points_and_widths");
    let knots = vec![
        DVec4::new(0.0, 0.0, 0.5, 1.0),
        DVec4::new(1.0, 2.0, -1.0, 2.0),
        DVec4::new(3.0, 2.5, 2.0, 0.5),
        DVec4::new(4.0, 0.0, 1.0, 3.0),
        DVec4::new(6.0, 1.0, 0.0, 1.5),
    ];
    let inline = write(&dir, "inline.json", &json_points(&knots, 4));
    let widths: Vec<String> = knots.iter().map(|k| format!("{:?}", k.w)).collect();
    let separate = write(
        &dir,
        "separate.json",
        &format!(
            r#"{{"curves": [{{"knots": {}, "widths": [{}]}}]}}"#,
            json_points(&knots, 3),
            widths.join(", ")
        ),
    );
    let csv_text: String = knots
        .iter()
        .map(|k| format!("{:?},{:?},{:?},{:?}\n", k.x, k.y, k.z, k.w))
        .collect();
    let csv = write(&dir, "k.csv", &csv_text);
    let curve = Curve::new(knots.clone(), Basis::catmull_rom(), Ends::Open);
    let want = reference_rows(&[curve], 4);
    for f in [&inline, &separate, &csv] {
        let rows = parse_csv(&tess(f, "catmull-rom", &["--samples", "4"]).ok());
        assert_rows_exact(&rows, &want, s(f));
        // Catmull-Rom interpolates: at t = 0 of segment i the vertex is knot i + 1, width included.
        for r in rows.iter().filter(|r| r.t() == 0.0) {
            assert_near(r.pos(), knots[r.segment + 1], "interpolated knot");
        }
        assert!(
            rows.iter().any(|r| r.v[3] != 0.0 && r.v[7] != 0.0),
            "z and dz are used"
        );
    }
    // 3D without widths: w defaults to 1.
    let no_w = write(&dir, "no_w.json", &json_points(&knots, 3));
    let rows = parse_csv(&tess(&no_w, "catmull-rom", &["--samples", "4"]).ok());
    assert!(rows.iter().all(|r| (r.v[4] - 1.0).abs() < 1e-14));
    assert!(rows.iter().any(|r| r.v[3] != 0.0));
}

#[test]
fn format_is_sniffed_without_an_extension() {
    let dir = tmpdir("format_is_sniffed_without_an_extension");
    let knots = six_knots();
    let j = write(&dir, "knots", &json_points(&knots, 2));
    let c = write(
        &dir,
        "knots2",
        "0.3,0.7\n1,2\n3.1,2.2\n4,0\n6,1\n7.5,-2.25\n",
    );
    let a = tess(&j, "bspline", &["--samples", "2"]).ok();
    let b = tess(&c, "bspline", &["--samples", "2"]).ok();
    assert_eq!(a, b);
}

// ---------------------------------------------------------------------------------------------
// svg
// ---------------------------------------------------------------------------------------------

#[test]
fn svg_one_path_per_curve_one_c_per_segment() {
    let dir = tmpdir("svg_one_path_per_curve_one_c_per_segment");
    let (_, b) = file_with(&dir, "unused.json", 7);
    let text = format!(
        r#"{{"curves": [
            {{"knots": {}}},
            {{"knots": {}, "basis": "bezier"}},
            {{"knots": [[0,0],[1,0],[1,1],[0,1]], "ends": "closed"}}
        ]}}"#,
        json_points(&six_knots(), 2),
        json_points(&b, 2)
    );
    let file = write(&dir, "k.json", &text);
    let out = run(&["svg", "--basis", "catmull-rom", "--knots", s(&file)]).ok();
    assert!(out.trim_start().starts_with("<svg"), "{out}");
    assert!(out.trim_end().ends_with("</svg>"), "{out}");
    let paths: Vec<&str> = out
        .split("<path")
        .skip(1)
        .map(|p| p.split("/>").next().unwrap())
        .collect();
    assert_eq!(paths.len(), 3, "one <path per curve:\n{out}");
    let count_c = |p: &str| {
        p.split_whitespace()
            .filter(|w| *w == "C" || w.starts_with("d=\"C"))
            .count()
    };
    let counts: Vec<usize> = paths.iter().map(|p| count_c(p)).collect();
    assert_eq!(counts, [3, 2, 4], "C commands per path:\n{out}");
    // -o writes the same document to a file.
    let o = dir.join("out.svg");
    let r = run(&[
        "svg",
        "--basis",
        "catmull-rom",
        "--knots",
        s(&file),
        "-o",
        s(&o),
    ]);
    assert_eq!(r.ok(), "");
    assert_eq!(std::fs::read_to_string(&o).unwrap(), out);
}

#[test]
fn svg_bad_input_is_an_input_error() {
    let dir = tmpdir("svg_bad_input_is_an_input_error");
    let three = write(&dir, "three.json", "[[0,0],[1,1],[2,0]]");
    assert_input_error(
        &run(&["svg", "--basis", "bspline", "--knots", s(&three)]),
        &["three.json"],
    );
    let ok = write(&dir, "ok.json", "[[0,0],[1,1],[2,0],[3,1]]");
    assert_input_error(
        &run(&["svg", "--basis", "nurbs", "--knots", s(&ok)]),
        &["nurbs"],
    );
}

// ---------------------------------------------------------------------------------------------
// Bad input: status 2, one paragraph naming the fault, nothing on stdout, no panic
// ---------------------------------------------------------------------------------------------

#[test]
fn bad_knot_files() {
    let dir = tmpdir("bad_knot_files");
    let missing = dir.join("missing.json");
    assert_input_error(&tess(&missing, "bspline", &[]), &["missing.json"]);

    let malformed = write(
        &dir,
        "malformed.json",
        "[\n  [0, 0],\n  [1, 2],,\n  [3, 4]\n]\n",
    );
    assert_input_error(
        &tess(&malformed, "bspline", &[]),
        &["malformed.json", "line 3"],
    );
    let truncated = write(&dir, "truncated.json", "[[0,0],[1,2],");
    assert_input_error(
        &tess(&truncated, "bspline", &[]),
        &["truncated.json", "line 1"],
    );

    let one = write(&dir, "one.json", "[[0,0],[1],[3,2],[4,0]]");
    assert_input_error(&tess(&one, "bspline", &[]), &["one.json", "[1]", "1"]);
    let five = write(&dir, "five.json", "[[0,0],[1,2],[3,2,1,1,1],[4,0]]");
    assert_input_error(&tess(&five, "bspline", &[]), &["five.json", "[2]", "5"]);
    let nested = write(
        &dir,
        "nested.json",
        r#"{"curves": [{"knots": [[0,0],[1,2],[3,2]]}, {"knots": [[0,0],[1,2,3,4,5],[3,2],[4,4]]}]}"#,
    );
    assert_input_error(
        &tess(&nested, "bspline", &[]),
        &["nested.json", "curves[1].knots[1]"],
    );

    let word = write(&dir, "word.json", r#"[[0,0],[1,"two"],[3,2],[4,0]]"#);
    assert_input_error(&tess(&word, "bspline", &[]), &["word.json", "[1][1]"]);
    let null = write(&dir, "null.json", "[[0,0],[1,null],[3,2],[4,0]]");
    assert_input_error(&tess(&null, "bspline", &[]), &["null.json", "[1][1]"]);
    let huge = write(&dir, "huge.json", "[[0,0],\n[1,1e999],[3,2],[4,0]]");
    assert_input_error(&tess(&huge, "bspline", &[]), &["huge.json", "line 2"]);

    let nan = write(&dir, "nan.csv", "0,0\n1,2\nnan,3\n4,4\n");
    assert_input_error(&tess(&nan, "bspline", &[]), &["nan.csv", "line 3", "nan"]);
    let inf = write(&dir, "inf.csv", "# comment\n0,0\n1,2\n\n3,inf\n4,4\n");
    assert_input_error(&tess(&inf, "bspline", &[]), &["inf.csv", "line 5", "inf"]);
    let neg_inf = write(&dir, "neginf.csv", "0,0\n-inf,2\n3,3\n4,4\n");
    assert_input_error(&tess(&neg_inf, "bspline", &[]), &["neginf.csv", "line 2"]);
    let text = write(&dir, "text.csv", "0,0\n1,2\n3,abc\n4,4\n");
    assert_input_error(&tess(&text, "bspline", &[]), &["text.csv", "line 3", "abc"]);
    let short = write(&dir, "short.csv", "0,0\n1,2\n3\n4,4\n");
    assert_input_error(&tess(&short, "bspline", &[]), &["short.csv", "line 3"]);
    let long = write(&dir, "long.csv", "0,0\n1,2\n3,3\n4,4,4,4,4\n");
    assert_input_error(&tess(&long, "bspline", &[]), &["long.csv", "line 4"]);

    let empty = write(&dir, "empty.csv", "# nothing but a comment\n\n");
    assert_input_error(&tess(&empty, "bspline", &[]), &["empty.csv"]);
    let no_curves = write(&dir, "none.json", r#"{"curves": []}"#);
    assert_input_error(&tess(&no_curves, "bspline", &[]), &["none.json"]);
}

#[test]
fn bad_knot_file_fields() {
    let dir = tmpdir("bad_knot_file_fields");
    let four = "[[0,0],[1,2],[3,2],[4,0]]";
    let curve = |extra: &str| format!(r#"{{"curves": [{{"knots": {four}{extra}}}]}}"#);

    let f = write(&dir, "key.json", &curve(r#", "colour": "red""#));
    assert_input_error(&tess(&f, "bspline", &[]), &["key.json", "colour"]);
    let f = write(&dir, "topkey.json", r#"{"curves": [], "scale": 2}"#);
    assert_input_error(&tess(&f, "bspline", &[]), &["topkey.json", "scale"]);
    let f = write(&dir, "basis.json", &curve(r#", "basis": "nurbs""#));
    assert_input_error(
        &tess(&f, "bspline", &[]),
        &["basis.json", "curves[0].basis", "nurbs"],
    );
    let f = write(
        &dir,
        "basiskey.json",
        &curve(r#", "basis": "cardinal(k=1)""#),
    );
    assert_input_error(
        &tess(&f, "bspline", &[]),
        &["basiskey.json", "curves[0].basis", "`k`"],
    );
    let f = write(&dir, "ends.json", &curve(r#", "ends": "loop""#));
    assert_input_error(
        &tess(&f, "bspline", &[]),
        &["ends.json", "curves[0].ends", "loop"],
    );
    let f = write(&dir, "widths.json", &curve(r#", "widths": [1, 2, 3]"#));
    assert_input_error(
        &tess(&f, "bspline", &[]),
        &["widths.json", "curves[0].widths"],
    );
    let f = write(
        &dir,
        "widths5.json",
        &curve(r#", "widths": [1, 2, 3, 4, 5]"#),
    );
    assert_input_error(&tess(&f, "bspline", &[]), &["widths5.json", "widths"]);
    let f = write(&dir, "wbad.json", &curve(r#", "widths": [1, 2, "x", 4]"#));
    assert_input_error(
        &tess(&f, "bspline", &[]),
        &["wbad.json", "curves[0].widths[2]"],
    );

    let f = write(&dir, "nobasis.json", four);
    let r = run(&["tessellate", "--cpu", "--knots", s(&f)]);
    assert_input_error(&r, &["nobasis.json", "basis"]);
}

#[test]
fn bad_specs() {
    let m15 = "matrix(1,2,3,4,5,6,7,8,9,10,11,12,13,14,15)";
    let cases: &[(&str, &[&str])] = &[
        ("nurbs", &["nurbs"]),
        ("cardinal(k=1)", &["`k`"]),
        ("cardinal(c=1, c=2)", &["`c`", "twice"]),
        ("cardinal(c=inf)", &["`c`", "finite"]),
        ("cardinal(c=nan)", &["`c`", "finite"]),
        ("tspline(t1=1e999)", &["t1", "finite"]),
        ("cardinal(c=abc)", &["`c`", "abc"]),
        ("beta-gamma(g1=-1)", &["beta-gamma", "g1"]),
        ("beta(b1=1,b2=-12)", &["beta", "normaliser"]),
        (m15, &["16", "15"]),
        ("cardinal(c=1", &["cardinal(c=1"]),
        ("", &["basis"]),
    ];
    for (spec, mentions) in cases {
        for json in [false, true] {
            let mut args = vec!["matrix", spec];
            if json {
                args.push("--json");
            }
            assert_input_error(&run(&args), mentions);
        }
        assert_input_error(&run(&["analyze", spec]), mentions);
    }
    // The same faults through --basis.
    let dir = tmpdir("bad_specs");
    let f = write(&dir, "k.json", "[[0,0],[1,2],[3,2],[4,0]]");
    for (spec, mentions) in cases {
        assert_input_error(&tess(&f, spec, &[]), mentions);
    }
}

#[test]
fn too_few_knots_and_bad_tilings() {
    let dir = tmpdir("too_few_knots_and_bad_tilings");
    let three = write(&dir, "three.json", "[[0,0],[1,2],[3,2]]");
    assert_input_error(&tess(&three, "bspline", &[]), &["three.json", "3"]);
    assert_input_error(
        &tess(&three, "catmull-rom", &["--ends", "open"]),
        &["three.json"],
    );
    let (six, _) = file_with(&dir, "six.json", 6);
    assert_input_error(&tess(&six, "bezier", &[]), &["six.json", "6"]);
    let (seven, _) = file_with(&dir, "seven.json", 7);
    assert_input_error(
        &tess(&seven, "bezier", &["--ends", "closed"]),
        &["seven.json"],
    );
    let one = write(&dir, "one.json", "[[0,0]]");
    assert_input_error(&tess(&one, "bspline", &["--ends", "pinned"]), &["one.json"]);
    let two = write(&dir, "two.json", "[[0,0],[1,1]]");
    assert_input_error(&tess(&two, "bspline", &["--ends", "closed"]), &["two.json"]);
    // The second curve of a file is named when it is the one at fault.
    let f = write(
        &dir,
        "second.json",
        r#"{"curves": [{"knots": [[0,0],[1,2],[3,2],[4,0]]}, {"knots": [[0,0],[1,2]]}]}"#,
    );
    assert_input_error(&tess(&f, "bspline", &[]), &["second.json", "curves[1]"]);
    let f = write(&dir, "second.csv", "0,0\n1,2\n3,2\n4,0\n\n5,5\n6,6\n");
    assert_input_error(&tess(&f, "bspline", &[]), &["second.csv", "line 6"]);
}

#[test]
fn unknown_end_mode() {
    let dir = tmpdir("unknown_end_mode");
    let f = write(&dir, "k.json", "[[0,0],[1,2],[3,2],[4,0]]");
    assert_input_error(
        &tess(&f, "bspline", &["--ends", "loop"]),
        &["loop", "--ends"],
    );
}

#[test]
fn unknown_flag() {
    let dir = tmpdir("unknown_flag");
    let f = write(&dir, "k.json", "[[0,0],[1,2],[3,2],[4,0]]");
    assert_input_error(&tess(&f, "bspline", &["--frobnicate"]), &["--frobnicate"]);
    assert_input_error(
        &run(&["matrix", "bspline", "--frobnicate"]),
        &["--frobnicate"],
    );
}

#[test]
fn samples_zero() {
    let dir = tmpdir("samples_zero");
    let f = write(&dir, "k.json", "[[0,0],[1,2],[3,2],[4,0]]");
    assert_input_error(&tess(&f, "bspline", &["--samples", "0"]), &["--samples"]);
}

#[test]
fn other_command_line_faults_exit_2() {
    // Other faults clap finds: status 2, the flag named, nothing on stdout. Their layout is
    // clap's (several paragraphs), which the three tests above already hold against `docs/cli.md`, so
    // only the first paragraph is checked here.
    let dir = tmpdir("other_command_line_faults_exit_2");
    let f = write(&dir, "k.json", "[[0,0],[1,2],[3,2],[4,0]]");
    assert_input_error(
        &tess(&f, "bspline", &["--samples", "-3"]).with_loose_paragraphs(),
        &["-3"],
    );
    assert_input_error(
        &tess(&f, "bspline", &["--format", "xml"]).with_loose_paragraphs(),
        &["xml"],
    );
    assert_input_error(
        &run(&["frobnicate"]).with_loose_paragraphs(),
        &["frobnicate"],
    );
    assert_input_error(
        &run(&["tessellate", "--cpu", "--basis", "bspline"]).with_loose_paragraphs(),
        &["--knots"],
    );
}

impl Run {
    /// This run with its stderr cut to the first paragraph, for checks of status, stdout and
    /// naming that should not repeat the one-paragraph failure of clap's messages.
    fn with_loose_paragraphs(mut self) -> Run {
        let first = self
            .stderr
            .trim()
            .split("\n\n")
            .next()
            .unwrap_or("")
            .to_string();
        self.stderr = first;
        self
    }
}

/// Knots for a curve with 47 open B-spline segments: at `--samples 1000000000` that is 47·10⁹ + 1
/// vertices, 1.5 TB, more than any machine this runs on.
fn fifty_knots(dir: &Path) -> PathBuf {
    file_with(dir, "fifty.json", 50).0
}

#[test]
fn huge_samples_fail_fast_with_the_size() {
    let dir = tmpdir("huge_samples_fail_fast_with_the_size");
    let f = fifty_knots(&dir);
    for format in ["csv", "json", "bin"] {
        let start = Instant::now();
        let r = tess(
            &f,
            "bspline",
            &["--samples", "1000000000", "--format", format],
        );
        let took = start.elapsed();
        assert_input_error(&r, &["--samples"]);
        assert!(took < Duration::from_secs(1), "took {took:?}");
        // The size it would need: a number with a byte unit, here about 1.5 TB.
        let units = [
            "bytes", "KB", "MB", "GB", "TB", "PB", "EB", "KiB", "MiB", "GiB", "TiB", "PiB",
        ];
        let words: Vec<&str> = r.stderr.split_whitespace().collect();
        let sized = words.windows(2).any(|w| {
            w[0].parse::<f64>().is_ok()
                && units.contains(&w[1].trim_matches(|c: char| !c.is_alphanumeric()))
        });
        assert!(sized, "the message states the size: {}", r.stderr);
        let exact = (47u128 * 1_000_000_000 + 1) * 32;
        assert!(
            r.stderr.contains("1.5 TB") || r.stderr.contains(&exact.to_string()),
            "about {exact} bytes: {}",
            r.stderr
        );
    }
    // Sizes that overflow 64 bits are refused the same way, not by a panic.
    let r = tess(&f, "bspline", &["--samples", &u64::MAX.to_string()]);
    assert_input_error(&r, &["--samples"]);
}

#[cfg(target_os = "linux")]
#[test]
fn huge_samples_fail_without_allocating() {
    // Under a 1 GiB address-space limit any attempt to reserve the output would fail.
    let dir = tmpdir("huge_samples_fail_without_allocating");
    let f = fifty_knots(&dir);
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 1048576 && exec '{}' tessellate --cpu --basis bspline --knots '{}' --samples 1000000000",
            bin(),
            s(&f)
        ))
        .output()
        .expect("sh runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(out.stdout.is_empty());
    assert!(
        !stderr.contains("panicked") && !stderr.contains("memory allocation"),
        "{stderr}"
    );
}
