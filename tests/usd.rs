//! USD stages written by Pixar's own library (`tests/fixtures/usd/make.py`, usd-core) read as USD defines them: every basis × wrap × width interpolation, Hermite curves, transforms, time samples, composition, and bad stages refused by prim and attribute.
//!
//! The expected values are derived here from the JSON that Pixar's library wrote beside each
//! stage (points in world space, segment counts, matrices), by USD's definitions of each basis, not
//! through our matrices: a bspline segment runs from `(P₀ + 4P₁ + P₂)/6` to `(P₁ + 4P₂ + P₃)/6`,
//! a Catmull-Rom segment from `P₁` to `P₂`, a Bézier segment from `P₀` to `P₃`, a linear one
//! between its points, with pinned phantoms `2P₀ − P₁`.

mod common;

use glam::{DMat4, DVec3, DVec4};
use matspline::formats::UsdOptions;
use matspline::formats::usd::{self, UsdCurves, UsdError};
use matspline::spline::reference;
use matspline::{Curve, Ends};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/usd")
        .join(name)
}

fn truth(name: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(fixture(name)).unwrap()).unwrap()
}

fn vec3(v: &Value) -> DVec3 {
    DVec3::new(
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    )
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().map(|x| x.as_f64().unwrap()).collect())
        .unwrap_or_default()
}

/// Pixar's row-major, row-vector matrix as glam's column-vector one.
fn matrix(v: &Value) -> DMat4 {
    let m: Vec<f64> = numbers(v);
    DMat4::from_cols_array(&m.try_into().unwrap())
}

/// Curve `c`'s segment `i` at `t`, by our reference evaluator.
fn at(curve: &Curve, i: usize, t: f64) -> DVec4 {
    let points = curve.control_points().unwrap();
    let w = reference::window(&points, i * curve.basis.step()).unwrap();
    reference::eval(&curve.basis, w, t)
}

fn near(a: DVec3, b: DVec3, what: &str) {
    let tol = 1e-9 * (1.0 + a.abs().max_element().max(b.abs().max_element()));
    assert!(
        (a - b).abs().max_element() <= tol,
        "{what}: {a} against {b}"
    );
}

fn near1(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs())),
        "{what}: {a} against {b}"
    );
}

/// The start and end of every segment of one USD curve of points `p` (any values that add and
/// scale, so widths too), by USD's definitions.
fn segment_ends<T>(ty: &str, basis: &str, wrap: &str, p: &[T]) -> Vec<(T, T)>
where
    T: Copy
        + std::ops::Add<Output = T>
        + std::ops::Sub<Output = T>
        + std::ops::Mul<f64, Output = T>,
{
    let m = p.len();
    let wrap = if wrap == "pinned" && (ty == "linear" || basis == "bezier") {
        "nonperiodic"
    } else {
        wrap
    };
    if ty == "linear" {
        let n = if wrap == "periodic" { m } else { m - 1 };
        return (0..n).map(|i| (p[i], p[(i + 1) % m])).collect();
    }
    if basis == "bezier" {
        let n = if wrap == "periodic" {
            m / 3
        } else {
            (m - 1) / 3
        };
        return (0..n).map(|i| (p[3 * i], p[(3 * i + 3) % m])).collect();
    }
    // bspline and catmullRom: windows of four, wrapped or with phantoms.
    let k: Vec<T> = match wrap {
        "periodic" => (0..m + 3).map(|i| p[i % m]).collect(),
        "pinned" => {
            let mut k = vec![p[0] * 2.0 - p[1]];
            k.extend_from_slice(p);
            k.push(p[m - 1] * 2.0 - p[m - 2]);
            k
        }
        _ => p.to_vec(),
    };
    let n = k.len() - 3;
    (0..n)
        .map(|i| {
            let w = &k[i..i + 4];
            if basis == "bspline" {
                (
                    (w[0] + w[1] * 4.0 + w[2]) * (1.0 / 6.0),
                    (w[1] + w[2] * 4.0 + w[3]) * (1.0 / 6.0),
                )
            } else {
                (w[1], w[2])
            }
        })
        .collect()
}

