//! The GPU tessellator against the f64 CPU reference, on lavapipe in CI.
//!
//! Every vertex must match the reference within `1e-5 · (1 + max |K|)` in position and tangent, and
//! every vertex must be written: the output is filled with NaN before each dispatch.

mod common;

use glam::{DVec4, Vec4};
use matspline::spline::reference;
use matspline::{Basis, Batch, Curve, Ends, UploadOptions, Vertex};
use proptest::prelude::*;

/// Tessellates on the GPU after poisoning the output with NaN.
fn gpu_vertices(gpu: &common::Gpu, tess: &matspline::Tessellator, batch: &Batch) -> Vec<Vertex> {
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let mut up = tess
        .upload(device, batch, &UploadOptions::uniform())
        .expect("upload");
    let poison = vec![0xFFu8; batch.output_bytes() as usize]; // all-ones f32 is a NaN
    queue.write_buffer(up.vertices(), 0, &poison);
    tess.run(device, queue, &mut up).expect("dispatch");
    up.read_vertices(device, queue).expect("read back")
}

/// Checks the GPU output of `curves` against the reference, vertex by vertex.
fn check(curves: &[Curve], samples: u32, tess: Option<&matspline::Tessellator>) {
    let Some(gpu) = common::gpu() else { return };
    let tess = tess.unwrap_or(&gpu.tessellator);
    let batch = Batch::uniform(curves, samples).expect("valid batch");
    let got = gpu_vertices(gpu, tess, &batch);
    assert_eq!(got.len() as u64, batch.vertex_count());
    for (n, c) in curves.iter().enumerate() {
        let tol = common::gpu_tolerance(c);
        let range = common::range(batch.curve_vertices(n));
        let want: Vec<_> = reference::uniform(c, samples).unwrap().collect();
        assert_eq!(want.len(), range.len(), "curve {n}: vertex count");
        for (k, (w, g)) in want.iter().zip(&got[range]).enumerate() {
            let p = Vec4::from(g.position).as_dvec4();
            let d = Vec4::from(g.tangent).as_dvec4();
            let ep = (p - w.position).abs().max_element();
            let ed = (d.truncate() - w.tangent).abs().max_element();
            let eu = (d.w - w.u).abs();
            assert!(
                ep <= tol && ed <= 3.0 * tol && eu <= 1e-6,
                "curve {n} ({:?}, {}), vertex {k} (segment {}, t = {}): position error {ep:e}, tangent error {ed:e}, u error {eu:e}, tolerance {tol:e}\n  gpu {g:?}\n  cpu {w:?}",
                c.ends,
                c.basis,
                w.segment,
                w.t
            );
        }
    }
}

