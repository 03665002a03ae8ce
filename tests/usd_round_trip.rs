//! Lossless USD round trips: every family × every end mode and per-knot curves written with `bezier_prim_with` and read back are the same `Curve`s, exactly (through matspline's `matspline:` record), widths are never negative in what is written, a record that does not hold together is refused naming the attribute, and linear prims carry no basis.

#![cfg(feature = "usd")]

use glam::DVec4;
use matspline::formats::UsdOptions;
use matspline::formats::knot_file::{self, Format};
use matspline::formats::usd::{
    self, PrimOut, UsdError, bezier_prim, bezier_prim_with, linear_prim,
};
use matspline::spline::{bezier, reference, spec};
use matspline::{Curve, Ends};
use std::path::{Path, PathBuf};

/// A stage writer: the prims as the bytes of a stage file, and the extension it is read by.
type Writer = (fn(&[PrimOut]) -> Result<Vec<u8>, UsdError>, &'static str);

/// Every writer the round trip is checked through. (`.usdc`: `stage_usdc` is added on another
/// branch; its line here is one entry.)
const WRITERS: &[Writer] = &[
    (|p| usd::stage_usda(p).map(String::into_bytes), "usda"),
    (
        |p| usd::stage(p, &usd::StageOptions::default(), usd::StageFormat::Usdc),
        "usdc",
    ),
];

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("matspline-trip-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write_read(dir: &Path, (write, ext): Writer, prims: &[PrimOut]) -> Vec<usd::UsdCurves> {
    let path = dir.join(format!("stage.{ext}"));
    std::fs::write(&path, write(prims).unwrap()).unwrap();
    usd::read(&path, &UsdOptions::default()).unwrap()
}

/// Ten knots that wind, with widths that vary (some near 0, so that families overshoot below).
fn knots() -> Vec<DVec4> {
    (0..10)
        .map(|k| {
            let a = k as f64 * 0.7;
            let w = [0.1, 0.1, 0.05, 1.0, 0.02, 0.3, 0.0, 0.6, 0.1, 0.25][k];
            DVec4::new(a.cos() * 2.0 + 1e-9 * k as f64, a.sin() / 3.0, 0.3 * a, w)
        })
        .collect()
}

/// A spec of every basis name the library knows, most with values other than their defaults.
const SPECS: &[&str] = &[
    "bspline",
    "beta(b1=1.5, b2=2)",
    "beta-gamma(g1=0.3, g2=0.7)",
    "tense-bspline(g2=4)",
    "cardinal(c=0.3)",
    "catmull-rom",
    "ease",
    "skew-left",
    "skew-right",
    "left",
    "right",
    "tspline(t1=0.2, t2=0.6)",
    "dspline(d1=0.4, d2=0.1)",
    "mspline(i=0.1, s=0.4, g=0.6, t=0.9, d=0.3)",
    "kochanek-bartels(tension=0.3, continuity=-0.2, bias=0.1)",
    "bezier",
    "matrix(0.1, 0.2, 0.3, 0.4, -1, 3, -3, 1, 3, -6, 3, 0, 1, 4, 1, 0, step=2)",
];

/// Every family × every end mode, and per-knot Kochanek–Bartels and cardinal curves, all in one
/// prim: read back, the same curves bit for bit, and each curve's family as written.
#[test]
fn every_family_every_end_mode_and_per_knot_curves_come_back_exactly() {
    for name in spec::NAMES {
        assert!(
            SPECS.iter().any(|s| s.split('(').next() == Some(name)),
            "{name} is not in SPECS"
        );
    }
    let mut curves = Vec::new();
    let mut families = Vec::new();
    for s in SPECS {
        let parsed = spec::parse_family(s).unwrap();
        let basis = parsed.basis().unwrap();
        let mut some = 0;
        for ends in [Ends::Open, Ends::Pinned, Ends::Closed] {
            let curve = Curve::new(knots(), basis, ends);
            if curve.segment_count().is_ok() {
                curves.push(curve);
                families.push(Some(parsed.to_spec()));
                some += 1;
            }
        }
        assert!(some >= 2, "{s}: {some} end modes draw");
    }
    // Per-knot parameters, as a knot file gives them, at every end mode.
    let text = r#"{"curves": [
        {"knots": [[0,0,0,0.1],[1,1,0,0.1],[2,0,1,0.05],[3,1,0,1],[4,0,0,0.2]], "basis": "tcb(bias=0.5)",
         "params": [{}, {"tension": 0.5}, {"continuity": -0.3, "bias": 0}, {"tension": -0.25}, {}]},
        {"knots": [[0,0],[1,2],[2,0],[3,2],[4,0],[5,1]], "basis": "cardinal",
         "params": [{"c": 0.1}, {}, {"c": 0.9}, {}, {"c": 0.3}, {}]}]}"#;
    for fc in knot_file::parse(text, Format::Json).unwrap() {
        for ends in [Ends::Open, Ends::Pinned, Ends::Closed] {
            let family = fc.family.as_ref().map(|f| f.to_spec());
            let curve = fc.clone().into_curve(None, ends).unwrap();
            assert!(curve.conditions.is_some());
            curve.segment_count().unwrap();
            curves.push(curve);
            families.push(family);
        }
    }
    // And a curve the writer is given no family for.
    curves.push(Curve::new(
        knots(),
        spec::parse("bspline").unwrap(),
        Ends::Open,
    ));
    families.push(None);
    let dir = scratch("families");
    for &writer in WRITERS {
        let prim = bezier_prim_with("every", &curves, &families).unwrap();
        let back = write_read(&dir, writer, &[prim]);
        assert_eq!(back.len(), 1);
        assert_eq!(back[0].curves.len(), curves.len(), "{}", writer.1);
        for (c, (a, b)) in curves.iter().zip(&back[0].curves).enumerate() {
            assert_eq!(a, b, "{} curve {c}", writer.1);
        }
        assert_eq!(back[0].families, families, "{}", writer.1);
        // Each family as read parses back to the same values.
        for f in back[0].families.iter().flatten() {
            let parsed = spec::parse_family(f).unwrap();
            assert_eq!(&parsed.to_spec(), f);
        }
        // Without the record the same prim is the exact Bézier, as any USD reader draws it.
        let plain = bezier_prim("every", &curves).unwrap().without_record();
        let drawn = write_read(&dir, writer, &[plain]);
        let beziers: usize = curves
            .iter()
            .map(|c| bezier::c0_runs(&bezier::curve_to_beziers(c).unwrap()).len())
            .sum();
        assert_eq!(drawn[0].curves.len(), beziers);
        assert!(drawn[0].families.is_empty());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The issue's Catmull-Rom of widths `[0.1, 0.1, 0.05, 1.0]`: its exact Bézier control widths go
/// below 0 (and its own width too, pinned), the stage holds 0 there, reads back (the Bézier alone
/// as well), and the record gives back the curve's own widths.
#[test]
fn widths_are_never_written_negative_and_read_back() {
    let knots: Vec<DVec4> = [0.1, 0.1, 0.05, 1.0]
        .iter()
        .enumerate()
        .map(|(k, &w)| DVec4::new(k as f64, (k % 2) as f64, 0.0, w))
        .collect();
    let dir = scratch("widths");
    for ends in [Ends::Open, Ends::Pinned] {
        let curve = Curve::new(knots.clone(), matspline::Basis::catmull_rom(), ends);
        // Catmull-Rom is C0: one USD curve, the segments' shared ends once.
        let controls: Vec<f64> = bezier::join(&bezier::curve_to_beziers(&curve).unwrap())
            .iter()
            .map(|p| p.w)
            .collect();
        let lowest = controls.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(lowest < -0.09, "{ends:?}: lowest control width {lowest}");
        for &writer in WRITERS {
            let prim = bezier_prim("strokes", std::slice::from_ref(&curve)).unwrap();
            let back = write_read(&dir, writer, &[prim]);
            assert_eq!(back[0].curves, vec![curve.clone()], "{ends:?}");
            let plain = bezier_prim("strokes", std::slice::from_ref(&curve))
                .unwrap()
                .without_record();
            let drawn = write_read(&dir, writer, &[plain]);
            let widths: Vec<f64> = drawn[0]
                .curves
                .iter()
                .flat_map(|c| c.knots.iter().map(|k| k.w))
                .collect();
            assert_eq!(widths.len(), controls.len());
            for (got, want) in widths.iter().zip(&controls) {
                assert_eq!(*got, want.max(0.0) as f32 as f64, "{ends:?}");
            }
        }
    }
    // Pinned, the curve's own width dips below 0 between the last two knots: tessellated and
    // written as linear curves, those vertices hold 0.
    let curve = Curve::new(knots, matspline::Basis::catmull_rom(), Ends::Pinned);
    let line: Vec<DVec4> = reference::uniform(&curve, 16)
        .unwrap()
        .map(|v| v.position)
        .collect();
    assert!(line.iter().any(|p| p.w < -0.006), "no dip below 0");
    for &writer in WRITERS {
        let prim = linear_prim("lines", std::slice::from_ref(&line), None).unwrap();
        let back = write_read(&dir, writer, &[prim]);
        let c = &back[0].curves[0];
        for (k, p) in line.iter().enumerate() {
            // A linear curve's knots are its Bézier control points: every third the vertex.
            assert_eq!(c.knots[3 * k].w, p.w.max(0.0) as f32 as f64);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A linear prim is written with no `basis`; a cubic one with `bezier`.
#[test]
fn linear_prims_have_no_basis() {
    let line = vec![
        DVec4::new(0.0, 0.0, 0.0, 1.0),
        DVec4::new(1.0, 0.0, 0.0, 1.0),
    ];
    let text = usd::stage_usda(&[linear_prim("lines", &[line], None).unwrap()]).unwrap();
    assert!(text.contains("uniform token type = \"linear\""), "{text}");
    assert!(!text.contains("basis"), "{text}");
    let curve = Curve::new(knots(), matspline::Basis::catmull_rom(), Ends::Open);
    let text = usd::stage_usda(&[bezier_prim("c", &[curve]).unwrap()]).unwrap();
    assert!(text.contains("uniform token basis = \"bezier\""), "{text}");
}

/// A record that does not hold together is an error naming the attribute, never a fallback.
#[test]
fn a_record_that_does_not_hold_together_is_refused_by_name() {
    let curves = [
        Curve::new(knots(), matspline::Basis::catmull_rom(), Ends::Pinned),
        Curve::new(knots(), matspline::Basis::bspline(), Ends::Closed),
    ];
    let families = [Some("catmull-rom".to_string()), None];
    let text = usd::stage_usda(&[bezier_prim_with("c", &curves, &families).unwrap()]).unwrap();
    let dir = scratch("bad");
    let refused = |edited: &str, attribute: &str| {
        assert_ne!(edited, text, "the edit for {attribute} changed nothing");
        let path = dir.join("bad.usda");
        std::fs::write(&path, edited).unwrap();
        let e = usd::read(&path, &UsdOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("/World/c.{attribute}")),
            "{attribute}: {e}"
        );
    };
    let line = |name: &str| {
        text.lines()
            .find(|l| l.contains(&format!(" {name} = ")))
            .unwrap_or_else(|| panic!("{name} in {text}"))
            .to_string()
    };
    let edit = |name: &str, f: &dyn Fn(&str) -> String| text.replace(&line(name), &f(&line(name)));
    let knot_counts = "matspline:knotCounts";
    refused(
        &edit(knot_counts, &|l| l.replace("10, 10", "10, 9")),
        knot_counts,
    );
    refused(
        &edit(knot_counts, &|l| l.replace("10, 10", "10, -1")),
        knot_counts,
    );
    refused(
        &edit(knot_counts, &|l| l.replace("int[]", "float[]")),
        knot_counts,
    );
    let ends = "matspline:ends";
    refused(&edit(ends, &|l| l.replace("closed", "loop")), ends);
    refused(&edit(ends, &|l| l.replace("\"pinned\", ", "")), ends);
    let basis = "matspline:basis";
    refused(&edit(basis, &|l| l.replace("step=1", "step=9")), basis);
    let family = "matspline:family";
    refused(
        &edit(family, &|l| l.replace("catmull-rom", "nurbs")),
        family,
    );
    refused(&text.replace(&line(family), ""), family);
    let conditions = "matspline:conditionCounts";
    refused(
        &edit(conditions, &|l| l.replace("0, 0", "0, 10")),
        "matspline:conditions",
    );
    // The record or the Bézier moved (another tool edited one): the stale record is not read.
    let knots = "matspline:knots";
    refused(
        &edit(knots, &|l| {
            l.replacen("(2.0, 0.0, 0.0, 0.1)", "(2.5, 0.0, 0.0, 0.1)", 1)
        }),
        "points",
    );
    refused(
        &edit("points", &|l| {
            l.replacen("(2.0, 0.0, 0.0)", "(123.25, 0.0, 0.0)", 1)
        }),
        "points",
    );
    refused(
        &edit("widths", &|l| {
            l.replacen("[0.10000000149011612, ", "[0.5, ", 1)
        }),
        "widths",
    );
    refused(
        &edit("curveVertexCounts", &|l| l.replace("[28, 31]", "[31, 28]")),
        "curveVertexCounts",
    );
    let _ = std::fs::remove_dir_all(&dir);
}
