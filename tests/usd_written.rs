//! The stages matspline writes (`tests/fixtures/usd/written/`, made by `make_written.py`) against Pixar's view of them: today's writer writes the same values, openusd reads back what Pixar's library saw, and Pixar-written stages of the same curves hold what matspline writes.
//!
//! The committed `.usdc` files were written by the patched openusd (vendor/openusd/PATCHED.md):
//! today's writer must write them byte for byte, and `some*` holds int arrays of 8 items, which
//! openusd 0.6.0 as released writes compressed and Pixar reads raw. Without the patch
//! (`[patch.crates-io]` removed) `todays_writer_writes_the_committed_values` and
//! `eight_curve_counts_cross_both_ways` fail.

use matspline::formats::knot_file;
use matspline::formats::usd::{self, PrimOut, StageFormat, StageOptions, UpAxis};
use matspline::spline::reference;
use matspline::{Curve, Ends};
use openusd::sdf::Value;
use openusd::usd::{PrimPredicate, Stage};
use serde_json::Value as Json;
use std::path::{Path, PathBuf};

fn written(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/usd/written")
        .join(name)
}

/// One `BasisCurves` prim as a reader sees it.
#[derive(Debug, PartialEq)]
struct Prim {
    path: String,
    ty: String,
    /// `None` on linear prims, which have none.
    basis: Option<String>,
    wrap: String,
    counts: Vec<i32>,
    points: Vec<[f32; 3]>,
    widths: Vec<f32>,
}

/// A stage's metadata and curve prims, read through openusd.
#[derive(Debug, PartialEq)]
struct Seen {
    up_axis: String,
    meters_per_unit: f64,
    default_prim: String,
    prims: Vec<Prim>,
}

fn token(v: Option<Value>) -> String {
    match v {
        Some(Value::Token(t)) => t.to_string(),
        other => panic!("not a token: {other:?}"),
    }
}

fn seen(path: &Path) -> Seen {
    let stage = Stage::open(path.to_str().unwrap()).unwrap();
    let mut paths = Vec::new();
    stage
        .traverse(PrimPredicate::DEFAULT, |p| paths.push(p.clone()))
        .unwrap();
    let mut prims = Vec::new();
    for p in paths {
        let prim = stage.prim(p.clone());
        let get = |name: &str| prim.attribute(name).get_at(None).unwrap();
        let Some(counts) = get("curveVertexCounts") else {
            continue;
        };
        let Value::IntVec(counts) = counts else {
            panic!("{p}: counts {counts:?}")
        };
        let Some(Value::Vec3fVec(points)) = get("points") else {
            panic!("{p}: no points")
        };
        let Some(Value::FloatVec(widths)) = get("widths") else {
            panic!("{p}: no widths")
        };
        prims.push(Prim {
            path: p.to_string(),
            ty: token(get("type")),
            basis: get("basis").map(|b| token(Some(b))),
            wrap: token(get("wrap")),
            counts,
            points: points.iter().map(|v| [v.x, v.y, v.z]).collect(),
            widths,
        });
    }
    let meters_per_unit = match stage.stage_metadata("metersPerUnit").unwrap() {
        Some(Value::Double(m)) => m,
        other => panic!("metersPerUnit {other:?}"),
    };
    Seen {
        up_axis: token(stage.stage_metadata("upAxis").unwrap()),
        meters_per_unit,
        default_prim: stage.default_prim().unwrap().to_string(),
        prims,
    }
}

/// The curves of a knot file in `written/`, as the command line makes them.
fn curves(name: &str) -> Vec<Curve> {
    knot_file::load(&written(name))
        .unwrap()
        .into_iter()
        .map(|fc| fc.into_curve(None, Ends::Open).unwrap())
        .collect()
}

/// The prim `matspline usd` writes for a knot file: the exact Bézier with matspline's record of
/// the curves and the families the file names.
fn bezier(name: &str) -> PrimOut {
    let families: Vec<Option<String>> = knot_file::load(&written(name))
        .unwrap()
        .iter()
        .map(|fc| fc.family.as_ref().map(|f| f.to_spec()))
        .collect();
    usd::bezier_prim_with("curves", &curves(name), &families).unwrap()
}

/// The prim `matspline tessellate --cpu --samples 4 --format usd*` writes for a knot file.
fn linear(name: &str) -> PrimOut {
    let lines: Vec<_> = curves(name)
        .iter()
        .map(|c| {
            reference::uniform(c, 4)
                .unwrap()
                .map(|v| v.position)
                .collect()
        })
        .collect();
    usd::linear_prim("curves", &lines, None).unwrap()
}

