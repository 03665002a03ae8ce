//! Adaptive tessellation on the GPU: exactly the CPU reference's counts, in order, positions within
//! the documented tolerance, and a prefix sum that is right at every length.

mod common;

use glam::{DVec4, Vec4};
use matspline::spline::flatten::{self, Tolerance};
use matspline::spline::reference;
use matspline::{Basis, Batch, Curve, Ends, UploadOptions};
use proptest::prelude::*;

fn curve(which: usize, p: &[f64], ends: usize, m: usize, xs: &[f64]) -> Curve {
    let basis = common::family(which, p);
    let ends = [Ends::Open, Ends::Pinned, Ends::Closed][ends % 3];
    let m = common::valid_count(m, &basis, ends);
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

/// The curves' attribute for the tests: the same shape, other knots (a rotation, a shift and
/// another `w`), as a groom's normals are.
fn attribute_of(c: &Curve) -> Curve {
    let knots = c
        .knots
        .iter()
        .map(|k| DVec4::new(2.0 * k.y, -k.x, k.z + 1.0, 0.5 - k.w))
        .collect();
    Curve { knots, ..c.clone() }
}

/// Asserts that `got` is `want` vertex for vertex, within `1e-5 · (1 + max |K|)` of `c`'s knots.
fn assert_matches(
    what: &str,
    c: &Curve,
    got: &[matspline::Vertex],
    want: impl Iterator<Item = reference::RefVertex>,
) {
    let tol = common::gpu_tolerance(c);
    let mut k = 0;
    for w in want {
        let g = &got[k];
        let p = Vec4::from(g.position).as_dvec4();
        let d = Vec4::from(g.tangent).as_dvec4();
        assert!(
            (p - w.position).abs().max_element() <= tol
                && (d.truncate() - w.tangent).abs().max_element() <= 3.0 * tol
                && (d.w - w.u).abs() <= 1e-6,
            "{what} ({}, {:?}), vertex {k} (segment {}, t {}): position error {:e}, tangent error {:e}, tolerance {tol:e}\n  gpu {g:?}\n  cpu {w:?}",
            c.basis,
            c.ends,
            w.segment,
            w.t,
            (p - w.position).abs().max_element(),
            (d.truncate() - w.tangent).abs().max_element(),
        );
        k += 1;
    }
    assert_eq!(
        k,
        got.len(),
        "{what}: the GPU wrote {} vertices, the reference {k}",
        got.len()
    );
}

/// Runs the adaptive GPU path, with each curve's [`attribute_of`] as an attribute, and checks it
/// against the CPU reference: counts exactly, vertices in order within `1e-5 · (1 + max |K|)`,
/// and the attribute's vertices at the curves' counts. Curve `c` has the tolerance
/// `tol · (1 + c/2)`, so that every batch also checks tolerances per curve.
fn check(curves: &[Curve], tol: f64) {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let tolerances: Vec<Tolerance> = (0..curves.len())
        .map(|c| Tolerance::World(tol * (1.0 + 0.5 * c as f64)))
        .collect();
    let attributes: Vec<Curve> = curves.iter().map(attribute_of).collect();
    let mut batch = gpu
        .tessellator
        .upload(
            device,
            &Batch::uniform(curves, 1).unwrap(),
            &UploadOptions::adaptive_per_curve(&tolerances).with_attributes(&[&attributes]),
        )
        .unwrap();
    let total = gpu.tessellator.run(device, queue, &mut batch).unwrap();
    compare(&batch, total, curves, &attributes, &tolerances);
}

/// Compares a run of `batch` (which wrote `total` vertices) with the CPU reference of `curves`
/// (curve `c` within `tolerances[c]`) and their attribute 0.
fn compare(
    batch: &matspline::GpuCurves,
    total: u64,
    curves: &[Curve],
    attributes: &[Curve],
    tolerances: &[Tolerance],
) {
    let gpu = common::gpu().unwrap();
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let got_counts = batch.read_counts(device, queue).unwrap();
    let per_curve: Vec<Vec<u32>> = curves
        .iter()
        .zip(tolerances)
        .map(|(c, &t)| flatten::counts(c, t).unwrap())
        .collect();
    assert_eq!(got_counts, per_curve.concat(), "GPU and CPU counts differ");
    let curve_vertices: Vec<u64> = per_curve
        .iter()
        .map(|c| c.iter().map(|&n| u64::from(n)).sum::<u64>() + 1)
        .collect();
    assert_eq!(
        batch.read_curve_vertex_counts(device, queue).unwrap(),
        curve_vertices
    );
    let got = batch.read_vertices(device, queue).unwrap();
    let got_attribute = batch.read_attribute_vertices(device, queue, 0).unwrap();
    assert_eq!(got.len() as u64, total);
    assert_eq!(got_attribute.len() as u64, total);
    let mut first = 0;
    for (n, c) in curves.iter().enumerate() {
        let range = first..first + curve_vertices[n] as usize;
        first = range.end;
        let want = reference::adaptive(c, tolerances[n]).unwrap();
        assert_matches(&format!("curve {n}"), c, &got[range.clone()], want);
        let a = &attributes[n];
        let want = reference::at_counts(a, per_curve[n].clone()).unwrap();
        assert_matches(
            &format!("attribute of curve {n}"),
            a,
            &got_attribute[range],
            want,
        );
    }
    assert_eq!(first, got.len());
}

/// Gives `batch` the knots of `curves` and of their attribute 0 (same shapes) for its next run.
fn move_knots(batch: &matspline::GpuCurves, curves: &[Curve], attributes: &[Curve]) {
    let queue = &common::gpu().unwrap().headless.queue;
    let knots = |cs: &[Curve]| matspline::Batch::uniform(cs, 1).unwrap().knots().to_vec();
    batch.write_knots(queue, &knots(curves)).unwrap();
    batch
        .write_attribute_knots(queue, 0, &knots(attributes))
        .unwrap();
}

/// Knots that move between runs (an animated groom): every run is the reference's for that
/// run's knots, when the total grows past the buffers, shrinks, stays the same with the counts
/// moved between segments, and when the output is split across bindings (whose windows depend
/// on every offset).
#[test]
fn moving_knots_are_tessellated_afresh_each_run() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let wave = |amplitude: &[f64]| -> Vec<Curve> {
        amplitude
            .iter()
            .enumerate()
            .map(|(c, &a)| {
                let knots = (0..24)
                    .map(|k| {
                        let x = k as f64 * 0.25;
                        DVec4::new(x, a * (x * 1.7).sin(), 0.1 * c as f64, 1.0)
                    })
                    .collect();
                Curve::new(knots, Basis::catmull_rom(), Ends::Pinned)
            })
            .collect()
    };
    let frames: [&[f64]; 6] = [
        &[1.0, 1.0, 1.0],
        &[4.0, 8.0, 4.0],
        &[0.5, 0.25, 0.5],
        &[0.25, 0.5, 0.5],
        &[16.0, 1.0, 16.0],
        &[1.0, 1.0, 1.0],
    ];
    let tolerance = Tolerance::World(1e-4);
    // 40 000-byte bindings: 1 250 vertices a window, the least that holds the longest segment
    // (1 025 vertices) past a stride of 224.
    let split = matspline::Tessellator::new(device)
        .unwrap()
        .with_binding_limit(40_000);
    for tessellator in [&gpu.tessellator, &split] {
        let first = wave(frames[0]);
        let attributes: Vec<Curve> = first.iter().map(attribute_of).collect();
        let mut batch = tessellator
            .upload(
                device,
                &Batch::uniform(&first, 1).unwrap(),
                &UploadOptions::adaptive(tolerance).with_attributes(&[&attributes]),
            )
            .unwrap();
        let mut totals = Vec::new();
        for amplitude in frames {
            let curves = wave(amplitude);
            let attributes: Vec<Curve> = curves.iter().map(attribute_of).collect();
            move_knots(&batch, &curves, &attributes);
            let total = tessellator.run(device, queue, &mut batch).unwrap();
            compare(&batch, total, &curves, &attributes, &[tolerance; 3]);
            totals.push(total);
        }
        // The frames did what they are for: growth past the first buffer, shrinking, and a
        // total repeated with its counts elsewhere (the curves differ only in amplitude).
        assert!(totals[1] > totals[0] + totals[0] / 4 && totals[2] < totals[0]);
        assert_eq!(totals[2], totals[3]);
        assert_eq!(totals[0], totals[5]);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    #[test]
    fn random_batches_match_the_reference_exactly_in_counts(
        specs in prop::collection::vec((0usize..15, prop::collection::vec(0.0f64..1.0, 5), 0usize..3, 4usize..60, 0usize..3), 1..8),
        xs in prop::collection::vec(-10.0f64..10.0, 3 * 60),
        per_knot in prop::collection::vec(0.0f64..1.0, 5 * 32),
        tol_exp in -3.5f64..-0.5,
    ) {
        // Uniform parameters, the family's varying per knot, and Kochanek–Bartels keys.
        let curves: Vec<Curve> = specs
            .iter()
            .map(|(w, p, e, m, how)| common::vary(curve(*w, p, *e, *m, &xs), *w, *how, &per_knot))
            .collect();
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
    let curve = common::workload(&Basis::bspline(), 300_000);
    let counts = flatten::counts(&curve, Tolerance::World(2e-6)).unwrap();
    let total: u64 = counts.iter().map(|&c| c as u64).sum::<u64>() + 1;
    assert!(
        total * 32 > 128 << 20,
        "{total} vertices is not beyond one binding"
    );
    check(&[curve], 2e-6);
}

/// The scan is exact at lengths around every power of two up to 2²² (4 M values) and beyond, with
/// its blocks of 8 192 values (two levels past that) and with blocks of 256 and of 768 values (a
/// run of 1 and of 3 a thread: three levels, and a block that is no power of two).
#[test]
fn prefix_sum_is_exact_at_every_length() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let mut lengths = vec![1usize, 2, 3];
    for k in 2..=22 {
        let p = 1usize << k;
        lengths.extend([p - 1, p, p + 1]);
    }
    lengths.extend([768 * 768 + 1, 5_000_003]);
    let short_runs = [1, 3].map(|run| {
        matspline::Tessellator::new(device)
            .unwrap()
            .with_scan_run(run)
    });
    for (n, tessellator) in std::iter::once(&gpu.tessellator)
        .chain(&short_runs)
        .enumerate()
    {
        // Short runs reach their deepest levels long before the default's largest lengths.
        for &len in lengths.iter().filter(|&&len| n == 0 || len <= 1 << 20) {
            let values: Vec<u32> = (0..len as u32)
                .map(|i| (i.wrapping_mul(2654435761) >> 28) + 1)
                .collect();
            let got = tessellator.prefix_sum(device, queue, &values).unwrap();
            assert_eq!(got.len(), len);
            let mut sum = 0u32;
            for (i, (&g, &v)) in got.iter().zip(&values).enumerate() {
                assert_eq!(g, sum, "length {len}, index {i}");
                sum += v;
            }
        }
    }
}

/// The extremes of the tolerances the GPU takes count as the CPU counts: the coarsest (one sample
/// a segment) and the finest (the most samples), in one batch.
#[test]
fn the_coarsest_and_finest_tolerances_count_as_on_the_cpu() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let xs: Vec<f64> = (0..60).map(|k| (k as f64 * 0.9).sin() * 3.0).collect();
    let curves: Vec<Curve> = (0..4).map(|n| curve(n, &[0.4; 5], n, 6, &xs)).collect();
    let tolerances = [1e12, 2e-20, 1e12, 2e-20].map(Tolerance::World);
    assert!(tolerances.iter().all(|t| t.is_valid()));
    let attributes: Vec<Curve> = curves.iter().map(attribute_of).collect();
    let mut batch = gpu
        .tessellator
        .upload(
            device,
            &Batch::uniform(&curves, 1).unwrap(),
            &UploadOptions::adaptive_per_curve(&tolerances).with_attributes(&[&attributes]),
        )
        .unwrap();
    let total = gpu.tessellator.run(device, queue, &mut batch).unwrap();
    compare(&batch, total, &curves, &attributes, &tolerances);
    let counts = batch.read_counts(device, queue).unwrap();
    assert!(counts.contains(&1) && counts.contains(&flatten::MAX_SAMPLES));
}

