//! Hair on lavapipe: ribbons read back and checked against their definition, widths of pinned
//! strands, a golden image of a small groom, and bad strand files refused with the documented exit
//! status.

mod common;

#[path = "../examples/compare_pictures.rs"]
#[allow(dead_code)]
mod compare_pictures;

use glam::{DVec3, DVec4, Vec3};
use matspline::gpu::ribbons::{
    Eye, Facing, GpuRibbons, RESTART, RibbonError, RibbonVertex, Ribbons,
};
use matspline::hair::{self, Groom, GroomOptions};
use matspline::hair::{HairRenderer, HairScene};
use matspline::spline::flatten::{self, Tolerance};
use matspline::spline::reference;
use matspline::{Basis, Batch, Curve, Ends, UploadOptions, Vertex};
use std::ops::Range;
use std::sync::OnceLock;

fn ribbons() -> Option<(&'static common::Gpu, &'static Ribbons)> {
    static RIBBONS: OnceLock<Ribbons> = OnceLock::new();
    let gpu = common::gpu()?;
    Some((
        gpu,
        RIBBONS.get_or_init(|| Ribbons::new(&gpu.headless.device).expect("the pipeline builds")),
    ))
}

/// What one expansion gave: the tessellated vertices, the normals' vertices (if any), the ribbon
/// vertices and the indices.
struct Expanded {
    /// Each strand's tessellated vertices.
    ranges: Vec<Range<usize>>,
    vertices: Vec<Vertex>,
    normals: Option<Vec<Vertex>>,
    ribbon: Vec<RibbonVertex>,
    indices: Vec<u32>,
}

/// Fills the ribbons' buffers with NaN and out-of-range indices, so that every record must be
/// written by the expansion.
fn poison(queue: &wgpu::Queue, ribbons: &GpuRibbons) {
    let vertex_bytes = ribbons.vertex_count() * RibbonVertex::SIZE as u64;
    queue.write_buffer(ribbons.vertices(), 0, &vec![0xFF; vertex_bytes as usize]);
    queue.write_buffer(
        ribbons.indices(),
        0,
        &vec![0x7F; (ribbons.index_count() * 4) as usize],
    );
}

/// Tessellates `strands` (and `normals`, if given) and builds their ribbons, facing `eye` or the
/// normals, after poisoning the outputs with NaN so that every record must be written.
fn expand(
    gpu: &common::Gpu,
    ribbons: &Ribbons,
    strands: &[Curve],
    normals: Option<&[Curve]>,
    eye: Eye,
    samples: u32,
) -> Expanded {
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let tess = &gpu.tessellator;
    let batch = Batch::uniform(strands, samples).expect("valid strands");
    let up = tess
        .upload(device, &batch, &UploadOptions::uniform())
        .expect("upload");
    let normal_batch = normals.map(|ns| {
        let b = Batch::uniform(ns, samples).expect("valid normals");
        tess.upload(device, &b, &UploadOptions::uniform())
            .expect("upload")
    });
    let facing = match &normal_batch {
        Some(n) => Facing::Normals(n.tessellated()),
        None => Facing::Camera(eye),
    };
    let gpu_ribbons = ribbons.upload(device, &up, facing).expect("ribbons upload");
    poison(queue, &gpu_ribbons);
    let mut encoder = device.create_command_encoder(&Default::default());
    tess.encode(&mut encoder, &up);
    if let Some(n) = &normal_batch {
        tess.encode(&mut encoder, n);
    }
    ribbons.encode(&mut encoder, &gpu_ribbons);
    queue.submit([encoder.finish()]);
    Expanded {
        vertices: up.read_vertices(device, queue).expect("read back"),
        normals: normal_batch.map(|n| n.read_vertices(device, queue).expect("read back")),
        ribbon: gpu_ribbons.read_vertices(device, queue).expect("read back"),
        indices: gpu_ribbons.read_indices(device, queue).expect("read back"),
        ranges: (0..strands.len())
            .map(|s| common::range(batch.curve_vertices(s)))
            .collect(),
    }
}

/// [`expand`] with adaptive tessellation within `tolerance` (the normals, if given, an attribute
/// at the strands' counts). Each strand's vertex range comes from the CPU's counts, which the GPU's
/// must equal.
fn expand_adaptive(
    gpu: &common::Gpu,
    ribbons: &Ribbons,
    strands: &[Curve],
    normals: Option<&[Curve]>,
    eye: Eye,
    tolerance: Tolerance,
) -> Expanded {
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let tess = &gpu.tessellator;
    let attributes: Vec<&[Curve]> = normals.into_iter().collect();
    let mut up = tess
        .upload(
            device,
            &Batch::uniform(strands, 1).unwrap(),
            &UploadOptions::adaptive(tolerance).with_attributes(&attributes),
        )
        .expect("upload");
    tess.run(device, queue, &mut up).expect("runs");
    let facing = match normals {
        Some(_) => Facing::Normals(up.attribute(0).unwrap()),
        None => Facing::Camera(eye),
    };
    let gpu_ribbons = ribbons
        .upload_read_back(device, queue, &up, facing)
        .expect("ribbons upload");
    poison(queue, &gpu_ribbons);
    let mut encoder = device.create_command_encoder(&Default::default());
    ribbons.encode(&mut encoder, &gpu_ribbons);
    queue.submit([encoder.finish()]);
    let mut first = 0;
    let ranges = strands
        .iter()
        .map(|c| {
            let n = flatten::counts(c, tolerance).unwrap().iter().sum::<u32>() as usize + 1;
            first += n;
            first - n..first
        })
        .collect();
    Expanded {
        vertices: up.read_vertices(device, queue).expect("read back"),
        normals: normals.map(|_| {
            up.read_attribute_vertices(device, queue, 0)
                .expect("read back")
        }),
        ribbon: gpu_ribbons.read_vertices(device, queue).expect("read back"),
        indices: gpu_ribbons.read_indices(device, queue).expect("read back"),
        ranges,
    }
}