/// Our varying rule, as documented: one value per segment end of USD's count.
fn varying_ends(ty: &str, wrap: &str, basis: &str, v: &[f64], segments: usize) -> Vec<(f64, f64)> {
    let pinned_cubic = ty == "cubic" && wrap == "pinned" && basis != "bezier";
    let closed_cubic = ty == "cubic" && wrap == "periodic";
    (0..segments)
        .map(|i| {
            if closed_cubic {
                (v[i], v[(i + 1) % v.len()])
            } else if pinned_cubic {
                if i == 0 {
                    (v[0], v[0])
                } else if i + 1 == segments {
                    (v[v.len() - 1], v[v.len() - 1])
                } else {
                    (v[i - 1], v[i])
                }
            } else {
                (v[i], v[i + 1])
            }
        })
        .collect()
}

fn read(name: &str, options: &UsdOptions) -> Vec<UsdCurves> {
    usd::read(&fixture(name), options).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Checks every prim we read against Pixar's record of it at `time`.
fn check_against(prims: &[UsdCurves], truth: &Value, time: &str) {
    let records = truth["curves"].as_array().unwrap();
    let expected: Vec<&str> = truth["readerCurves"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_str().unwrap())
        .collect();
    let ours: Vec<&str> = prims.iter().map(|p| p.path.as_str()).collect();
    assert_eq!(ours, expected, "the prims read, in USD's traversal order");
    for prim in prims {
        let r = records
            .iter()
            .find(|r| r["path"] == prim.path.as_str())
            .unwrap();
        let s = &r["samples"][time];
        let counts: Vec<usize> = numbers(&r["curveVertexCounts"])
            .iter()
            .map(|&n| n as usize)
            .collect();
        // Curves USD counts no segments in are left out, and said to be.
        let segment_counts = numbers(&r["segmentCounts"]);
        let empty: Vec<usize> = (0..counts.len())
            .filter(|&c| segment_counts.get(c).is_some_and(|&n| n <= 0.0))
            .collect();
        assert_eq!(prim.empty, empty, "{}", prim.path);
        assert_eq!(
            prim.curves.len() + empty.len(),
            counts.len(),
            "{}",
            prim.path
        );
        let mut ours = prim.curves.iter();
        let world = matrix(&s["localToWorld"]);
        let scale = glam::DMat3::from_mat4(world).determinant().abs().cbrt();
        let points: Vec<DVec3> = s["worldPoints"]
            .as_array()
            .unwrap()
            .iter()
            .map(vec3)
            .collect();
        let hermite = r["schema"] == "HermiteCurves";
        let (ty, basis, wrap) = if hermite {
            ("hermite", "", "nonperiodic")
        } else {
            (
                r["type"].as_str().unwrap(),
                r["basis"].as_str().unwrap(),
                r["wrap"].as_str().unwrap(),
            )
        };
        let usd_step = if basis == "bezier" { 3 } else { 1 };
        let widths = numbers(&s["widths"]);
        let interpolation = r["widthsInterpolation"].as_str().unwrap_or("vertex");
        let mut first = 0;
        let mut first_varying = 0;
        for (c, &m) in counts.iter().enumerate() {
            if empty.contains(&c) {
                first += m;
                continue;
            }
            let curve = ours.next().unwrap();
            let what = format!("{} curve {c}", prim.path);
            let p = &points[first..first + m];
            let segments = curve.segment_count().unwrap();
            if !hermite {
                assert_eq!(
                    segments as f64,
                    r["segmentCounts"][c].as_f64().unwrap(),
                    "{what}: Pixar's segment count"
                );
            }
            let ends = if hermite {
                (0..m - 1).map(|i| (p[i], p[i + 1])).collect()
            } else {
                segment_ends(ty, basis, wrap, p)
            };
            assert_eq!(ends.len(), segments, "{what}");
            for (i, (a, b)) in ends.iter().enumerate() {
                near(
                    at(curve, i, 0.0).truncate(),
                    *a,
                    &format!("{what} segment {i} start"),
                );
                near(
                    at(curve, i, 1.0).truncate(),
                    *b,
                    &format!("{what} segment {i} end"),
                );
            }
            // Widths, at the segment ends, scaled to world space.
            let n_varying = if interpolation == "varying" {
                if ty == "linear" {
                    if wrap == "periodic" { m + 1 } else { m }
                } else if wrap == "periodic" {
                    m / usd_step
                } else {
                    (m - 4) / usd_step + 2
                }
            } else {
                0
            };
            let expected_widths: Vec<(f64, f64)> = match (widths.is_empty(), interpolation) {
                (true, _) => vec![(1.0, 1.0); segments],
                (false, "constant") => vec![(widths[0], widths[0]); segments],
                (false, "uniform") => vec![(widths[c], widths[c]); segments],
                (false, "varying") => varying_ends(
                    ty,
                    wrap,
                    basis,
                    &widths[first_varying..first_varying + n_varying],
                    segments,
                ),
                (false, _) if hermite => (0..m - 1)
                    .map(|i| (widths[first + i], widths[first + i + 1]))
                    .collect(),
                (false, _) => segment_ends(ty, basis, wrap, &widths[first..first + m]),
            };
            for (i, (a, b)) in expected_widths.iter().enumerate() {
                near1(
                    at(curve, i, 0.0).w,
                    a * scale,
                    &format!("{what} segment {i} start width"),
                );
                near1(
                    at(curve, i, 1.0).w,
                    b * scale,
                    &format!("{what} segment {i} end width"),
                );
            }
            first += m;
            first_varying += n_varying;
        }
    }
}

#[test]
fn every_basis_wrap_and_width_interpolation_reads_as_usd_defines() {
    let truth = truth("curves.json");
    for name in ["curves.usda", "curves.usdc", "curves.usdz"] {
        let prims = read(name, &UsdOptions::default());
        check_against(&prims, &truth, "default");
        // Bases and ends are USD's: a pinned Catmull-Rom is ours, pinned, and so on.
        let p = prims
            .iter()
            .find(|p| p.path == "/World/catmullRom_pinned_vertexWidths")
            .unwrap();
        assert_eq!(p.curves[0].ends, Ends::Pinned);
        assert_eq!(p.curves[0].basis, matspline::Basis::catmull_rom());
    }
}

#[test]
fn hermite_curves_are_a_step_two_matrix_spline() {
    let truth = truth("hermite.json");
    let prims = read("hermite.usda", &UsdOptions::default());
    check_against(&prims, &truth, "default");
    // S'(0) of each segment is the world tangent at its start (the linear part applied).
    for prim in &prims {
        let r = truth["curves"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["path"] == prim.path.as_str())
            .unwrap();
        let tangents: Vec<DVec3> = r["samples"]["default"]["worldTangents"]
            .as_array()
            .unwrap()
            .iter()
            .map(vec3)
            .collect();
        let mut first = 0;
        for curve in &prim.curves {
            let points = curve.control_points().unwrap();
            for i in 0..curve.segment_count().unwrap() {
                let w = reference::window(&points, 2 * i).unwrap();
                let d0 = reference::eval_d1(&curve.basis, w, 0.0).truncate();
                let d1 = reference::eval_d1(&curve.basis, w, 1.0).truncate();
                near(
                    d0,
                    tangents[first + i],
                    &format!("{} segment {i} S'(0)", prim.path),
                );
                near(
                    d1,
                    tangents[first + i + 1],
                    &format!("{} segment {i} S'(1)", prim.path),
                );
            }
            first += curve.knots.len() / 2;
        }
    }
}

/// A curve USD draws nothing of (a 3-point nonperiodic B-spline) is left out, and the curves
/// after it keep their `curveVertexCounts` numbers in messages and origins.
#[test]
fn curves_after_a_skipped_one_keep_their_numbers() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("usd-skipped-numbers");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("s.usda");
    std::fs::write(
        &path,
        r#"#usda 1.0
def BasisCurves "c"
{
    uniform token type = "cubic"
    uniform token basis = "bspline"
    int[] curveVertexCounts = [3, 4]
    point3f[] points = [(0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 1, 0), (1, 2, 0), (2, 1, 0), (3, 2, 0)]
}
"#,
    )
    .unwrap();
    let file = matspline::formats::knot_file::load(&path).unwrap();
    assert_eq!(file.len(), 1);
    assert_eq!(file[0].origin, "/c, curve 1");
}