/// Tolerances rewritten between runs (a camera that moved) count as the CPU counts with them, and
/// an invalid one is refused without touching the batch.
#[test]
fn tolerances_change_between_runs() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let xs: Vec<f64> = (0..90).map(|k| (k as f64 * 0.7).cos() * 2.0).collect();
    let curves: Vec<Curve> = (0..3)
        .map(|n| curve(n + 3, &[0.5; 5], n, 20, &xs))
        .collect();
    let attributes: Vec<Curve> = curves.iter().map(attribute_of).collect();
    let first = [1e-3, 1e-3, 1e-3].map(Tolerance::World);
    let mut batch = gpu
        .tessellator
        .upload(
            device,
            &Batch::uniform(&curves, 1).unwrap(),
            &UploadOptions::adaptive_per_curve(&first).with_attributes(&[&attributes]),
        )
        .unwrap();
    let mut totals = Vec::new();
    for tolerances in [first, [1e-5, 1e-2, 1e-4].map(Tolerance::World), first] {
        batch.write_tolerances(queue, &tolerances).unwrap();
        let total = gpu.tessellator.run(device, queue, &mut batch).unwrap();
        compare(&batch, total, &curves, &attributes, &tolerances);
        totals.push(total);
    }
    assert!(totals[1] > totals[0] && totals[2] == totals[0]);
    let bad = [1e-3, -1.0, 1e-3].map(Tolerance::World);
    assert!(matches!(
        batch.write_tolerances(queue, &bad),
        Err(matspline::GpuError::Batch(
            matspline::BatchError::Tolerance(_)
        ))
    ));
    let total = gpu.tessellator.run(device, queue, &mut batch).unwrap();
    compare(&batch, total, &curves, &attributes, &first);
}