/// Strands of every kind the expansion meets: a procedural groom's, and hand-made ones of other
/// bases and lengths (so strands differ in vertex count), one with a repeated knot (a vanishing
/// derivative) and one of width 0.
fn mixed_strands() -> Vec<Curve> {
    let mut strands = hair::procedural(&GroomOptions {
        strands: 40,
        ..Default::default()
    })
    .strands;
    let k = |x: f64, y: f64, z: f64, w: f64| DVec4::new(x, y, z, w);
    strands.push(Curve::new(
        vec![
            k(0.0, 1.0, 0.0, 0.02),
            k(0.3, 1.2, 0.1, 0.015),
            k(0.6, 1.0, 0.3, 0.01),
            k(0.9, 0.5, 0.2, 0.004),
            k(1.0, 0.0, 0.0, 0.001),
        ],
        Basis::bspline(),
        Ends::Pinned,
    ));
    strands.push(Curve::new(
        vec![
            k(0.0, 0.0, 1.0, 0.1),
            k(0.0, 0.0, 1.0, 0.1),
            k(0.5, -0.5, 1.0, 0.05),
            k(1.0, -0.5, 1.5, 0.0),
        ],
        Basis::catmull_rom(),
        Ends::Pinned,
    ));
    strands.push(Curve::new(
        vec![
            k(-1.0, 0.0, 0.0, 0.0),
            k(-1.2, -0.5, 0.2, 0.0),
            k(-1.1, -1.0, 0.1, 0.0),
        ],
        Basis::tspline(0.3, 0.8).unwrap(),
        Ends::Pinned,
    ));
    strands
}

/// Checks every ribbon vertex against the definition: the tessellated centre ∓ ½·w along a unit
/// side perpendicular to the tangent and to `facing(centre)` (the view, or the normal), the unit
/// analytic tangent, `u`, the strand, and the strips' indices.
fn check(e: &Expanded, facing: impl Fn(usize, Vec3) -> Vec3) {
    let v = &e.vertices;
    assert_eq!(e.ribbon.len(), 2 * v.len());
    for (k, t) in v.iter().enumerate() {
        let centre = Vec3::from_slice(&t.position[..3]);
        let w = t.position[3];
        let d = Vec3::from_slice(&t.tangent[..3]);
        let (a, b) = (&e.ribbon[2 * k], &e.ribbon[2 * k + 1]);
        let side = Vec3::from(a.side);
        let tol = 1e-5 * (1.0 + centre.abs().max_element());
        assert!(
            (side.length() - 1.0).abs() < 1e-5,
            "vertex {k}: side {side}"
        );
        assert_eq!(a.side, b.side);
        let pa = Vec3::from_slice(&a.position[..3]);
        let pb = Vec3::from_slice(&b.position[..3]);
        assert!(
            (pa - (centre - 0.5 * w * side)).length() <= tol
                && (pb - (centre + 0.5 * w * side)).length() <= tol,
            "vertex {k}: edges {pa} {pb}, centre {centre}, width {w}, side {side}"
        );
        assert!(((pb - pa).length() - w).abs() <= 2.0 * tol);
        assert_eq!((a.tangent[3], b.tangent[3]), (-0.5 * w, 0.5 * w));
        assert_eq!((a.position[3], b.position[3]), (t.tangent[3], t.tangent[3]));
        assert!((a.centre() - centre).length() <= tol);
        let unit = Vec3::from_slice(&a.tangent[..3]);
        assert!((unit.length() - 1.0).abs() < 1e-5);
        if d.length() > 1e-6 {
            assert!((unit - d.normalize()).length() < 1e-5, "vertex {k}");
            assert!(side.dot(unit).abs() < 1e-5, "vertex {k}: side·tangent");
            let f = facing(k, centre);
            // Perpendicular to the facing direction, unless the tangent lies along it.
            if unit.cross(f.normalize()).length() > 1e-3 {
                assert!(
                    side.dot(f.normalize()).abs() < 1e-4,
                    "vertex {k}: side·view = {}",
                    side.dot(f.normalize())
                );
            }
        }
    }
    // One strip per strand: its vertices' pairs in order, then the restart index.
    let mut next = 0;
    for (s, range) in e.ranges.iter().enumerate() {
        for k in range.clone() {
            assert_eq!(e.ribbon[2 * k].strand, s as u32);
            assert_eq!(
                &e.indices[next..next + 2],
                &[2 * k as u32, 2 * k as u32 + 1],
                "strand {s}"
            );
            next += 2;
        }
        // A strand without vertices has no strip, so no restart either.
        if !range.is_empty() {
            assert_eq!(e.indices[next], RESTART, "strand {s}");
            next += 1;
        }
    }
    assert_eq!(next, e.indices.len());
}

#[test]
fn ribbon_vertices_lie_at_the_centre_plus_minus_half_the_width_across_tangent_and_view() {
    let Some((gpu, ribbons)) = ribbons() else {
        return;
    };
    let strands = mixed_strands();
    let eye = Vec3::new(3.0, 1.5, 4.0);
    let e = expand(gpu, ribbons, &strands, None, Eye::Point(eye), 6);
    check(&e, |_, c| c - eye);
    // The ribbons' tangents are the analytic derivative's direction: the CPU reference's.
    for (n, c) in strands.iter().enumerate() {
        let range = e.ranges[n].clone();
        for (r, k) in reference::uniform(c, 6).unwrap().zip(range) {
            let want = r.tangent;
            if want.length() > 1e-6 {
                let got = Vec3::from_slice(&e.ribbon[2 * k].tangent[..3]).as_dvec3();
                assert!(
                    (got - want.normalize()).length() < 1e-4,
                    "strand {n}, vertex {k}"
                );
            }
        }
    }
    // An orthographic view: every side is perpendicular to the one view direction.
    let dir = Vec3::new(-1.0, -0.2, -0.5);
    let e = expand(gpu, ribbons, &strands, None, Eye::Direction(dir), 3);
    check(&e, |_, _| dir);
}

/// Camera-facing ribbons, or ribbons oriented by the adaptive batch's attribute 0.
fn facing_of(a: &matspline::GpuCurves, oriented: bool, eye: Vec3) -> Facing<'_> {
    match oriented {
        true => Facing::Normals(a.attribute(0).unwrap()),
        false => Facing::Camera(Eye::Point(eye)),
    }
}