/// Each committed matspline stage: (file, the prim today's writer makes, its options).
fn cases() -> Vec<(&'static str, PrimOut, StageOptions)> {
    let d = StageOptions::default();
    let zup = StageOptions {
        up_axis: UpAxis::Z,
        meters_per_unit: 1.0,
    };
    vec![
        ("few.usda", bezier("few.json"), d),
        ("few.usdc", bezier("few.json"), d),
        ("few.usdz", bezier("few.json"), d),
        ("some.usda", bezier("some.json"), d),
        ("some.usdc", bezier("some.json"), d),
        ("many.usda", bezier("many.json"), d),
        ("many.usdc", bezier("many.json"), d),
        ("few_zup.usdc", bezier("few.json"), zup),
        ("few_linear.usda", linear("few.json"), d),
        ("some_linear.usdc", linear("some.json"), d),
    ]
}

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("matspline-written-{}-{name}", std::process::id()))
}

/// Today's writer writes the values the committed stages hold (the ones Pixar checked).
#[test]
fn todays_writer_writes_the_committed_values() {
    for (file, prim, options) in cases() {
        let format = StageFormat::of_path(Path::new(file)).unwrap();
        let bytes = usd::stage(&[prim], &options, format).unwrap();
        // The binary files byte for byte: what Pixar's library read and validated is what the
        // writer writes today (regenerate with make_written.py when the writer changes).
        if format != StageFormat::Usda {
            let committed = std::fs::read(written(file)).unwrap();
            assert!(
                bytes == committed,
                "{file}: not the bytes Pixar's library checked"
            );
        }
        let path = temp(file);
        std::fs::write(&path, bytes).unwrap();
        let now = seen(&path);
        std::fs::remove_file(&path).unwrap();
        assert_eq!(now, seen(&written(file)), "{file}");
    }
}