/// A run that fails leaves no tessellation behind (no vertices, no offsets to read), and the next
/// run starts afresh and is right: here an output that outgrows a binding too small to hold the
/// longest segment past a window's stride (adaptive outputs larger than one binding need
/// bindings of at least 1 041 vertices).
#[test]
fn a_failed_run_is_forgotten_and_the_next_is_right() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    // 4 KiB bindings: 128 vertices a window.
    let small = matspline::Tessellator::new(device)
        .unwrap()
        .with_binding_limit(4096);
    let wave = |amplitude: f64| {
        let knots = (0..8)
            .map(|k| DVec4::new(k as f64, amplitude * (k % 2) as f64, 0.0, 1.0))
            .collect();
        vec![Curve::new(knots, Basis::bspline(), Ends::Open)]
    };
    let tolerance = Tolerance::World(1e-2);
    let first = wave(0.1);
    let attributes: Vec<Curve> = first.iter().map(attribute_of).collect();
    let mut batch = small
        .upload(
            device,
            &Batch::uniform(&first, 1).unwrap(),
            &UploadOptions::adaptive(tolerance).with_attributes(&[&attributes]),
        )
        .unwrap();
    for (amplitude, fails) in [(0.1, false), (1e5, true), (0.2, false)] {
        let curves = wave(amplitude);
        let attributes: Vec<Curve> = curves.iter().map(attribute_of).collect();
        move_knots(&batch, &curves, &attributes);
        match small.run(device, queue, &mut batch) {
            Ok(total) => {
                assert!(!fails, "amplitude {amplitude}: {total} vertices");
                compare(&batch, total, &curves, &attributes, &[tolerance]);
            }
            Err(e) => {
                assert!(fails, "amplitude {amplitude}: {e}");
                assert_eq!(batch.vertex_count(), 0);
                assert!(matches!(
                    batch.read_curve_vertex_counts(device, queue),
                    Err(matspline::GpuError::NotRun)
                ));
            }
        }
    }
}