/// Ribbons made once follow an adaptive groom whose strands move: each run's ribbons are those of
/// that run's counts (strand records rebuilt on the GPU, nothing read back), camera-facing and
/// oriented by normals, in one binding and split across small ones; a run that grows the batch's
/// buffers is reported, and ribbons made again follow it.
#[test]
fn following_ribbons_track_moving_strands() {
    let Some((gpu, whole)) = ribbons() else {
        return;
    };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let small = Ribbons::new(device).unwrap().with_binding_limit(16_384);
    let (strands, normals) = waves();
    let moved = |a: f64, cs: &[Curve]| -> Vec<Curve> {
        cs.iter()
            .map(|c| {
                let knots = c
                    .knots
                    .iter()
                    .map(|k| DVec4::new(k.x, k.y * a, k.z, k.w))
                    .collect();
                Curve::new(knots, c.basis, c.ends)
            })
            .collect()
    };
    let knots = |cs: &[Curve]| Batch::uniform(cs, 1).unwrap().knots().to_vec();
    let tolerance = Tolerance::World(1e-4);
    let eye = Vec3::new(1.0, 2.0, 5.0);
    for ribbons in [whole, &small] {
        for oriented in [false, true] {
            let mut adaptive = gpu
                .tessellator
                .upload(
                    device,
                    &Batch::uniform(&strands, 1).unwrap(),
                    &UploadOptions::adaptive(tolerance).with_attributes(&[&normals]),
                )
                .unwrap();
            gpu.tessellator.run(device, queue, &mut adaptive).unwrap();
            let mut built = ribbons
                .upload_following(device, &adaptive, facing_of(&adaptive, oriented, eye))
                .unwrap();
            // Normals that do not grow with the batch are refused.
            let foreign = gpu
                .tessellator
                .upload(
                    device,
                    &Batch::uniform(&normals, 4).unwrap(),
                    &UploadOptions::uniform(),
                )
                .unwrap();
            assert!(matches!(
                ribbons.upload_following(device, &adaptive, Facing::Normals(foreign.tessellated())),
                Err(RibbonError::ForeignNormals)
            ));
            // Amplitudes that shrink the counts, raise them within the buffers, then outgrow them.
            for (a, outgrows) in [
                (1.0, false),
                (0.3, false),
                (1.1, false),
                (6.0, true),
                (2.0, false),
            ] {
                let frame = moved(a, &strands);
                adaptive.write_knots(queue, &knots(&frame)).unwrap();
                gpu.tessellator.run(device, queue, &mut adaptive).unwrap();
                match built.follow(queue, &adaptive) {
                    Err(RibbonError::Outgrown { .. }) if outgrows => {
                        // Nothing stale is drawn meanwhile.
                        assert_eq!((built.dispatch_count(), built.index_count()), (0, 0));
                        built = ribbons
                            .upload_following(
                                device,
                                &adaptive,
                                facing_of(&adaptive, oriented, eye),
                            )
                            .unwrap();
                        built.follow(queue, &adaptive).unwrap();
                    }
                    result => {
                        assert!(!outgrows, "amplitude {a}: the buffers did not grow");
                        result.unwrap();
                    }
                }
                if std::ptr::eq(ribbons, &small) {
                    assert!(built.dispatch_count() > 1, "amplitude {a}: one window");
                }
                poison(queue, &built);
                let mut encoder = device.create_command_encoder(&Default::default());
                ribbons.encode(&mut encoder, &built);
                queue.submit([encoder.finish()]);
                let mut first = 0;
                let ranges = frame
                    .iter()
                    .map(|c| {
                        let n = flatten::counts(c, tolerance).unwrap().iter().sum::<u32>();
                        first += n as usize + 1;
                        first - n as usize - 1..first
                    })
                    .collect();
                let e = Expanded {
                    ranges,
                    vertices: adaptive.read_vertices(device, queue).unwrap(),
                    normals: oriented
                        .then(|| adaptive.read_attribute_vertices(device, queue, 0).unwrap()),
                    ribbon: built.read_vertices(device, queue).unwrap(),
                    indices: built.read_indices(device, queue).unwrap(),
                };
                match &e.normals {
                    Some(n) => check(&e, |k, _| Vec3::from_slice(&n[k].position[..3])),
                    None => check(&e, |_, c| c - eye),
                }
            }
        }
    }
}

/// Strands without vertices (allowed by `upload_strands`) draw nothing: no strip, no restart, and
/// the strands around them are as they would be without them.
#[test]
fn strands_without_vertices_draw_nothing() {
    let Some((gpu, ribbons)) = ribbons() else {
        return;
    };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let strands = &mixed_strands()[..6];
    let batch = Batch::uniform(strands, 3).unwrap();
    let up = gpu
        .tessellator
        .upload(device, &batch, &UploadOptions::uniform())
        .unwrap();
    let mut counts = vec![0];
    let mut ranges: Vec<Range<usize>> = Vec::new();
    ranges.push(0..0);
    for s in 0..strands.len() {
        let r = common::range(batch.curve_vertices(s));
        counts.push(r.len() as u64);
        ranges.push(r.clone());
        if s % 2 == 1 {
            counts.extend([0, 0]);
            ranges.extend([r.end..r.end, r.end..r.end]);
        }
    }
    let eye = Vec3::new(2.0, 3.0, 4.0);
    let built = ribbons
        .upload_strands(
            device,
            up.tessellated(),
            &counts,
            Facing::Camera(Eye::Point(eye)),
        )
        .unwrap();
    assert_eq!(
        built.index_count(),
        2 * batch.vertex_count() + strands.len() as u64
    );
    poison(queue, &built);
    let mut encoder = device.create_command_encoder(&Default::default());
    gpu.tessellator.encode(&mut encoder, &up);
    ribbons.encode(&mut encoder, &built);
    queue.submit([encoder.finish()]);
    let e = Expanded {
        ranges,
        vertices: up.read_vertices(device, queue).unwrap(),
        normals: None,
        ribbon: built.read_vertices(device, queue).unwrap(),
        indices: built.read_indices(device, queue).unwrap(),
    };
    check(&e, |_, c| c - eye);
}

/// Ribbons refuse what does not go with the strands: normals at other samples than the strands',
/// counts that do not add up to the tessellated vertices, and an adaptive batch not yet run.
#[test]
fn ribbons_refuse_what_does_not_match_the_strands() {
    let Some((gpu, ribbons)) = ribbons() else {
        return;
    };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let (strands, normals) = waves();
    let batch = Batch::uniform(&strands, 4).unwrap();
    let up = gpu
        .tessellator
        .upload(device, &batch, &UploadOptions::uniform())
        .unwrap();
    let denser = gpu
        .tessellator
        .upload(
            device,
            &Batch::uniform(&normals, 5).unwrap(),
            &UploadOptions::uniform(),
        )
        .unwrap();
    let refused = ribbons.upload(device, &up, Facing::Normals(denser.tessellated()));
    assert!(
        matches!(
            refused,
            Err(RibbonError::Mismatch {
                what: "normals'",
                ..
            })
        ),
        "{refused:?}"
    );
    let eye = Facing::Camera(Eye::Direction(Vec3::Z));
    let short = vec![3; strands.len()];
    assert!(matches!(
        ribbons.upload_strands(device, up.tessellated(), &short, eye),
        Err(RibbonError::Mismatch {
            what: "tessellated",
            ..
        })
    ));
    let adaptive = gpu
        .tessellator
        .upload(
            device,
            &Batch::uniform(&strands, 1).unwrap(),
            &UploadOptions::adaptive(Tolerance::World(1e-3)),
        )
        .unwrap();
    let before_run = ribbons.upload_read_back(device, queue, &adaptive, eye);
    assert!(
        matches!(
            before_run,
            Err(RibbonError::Gpu(matspline::GpuError::NotRun))
        ),
        "{before_run:?}"
    );
}