fn curve_strategy() -> impl Strategy<Value = Curve> {
    (
        0usize..16,
        prop::collection::vec(0.0f64..1.0, 8),
        0usize..3,
        4usize..200,
        any::<bool>(),
        prop::collection::vec(-10.0f64..10.0, 4 * 200),
        0usize..4,
        (0usize..3, prop::collection::vec(0.0f64..1.0, 5 * 32)),
    )
        .prop_map(
            |(which, p, ends, m, three_d, xs, repeat, (how, per_knot))| {
                let basis = common::family(which, &p);
                let ends = [Ends::Open, Ends::Pinned, Ends::Closed][ends];
                let m = common::valid_count(m, &basis, ends);
                let mut knots: Vec<DVec4> = (0..m)
                    .map(|k| {
                        let z = if three_d { xs[4 * k + 2] } else { 0.0 };
                        DVec4::new(xs[4 * k], xs[4 * k + 1], z, 1.0 + 0.1 * xs[4 * k + 3])
                    })
                    .collect();
                // Repeated knots: the degenerate case where a segment's window has coincident knots.
                for k in 0..repeat.min(m - 1) {
                    knots[k + 1] = knots[k];
                }
                // A third of the curves vary their family's parameters per knot, a third are
                // Kochanek–Bartels keys.
                common::vary(Curve::new(knots, basis, ends), which, how, &per_knot)
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Random families, parameters (uniform and per knot), 2D and 3D knots, end modes and
    /// lengths, a batch at a time.
    #[test]
    fn random_batches_match_the_reference(
        curves in prop::collection::vec(curve_strategy(), 1..12),
        samples in 1u32..24,
    ) {
        check(&curves, samples, None);
    }
}

#[test]
fn long_curves_of_every_family() {
    let p = [0.3, 0.6, 0.2, 0.8, 0.4, 0.5, 0.5, 0.5];
    let curves: Vec<Curve> = (0..16)
        .flat_map(|f| {
            let basis = common::family(f, &p);
            [Ends::Open, Ends::Pinned, Ends::Closed].map(|ends| {
                let m = common::valid_count(1000, &basis, ends);
                let knots = (0..m)
                    .map(|k| {
                        let a = k as f64 * 0.37;
                        DVec4::new(a.cos() * (1.0 + a), a.sin() * 3.0, (a * 0.5).sin(), 1.0)
                    })
                    .collect();
                Curve::new(knots, basis, ends)
            })
        })
        .collect();
    check(&curves, 16, None);
}

#[test]
fn ten_thousand_mixed_curves_in_one_batch() {
    let p = [0.7, 0.2, 0.5, 0.5, 0.9, 0.1, 0.5, 0.5];
    let curves: Vec<Curve> = (0..10_000)
        .map(|n| {
            let basis = common::family(n, &p);
            let ends = [Ends::Open, Ends::Pinned, Ends::Closed][n % 3];
            let m = common::valid_count(4 + n % 29, &basis, ends);
            let knots = (0..m)
                .map(|k| {
                    let a = (n * 7 + k * 13) as f64;
                    DVec4::new(a.sin() * 5.0, (a * 0.7).cos() * 5.0, (a * 0.3).sin(), 0.5)
                })
                .collect();
            Curve::new(knots, basis, ends)
        })
        .collect();
    check(&curves, 8, None);
}

#[test]
fn all_knots_equal_and_minimal_curves() {
    let k = DVec4::new(1.5, -2.0, 0.25, 3.0);
    let curves = vec![
        Curve::new(vec![k; 4], Basis::catmull_rom(), Ends::Open),
        Curve::new(vec![k; 2], Basis::bspline(), Ends::Pinned),
        Curve::new(vec![k; 3], Basis::tspline(0.2, 0.7).unwrap(), Ends::Closed),
        Curve::new(vec![k; 4], Basis::bezier(), Ends::Open),
        Curve::new(
            vec![k, k, k * 2.0],
            Basis::cardinal(0.3).unwrap(),
            Ends::Pinned,
        ),
    ];
    check(&curves, 1, None);
    check(&curves, 5, None);
}

/// The split across bindings, forced small so that it happens often: windows of 4 KiB (128
/// vertices) and of 256 bytes + 32 (the smallest a 8-sample segment fits).
#[test]
fn batches_split_across_many_small_windows_match() {
    let Some(gpu) = common::gpu() else { return };
    let p = [0.5; 8];
    let curves: Vec<Curve> = (0..300)
        .map(|n| {
            let basis = common::family(n, &p);
            let m = common::valid_count(4 + n % 40, &basis, Ends::Open);
            let knots = (0..m)
                .map(|k| DVec4::new(k as f64, ((n + k) % 5) as f64, 0.0, 1.0))
                .collect();
            Curve::new(knots, basis, Ends::Open)
        })
        .collect();
    for limit in [4096, 512, 320] {
        let small = matspline::Tessellator::new(&gpu.headless.device)
            .unwrap()
            .with_binding_limit(limit);
        check(&curves, 8, Some(&small));
    }
}

/// A batch larger than lavapipe's real 128 MiB binding (4.5 M vertices, 144 MB): split for real.
#[test]
fn batch_larger_than_one_binding_matches() {
    let knots: Vec<DVec4> = (0..280_003)
        .map(|k| {
            let a = k as f64 * 1e-3;
            DVec4::new(a, (a * 7.0).sin(), (a * 3.0).cos(), 1.0)
        })
        .collect();
    let curves = vec![
        Curve::new(knots.clone(), Basis::bspline(), Ends::Open),
        Curve::new(knots[..1000].to_vec(), Basis::catmull_rom(), Ends::Closed),
    ];
    check(&curves, 16, None);
}

#[test]
fn write_knots_retessellates_in_place() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let knots: Vec<DVec4> = (0..8)
        .map(|k| DVec4::new(k as f64, 0.0, 0.0, 1.0))
        .collect();
    let mut curve = Curve::new(knots, Basis::catmull_rom(), Ends::Pinned);
    let batch = Batch::uniform(std::slice::from_ref(&curve), 4).unwrap();
    let mut up = gpu
        .tessellator
        .upload(device, &batch, &UploadOptions::uniform())
        .unwrap();
    for frame in 0..3 {
        curve.knots.iter_mut().for_each(|k| k.y = frame as f64);
        let f32_knots: Vec<Vec4> = curve.knots.iter().map(|k| k.as_vec4()).collect();
        up.write_knots(queue, &f32_knots).unwrap();
        gpu.tessellator.run(device, queue, &mut up).unwrap();
        let v = up.read_vertices(device, queue).unwrap();
        assert!(
            v.iter()
                .all(|v| (v.position[1] - frame as f32).abs() < 1e-6)
        );
    }
    assert!(up.write_knots(queue, &[Vec4::ZERO]).is_err());
}

/// The scaling path, checked for correctness only (timings belong to the benchmark): a batch of
/// ten million vertices, 320 MB, written through three 128 MiB windows on lavapipe. Every vertex
/// must be written (the output is poisoned first) and every 1 009th is compared with the reference.
#[test]
fn ten_million_vertices_through_binding_windows() {
    let Some(gpu) = common::gpu() else { return };
    let segments = 625_000;
    let curve = common::workload(&Basis::catmull_rom(), segments);
    let batch = Batch::uniform(std::slice::from_ref(&curve), 16).unwrap();
    assert!(batch.vertex_count() >= 10_000_000);
    let got = gpu_vertices(gpu, &gpu.tessellator, &batch);
    assert_eq!(got.len() as u64, batch.vertex_count());
    assert!(
        got.iter()
            .all(|v| v.position.iter().chain(&v.tangent).all(|x| x.is_finite())),
        "a vertex was not written"
    );
    let tol = common::gpu_tolerance(&curve);
    let points = curve.control_points().unwrap();
    let n = curve.segment_count().unwrap();
    for k in (0..got.len()).step_by(1009).chain([got.len() - 1]) {
        let (i, t) = reference::uniform_site(k, n, 16);
        let want = reference::eval(&curve.basis, common::win(&points[i..i + 4]), t);
        let p = Vec4::from(got[k].position).as_dvec4();
        assert!(
            (p - want).abs().max_element() <= tol,
            "vertex {k}: {p} vs {want}"
        );
    }
}

/// The device contract: a device below `Tessellator::required_limits` is refused with the limit's
/// name, what is needed and what it has; one with exactly those limits works.
#[test]
fn device_limits_are_checked_by_name() {
    let Some(_) = common::gpu() else { return };
    use matspline::wgpu;
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::PRIMARY,
        ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
    });
    let adapter = pollster::block_on(instance.request_adapter(&Default::default()))
        .expect("the adapter the shared device came from");
    let device = |limits: wgpu::Limits| {
        pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            required_limits: limits,
            ..Default::default()
        }))
        .expect("a device")
        .0
    };
    let low = device(wgpu::Limits::downlevel_defaults());
    match matspline::Tessellator::new(&low) {
        Err(matspline::GpuError::Limit {
            limit,
            needed,
            have,
        }) => {
            assert_eq!(limit, "max_storage_buffers_per_shader_stage");
            assert_eq!((needed, have), (8, 4));
        }
        other => panic!("{other:?}"),
    }
    // A device with exactly the required limits runs the whole path: a pinned curve tessellated
    // as the reference says.
    let (enough, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        required_limits: matspline::Tessellator::required_limits(),
        ..Default::default()
    }))
    .expect("a device");
    let t = matspline::Tessellator::new(&enough).expect("the required limits suffice");
    let curve = Curve::new(
        (0..7)
            .map(|k| DVec4::new(k as f64, (k % 3) as f64, 0.0, 1.0))
            .collect(),
        Basis::catmull_rom(),
        Ends::Pinned,
    );
    let batch = Batch::uniform(std::slice::from_ref(&curve), 5).unwrap();
    let got = t.tessellate(&enough, &queue, &batch).unwrap();
    let want: Vec<_> = reference::uniform(&curve, 5).unwrap().collect();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        let p = Vec4::from(g.position).as_dvec4();
        assert!((p - w.position).abs().max_element() <= common::gpu_tolerance(&curve));
    }
}