/// Sums past `u32::MAX` saturate there, in a block and across blocks, instead of wrapping to a
/// small total that would look valid.
#[test]
fn prefix_sums_saturate_instead_of_wrapping() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let short_run = matspline::Tessellator::new(device)
        .unwrap()
        .with_scan_run(1);
    for values in [
        vec![3_000_000_000u32, 3_000_000_000, 1, 2],
        (0..100_000u32).map(|i| 60_000 + i % 7).collect(),
    ] {
        for tessellator in [&gpu.tessellator, &short_run] {
            let got = tessellator.prefix_sum(device, queue, &values).unwrap();
            let mut exact = 0u64;
            for (i, (&g, &v)) in got.iter().zip(&values).enumerate() {
                assert_eq!(g as u64, exact.min(u32::MAX as u64), "index {i}");
                exact += v as u64;
            }
            assert!(exact > u32::MAX as u64);
        }
    }
}

/// An adaptive batch of more than `u32::MAX` vertices is an error, not a wrapped total: 4.2 M
/// zig-zag segments at a tolerance that gives each the most samples, 1 024.
#[test]
fn an_adaptive_total_past_u32_is_an_error() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let segments = 4_200_000;
    let knots = (0..segments + 3)
        .map(|k| DVec4::new(k as f64 * 1e-3, (k % 2) as f64, 0.0, 1.0))
        .collect();
    let curve = Curve::new(knots, Basis::bspline(), Ends::Open);
    let tolerance = Tolerance::World(1e-8);
    assert_eq!(
        flatten::counts(&curve, tolerance).unwrap()[..3],
        [flatten::MAX_SAMPLES; 3]
    );
    let mut batch = gpu
        .tessellator
        .upload(
            device,
            &Batch::uniform(&[curve], 1).unwrap(),
            &UploadOptions::adaptive(tolerance),
        )
        .unwrap();
    match gpu.tessellator.run(device, queue, &mut batch) {
        Err(matspline::GpuError::TooLarge { .. }) => {}
        other => panic!("expected TooLarge, got {other:?}"),
    }
}