/// Only `hair` reads `Mesh` prims: a broken one is an error there and no concern of the readers
/// of curves.
#[test]
fn a_bad_mesh_concerns_only_what_draws_meshes() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("usd-bad-mesh");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("m.usda");
    std::fs::write(
        &path,
        r#"#usda 1.0
def BasisCurves "c"
{
    uniform token type = "cubic"
    uniform token basis = "bspline"
    int[] curveVertexCounts = [4]
    point3f[] points = [(0, 1, 0), (1, 2, 0), (2, 1, 0), (3, 2, 0)]
}
def Mesh "head"
{
    int[] faceVertexCounts = [3]
    int[] faceVertexIndices = [0, 1, 7]
    point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
}
"#,
    )
    .unwrap();
    assert_eq!(usd::read(&path, &UsdOptions::default()).unwrap().len(), 1);
    assert_eq!(matspline::formats::knot_file::load(&path).unwrap().len(), 1);
    let e = usd::read_with_meshes(&path, &UsdOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("/head.faceVertexIndices"), "{e}");
}

/// A Hermite curve's segments run between consecutive points, so its varying widths are one per
/// point (as its vertex ones are): each segment's width runs from its start point's to its end's.
#[test]
fn hermite_varying_widths_are_one_per_point() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("usd-hermite-varying");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("h.usda");
    std::fs::write(
        &path,
        r#"#usda 1.0
def HermiteCurves "h"
{
    int[] curveVertexCounts = [4]
    point3f[] points = [(0, 0, 0), (1, 0, 0), (2, 1, 0), (3, 0, 0)]
    vector3f[] tangents = [(1, 0, 0), (1, 0, 0), (1, 0, 0), (1, 0, 0)]
    float[] widths = [1, 2, 3, 4] (
        interpolation = "varying"
    )
}
"#,
    )
    .unwrap();
    let prims = usd::read(&path, &UsdOptions::default()).expect("varying widths, one per point");
    let curve = &prims[0].curves[0];
    assert_eq!(curve.segment_count().unwrap(), 3);
    for i in 0..3 {
        near1(
            at(curve, i, 0.0).w,
            1.0 + i as f64,
            "width at a segment's start",
        );
        near1(
            at(curve, i, 1.0).w,
            2.0 + i as f64,
            "width at a segment's end",
        );
    }
}

