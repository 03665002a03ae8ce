//! Thick strokes on lavapipe: no pinholes at their joints, and no pixel blended twice.
//!
//! The line shader draws one capsule per segment and leaves each pixel to the segment nearest to
//! it among its neighbours, so that a joint is drawn once. If the two pieces of a joint decide
//! that tie differently, a pixel near the joint is dropped by both (a hole) or kept by both (a
//! pixel blended twice). These tests draw thick strokes (2 to 16 px wide; sharp bends up to
//! hairpins, gentle ones, polylines and tessellated curves, in many orientations so that rounding
//! varies) at 1× and 4× multisampling, and compare every pixel with the stroke's exact outline,
//! computed on the CPU in f64 from the vertices the renderer draws: the reference tessellation,
//! mapped to pixels and thinned exactly as `prep` in `shaders/lines.wgsl` does (in f32).
//!
//! - Opaque: every pixel centre farther than [`MARGIN`] inside the outline is ink (0 holes), in
//!   the renderer's own image and in an app's pass whose viewport puts the picture at a whole or
//!   a fractional pixel offset.
//! - Half transparent: every pixel inside is one coverage of the colour (neither background nor
//!   twice blended), and no pixel anywhere is darker than one coverage, except where the stroke
//!   overlaps itself through pieces that are not neighbours (a curve turning tighter than its
//!   half width, or crossing itself), which the renderer documents as drawn once per piece; the
//!   polylines are laid out so that this never happens, and the curves count those pixels.

mod common;

use glam::{DVec2, DVec4};
use matspline::render::{LineStyle, Panel, Picture, PlotCurve, Renderer, RendererOptions, View};
use matspline::spline::reference;
use matspline::{Basis, Curve, Ends};

/// How far inside the outline (in pixels) a pixel centre must be to count as inside. The shader's
/// coverage is 1 from half a pixel inside its edge; the rest is slack for the difference between
/// the vertices here and on the GPU: the GPU's f32 positions are within a few thousandths of a
/// pixel of the f64 reference (`tests/gpu.rs` holds them to it), and where the two disagree on
/// thinning a vertex that is less than a quarter pixel from the previous one, the polyline moves
/// by less than that quarter pixel.
const MARGIN: f64 = 0.75;

/// The widths drawn, in pixels.
const WIDTHS: [f32; 12] = [
    2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 12.0, 14.0, 16.0,
];

/// The canvas: a grid of panels, one shape in each.
const COLUMNS: usize = 4;
const ROWS: usize = 3;
const PANEL: (f32, f32) = (180.0, 160.0);

/// A deterministic sequence in [0, 1), so that every run draws the same orientations.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn rotate(points: &[DVec2], angle: f64, shift: DVec2) -> Vec<DVec2> {
    let r = DVec2::from_angle(angle);
    points.iter().map(|&p| r.rotate(p) + shift).collect()
}

fn knots(points: &[DVec2]) -> Vec<DVec4> {
    points
        .iter()
        .map(|p| DVec4::new(p.x, p.y, 0.0, 1.0))
        .collect()
}

/// A Catmull-Rom curve drawn with one sample per segment is exactly the polyline through its
/// knots: a repeated first and last knot make it start and end at the polyline's ends.
fn polyline(points: &[DVec2]) -> Curve {
    let mut k = vec![points[0]];
    k.extend_from_slice(points);
    k.push(points[points.len() - 1]);
    Curve::new(knots(&k), Basis::catmull_rom(), Ends::Open)
}

/// A polyline that turns by `turn` degrees at each of its `joints` joints, alternating left and
/// right, with arms `arm` long (after the first, which is one unit).
fn zigzag(turn: f64, joints: usize, arm: f64) -> Vec<DVec2> {
    let mut points = vec![DVec2::ZERO];
    let mut heading: f64 = 0.0;
    for j in 0..=joints {
        let len = if j == 0 { 1.0 } else { arm };
        let p = points[j] + len * DVec2::from_angle(heading);
        points.push(p);
        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
        heading += sign * turn.to_radians();
    }
    points
}

/// A spiral of `n` short segments turning `turn` degrees each: a tessellated arc, as a polyline.
fn arc(n: usize, turn: f64) -> Vec<DVec2> {
    let mut points = vec![DVec2::ZERO];
    let mut heading: f64 = 0.0;
    for j in 0..n {
        let p = points[j] + (1.0 + 0.01 * j as f64) * DVec2::from_angle(heading);
        points.push(p);
        heading += turn.to_radians();
    }
    points
}