/// An attribute must have the curves' shape: the first curve that differs is named. (And a
/// tolerance must be one, also in `f32`.)
#[test]
fn attributes_of_another_shape_are_refused() {
    let Some(gpu) = common::gpu() else { return };
    let device = &gpu.headless.device;
    let xs: Vec<f64> = (0..60).map(|k| (k as f64 * 0.7).sin()).collect();
    let curves: Vec<Curve> = (0..4).map(|n| curve(5, &[0.5; 5], 1, 6 + n, &xs)).collect();
    let tolerance = Tolerance::World(1e-3);
    let mut fewer: Vec<Curve> = curves.iter().map(attribute_of).collect();
    fewer[2].knots.pop();
    let mut other_basis: Vec<Curve> = curves.iter().map(attribute_of).collect();
    other_basis[1].basis = Basis::bspline();
    let mut other_ends: Vec<Curve> = curves.iter().map(attribute_of).collect();
    other_ends[3].ends = Ends::Open;
    let missing: Vec<Curve> = curves[..3].iter().map(attribute_of).collect();
    let same: Vec<Curve> = curves.iter().map(attribute_of).collect();
    for bad in [
        0.0,
        -1e-3,
        f64::NAN,
        f64::INFINITY,
        1e-50,
        1e-21,
        1e20,
        1e39,
    ] {
        assert!(
            matches!(
                gpu.tessellator.upload(
                    device,
                    &Batch::uniform(&curves, 1).unwrap(),
                    &UploadOptions::adaptive(Tolerance::World(bad))
                ),
                Err(matspline::GpuError::Batch(
                    matspline::BatchError::Tolerance(_)
                ))
            ),
            "{bad}"
        );
    }
    for (attributes, attribute, curve) in [
        (vec![&fewer[..]], 0, 2),
        (vec![&same[..], &other_basis[..]], 1, 1),
        (vec![&other_ends[..]], 0, 3),
        (vec![&missing[..]], 0, 3),
    ] {
        match gpu.tessellator.upload(
            device,
            &Batch::uniform(&curves, 1).unwrap(),
            &UploadOptions::adaptive(tolerance).with_attributes(&attributes),
        ) {
            Err(matspline::GpuError::AttributeShape {
                attribute: a,
                curve: c,
            }) => assert_eq!((a, c), (attribute, curve)),
            other => panic!("expected AttributeShape, got {other:?}"),
        }
    }
}