#[test]
fn transforms_and_time_samples_are_usds() {
    let truth = truth("xforms.json");
    for name in ["xforms.usda", "xforms.usdc"] {
        for time in ["1.0", "1.5", "2.0"] {
            let t: f64 = time.parse().unwrap();
            let prims = read(
                name,
                &UsdOptions {
                    time: Some(t),
                    prim: None,
                    ..UsdOptions::default()
                },
            );
            check_against(&prims, &truth, time);
        }
    }
}

#[test]
fn composition_instancing_and_skipped_prims_follow_usd() {
    let truth = truth("composed.json");
    for name in ["composed.usda", "composed.usdz"] {
        let prims = read(name, &UsdOptions::default());
        check_against(&prims, &truth, "default");
    }
    // --prim restricts to a subtree.
    let all = read("composed.usda", &UsdOptions::default());
    let first = &all[0].path;
    let parent = &first[..first.rfind('/').unwrap()];
    let some = read(
        "composed.usda",
        &UsdOptions {
            time: None,
            prim: Some(first.clone()),
            ..UsdOptions::default()
        },
    );
    assert_eq!(some.len(), 1, "{first}");
    let under = read(
        "composed.usda",
        &UsdOptions {
            time: None,
            prim: Some(parent.to_string()),
            ..UsdOptions::default()
        },
    );
    assert!(under.iter().all(|p| p.path.starts_with(parent)));
}

#[test]
fn nurbs_curves_are_refused_by_name() {
    let e = usd::read(&fixture("nurbs.usda"), &UsdOptions::default()).unwrap_err();
    let text = e.to_string();
    assert!(text.contains("/World/nurbs_cubicAndQuadratic"), "{text}");
    assert!(text.contains("NurbsCurves"), "{text}");
}