/// Batches split into windows of a small binding give the same ribbons as one window.
#[test]
fn ribbons_split_across_bindings_match() {
    let Some((gpu, whole)) = ribbons() else {
        return;
    };
    let small = Ribbons::new(&gpu.headless.device)
        .unwrap()
        .with_binding_limit(8192);
    let strands = mixed_strands();
    let eye = Eye::Point(Vec3::new(0.5, 4.0, 2.0));
    let a = expand(gpu, whole, &strands, None, eye, 5);
    let b = expand(gpu, &small, &strands, None, eye, 5);
    assert_eq!(a.ribbon, b.ribbon);
    assert_eq!(a.indices, b.indices);
    let batch = Batch::uniform(&strands, 5).unwrap();
    let up = gpu
        .tessellator
        .upload(&gpu.headless.device, &batch, &UploadOptions::uniform())
        .unwrap();
    let split = small
        .upload(&gpu.headless.device, &up, Facing::Camera(eye))
        .unwrap();
    assert!(split.dispatch_count() > 1);
}

/// Strands along a wave, with normals that turn about them.
fn waves() -> (Vec<Curve>, Vec<Curve>) {
    let strands: Vec<Curve> = (0..5)
        .map(|s| {
            let knots = (0..7)
                .map(|i| {
                    let x = i as f64 * 0.3;
                    DVec4::new(x, (x * 2.0 + s as f64).sin() * 0.2, s as f64 * 0.1, 0.05)
                })
                .collect();
            Curve::new(knots, Basis::catmull_rom(), Ends::Pinned)
        })
        .collect();
    let normals: Vec<Curve> = strands
        .iter()
        .map(|c| {
            let knots = (0..c.knots.len())
                .map(|i| {
                    let a = i as f64 * 0.4;
                    DVec4::new(0.0, a.cos(), a.sin(), 0.0)
                })
                .collect();
            Curve::new(knots, c.basis, c.ends)
        })
        .collect();
    (strands, normals)
}

#[test]
fn oriented_ribbons_are_perpendicular_to_the_interpolated_normals() {
    let Some((gpu, ribbons)) = ribbons() else {
        return;
    };
    let (strands, normals) = waves();
    let e = expand(
        gpu,
        ribbons,
        &strands,
        Some(&normals),
        Eye::Direction(Vec3::NEG_Z),
        8,
    );
    let n = e.normals.clone().unwrap();
    check(&e, |k, _| Vec3::from_slice(&n[k].position[..3]));
    // The normal is the spline's: the same as the CPU reference of the normals' curves.
    for (s, c) in normals.iter().enumerate() {
        for (r, k) in reference::uniform(c, 8).unwrap().zip(e.ranges[s].clone()) {
            let got = Vec3::from_slice(&n[k].position[..3]).as_dvec3();
            assert!((got - r.position.truncate()).length() < 1e-5);
        }
    }
}

#[test]
fn pinned_strands_start_at_their_root_width_and_end_at_their_tip_width() {
    let Some((gpu, ribbons)) = ribbons() else {
        return;
    };
    let widths = [0.08, 0.05, 0.045, 0.03, 0.02, 0.012, 0.005];
    let knots: Vec<DVec4> = widths
        .iter()
        .enumerate()
        .map(|(i, &w)| {
            let a = i as f64 * 0.7;
            DVec4::new(a.cos(), i as f64 * 0.3, a.sin(), w)
        })
        .collect();
    // Every family the memo pins, and a groom.
    let mut strands: Vec<Curve> = [
        Basis::bspline(),
        Basis::catmull_rom(),
        Basis::beta(1.5, 4.0).unwrap(),
        Basis::tense_bspline(0.3).unwrap(),
        Basis::cardinal(0.2).unwrap(),
        Basis::tspline(0.2, 0.7).unwrap(),
        Basis::dspline(0.4, 0.6).unwrap(),
        Basis::ease(),
        Basis::bezier(),
    ]
    .iter()
    .map(|b| Curve::new(knots.clone(), *b, Ends::Pinned))
    .collect();
    strands.extend(
        hair::procedural(&GroomOptions {
            strands: 30,
            ..Default::default()
        })
        .strands,
    );
    let e = expand(
        gpu,
        ribbons,
        &strands,
        None,
        Eye::Point(Vec3::splat(5.0)),
        4,
    );
    for (s, c) in strands.iter().enumerate() {
        let range = e.ranges[s].clone();
        let (root, tip) = (c.knots[0].w as f32, c.knots.last().unwrap().w as f32);
        let first = e.vertices[range.start].position[3];
        let last = e.vertices[range.end - 1].position[3];
        assert!(
            (first - root).abs() < 1e-6,
            "{}: w(0) = {first}, root {root}",
            c.basis
        );
        assert!(
            (last - tip).abs() < 1e-6,
            "{}: w(1) = {last}, tip {tip}",
            c.basis
        );
        // And the ribbon is exactly that wide at the root.
        let (a, b) = (&e.ribbon[2 * range.start], &e.ribbon[2 * range.start + 1]);
        let across = Vec3::from_slice(&b.position[..3]) - Vec3::from_slice(&a.position[..3]);
        assert!((across.length() - root).abs() < 1e-5, "{}", c.basis);
        let at_root = Vec3::from_slice(&e.vertices[range.start].position[..3]).as_dvec3();
        assert!(
            (at_root - c.knots[0].truncate()).length() < 1e-5,
            "{}",
            c.basis
        );
    }
}