fn pixar_view() -> Json {
    let text = std::fs::read_to_string(written("pixar_view.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1.0)
}

/// openusd reads the committed matspline stages as Pixar's library read them: counts exactly,
/// floats to f32 rounding, metadata; and matspline's segment counts are Pixar's.
#[test]
fn openusd_reads_what_pixar_read() {
    let view = pixar_view();
    for (file, _, _) in cases() {
        let pixar = &view["stages"][file];
        let ours = seen(&written(file));
        assert_eq!(pixar["upAxis"], ours.up_axis.as_str(), "{file}");
        assert_eq!(pixar["hasAuthoredUpAxis"], true, "{file}");
        assert_eq!(pixar["hasAuthoredMetersPerUnit"], true, "{file}");
        assert_eq!(pixar["metersPerUnit"].as_f64(), Some(ours.meters_per_unit));
        assert_eq!(pixar["defaultPrim"], format!("/{}", ours.default_prim));
        let prims = pixar["prims"].as_array().unwrap();
        assert_eq!(prims.len(), ours.prims.len(), "{file}");
        let read = usd::read(&written(file), &Default::default()).unwrap();
        for ((p, o), r) in prims.iter().zip(&ours.prims).zip(&read) {
            assert_eq!(p["path"], o.path.as_str());
            assert_eq!(p["type"], o.ty.as_str(), "{file}");
            assert_eq!(p["wrap"], o.wrap.as_str(), "{file}");
            if o.ty == "cubic" {
                assert_eq!(
                    Some(p["basis"].as_str().unwrap()),
                    o.basis.as_deref(),
                    "{file}"
                );
            } else {
                assert_eq!(o.basis, None, "{file}: a linear prim has no basis");
            }
            let counts: Vec<i64> = o.counts.iter().map(|&c| c as i64).collect();
            let pc: Vec<i64> = p["curveVertexCounts"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c.as_i64().unwrap())
                .collect();
            assert_eq!(pc, counts, "{file}");
            let pp = p["points"].as_array().unwrap();
            assert_eq!(pp.len(), o.points.len(), "{file}");
            for (a, b) in pp.iter().zip(&o.points) {
                for k in 0..3 {
                    assert!(close(a[k].as_f64().unwrap(), b[k] as f64), "{file}");
                }
            }
            let pw = p["widths"].as_array().unwrap();
            assert_eq!(pw.len(), o.widths.len(), "{file}");
            for (a, b) in pw.iter().zip(&o.widths) {
                assert!(close(a.as_f64().unwrap(), *b as f64), "{file}");
            }
            assert_eq!(p["widthsInterpolation"], "vertex");
            let segments: Vec<i64> = r
                .curves
                .iter()
                .map(|c| c.segment_count().unwrap() as i64)
                .collect();
            let ps: Vec<i64> = p["segmentCounts"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c.as_i64().unwrap())
                .collect();
            assert_eq!(ps, segments, "{file}: segment counts");
        }
    }
}

/// Stages Pixar's library wrote of the same curves (control points and vertices computed in the
/// script from USD's definitions) hold what matspline writes for them, to f32 rounding.
#[test]
fn pixar_written_stages_hold_what_matspline_writes() {
    let cases = [
        ("pixar_few.usdc", bezier("few.json")),
        ("pixar_some.usdc", bezier("some.json")),
        ("pixar_some.usda", bezier("some.json")),
        ("pixar_many.usdc", bezier("many.json")),
        ("pixar_few_linear.usdc", linear("few.json")),
        ("pixar_some_linear.usdc", linear("some.json")),
    ];
    for (file, prim) in cases {
        let path = temp(file);
        let format = StageFormat::of_path(Path::new(file)).unwrap();
        std::fs::write(
            &path,
            usd::stage(&[prim], &StageOptions::default(), format).unwrap(),
        )
        .unwrap();
        let ours = seen(&path);
        std::fs::remove_file(&path).unwrap();
        let pixar = seen(&written(file));
        assert_eq!(
            (&pixar.up_axis, pixar.meters_per_unit),
            (&ours.up_axis, ours.meters_per_unit)
        );
        let (p, o) = (&pixar.prims[0], &ours.prims[0]);
        assert_eq!((&p.ty, &p.wrap), (&o.ty, &o.wrap), "{file}");
        assert_eq!(p.counts, o.counts, "{file}");
        assert_eq!(p.points.len(), o.points.len(), "{file}");
        for (a, b) in p.points.iter().zip(&o.points) {
            for k in 0..3 {
                assert!(close(a[k] as f64, b[k] as f64), "{file}: {a:?} {b:?}");
            }
        }
        for (a, b) in p.widths.iter().zip(&o.widths) {
            assert!(close(*a as f64, *b as f64), "{file}: widths {a} {b}");
        }
    }
}

/// The int arrays of 4–15 items openusd 0.6.0 got wrong: 8 curves, read from Pixar's `.usdc` and
/// from matspline's, are 8 real counts (no compressed bytes read raw, nor raw read as compressed).
#[test]
fn eight_curve_counts_cross_both_ways() {
    let want: Vec<i32> = curves("some.json")
        .iter()
        .map(|c| 3 * c.segment_count().unwrap() as i32 + 1)
        .collect();
    assert_eq!(want.len(), 8);
    assert_eq!(seen(&written("pixar_some.usdc")).prims[0].counts, want);
    assert_eq!(seen(&written("some.usdc")).prims[0].counts, want);
    // Pixar's reader takes an int array of fewer than 16 items raw, whatever its compressed bit
    // says (openusd's reader honours the bit, so reading back alone cannot see this): the
    // counts must be in today's file as Pixar wrote them, a u64 length and the raw i32s.
    let mut raw = 8u64.to_le_bytes().to_vec();
    raw.extend(want.iter().flat_map(|c| c.to_le_bytes()));
    let ours = usd::stage(
        &[bezier("some.json")],
        &StageOptions::default(),
        StageFormat::Usdc,
    )
    .unwrap();
    let pixar = std::fs::read(written("pixar_some.usdc")).unwrap();
    for (who, bytes) in [("Pixar's", &pixar), ("today's", &ours)] {
        let found = bytes.windows(raw.len()).any(|w| w == raw.as_slice());
        assert!(found, "{who} .usdc does not hold the 8 counts raw");
    }
}

/// Pixar's validators (all 30 registered in usd-core 26.11) found no error on any stage
/// matspline wrote.
#[test]
fn pixar_validators_found_no_error() {
    let text = std::fs::read_to_string(written("validation.json")).unwrap();
    let v: Json = serde_json::from_str(&text).unwrap();
    let stages = v["stages"].as_object().unwrap();
    assert_eq!(stages.len(), cases().len());
    for (file, r) in stages {
        assert!(
            r["validators"].as_array().unwrap().len() >= 30,
            "{file}: validators"
        );
        assert_eq!(r["errors"], Json::Array(vec![]), "{file}");
    }
}

/// A `metersPerUnit` that is not finite and positive is refused, by the stage.
#[test]
fn bad_meters_per_unit_is_refused() {
    let prim = bezier("few.json");
    for m in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let options = StageOptions {
            up_axis: UpAxis::Y,
            meters_per_unit: m,
        };
        let e = usd::stage(std::slice::from_ref(&prim), &options, StageFormat::Usdc)
            .unwrap_err()
            .to_string();
        assert!(e.contains("metersPerUnit"), "{e}");
    }
}