#[test]
fn bad_stages_are_refused_naming_prim_and_attribute() {
    let bad = truth("bad/bad.json");
    for case in bad.as_array().unwrap() {
        let file = case["file"].as_str().unwrap();
        let e = usd::read(&fixture(file), &UsdOptions::default())
            .err()
            .unwrap_or_else(|| panic!("{file} was read"));
        let text = e.to_string();
        match case["prim"].as_str() {
            Some(prim) => {
                let attrs: Vec<String> = std::iter::once(&case["attribute"])
                    .chain(case["alsoAcceptableAttributes"].as_array().unwrap())
                    .filter_map(|a| a.as_str())
                    .map(|a| format!("{prim}.{a}"))
                    .collect();
                assert!(
                    attrs.iter().any(|a| text.contains(a.as_str())),
                    "{file}: {text} (expected one of {attrs:?})"
                );
                assert!(matches!(e, UsdError::Prim { .. }), "{file}: {e:?}");
            }
            None => assert!(matches!(e, UsdError::Open(_)), "{file}: {e:?}"),
        }
    }
}

/// Any basis of the memo, written as exact Bézier `BasisCurves` and read back, is the same curve
/// (to `f32` rounding of the points), its widths too, at every end mode.
#[test]
fn every_family_written_as_bezier_curves_reads_back_equal() {
    use matspline::formats::usd::{bezier_prim, stage_usda};
    let dir = std::env::temp_dir().join(format!("matspline-usd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let knots: Vec<DVec4> = (0..9)
        .map(|k| {
            let a = k as f64 * 0.7;
            DVec4::new(a.cos() * 2.0, a.sin(), 0.3 * a, 0.05 + 0.01 * k as f64)
        })
        .collect();
    let specs = [
        "bspline",
        "catmull-rom",
        "cardinal(c=0.3)",
        "tense-bspline(g2=4)",
        "beta(b1=1.5, b2=2)",
        "tspline(t1=0.2, t2=0.6)",
        "dspline(d1=0.5, d2=0.1)",
        "bezier",
    ];
    for spec in specs {
        let basis: matspline::Basis = spec.parse().unwrap_or_else(|e| panic!("{spec}: {e:?}"));
        for ends in [Ends::Open, Ends::Pinned, Ends::Closed] {
            let curve = Curve::new(knots.clone(), basis, ends);
            if curve.segment_count().is_err() {
                continue;
            }
            // The Bézier alone (no record), as any USD reader sees it.
            let prim = bezier_prim("family", std::slice::from_ref(&curve)).unwrap();
            let text = stage_usda(&[prim.without_record()]).unwrap();
            let path = dir.join("family.usda");
            std::fs::write(&path, text).unwrap();
            let back = usd::read(&path, &UsdOptions::default()).unwrap();
            assert_eq!(back.len(), 1);
            let read = &back[0].curves[0];
            let n = curve.segment_count().unwrap();
            assert_eq!(read.segment_count().unwrap(), n, "{spec} {ends:?}");
            let scale = knots
                .iter()
                .map(|k| k.abs().max_element())
                .fold(0.0, f64::max);
            for i in 0..n {
                for t in [0.0, 0.25, 0.5, 0.75, 1.0] {
                    let (a, b) = (at(&curve, i, t), at(read, i, t));
                    assert!(
                        (a - b).abs().max_element() <= 1e-6 * (1.0 + 8.0 * scale),
                        "{spec} {ends:?} segment {i} t {t}: {a} against {b}"
                    );
                }
            }
        }
    }
    // A basis that is not C0 (each segment a point, here its window's second knot): its segments
    // do not join, so each is a USD curve of its own, and no segment bridges the gaps.
    let jumps: matspline::Basis = "matrix(0,0,0,0, 0,0,0,0, 0,0,0,0, 0,1,0,0)"
        .parse()
        .unwrap();
    let curve = Curve::new(knots.clone(), jumps, Ends::Open);
    let prim = bezier_prim("jumps", std::slice::from_ref(&curve))
        .unwrap()
        .without_record();
    let n = curve.segment_count().unwrap();
    let path = dir.join("jumps.usda");
    std::fs::write(&path, stage_usda(&[prim]).unwrap()).unwrap();
    let back = usd::read(&path, &UsdOptions::default()).unwrap();
    assert_eq!(
        back[0].curves.len(),
        n,
        "one curve per segment that does not join"
    );
    for (i, read) in back[0].curves.iter().enumerate() {
        for t in [0.0, 0.5, 1.0] {
            let (a, b) = (at(&curve, i, t), at(read, 0, t));
            assert!(
                (a - b).abs().max_element() <= 1e-5,
                "segment {i} t {t}: {a} against {b}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The stage reader and the USD-like JSON strand files read `basis` and `wrap` through one token
/// table: every basis × wrap is the same curve from both (a pinned Bézier is nonperiodic, as USD
/// defines it), and the same as the table says.
#[cfg(feature = "hair")]
#[test]
fn stage_and_strand_file_readers_agree_on_every_basis_and_wrap() {
    use matspline::formats::knot_file::Format;
    use matspline::formats::tokens::{BASES, UsdWrap, WRAPS};
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("usd-token-table");
    std::fs::create_dir_all(&dir).unwrap();
    let mut pinned_bezier = None;
    for basis in BASES {
        for wrap in WRAPS {
            // A periodic Bézier curve has 3n points, every other one here 3n + 1.
            let m = if basis.token() == "bezier" && wrap == UsdWrap::Periodic {
                6
            } else {
                7
            };
            let points: Vec<[i32; 3]> = (0..m).map(|k| [k, (k * k) % 5, k % 2]).collect();
            let usda_points: Vec<String> = points
                .iter()
                .map(|[x, y, z]| format!("({x}, {y}, {z})"))
                .collect();
            let path = dir.join(format!("{}-{}.usda", basis.token(), wrap.token()));
            std::fs::write(
                &path,
                format!(
                    "#usda 1.0\ndef BasisCurves \"c\"\n{{\n    uniform token type = \"cubic\"\n    \
                     uniform token basis = \"{}\"\n    uniform token wrap = \"{}\"\n    \
                     int[] curveVertexCounts = [{m}]\n    point3f[] points = [{}]\n}}\n",
                    basis.token(),
                    wrap.token(),
                    usda_points.join(", ")
                ),
            )
            .unwrap();
            let stage = usd::read(&path, &UsdOptions::default()).unwrap();
            let from_stage = &stage[0].curves[0];
            let json = serde_json::json!({
                "curveVertexCounts": [m],
                "points": points,
                "basis": basis.token(),
                "wrap": wrap.token(),
            });
            let strands = matspline::hair::parse(&json.to_string(), Format::Json).unwrap();
            let from_file = &strands.curves[0];
            let what = format!("{} × {}", basis.token(), wrap.token());
            assert_eq!(from_file.basis, Some(from_stage.basis), "{what}");
            assert_eq!(from_file.ends, Some(from_stage.ends), "{what}");
            assert_eq!(from_file.knots, from_stage.knots, "{what}");
            assert_eq!(from_stage.basis, basis.basis(), "{what}");
            assert_eq!(from_stage.ends, wrap.ends(Some(basis)), "{what}");
            if basis.token() == "bezier" && wrap == UsdWrap::Pinned {
                pinned_bezier = Some(from_stage.ends);
            }
        }
    }
    assert_eq!(pinned_bezier, Some(Ends::Open));
}

/// A stage that cannot be read is the formats layer's `Problem::Usd`, holding the USD reader's
/// typed error; one with nothing to draw is `Problem::NoCurves`; the messages are as before.
#[test]
fn loader_errors_keep_their_types() {
    use matspline::formats::Problem;
    use matspline::formats::knot_file;
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("usd-typed-errors");
    std::fs::create_dir_all(&dir).unwrap();
    let empty = dir.join("empty.usda");
    std::fs::write(&empty, "#usda 1.0\ndef Xform \"World\"\n{\n}\n").unwrap();
    let e = knot_file::load(&empty).unwrap_err();
    assert!(
        matches!(e.problem, Problem::NoCurves { prim: None }),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .ends_with(": it holds no BasisCurves or HermiteCurves prim to draw"),
        "{e}"
    );
    let options = UsdOptions {
        prim: Some("/World/groom".into()),
        ..UsdOptions::default()
    };
    let e = knot_file::load_with(&empty, 1 << 20, &options).unwrap_err();
    assert_eq!(
        e.problem.to_string(),
        "no BasisCurves or HermiteCurves prim to draw at or below /World/groom"
    );
    let garbage = dir.join("garbage.usda");
    std::fs::write(&garbage, "this is not a stage").unwrap();
    let e = knot_file::load(&garbage).unwrap_err();
    assert!(
        matches!(&e.problem, Problem::Usd(UsdError::Open(_))),
        "{e:?}"
    );
    assert!(
        e.problem
            .to_string()
            .starts_with("cannot open it as a USD stage: "),
        "{e}"
    );
}