/// Adaptive strands: the ribbons follow their definition at the GPU's counts (which the strips'
/// layout checks against the CPU's), and the centres are the CPU reference's.
#[test]
fn adaptive_ribbons_follow_their_definition_at_the_cpu_counts() {
    let Some((gpu, ribbons)) = ribbons() else {
        return;
    };
    let strands = mixed_strands();
    let eye = Vec3::new(3.0, 1.5, 4.0);
    let tolerance = Tolerance::World(2e-4);
    let e = expand_adaptive(gpu, ribbons, &strands, None, Eye::Point(eye), tolerance);
    check(&e, |_, c| c - eye);
    let uniform: usize = strands
        .iter()
        .map(|c| c.segment_count().unwrap() * 6 + 1)
        .sum();
    assert_ne!(e.vertices.len(), uniform, "the counts vary");
    for (n, c) in strands.iter().enumerate() {
        let tol = common::gpu_tolerance(c);
        let want = reference::adaptive(c, tolerance).unwrap();
        for (r, k) in want.zip(e.ranges[n].clone()) {
            let got = Vec3::from_slice(&e.vertices[k].position[..3]).as_dvec3();
            assert!(
                (got - r.position.truncate()).abs().max_element() <= tol,
                "strand {n}, vertex {k}"
            );
        }
    }
}

/// Adaptive strands with normals: the normals are tessellated at the strands' counts, so the
/// ribbons turn with the spline of the normals at exactly the strands' samples.
#[test]
fn adaptive_oriented_ribbons_take_their_normals_at_the_strands_counts() {
    let Some((gpu, ribbons)) = ribbons() else {
        return;
    };
    let (strands, normals) = waves();
    let tolerance = Tolerance::World(1e-4);
    let e = expand_adaptive(
        gpu,
        ribbons,
        &strands,
        Some(&normals),
        Eye::Direction(Vec3::NEG_Z),
        tolerance,
    );
    let n = e.normals.clone().unwrap();
    check(&e, |k, _| Vec3::from_slice(&n[k].position[..3]));
    for (s, c) in normals.iter().enumerate() {
        let counts = flatten::counts(&strands[s], tolerance).unwrap();
        // The normals' own curves would need other counts: they are not what is used.
        assert_ne!(counts, flatten::counts(c, tolerance).unwrap());
        for (r, k) in reference::at_counts(c, counts)
            .unwrap()
            .zip(e.ranges[s].clone())
        {
            let got = Vec3::from_slice(&n[k].position[..3]).as_dvec3();
            assert!(
                (got - r.position.truncate()).length() < 1e-5,
                "strand {s}, vertex {k}"
            );
        }
    }
}

/// How far `strands`, sampled `counts(strand)` times a segment, are from their polylines on
/// `scene`'s screen: the exact curve sampled densely and projected by the camera, against the
/// projected chord of its piece. The worst and the mean distance in pixels, and the vertices.
fn screen_error(
    strands: &[Curve],
    scene: &HairScene,
    counts: impl Fn(usize, &Curve) -> Vec<u32>,
) -> (f64, f64, usize) {
    let (w, h) = (scene.width as f64, scene.height as f64);
    let vp = scene.camera.view_proj(w / h);
    let pixel = |p: DVec4| {
        let c = vp * p.truncate().extend(1.0);
        glam::DVec2::new((c.x / c.w + 1.0) * 0.5 * w, (1.0 - c.y / c.w) * 0.5 * h)
    };
    let (mut worst, mut sum, mut samples, mut vertices) = (0.0f64, 0.0, 0usize, 0usize);
    for (s, c) in strands.iter().enumerate() {
        let points = c.control_points().unwrap();
        let counts = counts(s, c);
        vertices += counts.iter().sum::<u32>() as usize + 1;
        let step = c.basis.step();
        for (i, &n) in counts.iter().enumerate() {
            let window = &points[i * step..i * step + 4];
            for j in 0..n {
                let (t0, t1) = (j as f64 / n as f64, (j + 1) as f64 / n as f64);
                let a = pixel(reference::eval(&c.basis, common::win(window), t0));
                let b = pixel(reference::eval(&c.basis, common::win(window), t1));
                for q in 1..8 {
                    let t = t0 + (t1 - t0) * q as f64 / 8.0;
                    let p = pixel(reference::eval(&c.basis, common::win(window), t));
                    let ab = b - a;
                    let along = ((p - a).dot(ab) / ab.length_squared().max(1e-300)).clamp(0.0, 1.0);
                    let d = (p - (a + along * ab)).length();
                    worst = worst.max(d);
                    sum += d;
                    samples += 1;
                }
            }
        }
    }
    (worst, sum / samples as f64, vertices)
}

/// With a pixel tolerance, every strand's centre line stays within it on screen. The bound is not
/// vacuous (the worst piece comes within a factor of ten of it), and it is worth its vertices: at
/// 0.1 px the groom needs fewer than at 4 uniform samples, whose worst piece is farther off, and
/// each strand's own tolerance (from its own depth) needs fewer than one for the whole groom (the
/// nearest strand's). (`--nocapture` prints the numbers.)
#[test]
fn a_pixel_tolerance_holds_on_screen() {
    let groom = small_groom();
    let mut scene = HairScene::framing(&groom, 320, 240, 4);
    for pixels in [0.5f32, 0.25, 0.1] {
        scene.tolerance = Some(pixels);
        let tolerances = scene.world_tolerances(&groom.strands).unwrap().unwrap();
        let (worst, mean, vertices) = screen_error(&groom.strands, &scene, |s, c| {
            flatten::counts(c, tolerances[s]).unwrap()
        });
        let finest = tolerances
            .iter()
            .copied()
            .min_by(|a, b| a.world().total_cmp(&b.world()))
            .unwrap();
        let (_, _, groom_wide) = screen_error(&groom.strands, &scene, |_, c| {
            flatten::counts(c, finest).unwrap()
        });
        eprintln!(
            "{pixels} px: {vertices} vertices ({groom_wide} at the nearest strand's tolerance), worst {worst:.3} px, mean {mean:.4} px"
        );
        assert!(vertices < groom_wide);
        let px = pixels as f64;
        assert!(
            worst <= px,
            "{pixels} px: a strand is {worst} px from its polyline"
        );
        assert!(
            worst >= 0.1 * px,
            "{pixels} px: the worst piece is only {worst} px off: the bound is far too loose"
        );
        if pixels == 0.1 {
            let (uniform_worst, uniform_mean, uniform_vertices) =
                screen_error(&groom.strands, &scene, |_, c| {
                    vec![4; c.segment_count().unwrap()]
                });
            eprintln!(
                "4 samples: {uniform_vertices} vertices, worst {uniform_worst:.3} px, mean {uniform_mean:.4} px"
            );
            assert!(vertices < uniform_vertices && worst < uniform_worst);
        }
    }
    // Not a tolerance at all: refused, not drawn at the densest sampling.
    for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        scene.tolerance = Some(bad);
        assert!(
            matches!(
                scene.world_tolerances(&groom.strands),
                Err(matspline::BatchError::Tolerance(_))
            ),
            "{bad}"
        );
    }
}