/// Twelve polylines: single joints from gentle to hairpins, zigzags and an arc. No two pieces
/// that are not neighbours come within a stroke's width of each other.
fn polylines(rng: &mut Lcg) -> Vec<Curve> {
    let mut shapes: Vec<Vec<DVec2>> = [30.0, 90.0, 135.0, 150.0, 160.0, 170.0, 175.0, 179.0]
        .iter()
        .map(|&turn| zigzag(turn, 1, 0.55 + 0.5 * rng.next()))
        .collect();
    shapes.push(zigzag(100.0, 4, 0.9));
    shapes.push(zigzag(60.0, 5, 0.7));
    shapes.push(zigzag(120.0, 3, 1.0));
    shapes.push(arc(40, 8.0));
    shapes
        .iter()
        .map(|s| {
            let shift = DVec2::new(rng.next(), rng.next()) * 3.0;
            polyline(&rotate(s, rng.next() * std::f64::consts::TAU, shift))
        })
        .collect()
}

/// Twelve tessellated curves of several bases: gentle waves, sharp bends at knots, hairpins,
/// a loop that crosses itself and a closed curve.
fn curves(rng: &mut Lcg) -> Vec<Curve> {
    let p = |v: &[(f64, f64)]| v.iter().map(|&(x, y)| DVec2::new(x, y)).collect::<Vec<_>>();
    let wave = p(&[
        (0.0, 0.0),
        (1.0, 2.0),
        (2.0, -1.0),
        (3.5, 1.5),
        (4.0, 0.2),
        (6.0, 1.0),
        (6.5, -0.5),
    ]);
    let sharp = p(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.1), (1.0, 0.4), (0.0, 0.5)]);
    let vee = p(&[
        (0.0, 0.0),
        (0.5, 1.0),
        (1.0, 2.0),
        (1.5, 0.0),
        (2.0, 2.0),
        (2.5, 1.0),
    ]);
    let hairpin = p(&[(0.0, 0.0), (2.0, 0.0), (2.2, 0.05), (2.0, 0.1), (0.0, 0.1)]);
    let looped = p(&[
        (0.0, 0.0),
        (2.0, 0.0),
        (2.0, 1.0),
        (1.0, 1.0),
        (1.0, -1.0),
        (1.5, -2.0),
    ]);
    let ring = p(&[
        (1.0, 0.0),
        (0.7, 0.7),
        (0.0, 1.0),
        (-0.7, 0.7),
        (-1.0, 0.0),
        (-0.7, -0.7),
        (0.0, -1.0),
        (0.7, -0.7),
    ]);
    let shapes: Vec<(Vec<DVec2>, Basis, Ends)> = vec![
        (wave.clone(), Basis::catmull_rom(), Ends::Pinned),
        (wave.clone(), Basis::bspline(), Ends::Pinned),
        (wave, Basis::cardinal(0.1).unwrap(), Ends::Pinned),
        (sharp.clone(), Basis::catmull_rom(), Ends::Pinned),
        (sharp, Basis::tspline(0.3, 0.9).unwrap(), Ends::Pinned),
        (vee.clone(), Basis::catmull_rom(), Ends::Pinned),
        (vee, Basis::cardinal(0.9).unwrap(), Ends::Pinned),
        (hairpin.clone(), Basis::catmull_rom(), Ends::Pinned),
        (hairpin, Basis::bspline(), Ends::Pinned),
        (looped.clone(), Basis::catmull_rom(), Ends::Pinned),
        (looped, Basis::bspline(), Ends::Pinned),
        (ring, Basis::bspline(), Ends::Closed),
    ];
    shapes
        .into_iter()
        .map(|(s, basis, ends)| {
            let shift = DVec2::new(rng.next(), rng.next()) * 3.0;
            let s = rotate(&s, rng.next() * std::f64::consts::TAU, shift);
            Curve::new(knots(&s), basis, ends)
        })
        .collect()
}