/// Knots written per curve and per range (`Vec4`, `[f32; 4]` or `DVec4`, and recorded through a
/// staging belt) tessellate like a batch made from the new knots; knots the GPU's `f32` cannot
/// carry, ranges outside the batch and curves that are not in it are errors, not panics.
#[test]
fn knots_are_written_per_curve_and_per_range() {
    let Some(gpu) = common::gpu() else { return };
    use matspline::wgpu;
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let line = |n: usize, y: f64| -> Vec<DVec4> {
        (0..n)
            .map(|k| DVec4::new(k as f64, y + (k % 2) as f64, 0.0, 1.0))
            .collect()
    };
    let curves = vec![
        Curve::new(line(6, 0.0), Basis::bspline(), Ends::Open),
        Curve::new(line(5, 3.0), Basis::catmull_rom(), Ends::Pinned),
        Curve::new(line(7, 6.0), Basis::bspline(), Ends::Closed),
    ];
    let batch = Batch::uniform(&curves, 6).unwrap();
    let up = gpu
        .tessellator
        .upload(device, &batch, &UploadOptions::uniform())
        .unwrap();
    // Curve 1 moved up (DVec4, per curve); curve 2's first three knots moved right (Vec4, per
    // range); curve 0's last two knots moved down, recorded through a staging belt.
    let mut moved = curves.clone();
    for k in &mut moved[1].knots {
        k.y += 0.5;
    }
    up.write_curve_knots(queue, 1, &moved[1].knots).unwrap();
    let r2 = batch.curve_knots(2).unwrap();
    let shifted: Vec<Vec4> = moved[2].knots[..3]
        .iter()
        .map(|k| (*k + DVec4::new(0.25, 0.0, 0.0, 0.0)).as_vec4())
        .collect();
    for (k, s) in moved[2].knots.iter_mut().zip(&shifted) {
        *k = s.as_dvec4();
    }
    up.write_knot_range(queue, r2.start as usize, &shifted)
        .unwrap();
    let tail: Vec<[f32; 4]> = moved[0].knots[4..]
        .iter()
        .map(|k| (*k - DVec4::new(0.0, 1.0, 0.0, 0.0)).as_vec4().to_array())
        .collect();
    for (k, t) in moved[0].knots[4..].iter_mut().zip(&tail) {
        *k = Vec4::from(*t).as_dvec4();
    }
    let mut belt = wgpu::util::StagingBelt::new(device.clone(), 1024);
    let mut encoder = device.create_command_encoder(&Default::default());
    up.encode_knot_range(&mut encoder, &mut belt, 4, &tail)
        .unwrap();
    belt.finish();
    gpu.tessellator.encode(&mut encoder, &up);
    queue.submit([encoder.finish()]);
    let got = up.read_vertices(device, queue).unwrap();
    let fresh = Batch::uniform(&moved, 6).unwrap();
    let want = gpu.tessellator.tessellate(device, queue, &fresh).unwrap();
    assert_eq!(got, want);
    // Refusals.
    let far = vec![DVec4::new(1e39, 0.0, 0.0, 1.0); 5];
    assert!(matches!(
        up.write_curve_knots(queue, 1, &far),
        Err(matspline::GpuError::KnotNotFinite { knot: 6, .. })
    ));
    assert!(matches!(
        up.write_curve_knots(queue, 1, &far[..4]),
        Err(matspline::GpuError::KnotCount {
            expected: 5,
            found: 4
        })
    ));
    assert!(matches!(
        up.write_curve_knots(queue, 3, &far),
        Err(matspline::GpuError::NoCurve {
            curve: 3,
            curves: 3
        })
    ));
    assert!(matches!(
        up.write_knot_range(queue, 16, &[Vec4::ZERO; 3]),
        Err(matspline::GpuError::KnotRange {
            first: 16,
            end: 19,
            knots: 18
        })
    ));
    assert!(matches!(
        up.write_knots(queue, &[Vec4::NAN; 18]),
        Err(matspline::GpuError::KnotNotFinite { knot: 0, .. })
    ));
}