fn small_groom() -> Groom {
    hair::procedural(&GroomOptions {
        strands: 2500,
        ..Default::default()
    })
}

fn render(groom: &Groom, width: u32, height: u32) -> Option<image::RgbaImage> {
    render_scene(groom, &HairScene::framing(groom, width, height, 4)).map(|(img, _)| img)
}

/// The picture of `groom` in `scene`, and how many vertices its strands were tessellated into.
fn render_scene(groom: &Groom, scene: &HairScene) -> Option<(image::RgbaImage, u64)> {
    render_scene_as(groom, scene, false)
}

/// [`render_scene`], as ribbons where `ribbons` even if the strands are thin enough for lines.
fn render_scene_as(
    groom: &Groom,
    scene: &HairScene,
    ribbons: bool,
) -> Option<(image::RgbaImage, u64)> {
    static RENDERER: OnceLock<HairRenderer> = OnceLock::new();
    let gpu = common::gpu()?;
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let r = RENDERER.get_or_init(|| {
        HairRenderer::new(device, &gpu.tessellator, HairRenderer::png_options()).expect("pipelines")
    });
    let prepared = r.prepare(device, queue, groom, scene).expect("prepares");
    if ribbons {
        let _ = prepared.ribbons();
    }
    let img = r.image(device, queue, &prepared).expect("renders");
    Some((img, prepared.vertex_count()))
}

#[test]
fn small_groom_matches_its_golden_image() {
    let groom = small_groom();
    let Some(img) = render(&groom, 320, 240) else {
        return;
    };
    common::golden("hair-small", &img);
    // The comparison can fail: another seed's groom is far from it.
    let other = render(
        &hair::procedural(&GroomOptions {
            strands: 2500,
            seed: 7,
            ..Default::default()
        }),
        320,
        240,
    )
    .unwrap();
    let mean = common::flip_mean(&img, &other);
    assert!(mean > common::FLIP_MEAN, "another seed scored only {mean}");
}

/// One sample a pixel (the PNG path) is about as near a 16×-supersampled picture of the groom
/// (drawn at four times the width and height, so strands down to a quarter of a pixel, and
/// box-filtered down) as 4× multisampling is, and a coarser picture is farther from it, so the
/// comparison can fail.
#[test]
fn one_sample_a_pixel_is_as_near_supersampling_as_multisampling() {
    let groom = small_groom();
    let Some(one) = render(&groom, 320, 240) else {
        return;
    };
    let gpu = common::gpu().unwrap();
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let options = HairRenderer::png_options().with_sample_count(4);
    let msaa = HairRenderer::new(device, &gpu.tessellator, options).unwrap();
    let scene = HairScene::framing(&groom, 320, 240, 4);
    let four = msaa.render_image(device, queue, &groom, &scene).unwrap();
    let big = image::DynamicImage::ImageRgba8(render(&groom, 1280, 960).unwrap()).to_rgb8();
    let reference =
        image::DynamicImage::ImageRgb8(compare_pictures::box_down(&big, 320, 240).unwrap())
            .to_rgba8();
    let (one_error, four_error) = (
        common::flip_mean(&reference, &one),
        common::flip_mean(&reference, &four),
    );
    let coarse = render_scene(&groom, &HairScene::framing(&groom, 320, 240, 1))
        .unwrap()
        .0;
    let coarse_error = common::flip_mean(&reference, &coarse);
    eprintln!(
        "FLIP against 16× supersampling: 1 sample {one_error}, 4× MSAA {four_error}, 1 sample a segment {coarse_error}"
    );
    assert!(
        one_error <= 1.05 * four_error,
        "1 sample a pixel {one_error}, 4× multisampled {four_error}"
    );
    assert!(
        coarse_error > one_error,
        "1 sample a segment: {coarse_error}"
    );
}

/// A groom whose strands are all thinner than `1/√2` pixel is drawn as lines, one line strip per
/// strand with its coverage as alpha, and that picture is at least as near a 16×-supersampled
/// one as its ribbons' (here 0.0546 against 0.0562 for the default 100 000-strand picture); a
/// camera near enough to widen the strands, or moved knots, bring the ribbons back.
#[test]
fn thin_strands_are_drawn_as_lines_as_near_supersampling_as_ribbons() {
    let groom = small_groom();
    let Some(gpu) = common::gpu() else {
        return;
    };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let renderer =
        HairRenderer::new(device, &gpu.tessellator, HairRenderer::png_options()).unwrap();
    let scene = HairScene::framing(&groom, 320, 240, 4);
    let as_lines = renderer.prepare(device, queue, &groom, &scene).unwrap();
    assert!(as_lines.drawn_as_lines());
    let lines = renderer.image(device, queue, &as_lines).unwrap();
    // The same groom as ribbons: asking for them turns the lines off.
    let as_ribbons = renderer.prepare(device, queue, &groom, &scene).unwrap();
    let _ = as_ribbons.ribbons();
    assert!(!as_ribbons.drawn_as_lines());
    let ribbons = renderer.image(device, queue, &as_ribbons).unwrap();
    // Strands several pixels wide stay ribbons.
    let near = HairScene::framing(&groom, 4800, 3600, 4);
    let near = renderer.prepare(device, queue, &groom, &near).unwrap();
    assert!(!near.drawn_as_lines(), "strands 15× wider stay ribbons");
    // The reference: 16 samples a pixel, the ribbons'.
    let big_scene = HairScene::framing(&groom, 1280, 960, 4);
    let big = renderer.prepare(device, queue, &groom, &big_scene).unwrap();
    let _ = big.ribbons();
    let big = image::DynamicImage::ImageRgba8(renderer.image(device, queue, &big).unwrap());
    let reference = image::DynamicImage::ImageRgb8(
        compare_pictures::box_down(&big.to_rgb8(), 320, 240).unwrap(),
    )
    .to_rgba8();
    let (line_error, ribbon_error) = (
        common::flip_mean(&reference, &lines),
        common::flip_mean(&reference, &ribbons),
    );
    eprintln!("FLIP against 16× supersampling: lines {line_error}, ribbons {ribbon_error}");
    assert!(
        line_error <= ribbon_error,
        "lines {line_error}, ribbons {ribbon_error}"
    );
    // The two pictures differ (the comparison above compares two things).
    assert!(common::flip_mean(&lines, &ribbons) > 0.0);
    // Moved knots: ribbons from then on.
    let knots: Vec<DVec4> = groom.strands.iter().flat_map(|s| s.knots.clone()).collect();
    as_lines.write_knots(queue, &knots).unwrap();
    assert!(!as_lines.drawn_as_lines());
    let moved = renderer.image(device, queue, &as_lines).unwrap();
    assert!(
        common::flip_mean(&moved, &ribbons) < 1e-6,
        "after a knot write the ribbons are drawn, the same picture"
    );
}

