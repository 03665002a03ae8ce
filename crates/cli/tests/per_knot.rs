//! Knots with their own parameters from the command line: the curve the reference draws from a
//! file is the one Kochanek and Bartels' formulas give, `analyze --knots` names the knot where
//! continuity fails, `matrix --knots --segment` prints that segment's matrix, and faults name the
//! curve and knot.

mod common;

use glam::DVec4;
use std::path::PathBuf;

fn dir(name: &str) -> PathBuf {
    common::scratch("per_knot", name)
}

fn ok(args: &[&str]) -> String {
    let out = common::matspline(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn fails(args: &[&str]) -> String {
    let out = common::matspline(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    String::from_utf8(out.stderr).unwrap()
}

const KNOTS: [[f64; 2]; 6] = [
    [0.0, 0.0],
    [1.0, 2.0],
    [3.0, 2.5],
    [4.0, 0.0],
    [6.0, 1.0],
    [7.0, 3.0],
];
// Tension, continuity, bias per key.
const KEYS: [[f64; 3]; 6] = [
    [0.0, 0.0, 0.0],
    [0.5, 0.0, 0.0],
    [0.0, 0.6, 0.0],
    [0.0, 0.0, -0.5],
    [-0.3, 0.2, 0.4],
    [0.0, 0.0, 0.0],
];

fn kb_file(d: &std::path::Path) -> PathBuf {
    let f = d.join("kb.json");
    let params: Vec<String> = KEYS
        .iter()
        .map(|[t, c, b]| format!(r#"{{"tension": {t}, "continuity": {c}, "bias": {b}}}"#))
        .collect();
    let knots: Vec<String> = KNOTS.iter().map(|[x, y]| format!("[{x}, {y}]")).collect();
    std::fs::write(
        &f,
        format!(
            r#"{{"curves": [{{"knots": [{}], "basis": "tcb", "params": [{}]}}]}}"#,
            knots.join(", "),
            params.join(", ")
        ),
    )
    .unwrap();
    f
}

/// The 1984 paper, evaluated on the knots without any matrix: segment `j` of an open curve runs
/// from key `j + 1` to key `j + 2` as the cubic Hermite of the keys and the source tangent of the
/// one and the destination tangent of the other.
fn paper(j: usize, t: f64) -> DVec4 {
    let p = |k: usize| DVec4::new(KNOTS[k][0], KNOTS[k][1], 0.0, 1.0);
    let source = |k: usize| {
        let [te, c, b] = KEYS[k];
        (p(k) - p(k - 1)) * ((1.0 - te) * (1.0 + c) * (1.0 + b) / 2.0)
            + (p(k + 1) - p(k)) * ((1.0 - te) * (1.0 - c) * (1.0 - b) / 2.0)
    };
    let destination = |k: usize| {
        let [te, c, b] = KEYS[k];
        (p(k) - p(k - 1)) * ((1.0 - te) * (1.0 - c) * (1.0 + b) / 2.0)
            + (p(k + 1) - p(k)) * ((1.0 - te) * (1.0 + c) * (1.0 - b) / 2.0)
    };
    let (h00, h10, h01, h11) = (
        2.0 * t * t * t - 3.0 * t * t + 1.0,
        t * t * t - 2.0 * t * t + t,
        -2.0 * t * t * t + 3.0 * t * t,
        t * t * t - t * t,
    );
    p(j + 1) * h00 + source(j + 1) * h10 + p(j + 2) * h01 + destination(j + 2) * h11
}

#[test]
fn a_kochanek_bartels_file_draws_the_papers_curve() {
    let d = dir("paper");
    let f = kb_file(&d);
    let csv = ok(&[
        "tessellate",
        "--cpu",
        "--knots",
        f.to_str().unwrap(),
        "--samples",
        "4",
    ]);
    let mut rows = 0;
    for line in csv.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (segment, t) = (v[1] as usize, v[2]);
        let want = paper(segment, t);
        assert!(
            (v[3] - want.x).abs() < 1e-12 && (v[4] - want.y).abs() < 1e-12,
            "segment {segment}, t {t}: {line} against {want}"
        );
        rows += 1;
    }
    assert_eq!(rows, 3 * 4 + 1);
}

#[test]
fn analyze_names_the_knot_where_continuity_fails() {
    let d = dir("analyze");
    let f = kb_file(&d);
    let json = ok(&["analyze", "--knots", f.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let c = &v["curves"][0];
    // Open: joints at knots 2 and 3. Knot 2 has continuity 0.6 (a corner), knot 3 only bias.
    assert_eq!(c["joints"][0]["knot"], 2);
    assert_eq!(c["c0"], true);
    assert_eq!(c["c1_fails_at"], 2);
    assert_eq!(c["g1_fails_at"], 2);
    assert_eq!(c["joints"][1]["c1"], true);
    assert_eq!(c["joints"][1]["g1_ratio"], 1.0);
    // Pinned: knots 1 … 4; knot 4's continuity 0.2 breaks C1 there too.
    let json = ok(&[
        "analyze",
        "--knots",
        f.to_str().unwrap(),
        "--ends",
        "pinned",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let knots: Vec<u64> = v["curves"][0]["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["knot"].as_u64().unwrap())
        .collect();
    assert_eq!(knots, vec![1, 2, 3, 4]);
    assert_eq!(v["curves"][0]["joints"][3]["c1"], false);
    let text = ok(&["analyze", "--knots", f.to_str().unwrap()]);
    assert!(text.contains("C1 fails first at knot 2"), "{text}");
    // An M-spline knot keeps G1 with its own ratio g/(1 − g).
    let m = d.join("m.csv");
    std::fs::write(&m, "x,y,g\n0,0,0.5\n1,1,0.5\n2,0,0.25\n3,1,0.5\n4,0,0.5\n").unwrap();
    let v: serde_json::Value = serde_json::from_str(&ok(&[
        "analyze",
        "--knots",
        m.to_str().unwrap(),
        "mspline",
        "--json",
    ]))
    .unwrap();
    let j = &v["curves"][0]["joints"][0];
    assert_eq!(j["knot"], 2);
    assert_eq!(j["c1"], false);
    assert!(
        (j["g1_ratio"].as_f64().unwrap() - 0.25 / 0.75).abs() < 1e-12,
        "{j}"
    );
}

#[test]
fn matrix_prints_each_segments_own() {
    let d = dir("matrix");
    let f = kb_file(&d);
    let json = ok(&[
        "matrix",
        "--knots",
        f.to_str().unwrap(),
        "--segment",
        "1",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let seg = &v["curves"][0]["segments"][0];
    assert_eq!(seg["segment"], 1);
    // Segment 1 leaves key 2 (continuity 0.6) and arrives at key 3 (bias −0.5): its S'(0) row
    // (row t) is key 2's source weights [−a, a − b, b, 0] with a = 0.8, b = 0.2.
    let row: Vec<f64> = seg["matrix"][2]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for (x, y) in row.iter().zip([-0.8, 0.6, 0.2, 0.0]) {
        assert!((x - y).abs() < 1e-12, "{row:?}");
    }
    let all = ok(&["matrix", "--knots", f.to_str().unwrap()]);
    assert_eq!(all.matches("segment").count(), 3, "{all}");
    assert!(
        fails(&["matrix", "--knots", f.to_str().unwrap(), "--segment", "3"])
            .contains("--segment 3")
    );
}

#[test]
fn faults_name_the_curve_and_knot() {
    let d = dir("faults");
    let f = d.join("bad.json");
    std::fs::write(
        &f,
        r#"{"curves": [{"knots": [[0,0],[1,1],[2,0],[3,1]], "basis": "tcb", "params": [{}, {"tenson": 1}, {}, {}]}]}"#,
    )
    .unwrap();
    let e = fails(&["tessellate", "--cpu", "--knots", f.to_str().unwrap()]);
    assert!(e.contains("curves[0].params[1].tenson"), "{e}");
    let csv = d.join("bad.csv");
    std::fs::write(&csv, "x,y,c\n0,0,0.5\n1,1,0.5\n2,0,0.5\n3,1,0.5\n").unwrap();
    let e = fails(&[
        "tessellate",
        "--cpu",
        "--knots",
        csv.to_str().unwrap(),
        "--basis",
        "tcb",
    ]);
    assert!(
        e.contains("line 2") && e.contains("no parameter `c`"),
        "{e}"
    );
    let bez = d.join("bezier.json");
    std::fs::write(
        &bez,
        r#"{"curves": [{"knots": [[0,0],[1,1],[2,0],[3,1]], "basis": "bezier", "params": [{}, {}, {}, {}]}]}"#,
    )
    .unwrap();
    let e = fails(&["svg", "--knots", bez.to_str().unwrap()]);
    assert!(
        e.contains("curves[0].params[0]") && e.contains("cannot vary per knot"),
        "{e}"
    );
    // The same file with the family it names draws.
    ok(&[
        "svg",
        "--knots",
        csv.to_str().unwrap(),
        "--basis",
        "cardinal",
    ]);
}

/// `hair --root-stiffness` draws a groom whose strands vary their tension (through the GPU's
/// per-knot path), and refuses a basis that has no tension to vary.
#[test]
fn hair_root_stiffness() {
    if common::gpu().is_none() {
        return;
    }
    let d = dir("hair");
    let png = d.join("stiff.png");
    let p = png.to_str().unwrap();
    let out = ok(&[
        "hair",
        "--strands",
        "300",
        "--root-stiffness",
        "0.7",
        "--width",
        "96",
        "--height",
        "72",
        "-o",
        p,
    ]);
    assert!(out.contains("300 strands"), "{out}");
    assert!(image::open(&png).is_ok());
    let e = fails(&[
        "hair",
        "--strands",
        "30",
        "--root-stiffness",
        "0.5",
        "--basis",
        "bezier",
        "-o",
        p,
    ]);
    assert!(
        e.contains("--root-stiffness") && e.contains("not an M-spline"),
        "{e}"
    );
    assert!(fails(&["hair", "--root-stiffness", "1.5", "-o", p]).contains("from 0 to 1"));
}
