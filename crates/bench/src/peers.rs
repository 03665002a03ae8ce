//! The benchmark's peers: what a Rust user would use instead of us, each the way its documentation
//! recommends, writing the same 32-byte vertices (with the `peers` feature).
//!
//! - `bevy`: `bevy_math` 0.19's cubic curves (`CubicBSpline`, `CubicCardinalSpline::new_catmull_rom`),
//!   `position` and `velocity` of each of `CubicCurve::segments()`, 3D. Its Catmull-Rom mirrors the
//!   end points, so it is given the knots that make the same number of segments.
//! - `lyon_geom`: `CubicBezierSegment<f32>::sample` and `derivative`, 2D, on our exact Bézier
//!   conversion of the curve (matspline's `bezier`).
//! - `kurbo`: `CubicBez` (`f64`) `eval` and `deriv().eval`, 2D, on the same Béziers.
//! - `splines`: a Catmull-Rom `Spline<f32, Vec3>` sampled at each parameter (positions only: the
//!   crate has no derivatives); run for Catmull-Rom only, at sizes up to 100 000 segments, since its
//!   per-sample key search makes it about 30× slower than the others.
//!
//! Each is measured twice: into host memory, and `+upload`, delivering the same vertices into a
//! wgpu buffer (`Queue::write_buffer`, submit, wait), which is what a wgpu app would do instead of us.
//! All run on one thread.

use super::{Row, SAMPLES, row, time, workload};
use bevy_math::cubic_splines::{CubicBSpline, CubicCardinalSpline, CubicGenerator};
use kurbo::{ParamCurve, ParamCurveDeriv};
use matspline::gpu::headless::Headless;
use matspline::spline::bezier::curve_to_beziers;
use matspline::wgpu;
use matspline::{Basis, GpuError, Vertex};

fn vertex(p: [f32; 3], d: [f32; 3], u: f32) -> Vertex {
    Vertex {
        position: [p[0], p[1], p[2], 1.0],
        tangent: [d[0], d[1], d[2], u],
    }
}

/// Samples `n` segments at [`SAMPLES`] each, numbered as the crate numbers them, with `f(segment, t)`.
fn sample(out: &mut Vec<Vertex>, n: usize, mut f: impl FnMut(usize, f32) -> ([f32; 3], [f32; 3])) {
    out.clear();
    let s = SAMPLES as usize;
    let (inv_s, inv_n) = (1.0 / s as f32, 1.0 / n as f32);
    for i in 0..n {
        let count = s + usize::from(i + 1 == n);
        for j in 0..count {
            let t = j as f32 * inv_s;
            let (p, d) = f(i, t);
            out.push(vertex(p, d, (i as f32 + t) * inv_n));
        }
    }
}

/// The Béziers as lyon's `f32` segments (2D).
fn lyon_segments(beziers: &[[glam::DVec4; 4]]) -> Vec<lyon_geom::CubicBezierSegment<f32>> {
    beziers
        .iter()
        .map(|b| {
            let p = |k: usize| lyon_geom::point(b[k].x as f32, b[k].y as f32);
            lyon_geom::CubicBezierSegment {
                from: p(0),
                ctrl1: p(1),
                ctrl2: p(2),
                to: p(3),
            }
        })
        .collect()
}

/// The Béziers as kurbo's `f64` segments (2D).
fn kurbo_segments(beziers: &[[glam::DVec4; 4]]) -> Vec<kurbo::CubicBez> {
    beziers
        .iter()
        .map(|b| {
            let p = |k: usize| kurbo::Point::new(b[k].x, b[k].y);
            kurbo::CubicBez::new(p(0), p(1), p(2), p(3))
        })
        .collect()
}

/// Bevy's curve of `knots` for the basis `name`, checked to make `segments` segments as ours do.
fn bevy_curve(
    name: &str,
    knots: &[bevy_math::Vec3],
    segments: usize,
) -> bevy_math::cubic_splines::CubicCurve<bevy_math::Vec3> {
    let bevy_curve = if name == "bspline" {
        CubicBSpline::new(knots.to_vec())
            .to_curve()
            .expect("enough knots")
    } else {
        // Bevy mirrors the end points: m knots give m − 1 segments, so drop the outer two.
        CubicCardinalSpline::new_catmull_rom(knots[1..knots.len() - 1].to_vec())
            .to_curve()
            .expect("enough knots")
    };
    assert_eq!(
        bevy_curve.segments().len(),
        segments,
        "bevy makes the same segments"
    );
    bevy_curve
}

/// The `splines` crate's Catmull-Rom spline of `knots`, for Catmull-Rom at up to 100 000 segments
/// only (it is about 30× slower than the others).
fn splines_spline(
    name: &str,
    n: u64,
    knots: &[bevy_math::Vec3],
) -> Option<splines::Spline<f32, glam_for_splines::Vec3>> {
    // Key k at t = k; Catmull-Rom needs a key on each side, so segment i runs from key i + 1.
    (name == "catmull-rom" && n <= 100_000).then(|| {
        splines::Spline::from_vec(
            knots
                .iter()
                .enumerate()
                .map(|(k, p)| {
                    let p = glam_for_splines::Vec3::new(p.x, p.y, p.z);
                    splines::Key::new(k as f32, p, splines::Interpolation::CatmullRom)
                })
                .collect(),
        )
    })
}

/// A peer: its name and what writes its vertices into a `Vec`.
type Peer<'a> = (&'static str, Box<dyn FnMut(&mut Vec<Vertex>) + 'a>);