/// The draw glue: per-curve ranges, an index buffer of line strips ended by restarts, and one
/// indirect draw per curve, all describing the curves' vertices exactly.
#[test]
fn strip_indices_and_draw_args_describe_the_curves() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let curves: Vec<Curve> = (4..9)
        .map(|m| {
            Curve::new(
                (0..m)
                    .map(|k| DVec4::new(k as f64, 0.0, 0.0, 1.0))
                    .collect(),
                Basis::bspline(),
                [Ends::Open, Ends::Pinned, Ends::Closed][m % 3],
            )
        })
        .collect();
    let batch = Batch::uniform(&curves, 3).unwrap();
    let mut up = gpu
        .tessellator
        .upload(
            device,
            &batch,
            &UploadOptions::uniform().with_strip_indices(),
        )
        .unwrap();
    assert_eq!(up.curve_ranges(), Some(batch.curve_ranges().as_slice()));
    let ranges = up.curve_ranges().unwrap().to_vec();
    let mut first = 0;
    for (c, r) in ranges.iter().enumerate() {
        let n = curves[c].segment_count().unwrap() as u32;
        assert_eq!(r.clone(), first..first + 3 * n + 1);
        first = r.end;
    }
    // The draws a uniform batch has from its upload on, as an adaptive one after its run.
    let draws = up.draws();
    let want: Vec<u32> = ranges
        .iter()
        .flat_map(|r| r.clone().chain([matspline::gpu::RESTART]))
        .collect();
    let strips: Vec<matspline::wgpu::util::DrawIndexedIndirectArgs> =
        bytemuck::pod_collect_to_vec(&common::read_buffer(device, queue, draws.strips, 20));
    assert_eq!(strips[0].index_count as usize, want.len());
    let got: Vec<u32> = bytemuck::pod_collect_to_vec(&common::read_buffer(
        device,
        queue,
        draws.strip_indices.expect("asked for"),
        want.len() as u64 * 4,
    ));
    assert_eq!(got, want);
    let got: Vec<matspline::wgpu::util::DrawIndirectArgs> = bytemuck::pod_collect_to_vec(
        &common::read_buffer(device, queue, draws.curves, 16 * curves.len() as u64),
    );
    for (a, r) in got.iter().zip(&ranges) {
        assert_eq!(
            (a.first_vertex, a.vertex_count, a.instance_count),
            (r.start, r.len() as u32, 1)
        );
    }
    // The typed reader says the same, and the status that every run would write.
    let typed = up.read_curve_draws(device, queue).unwrap();
    assert!(
        typed
            .iter()
            .zip(&ranges)
            .all(|(d, r)| d.range() == (r.start as u64..r.end as u64))
    );
    let status = up.read_status(device, queue).unwrap();
    assert_eq!(
        (
            status.drawn_vertices,
            status.drawn_curves,
            status.overflowed()
        ),
        (batch.vertex_count(), curves.len() as u64, false)
    );
    assert_eq!(
        gpu.tessellator.run(device, queue, &mut up).unwrap(),
        batch.vertex_count()
    );
}

