//! Adaptive tessellation on the GPU: exactly the CPU reference's counts, in order, positions within
//! DESIGN.md's tolerance, and a prefix sum that is right at every length.

mod common;

use glam::{DVec4, Vec4};
use matspline::flatten::{self, Tolerance};
use matspline::{Basis, Curve, Ends, reference};
use proptest::prelude::*;

fn curve(which: usize, p: &[f64], ends: usize, m: usize, xs: &[f64]) -> Curve {
    let basis = common::family(which, p);
    let ends = [Ends::Open, Ends::Pinned, Ends::Closed][ends % 3];
    let m = match (basis.step(), ends) {
        (1, _) => m,
        (_, Ends::Closed) => m / 3 * 3,
        _ => (m.max(4) - 4) / 3 * 3 + 4,
    }
    .max(4);
    let knots = (0..m)
        .map(|k| {
            DVec4::new(
                xs[3 * k],
                xs[3 * k + 1],
                xs[3 * k + 2],
                1.0 + 0.01 * k as f64,
            )
        })
        .collect();
    Curve::new(knots, basis, ends)
}

/// Runs the adaptive GPU path and checks it against the CPU reference: counts exactly, vertices
/// in order within `1e-5 · (1 + max |K|)`.
fn check(curves: &[Curve], tol: f64) {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let tolerance = Tolerance::World(tol);
    let mut batch = gpu
        .tessellator
        .upload_adaptive(device, curves, tolerance)
        .unwrap();
    let total = gpu
        .tessellator
        .run_adaptive(device, queue, &mut batch)
        .unwrap();
    let got_counts = batch.read_counts(device, queue).unwrap();
    let want_counts: Vec<u32> = curves
        .iter()
        .flat_map(|c| flatten::counts(c, tolerance).unwrap())
        .collect();
    assert_eq!(got_counts, want_counts, "GPU and CPU counts differ");
    let got = batch.read_vertices(device, queue).unwrap();
    assert_eq!(got.len() as u64, total);
    let mut k = 0;
    for (n, c) in curves.iter().enumerate() {
        let scale = c
            .knots
            .iter()
            .map(|k| k.abs().max_element())
            .fold(0.0, f64::max);
        let tol = 1e-5 * (1.0 + scale);
        for w in reference::adaptive(c, tolerance).unwrap() {
            let g = &got[k];
            let p = Vec4::from(g.position).as_dvec4();
            let d = Vec4::from(g.tangent).as_dvec4();
            assert!(
                (p - w.position).abs().max_element() <= tol
                    && (d.truncate() - w.tangent).abs().max_element() <= tol
                    && (d.w - w.u).abs() <= 1e-6,
                "curve {n}, vertex {k} (segment {}, t {}): gpu {g:?} cpu {w:?}",
                w.segment,
                w.t
            );
            k += 1;
        }
    }
    assert_eq!(
        k,
        got.len(),
        "the GPU wrote more vertices than the reference has"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    #[test]
    fn random_batches_match_the_reference_exactly_in_counts(
        specs in prop::collection::vec((0usize..15, prop::collection::vec(0.0f64..1.0, 5), 0usize..3, 4usize..60), 1..8),
        xs in prop::collection::vec(-10.0f64..10.0, 3 * 60),
        tol_exp in -3.5f64..-0.5,
    ) {
        let curves: Vec<Curve> = specs.iter().map(|(w, p, e, m)| curve(*w, p, *e, *m, &xs)).collect();
        check(&curves, 10f64.powf(tol_exp));
    }
}

#[test]
fn many_curves_and_a_tight_tolerance() {
    let xs: Vec<f64> = (0..600)
        .map(|k| ((k * 37 % 101) as f64 - 50.0) * 0.2)
        .collect();
    let curves: Vec<Curve> = (0..300)
        .map(|n| curve(n, &[0.3, 0.6, 0.4, 0.5, 0.7], n, 4 + n % 50, &xs[n % 400..]))
        .collect();
    check(&curves, 1e-4);
}

/// An adaptive output larger than lavapipe's 128 MiB binding, split into windows by the
/// read-back offsets: 300 000 segments at a tolerance that needs 16 samples or so each.
#[test]
fn adaptive_output_beyond_one_binding() {
    let curve = matspline::bench::workload(&Basis::bspline(), 300_000);
    let counts = flatten::counts(&curve, Tolerance::World(2e-6)).unwrap();
    let total: u64 = counts.iter().map(|&c| c as u64).sum::<u64>() + 1;
    assert!(
        total * 32 > 128 << 20,
        "{total} vertices is not beyond one binding"
    );
    check(&[curve], 2e-6);
}

/// The scan is exact at lengths around every power of two up to 2²² (4 M values) and beyond.
#[test]
fn prefix_sum_is_exact_at_every_length() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let mut lengths = vec![1usize, 2, 3];
    for k in 2..=22 {
        let p = 1usize << k;
        lengths.extend([p - 1, p, p + 1]);
    }
    lengths.push(5_000_003);
    for len in lengths {
        let values: Vec<u32> = (0..len as u32)
            .map(|i| (i.wrapping_mul(2654435761) >> 28) + 1)
            .collect();
        let got = gpu.tessellator.prefix_sum(device, queue, &values).unwrap();
        let mut sum = 0u32;
        for (i, (&g, &v)) in got.iter().zip(&values).enumerate() {
            assert_eq!(g, sum, "length {len}, index {i}");
            sum += v;
        }
    }
}