/// A groom drawn within a tenth of a pixel is the picture of a densely sampled one (as close
/// as the golden images must be), from far fewer vertices, and its tessellated strands are the
/// CPU reference's. (At 0.25 px it scored about 0.006 against 64 samples: adaptive sampling takes
/// every piece close to the bound, so its mean error is larger than uniform sampling's at the
/// same worst case, and FLIP averages.) Adaptive strands are ribbons, so the uniform ones they
/// are compared with are too: the comparison is of the sampling, not of lines and ribbons.
#[test]
fn a_groom_drawn_to_a_tolerance_looks_like_a_dense_one() {
    let groom = small_groom();
    let mut scene = HairScene::framing(&groom, 320, 240, 32);
    let Some((dense, dense_vertices)) = render_scene_as(&groom, &scene, true) else {
        return;
    };
    scene.tolerance = Some(0.1);
    let (adaptive, vertices) = render_scene(&groom, &scene).unwrap();
    let mean = common::flip_mean(&dense, &adaptive);
    assert!(
        mean < common::FLIP_MEAN,
        "0.1 px against 32 samples: FLIP mean {mean}"
    );
    assert!(
        vertices < dense_vertices,
        "{vertices} adaptive vertices, {dense_vertices} at 32 samples"
    );
    // And coarse sampling is visibly different, so the comparison can fail.
    scene.tolerance = None;
    scene.samples = 1;
    let (coarse, _) = render_scene_as(&groom, &scene, true).unwrap();
    let coarse_mean = common::flip_mean(&dense, &coarse);
    assert!(
        coarse_mean > mean,
        "1 sample scored {coarse_mean}, 0.1 px {mean}"
    );
    // The vertices drawn are the CPU reference's, strand by strand in back-to-front order.
    let gpu = common::gpu().unwrap();
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    scene.tolerance = Some(0.1);
    let r = HairRenderer::new(device, &gpu.tessellator, HairRenderer::png_options()).unwrap();
    let prepared = r.prepare(device, queue, &groom, &scene).unwrap();
    let tolerances = scene.world_tolerances(&groom.strands).unwrap().unwrap();
    let mut want = Vec::new();
    for n in hair::back_to_front(&groom, scene.camera.eye) {
        want.extend(reference::adaptive(&groom.strands[n], tolerances[n]).unwrap());
    }
    assert_eq!(want.len() as u64, prepared.vertex_count());
    let got = prepared.read_vertices(device, queue).unwrap();
    let tol = 1e-5 * (1.0 + groom.bounds().1.abs().max_element());
    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
        let p = Vec3::from_slice(&g.position[..3]).as_dvec3();
        assert!(
            (p - w.position.truncate()).abs().max_element() <= tol,
            "vertex {k}"
        );
    }
}

/// The picture has hair in front of the head and the head in front of the background: the head is
/// drawn with depth, and hair behind it is hidden.
#[test]
fn the_head_hides_the_hair_behind_it() {
    let mut groom = small_groom();
    // One bright strand straight behind the head, seen from the camera, and nothing else.
    let scene = HairScene::framing(&groom, 200, 150, 4);
    let eye = scene.camera.eye;
    let away = (DVec3::ZERO - eye).normalize();
    let behind = away * 2.0;
    let across = away.cross(DVec3::Y).normalize();
    groom.strands = vec![Curve::new(
        (0..4)
            .map(|i| (behind + across * (i as f64 - 1.5) * 2.0).extend(0.2))
            .collect(),
        Basis::catmull_rom(),
        Ends::Pinned,
    )];
    let Some(gpu) = common::gpu() else { return };
    let r = HairRenderer::new(
        &gpu.headless.device,
        &gpu.tessellator,
        HairRenderer::png_options(),
    )
    .unwrap();
    let img = r
        .render_image(&gpu.headless.device, &gpu.headless.queue, &groom, &scene)
        .unwrap();
    let without = {
        let mut g = groom.clone();
        g.strands.clear();
        g.strands.push(Curve::new(
            vec![DVec4::new(50.0, 50.0, 50.0, 0.0); 2],
            Basis::catmull_rom(),
            Ends::Pinned,
        ));
        r.render_image(&gpu.headless.device, &gpu.headless.queue, &g, &scene)
            .unwrap()
    };
    // The head's centre is the head in both; the strand shows beside it only.
    let clip = scene.camera.view_proj(200.0 / 150.0) * glam::DVec4::new(0.0, 0.0, 0.0, 1.0);
    let (cx, cy) = (
        ((clip.x / clip.w + 1.0) * 100.0) as u32,
        ((1.0 - clip.y / clip.w) * 75.0) as u32,
    );
    assert_eq!(img.get_pixel(cx, cy), without.get_pixel(cx, cy));
    assert_ne!(
        img.get_pixel(cx, cy),
        img.get_pixel(2, 2),
        "the head is drawn"
    );
    let changed = img
        .pixels()
        .zip(without.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        changed > 100,
        "the strand beside the head is drawn ({changed} pixels)"
    );
}

/// No strands at all is a picture of the backdrop, not an error or a panic.
#[test]
fn an_empty_groom_draws_the_backdrop() {
    let mut groom = small_groom();
    groom.strands.clear();
    let Some(with_head) = render(&groom, 64, 48) else {
        return;
    };
    groom.head = None;
    let bare = render(&groom, 64, 48).unwrap();
    // A vertical gradient, the same along every row.
    for y in [0, 24, 47] {
        assert_eq!(bare.get_pixel(0, y), bare.get_pixel(63, y));
    }
    assert_ne!(bare.get_pixel(0, 0), bare.get_pixel(0, 47));
    assert_ne!(with_head, bare);
}