/// Curves a device could not take in one batch, split for its limits: every part is a batch the
/// device takes, and together they tessellate exactly as one batch does.
#[test]
fn split_batches_tessellate_like_one() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let curves: Vec<Curve> = (0..60)
        .map(|n| {
            Curve::new(
                (0..4 + n % 11)
                    .map(|k| DVec4::new(k as f64, ((k * n) % 5) as f64, n as f64, 1.0))
                    .collect(),
                common::family(n, &[0.3, 0.6, 0.2, 0.5, 0.4]),
                [Ends::Open, Ends::Pinned, Ends::Closed][n % 3],
            )
        })
        .map(|c| {
            let m = common::valid_count(c.knots.len(), &c.basis, c.ends);
            Curve::new(c.knots[..m.min(c.knots.len())].to_vec(), c.basis, c.ends)
        })
        .filter(|c| c.segment_count().is_ok())
        .collect();
    let whole = Batch::uniform(&curves, 4).unwrap();
    let want = gpu.tessellator.tessellate(device, queue, &whole).unwrap();
    let limits = matspline::gpu::BatchLimits {
        binding: 1024,
        buffer: 8192,
    };
    let parts = Batch::split(&curves, 4, limits).unwrap();
    assert!(parts.len() > 3, "{} parts", parts.len());
    let mut got = Vec::new();
    for p in &parts {
        assert!(p.output_bytes() <= limits.buffer);
        got.extend(gpu.tessellator.tessellate(device, queue, p).unwrap());
    }
    assert_eq!(got, want);
}

