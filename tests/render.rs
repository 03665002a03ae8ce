//! Pictures on lavapipe: golden images compared perceptually, and ink where the CPU reference puts
//! the curve (bad scene files are the command line's tests: `crates/cli/tests/pictures_cli.rs`).
//!
//! Golden images live in `assets/golden/` and are compared by [`common::golden`] (NVIDIA's FLIP,
//! mean error below [`common::FLIP_MEAN`]). `MATSPLINE_BLESS=1 cargo test --test render` rewrites
//! the references.

mod common;

/// The memo's Figure 1, as `matspline figure1` draws it.
use matspline::render::figure1;

use glam::{DVec2, DVec4};
use matspline::render::{LineStyle, Panel, Picture, PlotCurve};
use matspline::render::{Renderer, RendererOptions};
use matspline::spline::reference;
use matspline::{Basis, Curve, Ends};
use std::path::Path;
use std::sync::OnceLock;

fn renderer() -> Option<(&'static common::Gpu, &'static Renderer)> {
    static RENDERER: OnceLock<Renderer> = OnceLock::new();
    let gpu = common::gpu()?;
    let r = RENDERER.get_or_init(|| {
        Renderer::new(
            &gpu.headless.device,
            &gpu.tessellator,
            RendererOptions::png(),
        )
        .expect("pipelines")
    });
    Some((gpu, r))
}

fn render(picture: &Picture) -> Option<image::RgbaImage> {
    let (gpu, r) = renderer()?;
    Some(
        r.render_image(&gpu.headless.device, &gpu.headless.queue, picture)
            .expect("renders"),
    )
}

#[test]
fn figure1_matches_its_golden_image() {
    if let Some(img) = render(&figure1::picture(600, 450)) {
        common::golden("figure1-600x450", &img);
    }
}

#[test]
fn example_scenes_match_their_golden_images() {
    for name in ["bias", "closed-and-bezier", "per-knot-tcb"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets/scenes")
            .join(format!("{name}.json"));
        let picture = matspline::render::scene::load(&path).expect("the example scenes load");
        if let Some(img) = render(&picture) {
            common::golden(name, &img);
        }
    }
}

/// The golden comparison itself must be able to fail: a picture with its curves moved by a few
/// pixels is far over the threshold.
#[test]
fn golden_comparison_detects_a_shifted_curve() {
    // Moving the middle knot by 0.03 moves the curve by up to 2 pixels.
    let pic = |dy: f64| {
        let mut p = one_curve_picture(Basis::catmull_rom(), 3.0);
        p.panels[0].curves[0].curve.knots[3].y += dy;
        p
    };
    let Some(a) = render(&pic(0.0)) else { return };
    for dy in [0.01, 0.03, 0.1] {
        let b = render(&pic(dy)).unwrap();
        let mean = common::flip_mean(&a, &b);
        eprintln!("knot moved by {dy}: mean FLIP {mean}");
        if dy >= 0.03 {
            assert!(
                mean > common::FLIP_MEAN,
                "a curve moved by {dy} scored only {mean}"
            );
        }
    }
    assert!(common::flip_mean(&a, &a) < 1e-6);
}

fn wavy_knots() -> Vec<DVec4> {
    [
        (0.0, 0.0),
        (1.0, 2.0),
        (2.0, -1.0),
        (3.5, 1.5),
        (4.0, 0.2),
        (6.0, 1.0),
        (6.5, -0.5),
    ]
    .iter()
    .map(|&(x, y)| DVec4::new(x, y, 0.0, 1.0))
    .collect()
}

fn one_curve_picture(basis: Basis, width: f32) -> Picture {
    Picture {
        width: 480,
        height: 320,
        background: [1.0; 4],
        samples: 24,
        tolerance: None,
        panels: vec![Panel {
            rect: [0.0, 0.0, 480.0, 320.0],
            title: None,
            curves: vec![PlotCurve {
                curve: Curve::new(wavy_knots(), basis, Ends::Pinned),
                style: LineStyle {
                    colour: [0.0, 0.0, 0.0, 1.0],
                    width,
                    dash: Vec::new(),
                },
                label: None,
            }],
            show_knots: false,
            show_polygon: false,
            frame: false,
            ui_scale: 1.0,
        }],
    }
}