/// The shapes in a grid of panels, all stroked alike.
fn picture(shapes: &[Curve], samples: u32, width: f32, colour: [f32; 4]) -> Picture {
    let panels = shapes
        .iter()
        .enumerate()
        .map(|(n, curve)| Panel {
            rect: [
                (n % COLUMNS) as f32 * PANEL.0,
                (n / COLUMNS) as f32 * PANEL.1,
                PANEL.0,
                PANEL.1,
            ],
            title: None,
            curves: vec![PlotCurve {
                curve: curve.clone(),
                style: LineStyle {
                    colour,
                    width,
                    dash: Vec::new(),
                },
                label: None,
            }],
            show_knots: false,
            show_polygon: false,
            frame: false,
            ui_scale: 1.0,
        })
        .collect();
    Picture {
        width: (COLUMNS as f32 * PANEL.0) as u32,
        height: (ROWS as f32 * PANEL.1) as u32,
        background: [1.0; 4],
        samples,
        tolerance: None,
        panels,
    }
}

/// The polyline the renderer draws for `curve` in `view`: the tessellated vertices mapped to
/// pixels in f32 with the renderer's transform, less those closer than a quarter pixel to the
/// previous kept one (the last is always kept), as `prep` in `shaders/lines.wgsl` does.
fn drawn_polyline(curve: &Curve, samples: u32, view: &View) -> Vec<DVec2> {
    let t = [
        view.scale as f32,
        -view.scale as f32,
        view.offset.x as f32,
        view.offset.y as f32,
    ];
    let vertices: Vec<[f32; 2]> = reference::uniform(curve, samples)
        .expect("the shapes tessellate")
        .map(|v| {
            let (x, y) = (v.position.x as f32, v.position.y as f32);
            [x * t[0] + t[2], y * t[1] + t[3]]
        })
        .collect();
    let mut kept: Vec<[f32; 2]> = Vec::new();
    for (k, &p) in vertices.iter().enumerate() {
        if let Some(&last) = kept.last() {
            let d = ((p[0] - last[0]).powi(2) + (p[1] - last[1]).powi(2)).sqrt();
            if d < 0.25 && k + 1 != vertices.len() {
                continue;
            }
        }
        kept.push(p);
    }
    kept.iter()
        .map(|p| DVec2::new(p[0] as f64, p[1] as f64))
        .collect()
}

fn segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let l2 = ab.length_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + t * ab)
}

/// What the CPU knows of each pixel of a picture: whether its centre lies inside a stroke's
/// outline by [`MARGIN`], and whether the stroke overlaps itself there through pieces that are
/// not neighbours (two local minima of the distance along the polyline, both near enough to
/// draw the pixel).
struct Outline {
    width: u32,
    height: u32,
    inside: Vec<bool>,
    self_overlap: Vec<bool>,
}

impl Outline {
    /// The picture drawn 1:1 into an image of its own size.
    fn of(picture: &Picture) -> Outline {
        Outline::new(picture, (picture.width, picture.height), DVec2::ZERO)
    }

    /// The picture drawn 1:1 into an image of `size`, its origin at `shift` (pixels).
    fn new(picture: &Picture, size: (u32, u32), shift: DVec2) -> Outline {
        let (w, h) = (size.0 as usize, size.1 as usize);
        let mut inside = vec![false; w * h];
        // Per pixel, the first and last piece whose distance is a local minimum.
        let mut minima: Vec<Option<(usize, usize)>> = vec![None; w * h];
        for panel in &picture.panels {
            let view = panel.view().expect("the shapes have views");
            for pc in &panel.curves {
                let half = 0.5 * pc.style.width as f64;
                let line: Vec<DVec2> = drawn_polyline(&pc.curve, picture.samples, &view)
                    .iter()
                    .map(|&p| p + shift)
                    .collect();
                let pieces = line.len() - 1;
                let dist = |k: usize, c: DVec2| segment_distance(c, line[k], line[k + 1]);
                for k in 0..pieces {
                    let (a, b) = (line[k], line[k + 1]);
                    let reach = half + 2.0;
                    let lo = (a.min(b) - reach).max(DVec2::ZERO).floor();
                    let hi = (a.max(b) + reach)
                        .min(DVec2::new(w as f64, h as f64))
                        .ceil();
                    for y in lo.y as usize..hi.y as usize {
                        for x in lo.x as usize..hi.x as usize {
                            let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                            let d = dist(k, c);
                            let i = y * w + x;
                            inside[i] |= d < half - MARGIN;
                            // Loosely a local minimum (near-ties count, so that f32 rounding
                            // on the GPU cannot make one the CPU does not see), near enough
                            // for the pixel to get coverage.
                            let below = |j: usize| d <= dist(j, c) + 1e-3;
                            let local =
                                (k == 0 || below(k - 1)) && (k + 1 == pieces || below(k + 1));
                            if local && d < half + 0.5 + 1e-3 {
                                minima[i] = Some(match minima[i] {
                                    None => (k, k),
                                    Some((f, l)) => (f.min(k), l.max(k)),
                                });
                            }
                        }
                    }
                }
            }
        }
        Outline {
            width: size.0,
            height: size.1,
            inside,
            self_overlap: minima
                .iter()
                .map(|m| m.is_some_and(|(f, l)| l >= f + 2))
                .collect(),
        }
    }