/// What an app shares between threads: the tessellator, batches, ribbons and renderers are
/// `Send + Sync` (checked at compile time).
#[test]
fn the_gpu_types_are_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<matspline::Tessellator>();
    check::<matspline::GpuCurves>();
    check::<matspline::GpuCurves>();
    check::<matspline::gpu::StatusReadback>();
    check::<matspline::gpu::ribbons::Ribbons>();
    check::<matspline::gpu::ribbons::GpuRibbons>();
}

/// Outputs read back in place (`mapped_output`, on a device with mappable buffers, as the
/// headless device of a CPU adapter has) and through a staging copy are the same vertices, for a
/// batch split across many windows and read in several pieces, into a new `Vec`, a caller's
/// slice and a stream; adaptive outputs too.
#[test]
fn mapped_and_copied_read_backs_agree() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let options = gpu.headless.tessellator_options();
    assert_eq!(
        options.mapped_output,
        gpu.headless.info.device_type == matspline::wgpu::DeviceType::Cpu,
        "lavapipe's device has mappable buffers; a discrete GPU's does not"
    );
    if !options.mapped_output {
        return;
    }
    let mapped = gpu.headless.tessellator().unwrap();
    assert!(mapped.options().mapped_output);
    let copied = &gpu.tessellator;
    let knots: Vec<DVec4> = (0..300_003)
        .map(|k| {
            let a = k as f64 * 1e-3;
            DVec4::new(a, (a * 7.0).sin(), (a * 3.0).cos(), 1.0)
        })
        .collect();
    let curves = vec![
        Curve::new(knots, Basis::bspline(), Ends::Open),
        Curve::new(
            (0..9).map(|k| DVec4::splat(k as f64)).collect(),
            Basis::catmull_rom(),
            Ends::Closed,
        ),
    ];
    // 4.8 M vertices, 154 MB: several 128 MiB windows, three 64 MiB read-back pieces.
    let batch = Batch::uniform(&curves, 16).unwrap();
    let want = gpu_vertices(gpu, copied, &batch);
    let mut up = mapped
        .upload(device, &batch, &UploadOptions::uniform())
        .unwrap();
    assert!(
        up.vertices()
            .usage()
            .contains(matspline::wgpu::BufferUsages::MAP_READ)
    );
    mapped.run(device, queue, &mut up).unwrap();
    let got = up.read_vertices(device, queue).unwrap();
    assert!(got == want, "mapped read-back differs");
    let mut into = vec![Vertex::default(); want.len()];
    up.read_vertices_into(device, queue, &mut into).unwrap();
    assert!(into == want);
    let mut streamed = Vec::new();
    let mut pieces = 0;
    up.read_vertices_with(device, queue, |v| {
        pieces += 1;
        streamed.extend_from_slice(v);
    })
    .unwrap();
    assert!(streamed == want && pieces >= 3, "{pieces} pieces");
    // The batch can run again after being mapped (a mapped buffer is unmapped after each read).
    mapped.run(device, queue, &mut up).unwrap();
    assert!(up.read_vertices(device, queue).unwrap() == want);
    // Adaptive outputs.
    let tolerance = matspline::Tolerance::World(1e-4);
    let mut a = mapped
        .upload(
            device,
            &Batch::uniform(&curves, 1).unwrap(),
            &UploadOptions::adaptive(tolerance),
        )
        .unwrap();
    let mut b = copied
        .upload(
            device,
            &Batch::uniform(&curves, 1).unwrap(),
            &UploadOptions::adaptive(tolerance),
        )
        .unwrap();
    mapped.run(device, queue, &mut a).unwrap();
    copied.run(device, queue, &mut b).unwrap();
    assert!(a.read_vertices(device, queue).unwrap() == b.read_vertices(device, queue).unwrap());
}