/// Records one adaptive run of `batch` into an encoder of its own, submits it and waits: the
/// recorded path, as an app's frame runs it (the wait is the test's, to read what it wrote).
fn record(batch: &matspline::GpuCurves) {
    let gpu = common::gpu().unwrap();
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let mut encoder = device.create_command_encoder(&Default::default());
    gpu.tessellator.encode(&mut encoder, batch);
    queue.submit([encoder.finish()]);
    device
        .poll(matspline::wgpu::PollType::wait_indefinitely())
        .unwrap();
}

/// The draws a recorded run writes for `batch`: per curve, for the whole batch, for its strips.
fn draws(
    batch: &matspline::GpuCurves,
) -> (
    Vec<matspline::wgpu::util::DrawIndirectArgs>,
    matspline::wgpu::util::DrawIndirectArgs,
    matspline::wgpu::util::DrawIndexedIndirectArgs,
) {
    let gpu = common::gpu().unwrap();
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let d = batch.draws();
    let curves = bytemuck::pod_collect_to_vec(&common::read_buffer(
        device,
        queue,
        d.curves,
        16 * batch.curve_count() as u64,
    ));
    let all = bytemuck::pod_read_unaligned(&common::read_buffer(device, queue, d.all, 16));
    let strips = bytemuck::pod_read_unaligned(&common::read_buffer(device, queue, d.strips, 20));
    (curves, all, strips)
}

/// Curves of every family and end mode, and their CPU counts at `tolerance`.
fn mixed(tolerance: Tolerance) -> (Vec<Curve>, Vec<u32>) {
    let xs: Vec<f64> = (0..300)
        .map(|k| ((k * 29 % 83) as f64 - 40.0) * 0.1)
        .collect();
    let curves: Vec<Curve> = (0..24)
        .map(|n| curve(n, &[0.3, 0.7, 0.4, 0.6, 0.2], n, 5 + n % 9, &xs[n..]))
        .collect();
    let counts = curves
        .iter()
        .map(|c| flatten::counts(c, tolerance).unwrap().iter().sum::<u32>() + 1)
        .collect();
    (curves, counts)
}

/// A run recorded into the caller's encoder, with buffers of exactly the CPU's count: the
/// reference's vertices, one indirect draw per curve over its vertices, the batch's draws, strip
/// indices ending every curve with a restart, and a status that says everything fitted.
#[test]
fn a_recorded_run_writes_its_draws_indices_and_status() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let tolerance = Tolerance::World(2e-3);
    let (curves, counts) = mixed(tolerance);
    let tolerances = vec![tolerance; curves.len()];
    let total = matspline::gpu::adaptive_vertex_count(&curves, &tolerances).unwrap();
    assert_eq!(total, counts.iter().map(|&c| c as u64).sum::<u64>());
    let attributes: Vec<Curve> = curves.iter().map(attribute_of).collect();
    let batch = gpu
        .tessellator
        .upload(
            device,
            &Batch::uniform(&curves, 1).unwrap(),
            &UploadOptions::adaptive_per_curve(&tolerances)
                .with_attributes(&[&attributes])
                .with_capacity(total)
                .with_strip_indices(),
        )
        .unwrap();
    assert!(!batch.has_run());
    record(&batch);
    let status = batch.read_status(device, queue).unwrap();
    assert!(!status.overflowed(), "{status:?}");
    assert_eq!(
        (status.needed, status.capacity, status.drawn_vertices),
        (total, total, total)
    );
    assert_eq!(status.drawn_curves as usize, curves.len());
    assert_eq!(status.curves as usize, curves.len());
    assert_eq!(status.generation, 1);
    assert_eq!(batch.vertex_count(), total);
    compare(&batch, total, &curves, &attributes, &tolerances);
    let (per_curve, all, strips) = draws(&batch);
    let mut first = 0;
    for (c, d) in per_curve.iter().enumerate() {
        assert_eq!(
            (d.first_vertex, d.vertex_count, d.instance_count),
            (first, counts[c], 1),
            "curve {c}"
        );
        first += counts[c];
    }
    assert_eq!((all.vertex_count, all.instance_count), (total as u32, 1));
    assert_eq!(
        (strips.index_count, strips.first_index),
        (total as u32 + curves.len() as u32, 0)
    );
    let indices: Vec<u32> = bytemuck::pod_collect_to_vec(&common::read_buffer(
        device,
        queue,
        batch.draws().strip_indices.unwrap(),
        strips.index_count as u64 * 4,
    ));
    let want: Vec<u32> = per_curve
        .iter()
        .flat_map(|d| (d.first_vertex..d.first_vertex + d.vertex_count).chain([u32::MAX]))
        .collect();
    assert_eq!(indices, want);
    // A second recording is the second run.
    record(&batch);
    assert_eq!(batch.read_status(device, queue).unwrap().generation, 2);
}