#[test]
fn the_hair_renderer_is_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<HairRenderer>();
    check::<matspline::hair::PreparedHair>();
}

/// A groom's occluding meshes hide the strands behind them: which strand is inside a closed box
/// leaves no trace on the picture (one inside or another: the same pixels, the strand outside
/// keeping its place in the drawing order and so its colour), and the box is drawn.
#[test]
fn occluding_meshes_hide_the_strands_inside_them() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let strand = |x: f64| {
        Curve::new(
            (0..4)
                .map(|i| DVec4::new(x + 0.1 * i as f64, 0.3 * i as f64 - 0.5, 0.0, 0.05))
                .collect(),
            Basis::catmull_rom(),
            Ends::Pinned,
        )
    };
    // A cube of side 2 about the origin, twelve triangles.
    let points: Vec<DVec3> = (0..8)
        .map(|i| {
            DVec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            )
        })
        .collect();
    let faces = [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ];
    let triangles = faces
        .iter()
        .flat_map(|f| [[f[0], f[1], f[2]], [f[0], f[2], f[3]]])
        .collect();
    let cube = matspline::formats::Triangles { points, triangles };
    let groom = |strands: Vec<Curve>, meshes: Vec<matspline::formats::Triangles>| Groom {
        strands,
        normals: None,
        colours: None,
        head: None,
        meshes,
    };
    let framing = groom(vec![strand(-0.2), strand(4.0)], vec![cube.clone()]);
    let scene = HairScene::framing(&framing, 160, 120, 4);
    let r = HairRenderer::new(device, &gpu.tessellator, HairRenderer::png_options()).unwrap();
    let draw = |g: &Groom| r.render_image(device, queue, g, &scene).unwrap();
    let inside_and_out = draw(&groom(vec![strand(-0.2), strand(4.0)], vec![cube.clone()]));
    let other_inside = draw(&groom(vec![strand(-0.6), strand(4.0)], vec![cube.clone()]));
    let no_cube = draw(&groom(vec![strand(-0.2), strand(4.0)], vec![]));
    let differ = |a: &image::RgbaImage, b: &image::RgbaImage| {
        a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count()
    };
    assert_eq!(
        differ(&inside_and_out, &other_inside),
        0,
        "the strand inside the cube shows"
    );
    assert!(
        differ(&inside_and_out, &no_cube) > 100,
        "the cube is not drawn"
    );
}

/// A prepared groom moved through knot writes in the groom's own strand order (whole, per
/// strand, per range across strands, recorded) tessellates every strand as a groom prepared
/// from the moved knots does, although the renderer draws the strands back to front: the writes
/// go through its permutation. Bad writes are refused and change nothing.
#[test]
fn a_prepared_groom_moves_in_its_own_strand_order() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let groom = hair::procedural(&GroomOptions {
        strands: 300,
        ..Default::default()
    });
    let mut moved = groom.clone();
    for s in &mut moved.strands {
        for k in &mut s.knots {
            *k += DVec4::new(0.05 * (3.0 * k.y).sin(), 0.0, 0.03 * (2.0 * k.x).cos(), 0.0);
        }
    }
    let scene = HairScene::framing(&groom, 160, 120, 4);
    let r = HairRenderer::new(device, &gpu.tessellator, HairRenderer::png_options()).unwrap();
    let a = r.prepare(device, queue, &groom, &scene).unwrap();
    let b = r.prepare(device, queue, &moved, &scene).unwrap();
    let order = a.drawing_order().to_vec();
    assert!(
        order.iter().enumerate().any(|(k, &s)| k != s),
        "the renderer must sort for this test to mean anything"
    );
    // Each strand's tessellated vertices, in the groom's order.
    let per_strand = |p: &hair::PreparedHair| -> Vec<Vec<[f32; 8]>> {
        let mut encoder = device.create_command_encoder(&Default::default());
        r.encode(&mut encoder, p);
        queue.submit([encoder.finish()]);
        let v = p.read_vertices(device, queue).unwrap();
        let ranges = p.curves().curve_ranges().unwrap();
        let mut out = vec![Vec::new(); p.strand_count()];
        for (k, &s) in p.drawing_order().iter().enumerate() {
            out[s] = v[common::range(Some(ranges[k].clone()))]
                .iter()
                .map(|x| bytemuck::cast(*x))
                .collect();
        }
        out
    };
    let want_still = per_strand(&a);
    let want_moved = per_strand(&b);
    assert!(want_still != want_moved);
    let knots: Vec<DVec4> = moved.strands.iter().flat_map(|s| s.knots.clone()).collect();
    let still: Vec<DVec4> = groom.strands.iter().flat_map(|s| s.knots.clone()).collect();

    // Whole, in the groom's order.
    a.write_knots(queue, &knots).unwrap();
    assert!(per_strand(&a) == want_moved);
    // Per range, in odd runs that cross strands.
    a.write_knots(queue, &still).unwrap();
    for (i, run) in knots.chunks(37).enumerate() {
        a.write_knot_range(queue, 37 * i, run).unwrap();
    }
    assert!(per_strand(&a) == want_moved);
    // Per strand: strand 7 (drawn elsewhere) back where it was.
    a.write_strand_knots(queue, 7, &groom.strands[7].knots)
        .unwrap();
    let got = per_strand(&a);
    assert!(got[7] == want_still[7] && got[8] == want_moved[8]);
    // Recorded through a staging belt.
    let mut belt = wgpu::util::StagingBelt::new(device.clone(), 1 << 16);
    let mut encoder = device.create_command_encoder(&Default::default());
    a.encode_knot_range(&mut encoder, &mut belt, 0, &still)
        .unwrap();
    belt.finish();
    queue.submit([encoder.finish()]);
    belt.recall();
    assert!(per_strand(&a) == want_still);

    // Refused, with nothing written: wrong counts, past the end, a strand not there, NaN.
    assert!(a.write_knots(queue, &knots[1..]).is_err());
    assert!(
        a.write_knot_range(queue, knots.len() - 2, &knots[..3])
            .is_err()
    );
    assert!(a.write_strand_knots(queue, 300, &knots[..4]).is_err());
    assert!(a.write_strand_knots(queue, 0, &knots[..3]).is_err());
    let mut nan = knots.clone();
    nan[500].x = f64::NAN;
    assert!(matches!(
        a.write_knot_range(queue, 0, &nan),
        Err(matspline::GpuError::KnotNotFinite { knot: 500, .. })
    ));
    assert!(per_strand(&a) == want_still);
}