/// Ink lies where the CPU reference puts the curve, and nowhere else: every reference point has a
/// dark pixel within a pixel of it, and every dark pixel is within half the line width (plus a
/// pixel of anti-aliasing) of the densely sampled reference curve.
#[test]
fn ink_lies_on_the_reference_curve() {
    for basis in [
        Basis::catmull_rom(),
        Basis::bspline(),
        Basis::tspline(0.2, 0.8).unwrap(),
    ] {
        let width = 3.0;
        let picture = one_curve_picture(basis, width);
        let Some(img) = render(&picture) else { return };
        let view = picture.panels[0].view().unwrap();
        let curve = &picture.panels[0].curves[0].curve;
        let points: Vec<DVec2> = reference::uniform(curve, 200)
            .unwrap()
            .map(|v| view.to_pixel(v.position.truncate().truncate()))
            .collect();
        let dark = |x: i64, y: i64| {
            x >= 0
                && y >= 0
                && (x as u32) < img.width()
                && (y as u32) < img.height()
                && img.get_pixel(x as u32, y as u32)[0] < 100
        };
        for p in points.iter().step_by(37) {
            // Pixel (x, y) covers [x, x + 1) × [y, y + 1); its centre is (x + 0.5, y + 0.5).
            let (cx, cy) = (p.x.floor() as i64, p.y.floor() as i64);
            let found = (-1..=1).any(|dy| (-1..=1).any(|dx| dark(cx + dx, cy + dy)));
            assert!(found, "{basis}: no ink near the reference point {p}");
        }
        let mut inked = 0;
        for (x, y, px) in img.enumerate_pixels() {
            if px[0] >= 100 {
                continue;
            }
            inked += 1;
            let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
            let nearest = points
                .iter()
                .map(|p| p.distance(c))
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest <= 0.5 * width as f64 + 1.0,
                "{basis}: ink at ({x}, {y}) is {nearest:.2} px from the curve"
            );
        }
        assert!(inked > 500, "{basis}: only {inked} dark pixels");
    }
}

/// Dashes have equal arc length wherever the curve is fast or slow: along a dashed line the runs
/// of ink are as long as the pattern says.
#[test]
fn dashes_are_measured_in_arc_length() {
    // A Ease spline is very slow near its knots and fast between them.
    let mut picture = one_curve_picture(Basis::ease(), 2.0);
    picture.panels[0].curves[0].curve.knots = [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 0.0)]
        .iter()
        .map(|&(x, y)| DVec4::new(x, y, 0.0, 1.0))
        .collect();
    picture.panels[0].curves[0].style.dash = vec![10.0, 10.0];
    let Some(img) = render(&picture) else { return };
    // The line is horizontal through the middle; measure runs of ink on its row.
    let view = picture.panels[0].view().unwrap();
    let y = view.to_pixel(DVec2::ZERO).y.floor() as u32;
    let (x0, x1) = (
        view.to_pixel(DVec2::ZERO).x as u32 + 3,
        view.to_pixel(DVec2::new(3.0, 0.0)).x as u32 - 3,
    );
    let mut runs = Vec::new();
    let mut run = 0;
    for x in x0..x1 {
        if img.get_pixel(x, y)[0] < 128 {
            run += 1;
        } else if run > 0 {
            runs.push(run);
            run = 0;
        }
    }
    assert!(runs.len() > 10, "{runs:?}");
    for r in &runs[1..runs.len() - 1] {
        assert!((9..=11).contains(r), "dash of {r} px, want 10: {runs:?}");
    }
}

/// Figure 1 tessellated adaptively to a tenth of a pixel looks like the uniformly sampled golden
/// image: the tolerance, in pixels through each panel's view, is tight enough to be invisible.
#[test]
fn adaptive_figure1_matches_the_uniform_golden_image() {
    let mut picture = figure1::picture(600, 450);
    picture.tolerance = Some(0.1);
    if let Some(img) = render(&picture) {
        common::golden("figure1-600x450", &img);
    }
}

/// The renderer and its prepared pictures are `Send + Sync` (checked at compile time).
#[test]
fn the_renderer_is_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<matspline::render::Renderer>();
    check::<matspline::render::Prepared>();
}