/// Buffers too small for the batch: a recorded run writes and draws only the curves that fit
/// (a prefix), leaves the rest of the buffer untouched, and reports the overflow with the size
/// it needed, never silently; grown to that size, the next run is whole.
#[test]
fn an_overflowing_recorded_run_is_reported_and_grows() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let tolerance = Tolerance::World(2e-3);
    let (curves, counts) = mixed(tolerance);
    let tolerances = vec![tolerance; curves.len()];
    let total: u64 = counts.iter().map(|&c| c as u64).sum();
    // Room for a little more than half of the curves.
    let fitting = curves.len() / 2;
    let prefix: u64 = counts[..fitting].iter().map(|&c| c as u64).sum();
    let capacity = prefix + counts[fitting] as u64 / 2;
    let mut batch = gpu
        .tessellator
        .upload(
            device,
            &Batch::uniform(&curves, 1).unwrap(),
            &UploadOptions::adaptive_per_curve(&tolerances)
                .with_capacity(capacity)
                .with_strip_indices(),
        )
        .unwrap();
    let poison = vec![0xFFu8; (capacity * 32) as usize];
    queue.write_buffer(batch.vertices(), 0, &poison);
    record(&batch);
    let status = batch.read_status(device, queue).unwrap();
    assert!(status.overflowed());
    assert_eq!((status.needed, status.capacity), (total, capacity));
    assert_eq!(
        (status.drawn_curves as usize, status.drawn_vertices),
        (fitting, prefix)
    );
    let (per_curve, all, strips) = draws(&batch);
    assert_eq!(all.vertex_count as u64, prefix);
    assert_eq!(strips.index_count as u64, prefix + fitting as u64);
    assert!(per_curve[fitting..].iter().all(|d| d.vertex_count == 0));
    // The curves that fit are the reference's; the rest of the buffer was not written.
    let written = common::read_buffer(device, queue, batch.vertices(), capacity * 32);
    let got: Vec<matspline::Vertex> = bytemuck::pod_collect_to_vec(&written);
    let mut first = 0;
    for (n, c) in curves[..fitting].iter().enumerate() {
        let range = first..first + counts[n] as usize;
        first = range.end;
        assert_matches(
            &format!("curve {n}"),
            c,
            &got[range],
            reference::adaptive(c, tolerance).unwrap(),
        );
    }
    assert!(written[(prefix * 32) as usize..].iter().all(|&b| b == 0xFF));
    // The app acts on the status: buffers of the size needed, and the next run is whole.
    gpu.tessellator
        .grow(device, &mut batch, status.needed)
        .unwrap();
    assert_eq!(batch.capacity(), total);
    record(&batch);
    let status = batch.read_status(device, queue).unwrap();
    assert!(!status.overflowed() && status.drawn_curves == curves.len() as u64);
    let got = batch.read_vertices(device, queue).unwrap();
    assert_eq!(got.len() as u64, total);
    // Growing past the device is refused and leaves the batch as it was.
    assert!(matches!(
        gpu.tessellator.grow(device, &mut batch, u64::MAX / 64),
        Err(matspline::GpuError::TooLarge { .. })
    ));
    assert_eq!(batch.capacity(), total);
}