/// `mapped_output` on a device without mappable buffers is refused, not a validation error later.
#[test]
fn mapped_output_needs_mappable_buffers() {
    let Some(gpu) = common::gpu() else { return };
    let _ = gpu;
    let instance = matspline::wgpu::Instance::default();
    let adapter = pollster::block_on(instance.request_adapter(&Default::default()))
        .or_else(|_| {
            pollster::block_on(
                instance.request_adapter(&matspline::wgpu::RequestAdapterOptions {
                    force_fallback_adapter: true,
                    ..Default::default()
                }),
            )
        })
        .expect("an adapter");
    let (device, _queue) =
        pollster::block_on(adapter.request_device(&matspline::wgpu::DeviceDescriptor {
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .unwrap();
    let mut options = matspline::gpu::TessellatorOptions::default();
    options.mapped_output = true;
    assert!(matches!(
        matspline::Tessellator::with_options(&device, options),
        Err(matspline::GpuError::Capability(_))
    ));
}

/// Curves tessellated into a buffer of the app's, at an aligned offset, write there exactly what
/// they write into a buffer of their own, and nothing outside their vertices; their draws count
/// from the buffer's start; a buffer that cannot take them is refused before anything is made.
#[test]
fn curves_tessellate_into_a_buffer_of_the_apps() {
    use matspline::GpuError;
    use matspline::wgpu::BufferUsages;
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let knots = |n: usize, y: f64| -> Vec<DVec4> {
        (0..n)
            .map(|k| DVec4::new(k as f64, y + (k % 2) as f64, 0.0, 1.0))
            .collect()
    };
    let curves = vec![
        Curve::new(knots(6, 0.0), Basis::bspline(), Ends::Open),
        Curve::new(knots(5, 3.0), Basis::catmull_rom(), Ends::Pinned),
    ];
    let batch = Batch::uniform(&curves, 7).unwrap();
    let want = gpu.tessellator.tessellate(device, queue, &batch).unwrap();
    let align = u64::from(device.limits().min_storage_buffer_offset_alignment).max(32);
    let offset = 2 * align;
    let size = offset + batch.output_bytes() + 512;
    let buffer = |usage| {
        device.create_buffer(&matspline::wgpu::BufferDescriptor {
            label: Some("the app's vertices"),
            size,
            usage,
            mapped_at_creation: false,
        })
    };
    let app = buffer(
        BufferUsages::STORAGE
            | BufferUsages::VERTEX
            | BufferUsages::COPY_SRC
            | BufferUsages::COPY_DST,
    );
    queue.write_buffer(&app, 0, &vec![0xAB; size as usize]);
    let t = &gpu.tessellator;
    let mut up = t
        .upload(
            device,
            &batch,
            &UploadOptions::uniform().with_output(&app, offset),
        )
        .unwrap();
    assert_eq!(up.vertex_offset(), offset);
    assert_eq!(t.run(device, queue, &mut up).unwrap(), batch.vertex_count());
    assert!(up.read_vertices(device, queue).unwrap() == want);
    let bytes = common::read_buffer(device, queue, &app, size);
    let end = (offset + batch.output_bytes()) as usize;
    assert!(
        bytes[..offset as usize].iter().all(|&b| b == 0xAB),
        "written before"
    );
    assert!(bytes[end..].iter().all(|&b| b == 0xAB), "written after");
    assert_eq!(
        &bytes[offset as usize..end],
        bytemuck::cast_slice::<_, u8>(&want)
    );
    // The draws count from the buffer's start, the ranges from the offset.
    let base = offset / Vertex::SIZE as u64;
    let draws = up.read_curve_draws(device, queue).unwrap();
    for (d, r) in draws.iter().zip(up.curve_ranges().unwrap()) {
        assert_eq!(d.range(), base + r.start as u64..base + r.end as u64);
    }

    // Refused: an offset off the alignment, no room past it, no STORAGE, adaptive sampling.
    let into = |b, o| UploadOptions::uniform().with_output(b, o);
    assert!(matches!(
        t.upload(device, &batch, &into(&app, offset + 16)),
        Err(GpuError::Output(_))
    ));
    assert!(matches!(
        t.upload(device, &batch, &into(&app, size - align)),
        Err(GpuError::TooLarge { .. })
    ));
    let drawn_only = buffer(BufferUsages::VERTEX | BufferUsages::COPY_DST);
    assert!(matches!(
        t.upload(device, &batch, &into(&drawn_only, 0)),
        Err(GpuError::Output(_))
    ));
    let adaptive = UploadOptions::adaptive(matspline::Tolerance::World(1e-3)).with_output(&app, 0);
    assert!(matches!(
        t.upload(device, &batch, &adaptive),
        Err(GpuError::Output(_))
    ));
}