/// A picture of two curves, the second moved by `dy` where `moved`.
fn two_curve_picture(tolerance: Option<f32>, dy: f64) -> Picture {
    let mut picture = one_curve_picture(Basis::catmull_rom(), 3.0);
    picture.tolerance = tolerance;
    let mut second = picture.panels[0].curves[0].clone();
    second.curve = Curve::new(
        wavy_knots()
            .iter()
            .map(|k| *k + DVec4::new(0.3, 1.0 + dy * (0.7 * k.x).sin(), 0.0, 0.0))
            .collect(),
        Basis::bspline(),
        Ends::Open,
    );
    picture.panels[0].curves.push(second);
    picture.panels[0].rect = [0.0, 0.0, 480.0, 320.0];
    picture
}

/// Every knot of a picture, curve after curve (panel after panel).
fn picture_knots(picture: &Picture) -> Vec<DVec4> {
    picture
        .panels
        .iter()
        .flat_map(|p| &p.curves)
        .flat_map(|c| c.curve.knots.clone())
        .collect()
}

/// A prepared picture whose knots are rewritten (whole, per curve, per range, or recorded into an
/// encoder) tessellates exactly as a picture prepared from the moved knots does, and draws as the
/// picture did when moved back, without preparing it again; bad writes are refused and leave it
/// as it was.
#[test]
fn a_prepared_picture_moves_like_one_prepared_at_its_new_knots() {
    use matspline::render::RenderError;
    let Some((gpu, r)) = renderer() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let still = two_curve_picture(None, 0.0);
    let moved = two_curve_picture(None, 0.8);
    // The tessellated curves (world coordinates) of a prepared picture after its compute work.
    let vertices = |p: &matspline::render::Prepared| {
        let mut encoder = device.create_command_encoder(&Default::default());
        r.encode(&mut encoder, p);
        queue.submit([encoder.finish()]);
        p.curves().unwrap().read_vertices(device, queue).unwrap()
    };
    let mut prepared = r.prepare(device, queue, &still).unwrap();
    let want_still = r.image(device, queue, &mut prepared).unwrap();
    let still_vertices = vertices(&prepared);
    // A picture prepared at the moved knots fits its view to them: compare the curves, and the
    // pixels of a picture moved and moved back (the view stays as prepared).
    let want_moved = vertices(&r.prepare(device, queue, &moved).unwrap());
    assert!(still_vertices != want_moved, "the move must show");
    let knots = picture_knots(&moved);

    // Whole.
    prepared.write_knots(queue, &knots).unwrap();
    assert!(vertices(&prepared) == want_moved);
    assert!(r.image(device, queue, &mut prepared).unwrap() != want_still);
    // Per curve: curve 1 back where it was.
    let back = &still.panels[0].curves[1].curve.knots;
    prepared.write_curve_knots(queue, 1, back).unwrap();
    let one = prepared.curves().unwrap().curve_ranges().unwrap()[1].clone();
    let one = one.start as usize..one.end as usize;
    let v = vertices(&prepared);
    assert!(v[one.clone()] == still_vertices[one.clone()]);
    assert!(v[..one.start] == want_moved[..one.start]);
    // Per range, across the two curves' boundary, in f32: moved again.
    let f32_knots: Vec<glam::Vec4> = knots.iter().map(|k| k.as_vec4()).collect();
    prepared
        .write_knot_range(queue, 5, &f32_knots[5..])
        .unwrap();
    assert!(vertices(&prepared) == want_moved);
    // Recorded into an encoder through a staging belt, ordered before the frame's work.
    let still_knots = picture_knots(&still);
    let mut belt = matspline::wgpu::util::StagingBelt::new(device.clone(), 1 << 12);
    let mut encoder = device.create_command_encoder(&Default::default());
    prepared
        .encode_knot_range(&mut encoder, &mut belt, 0, &still_knots)
        .unwrap();
    belt.finish();
    queue.submit([encoder.finish()]);
    belt.recall();
    assert!(r.image(device, queue, &mut prepared).unwrap() == want_still);

    // Refused: wrong counts, knots outside the batch, NaN, a curve that is not there. Nothing
    // of a refused write lands.
    let gpu_err = |e| matches!(e, Err(RenderError::Gpu(_)));
    assert!(gpu_err(prepared.write_knots(queue, &knots[1..])));
    assert!(gpu_err(prepared.write_curve_knots(queue, 0, &knots)));
    assert!(gpu_err(prepared.write_curve_knots(queue, 2, &knots[..4])));
    assert!(gpu_err(prepared.write_knot_range(
        queue,
        knots.len(),
        &knots[..1]
    )));
    let mut nan = knots.clone();
    nan[9].y = f64::NAN;
    assert!(matches!(
        prepared.write_knots(queue, &nan),
        Err(RenderError::Gpu(matspline::GpuError::KnotNotFinite {
            knot: 9,
            ..
        }))
    ));
    assert!(r.image(device, queue, &mut prepared).unwrap() == want_still);

    // Sampled uniformly, a picture holds its vertices exactly: nothing to grow.
    assert!(matches!(
        r.grow(device, queue, &mut prepared, 1 << 20),
        Err(RenderError::Gpu(matspline::GpuError::NotAdaptive(_)))
    ));
}

