//! Adaptive tessellation on the CPU: the polyline stays within the tolerance, the counts never exceed
//! the closed-form bound, and they compare with lyon's flattening of the same curves.

mod common;

use glam::DVec4;
use matspline::spline::flatten::{self, MAX_SAMPLES, Tolerance};
use matspline::spline::reference;
use matspline::{Basis, Curve, Ends};
use proptest::prelude::*;

fn curve_strategy() -> impl Strategy<Value = Curve> {
    (
        0usize..15,
        prop::collection::vec(0.0f64..1.0, 5),
        0usize..3,
        4usize..30,
        prop::collection::vec(-10.0f64..10.0, 3 * 30),
    )
        .prop_map(|(which, p, ends, m, xs)| {
            let basis = common::family(which, &p);
            let ends = [Ends::Open, Ends::Pinned, Ends::Closed][ends];
            let m = common::valid_count(m, &basis, ends);
            let knots = (0..m)
                .map(|k| DVec4::new(xs[3 * k], xs[3 * k + 1], xs[3 * k + 2], 1.0))
                .collect();
            Curve::new(knots, basis, ends)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Every point of every segment, sampled densely, is within the tolerance of the chord of its
    /// piece (the chord at the same parameter, which bounds the distance to the polyline), and no
    /// count exceeds the closed-form bound `⌈√(max |S''| / (8·tol))⌉`.
    #[test]
    fn polylines_stay_within_the_tolerance(curve in curve_strategy(), tol_exp in -4.0f64..0.0) {
        let tol = 10f64.powf(tol_exp);
        let counts = flatten::counts(&curve, Tolerance::World(tol)).unwrap();
        let points = curve.control_points().unwrap();
        let step = curve.basis.step();
        for (i, &n) in counts.iter().enumerate() {
            let w = &points[i * step..i * step + 4];
            let d2 = |t| reference::eval_d2(&curve.basis, common::win(w), t).truncate().length();
            let max_d2 = d2(0.0).max(d2(1.0));
            // f32 rounding of |S''|² moves a threshold by a few parts in a million.
            let bound = (max_d2 * (1.0 + 1e-5) / (8.0 * tol)).sqrt().ceil().max(1.0) as u32;
            prop_assert!(n <= bound.min(MAX_SAMPLES), "segment {i}: {n} > bound {bound}");
            if n == MAX_SAMPLES {
                continue;
            }
            let at = |t: f64| reference::eval(&curve.basis, common::win(w), t).truncate();
            for j in 0..n {
                let (t0, t1) = (j as f64 / n as f64, (j + 1) as f64 / n as f64);
                let (a, b) = (at(t0), at(t1));
                for k in 1..16 {
                    let s = k as f64 / 16.0;
                    let e = (at(t0 + s * (t1 - t0)) - a.lerp(b, s)).length();
                    prop_assert!(e <= tol * (1.0 + 1e-4) + 1e-12, "segment {i} piece {j}: {e} > {tol}");
                }
            }
        }
        // The vertices follow the documented adaptive numbering.
        let v: Vec<_> = reference::adaptive(&curve, Tolerance::World(tol)).unwrap().collect();
        prop_assert_eq!(v.len() as u32, counts.iter().sum::<u32>() + 1);
        prop_assert_eq!((v[v.len() - 1].segment, v[v.len() - 1].t), (counts.len() - 1, 1.0));
    }
}

/// Our vertex counts against lyon's flattening of the same curves converted exactly to Béziers, at
/// the same tolerance. Our bound, applied to a cubic, is Wang's formula (`S''` at the ends is six
/// times the Bézier's second differences), which is also what lyon_geom 1.0 uses to flatten cubics:
/// the counts agree segment for segment (measured: 1.00× on every curve and tolerance here). The
/// assertion allows 1% for a count rounding the other way at a threshold.
#[test]
fn vertex_counts_against_lyon() {
    let mut ours_total = 0u64;
    let mut lyon_total = 0u64;
    let bases = [
        ("bspline", Basis::bspline()),
        ("catmull-rom", Basis::catmull_rom()),
        ("tspline(t1=0.3, t2=0.8)", Basis::tspline(0.3, 0.8).unwrap()),
        ("tense-bspline(g2=0.5)", Basis::tense_bspline(0.5).unwrap()),
    ];
    for (n, (name, basis)) in bases.iter().enumerate() {
        let knots = (0..40)
            .map(|k| {
                let a = k as f64 * 0.7 + n as f64;
                DVec4::new(a.cos() * (3.0 + a.sin()), a.sin() * 2.0 + 0.3 * a, 0.0, 1.0)
            })
            .collect();
        let curve = Curve::new(knots, *basis, Ends::Pinned);
        for tol in [0.1, 0.01, 0.001] {
            let ours: u64 = flatten::counts(&curve, Tolerance::World(tol))
                .unwrap()
                .iter()
                .map(|&c| c as u64)
                .sum();
            let mut lyon = 0u64;
            for b in matspline::spline::bezier::curve_to_beziers(&curve).unwrap() {
                let p = |k: usize| lyon_geom::point(b[k].x, b[k].y);
                let seg = lyon_geom::CubicBezierSegment {
                    from: p(0),
                    ctrl1: p(1),
                    ctrl2: p(2),
                    to: p(3),
                };
                seg.for_each_flattened(tol, &mut |_| lyon += 1);
            }
            eprintln!(
                "{name} tol {tol}: ours {ours} line segments, lyon {lyon} ({:.2}×)",
                ours as f64 / lyon as f64
            );
            ours_total += ours;
            lyon_total += lyon;
        }
    }
    let ratio = ours_total as f64 / lyon_total as f64;
    eprintln!("all: ours {ours_total}, lyon {lyon_total}: {ratio:.2}×");
    assert!(
        ratio <= 1.01,
        "we need {ratio:.2}× lyon's vertices for the same tolerance"
    );
}