/// The rows of every peer for `basis` at `n` segments.
pub fn rows(
    gpu: &Headless,
    name: &'static str,
    basis: &Basis,
    n: u64,
    runs: usize,
) -> Result<Vec<Row>, GpuError> {
    let curve = workload(basis, n);
    let beziers = curve_to_beziers(&curve).expect("the workload is valid");
    let knots: Vec<bevy_math::Vec3> = curve
        .knots
        .iter()
        .map(|k| bevy_math::Vec3::new(k.x as f32, k.y as f32, k.z as f32))
        .collect();
    let segments = n as usize;
    let bevy_curve = bevy_curve(name, &knots, segments);
    let lyon = lyon_segments(&beziers);
    let kurbo = kurbo_segments(&beziers);
    let spline = splines_spline(name, n, &knots);
    let mut peers: Vec<Peer<'_>> = vec![
        (
            "bevy",
            Box::new(|out: &mut Vec<Vertex>| {
                let segs = bevy_curve.segments();
                sample(out, segments, |i, t| {
                    (
                        segs[i].position(t).to_array(),
                        segs[i].velocity(t).to_array(),
                    )
                })
            }),
        ),
        (
            "lyon_geom",
            Box::new(|out: &mut Vec<Vertex>| {
                sample(out, segments, |i, t| {
                    let (p, d) = (lyon[i].sample(t), lyon[i].derivative(t));
                    ([p.x, p.y, 0.0], [d.x, d.y, 0.0])
                })
            }),
        ),
        (
            "kurbo",
            Box::new(|out: &mut Vec<Vertex>| {
                sample(out, segments, |i, t| {
                    let (p, d) = (kurbo[i].eval(t as f64), kurbo[i].deriv().eval(t as f64));
                    ([p.x as f32, p.y as f32, 0.0], [d.x as f32, d.y as f32, 0.0])
                })
            }),
        ),
    ];
    if let Some(spline) = &spline {
        peers.push((
            "splines",
            Box::new(move |out: &mut Vec<Vertex>| {
                sample(out, segments, |i, t| {
                    let p = spline
                        .clamped_sample(i as f32 + 1.0 + t)
                        .unwrap_or_default();
                    (p.to_array(), [0.0; 3])
                })
            }),
        ));
    }
    measure(gpu, &mut peers, name, n, runs)
}

/// Times each peer into host memory and `+upload`, delivering its vertices into a wgpu buffer
/// as a wgpu app would.
fn measure(
    gpu: &Headless,
    peers: &mut [Peer<'_>],
    name: &'static str,
    n: u64,
    runs: usize,
) -> Result<Vec<Row>, GpuError> {
    let segments = n as usize;
    let mut out: Vec<Vertex> = Vec::with_capacity(segments * SAMPLES as usize + 1);
    let bytes = (segments * SAMPLES as usize + 1) * Vertex::SIZE;
    let target = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("matspline bench peer upload"),
        size: bytes as u64,
        usage: wgpu::BufferUsages::VERTEX
            | wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut rows = Vec::new();
    for (peer, f) in peers {
        let host = time(runs, || {
            f(&mut out);
            std::hint::black_box(&out);
        });
        rows.push(row(peer, name, n, host, "wall"));
        let mut failure = None;
        let upload = time(runs, || {
            f(&mut out);
            // What a wgpu app does with CPU-made vertices: copy them into its buffer and submit.
            gpu.queue
                .write_buffer(&target, 0, bytemuck::cast_slice(&out));
            gpu.queue.submit([]);
            if let Err(e) = gpu.device.poll(wgpu::PollType::wait_indefinitely()) {
                failure = Some(GpuError::Poll(e.to_string()));
            }
        });
        if let Some(e) = failure {
            return Err(e);
        }
        rows.push(row(&format!("{peer}+upload"), name, n, upload, "wall"));
    }
    Ok(rows)
}

/// The adaptive peers: `lyon_geom`'s `CubicBezierSegment::for_each_flattened` and `kurbo::flatten`
/// on our exact Bézier conversion of `curve`, at the same tolerance, collecting the points (2D:
/// 8 bytes a point for lyon's `f32`, 16 for kurbo's `f64`). One thread, host memory.
pub fn flatten_rows(
    name: &'static str,
    curve: &matspline::Curve,
    tolerance: f64,
    runs: usize,
) -> Vec<Row> {
    use crate::adaptive_row;
    let beziers = curve_to_beziers(curve).expect("the workload is valid");
    let n = beziers.len() as u64;
    let lyon = lyon_segments(&beziers);
    let mut path = kurbo::BezPath::new();
    for (k, b) in beziers.iter().enumerate() {
        let p = |i: usize| kurbo::Point::new(b[i].x, b[i].y);
        if k == 0 {
            path.move_to(p(0));
        }
        path.curve_to(p(1), p(2), p(3));
    }
    let mut points: Vec<lyon_geom::Point<f32>> = Vec::new();
    let t_lyon = time(runs, || {
        points.clear();
        points.push(lyon[0].from);
        for seg in &lyon {
            seg.for_each_flattened(tolerance as f32, &mut |line| points.push(line.to));
        }
        std::hint::black_box(&points);
    });
    let lyon_count = points.len() as u64;
    let mut kpoints: Vec<kurbo::Point> = Vec::new();
    let t_kurbo = time(runs, || {
        kpoints.clear();
        kurbo::flatten(&path, tolerance, |el| match el {
            kurbo::PathEl::MoveTo(p) | kurbo::PathEl::LineTo(p) => kpoints.push(p),
            _ => {}
        });
        std::hint::black_box(&kpoints);
    });
    vec![
        adaptive_row(
            "lyon_geom-flatten",
            name,
            n,
            tolerance,
            lyon_count,
            8,
            t_lyon,
        ),
        adaptive_row(
            "kurbo-flatten",
            name,
            n,
            tolerance,
            kpoints.len() as u64,
            16,
            t_kurbo,
        ),
    ]
}