/// A picture drawn to a pixel tolerance moves too: its curves are tessellated again on the GPU at
/// their new knots and the lines follow the GPU's own draws, so a prepared picture moved draws
/// exactly as one prepared at the moved knots (a large frame curve keeps the two views the same).
/// A move that needs more vertices than the picture was prepared with draws the curves that fit
/// and reports the overflow in the status, until the picture grows (`image` grows it itself).
#[test]
fn an_adaptive_picture_moves_and_grows_to_what_its_new_knots_need() {
    let Some((gpu, r)) = renderer() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let framed = |dy: f64| {
        let mut picture = two_curve_picture(Some(0.05), dy);
        let mut frame = picture.panels[0].curves[0].clone();
        frame.curve = Curve::new(
            [(-4.0, -8.0), (14.0, -8.0), (14.0, 10.0), (-4.0, 10.0)]
                .iter()
                .map(|&(x, y)| DVec4::new(x, y, 0.0, 1.0))
                .collect(),
            Basis::bspline(),
            Ends::Open,
        );
        picture.panels[0].curves.insert(0, frame);
        picture
    };
    let (still, moved) = (framed(0.0), framed(6.0));
    let mut prepared = r.prepare(device, queue, &still).unwrap();
    assert!(prepared.curves().is_some_and(|c| c.is_adaptive()));
    let want_still = r.image(device, queue, &mut prepared).unwrap();
    let mut fresh = r.prepare(device, queue, &moved).unwrap();
    let want_moved = r.image(device, queue, &mut fresh).unwrap();
    assert!(want_moved != want_still, "the move must show");
    let fresh_curves = fresh.curves().unwrap();
    let needed = fresh_curves.capacity();
    let prepared_for = prepared.curves().unwrap().capacity();
    assert!(
        needed > prepared_for,
        "the move must need more vertices than the picture was prepared with: {needed} vs {prepared_for}"
    );

    // An app's frame after the move: the status reports the overflow; the curves that fit are
    // tessellated at their new knots, exactly as in the picture prepared at them.
    prepared.write_knots(queue, &picture_knots(&moved)).unwrap();
    let mut encoder = device.create_command_encoder(&Default::default());
    r.encode(&mut encoder, &prepared);
    queue.submit([encoder.finish()]);
    let curves = prepared.curves().unwrap();
    let status = curves.read_status(device, queue).unwrap();
    assert!(status.overflowed());
    assert_eq!(status.needed, needed);
    let want_draws = fresh_curves.read_curve_draws(device, queue).unwrap();
    let draws = curves.read_curve_draws(device, queue).unwrap();
    let fitted = status.drawn_curves as usize;
    assert!(fitted < draws.len());
    assert_eq!(draws[..fitted], want_draws[..fitted]);
    assert!(draws[fitted..].iter().all(|d| d.vertex_count == 0));

    // Drawn as an image: grown to fit, then the same pixels as the picture prepared moved.
    assert!(r.image(device, queue, &mut prepared).unwrap() == want_moved);
    let curves = prepared.curves().unwrap();
    assert!(curves.capacity() >= needed);
    assert_eq!(curves.read_curve_draws(device, queue).unwrap(), want_draws);
    // Moved back, in pieces: the picture as prepared.
    let back = picture_knots(&still);
    prepared.write_knot_range(queue, 0, &back[..6]).unwrap();
    prepared.write_knot_range(queue, 6, &back[6..]).unwrap();
    assert!(r.image(device, queue, &mut prepared).unwrap() == want_still);
}