    fn at(&self, x: u32, y: u32) -> usize {
        (y * self.width + x) as usize
    }

    /// The pixels inside the outline that are not fully inked with opaque black, and how many
    /// pixels are inside.
    fn holes(&self, img: &image::RgbaImage) -> (usize, usize) {
        assert_eq!(img.dimensions(), (self.width, self.height));
        let (mut inside, mut holes) = (0, 0);
        for (x, y, px) in img.enumerate_pixels() {
            if self.inside[self.at(x, y)] {
                inside += 1;
                if px[0] > 2 {
                    holes += 1;
                    if holes <= 3 {
                        eprintln!("  hole at ({x}, {y}): {px:?}");
                    }
                }
            }
        }
        (holes, inside)
    }
}

/// One renderer per sample count, on the shared device.
fn renderers() -> Option<(&'static common::Gpu, Vec<(u32, Renderer)>)> {
    let gpu = common::gpu()?;
    let renderers = [1, 4]
        .into_iter()
        .map(|samples| {
            let options =
                RendererOptions::new(wgpu::TextureFormat::Rgba8Unorm).with_sample_count(samples);
            let r =
                Renderer::new(&gpu.headless.device, &gpu.tessellator, options).expect("pipelines");
            (samples, r)
        })
        .collect();
    Some((gpu, renderers))
}

fn render(gpu: &common::Gpu, r: &Renderer, picture: &Picture) -> image::RgbaImage {
    r.render_image(&gpu.headless.device, &gpu.headless.queue, picture)
        .expect("renders")
}

/// The sets of shapes, each in three orientations, and how many samples per segment each is
/// tessellated with.
fn shape_sets() -> Vec<(String, Vec<Curve>, u32)> {
    let mut sets = Vec::new();
    for seed in [20, 21, 22] {
        let mut rng = Lcg(seed);
        sets.push((format!("polylines {seed}"), polylines(&mut rng), 1));
        sets.push((format!("curves {seed}"), curves(&mut rng), 16));
    }
    sets
}

/// Opaque black on white: every pixel centre inside the outline is fully inked.
#[test]
fn thick_strokes_have_no_holes() {
    let Some((gpu, renderers)) = renderers() else {
        return;
    };
    let mut holes_total = 0;
    let mut inside_total = 0;
    for (set, shapes, samples) in shape_sets() {
        for width in WIDTHS {
            let picture = picture(&shapes, samples, width, [0.0, 0.0, 0.0, 1.0]);
            let outline = Outline::of(&picture);
            for (msaa, r) in &renderers {
                let (holes, inside) = outline.holes(&render(gpu, r, &picture));
                eprintln!("{set}, width {width}, {msaa}× MSAA: {holes} holes in {inside} pixels");
                assert!(inside > 1000, "{set}: only {inside} pixels inside");
                holes_total += holes;
                inside_total += inside;
            }
        }
    }
    assert_eq!(
        holes_total, 0,
        "{holes_total} pixels inside the strokes ({inside_total}) show the background"
    );
}

