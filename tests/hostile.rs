//! Hostile input to the library, one test per class of issue 24 that the library owns: a CSV header with a coordinate out of place, a malformed `--prim`, joints of huge per-knot parameters, normals under singular and tiny transforms.

use matspline::Ends;
use matspline::formats::UsdOptions;
use matspline::formats::knot_file::{Format, parse};
use matspline::formats::usd::{self, UsdError};
use matspline::spline::{per_knot, spec};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/usd")
        .join(name)
}

/// Class 19: `x,y,w,tension` skips `z`; coordinates are positional (a line of three numbers is
/// `x,y,z`), so the header is refused for what it is, not as a name given twice.
#[test]
fn a_csv_width_without_z_is_out_of_place_not_named_twice() {
    let e = parse("x,y,w,tension\n0,0,1,0\n", Format::Csv)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("column 3: `w` is out of place") && e.contains("`x,y,z,w`"),
        "{e}"
    );
    assert!(!e.contains("twice"), "{e}");
    let e = parse("x,y,tension,z\n0,0,0,1\n", Format::Csv)
        .unwrap_err()
        .to_string();
    assert!(e.contains("column 4: `z` is out of place"), "{e}");
    // A coordinate the header has, named again, is named twice.
    let e = parse("x,y,z,tension,z\n0,0,0,0,0\n", Format::Csv)
        .unwrap_err()
        .to_string();
    assert!(e.contains("column 5: `z` is named twice"), "{e}");
    // The documented form reads.
    let c = parse("x,y,z,w,tension\n0,0,0,2,0.5\n", Format::Csv).unwrap();
    assert_eq!(c[0].knots[0].w, 2.0);
    assert_eq!(
        c[0].params.as_ref().unwrap()[0],
        vec![("tension".to_string(), 0.5)]
    );
}

/// Class 17: a `--prim` that is not an absolute prim path is an error naming the flag; it once
/// selected the whole stage (`//`, the empty path) or nothing.
#[test]
fn a_malformed_prim_path_is_refused_naming_the_flag() {
    let stage = fixture("curves.usda");
    let with = |p: &str| {
        usd::read(
            &stage,
            &UsdOptions {
                prim: Some(p.into()),
                ..UsdOptions::default()
            },
        )
    };
    for bad in [
        "",
        "//",
        "/World/",
        "World",
        "/World//x",
        "/Wor ld",
        "/1x",
        "/a.b",
        "/../x",
        "/\u{1b}[2J",
    ] {
        match with(bad) {
            Err(UsdError::Prim { at, problem }) => {
                assert_eq!(at, "--prim", "{bad:?}: {problem}");
                assert!(problem.contains("not an absolute prim path"), "{problem}");
                assert!(!problem.contains('\u{1b}'), "{problem}");
            }
            other => panic!("--prim {bad:?}: {other:?}"),
        }
    }
    let all = usd::read(&stage, &UsdOptions::default()).unwrap().len();
    assert!(all > 1);
    assert_eq!(with("/").unwrap().len(), all);
    let first = usd::read(&stage, &UsdOptions::default()).unwrap()[0]
        .path
        .clone();
    let one = with(&first).unwrap();
    assert!(one.iter().all(|p| p.path == first), "{first}");
}

/// Class 10: tension −1e12 at knot 2 of a Kochanek–Bartels curve. With continuity 0 the curve is
/// C1 at every knot, with derivatives that are not zero: C1 there must be G1 with ratio 1 (the
/// numbers of the huge matrix once made knot 3 "C1 yes, G1 no").
#[test]
fn joints_of_huge_parameters_keep_c1_implying_g1() {
    let csv = "x,y,tension\n0,0,0\n1,2,0\n3,2.5,-1e12\n4,0,0\n6,1,0\n7,3,0\n";
    let tcb = spec::parse_family("tcb").unwrap();
    for ends in [Ends::Open, Ends::Pinned, Ends::Closed] {
        let curve = parse(csv, Format::Csv)
            .unwrap()
            .remove(0)
            .into_curve(Some(&tcb), ends)
            .unwrap();
        let joints = per_knot::joints(&curve).unwrap();
        assert!(joints.iter().any(|j| j.knot == 3), "{joints:?}");
        for j in &joints {
            assert!(j.c0, "{ends:?}: {j:?}");
            if j.c1 {
                let r =
                    j.g1.unwrap_or_else(|| panic!("{ends:?}: C1 but not G1: {j:?}"));
                assert!((r - 1.0).abs() <= 1e-6, "{ends:?}: {j:?}");
            }
            if let Some(r) = j.g1 {
                assert!(r.is_finite() && r > 0.0, "{ends:?}: {j:?}");
            }
        }
    }
}

/// Class 9: normals go to world space by the inverse transpose. A singular transform has none: an
/// error naming the prim's normals and the transform, never NaN normals. A tiny scale (1e-150,
/// det 1e-450 underflows) is invertible and reads; normals keep their own lengths.
#[test]
fn normals_under_singular_and_tiny_transforms() {
    let read = |f: &str| usd::read(&fixture(&format!("singular/{f}")), &UsdOptions::default());
    for f in ["scale_zero.usda", "scale_flat.usda"] {
        let e = read(f).unwrap_err();
        let text = e.to_string();
        assert!(matches!(e, UsdError::Prim { .. }), "{f}: {e:?}");
        assert!(
            text.starts_with("/World/groom.normals: ") && text.contains("singular"),
            "{f}: {text}"
        );
        assert!(
            text.contains("linear part ["),
            "{f}: names the transform: {text}"
        );
    }
    let normals = |f: &str| {
        let prims = read(f).unwrap_or_else(|e| panic!("{f}: {e}"));
        let ns = prims[0].normals.clone().expect("normals");
        let curve = &prims[0].curves[0];
        assert!(
            curve.knots.iter().all(|k| k.is_finite() && k.w > 0.0),
            "{f}: {:?}",
            curve.knots
        );
        ns[0].knots.iter().map(|k| k.truncate()).collect::<Vec<_>>()
    };
    let tiny = normals("scale_tiny.usda");
    let authored = [
        glam::DVec3::Z,
        glam::DVec3::Z,
        glam::DVec3::new(0.0, 1.0, 1.0),
        glam::DVec3::new(0.0, 0.0, 2.0),
    ];
    for (n, a) in tiny.iter().zip(&authored) {
        assert!((*n - *a).length() <= 1e-12, "{tiny:?}");
    }
    // Mirror and stretch: diag(−2, 3, 0.5)⁻ᵀ = diag(−1/2, 1/3, 2), each normal its own length.
    let mirror = normals("scale_mirror.usda");
    for (n, a) in mirror.iter().zip(&authored) {
        let t = glam::DVec3::new(-0.5 * a.x, a.y / 3.0, 2.0 * a.z);
        let want = t.normalize() * a.length();
        assert!((*n - want).length() <= 1e-12, "{n} vs {want}");
    }
}