/// Statuses copied each frame and read without waiting arrive in order, newest last, never an
/// older one after a newer.
#[test]
fn statuses_arrive_without_waiting_and_in_order() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let tolerance = Tolerance::World(2e-3);
    let (curves, _) = mixed(tolerance);
    let batch = gpu
        .tessellator
        .upload(
            device,
            &Batch::uniform(&curves, 1).unwrap(),
            &UploadOptions::adaptive_per_curve(&vec![tolerance; curves.len()])
                .with_capacity(1 << 16),
        )
        .unwrap();
    let mut readback = matspline::gpu::StatusReadback::new(device).unwrap();
    let mut seen = Vec::new();
    for _ in 0..20 {
        let mut encoder = device.create_command_encoder(&Default::default());
        gpu.tessellator.encode(&mut encoder, &batch);
        readback.encode(&mut encoder, &batch);
        queue.submit([encoder.finish()]);
        readback.map();
        device.poll(matspline::wgpu::PollType::Poll).unwrap();
        seen.extend(readback.latest());
    }
    // Once everything in flight has arrived, every slot is free again: one more copy reads the
    // last run's status.
    let wait = || {
        device
            .poll(matspline::wgpu::PollType::wait_indefinitely())
            .unwrap()
    };
    wait();
    seen.extend(readback.latest());
    let mut encoder = device.create_command_encoder(&Default::default());
    assert!(readback.encode(&mut encoder, &batch));
    queue.submit([encoder.finish()]);
    readback.map();
    wait();
    // `latest` gives nothing where the newest is one it gave before.
    seen.extend(readback.latest());
    assert!(seen.windows(2).all(|w| w[1].generation > w[0].generation));
    assert_eq!(seen.last().expect("a status arrived").generation, 20);
}

/// Runs recorded into the app's frames report their counts through the status: the curves' vertex
/// count is 0 until a status read-back of them arrives, then the GPU's (the CPU's exact count),
/// and a ring of the app's depth serves as many frames in flight.
#[test]
fn recorded_runs_report_their_counts_through_the_status() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let tolerance = Tolerance::World(2e-3);
    let (curves, _) = mixed(tolerance);
    let tolerances = vec![tolerance; curves.len()];
    let total = matspline::gpu::adaptive_vertex_count(&curves, &tolerances).unwrap();
    let batch = gpu
        .tessellator
        .upload(
            device,
            &Batch::uniform(&curves, 1).unwrap(),
            &UploadOptions::adaptive_per_curve(&tolerances).with_capacity(total),
        )
        .unwrap();
    let mut readback = matspline::gpu::StatusReadback::with_depth(device, 5).unwrap();
    assert_eq!(readback.depth(), 5);
    // Five frames in flight, none waited for: each finds a slot.
    for _ in 0..5 {
        let mut encoder = device.create_command_encoder(&Default::default());
        gpu.tessellator.encode(&mut encoder, &batch);
        assert!(readback.encode(&mut encoder, &batch));
        queue.submit([encoder.finish()]);
        readback.map();
    }
    assert_eq!(batch.vertex_count(), 0, "no status has arrived yet");
    device
        .poll(matspline::wgpu::PollType::wait_indefinitely())
        .unwrap();
    let status = readback.latest().expect("arrived");
    assert_eq!(
        (status.drawn_vertices, status.needed, status.generation),
        (total, total, 5)
    );
    assert_eq!(batch.vertex_count(), total);
    assert_eq!(batch.tessellated().vertex_count, total);
    assert_eq!(
        batch.read_vertices(device, queue).unwrap().len() as u64,
        total
    );
    // The per-curve draws, typed, lie curve after curve and hold every vertex.
    let draws = batch.read_curve_draws(device, queue).unwrap();
    assert_eq!(draws.len(), curves.len());
    let mut next = 0;
    for (d, want) in draws
        .iter()
        .zip(batch.read_curve_vertex_counts(device, queue).unwrap())
    {
        assert_eq!((d.first_vertex, d.vertex_count), (next, want));
        next += want;
    }
    assert_eq!(next, total);
}