/// Half-transparent black on white: each pixel is blended once. Inside the outline every pixel is
/// one coverage of the colour; anywhere, none is darker than one coverage, except where a curve
/// overlaps itself through pieces that are not neighbours.
#[test]
fn translucent_strokes_blend_each_pixel_once() {
    let Some((gpu, renderers)) = renderers() else {
        return;
    };
    // 255 · (1 − 0.5), rounded either way, and a little slack for the blend's rounding.
    let (darkest, lightest) = (124u8, 131u8);
    let mut failures = 0;
    for (set, shapes, samples) in shape_sets() {
        for width in WIDTHS {
            let picture = picture(&shapes, samples, width, [0.0, 0.0, 0.0, 0.5]);
            let outline = Outline::of(&picture);
            let overlaps = outline.self_overlap.iter().filter(|&&o| o).count();
            if set.starts_with("polylines") {
                assert_eq!(overlaps, 0, "the polylines must not overlap themselves");
            }
            for (msaa, r) in &renderers {
                let img = render(gpu, r, &picture);
                let (mut holes, mut twice) = (0, 0);
                for (x, y, px) in img.enumerate_pixels() {
                    let i = outline.at(x, y);
                    if outline.self_overlap[i] {
                        continue;
                    }
                    if outline.inside[i] && px[0] > lightest {
                        holes += 1;
                    }
                    if px[0] < darkest {
                        twice += 1;
                        if twice <= 3 {
                            eprintln!("  blended twice at ({x}, {y}): {px:?}");
                        }
                    }
                }
                eprintln!(
                    "{set}, width {width}, {msaa}× MSAA: {holes} holes, {twice} pixels blended \
                     twice ({overlaps} pixels where the curve overlaps itself, not counted)"
                );
                failures += holes + twice;
            }
        }
    }
    assert_eq!(
        failures, 0,
        "{failures} translucent pixels are not one coverage"
    );
}

/// `picture` drawn as an app draws it: `encode` into its encoder, `render` into its own
/// single-sampled pass over a target of `size` cleared to white, through a viewport of the
/// picture's size at `shift`; read back.
fn render_in_app_pass(
    gpu: &common::Gpu,
    r: &Renderer,
    picture: &Picture,
    (w, h): (u32, u32),
    shift: DVec2,
) -> image::RgbaImage {
    use matspline::wgpu;
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let prepared = r.prepare(device, queue, picture).expect("prepares");
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("app target"),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8Unorm,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&Default::default());
    let row = (w * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("app read-back"),
        size: row as u64 * h as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    r.encode(&mut encoder, &prepared);
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("app pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                    store: wgpu::StoreOp::Store,
                },
            })],
            ..Default::default()
        });
        let (pw, ph) = prepared.size();
        pass.set_viewport(
            shift.x as f32,
            shift.y as f32,
            pw as f32,
            ph as f32,
            0.0,
            1.0,
        );
        r.render(&mut pass, &prepared);
    }
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: None,
            },
        },
        texture.size(),
    );
    queue.submit([encoder.finish()]);
    let slice = readback.slice(..);
    slice.map_async(wgpu::MapMode::Read, |r| r.expect("maps"));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("the device finishes");
    let pixels = slice
        .get_mapped_range()
        .expect("mapped")
        .chunks(row as usize)
        .flat_map(|r| r[..w as usize * 4].to_vec())
        .collect();
    image::RgbaImage::from_raw(w, h, pixels).expect("the read-back has the image's size")
}

/// Drawn into an app's own pass with the picture's viewport at a whole-pixel offset and at a
/// fractional one, the strokes have no holes either: the tie does not depend on where the
/// picture lands.
#[test]
fn strokes_in_an_offset_viewport_have_no_holes() {
    let Some((gpu, renderers)) = renderers() else {
        return;
    };
    let r = &renderers[0].1;
    let mut holes_total = 0;
    for shift in [DVec2::new(7.0, 3.0), DVec2::new(2.3, 5.6)] {
        for (set, shapes, samples) in shape_sets() {
            for width in WIDTHS {
                let picture = picture(&shapes, samples, width, [0.0, 0.0, 0.0, 1.0]);
                let size = (picture.width + 10, picture.height + 10);
                let outline = Outline::new(&picture, size, shift);
                let img = render_in_app_pass(gpu, r, &picture, size, shift);
                let (holes, inside) = outline.holes(&img);
                eprintln!(
                    "{set}, width {width}, viewport at {shift}: {holes} holes in {inside} pixels"
                );
                assert!(inside > 1000, "{set}: only {inside} pixels inside");
                holes_total += holes;
            }
        }
    }
    assert_eq!(
        holes_total, 0,
        "{holes_total} pixels inside the strokes show the background"
    );
}
