//! The examples, run as an app runs them: matspline's curves drawn into the app's own pass over
//! its own content, and an adaptive groom recorded every frame in one submission with no CPU
//! wait, reacting to the overflow flag. Each example's own code is included and run here.

mod common;

#[path = "../examples/draw_over_your_scene.rs"]
mod over;

#[path = "../examples/animated_groom.rs"]
mod animated;

use matspline::spline::reference;

fn pixel(pixels: &[u8], width: u32, x: u32, y: u32) -> [u8; 4] {
    let i = ((y * width + x) * 4) as usize;
    [pixels[i], pixels[i + 1], pixels[i + 2], pixels[i + 3]]
}

fn near(a: [u8; 4], b: [f64; 4], slack: f64) -> bool {
    a.iter()
        .zip(b)
        .all(|(&x, y)| (x as f64 / 255.0 - y).abs() <= slack)
}

/// The app's clear colour where nothing is drawn, its triangle where only it is, and the curves'
/// ink over both, at the pixels where the f64 reference puts the curves.
#[test]
fn curves_are_drawn_into_the_apps_pass_over_its_content() {
    let Some(_) = common::gpu() else { return };
    let (device, queue) = over::device().expect("a device with the required limits");
    let pixels = over::frame(&device, &queue).expect("a frame");
    let (w, h) = over::SIZE;
    assert_eq!(pixels.len(), (w * h * 4) as usize);
    // A corner: the app's clear colour (no clear or background of matspline's).
    assert!(near(pixel(&pixels, w, 2, h - 3), over::CLEAR, 0.01));
    // The triangle's interior just above its base, between the curves: the app's shape.
    let shape = over::SHAPE.map(f64::from);
    assert!(near(pixel(&pixels, w, w / 2, h * 5 / 6), shape, 0.02));
    // Where the reference says the Catmull-Rom curve is, its colour, over the triangle and
    // over the clear colour alike.
    let picture = over::picture();
    let panel = &picture.panels[0];
    let view = panel.view().unwrap();
    let curve = &panel.curves[1];
    let ink = curve.style.colour.map(f64::from);
    let (mut over_shape, mut over_clear) = (0, 0);
    for v in reference::uniform(&curve.curve, 64).unwrap().step_by(7) {
        let p = view.to_pixel(v.position.truncate().truncate());
        let (x, y) = (p.x.round() as u32, p.y.round() as u32);
        if x >= w || y >= h {
            continue;
        }
        let c = pixel(&pixels, w, x, y);
        // Another curve may cross here; most samples must show this one's ink.
        if near(c, ink, 0.2) {
            let below = pixel(&pixels, w, x, (y + 12).min(h - 1));
            if near(below, shape, 0.05) {
                over_shape += 1;
            } else if near(below, over::CLEAR, 0.05) {
                over_clear += 1;
            }
        }
    }
    assert!(
        over_shape >= 3 && over_clear >= 3,
        "{over_shape} samples over the shape, {over_clear} over the clear colour"
    );
}

/// Buffers a tenth short of the groom: the first frames overflow (and draw only the strands that
/// fit), the status says so a few frames later without any wait, the loop grows the buffers, and
/// the last frame draws every strand, with the counts the CPU reference computes.
#[test]
fn an_animated_groom_records_every_frame_and_grows_on_overflow() {
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let run = animated::run(device, queue, 400, 16, 0.9).expect("the loop runs");
    assert_eq!(run.frames, 16);
    let first = run
        .statuses
        .first()
        .expect("statuses arrive while the loop runs");
    assert!(first.overflowed(), "{first:?}");
    assert!(first.drawn_curves < first.curves && first.needed > first.capacity);
    assert!(!run.grown.is_empty(), "the loop grew the buffers");
    assert!(!run.last.overflowed(), "{:?}", run.last);
    assert_eq!(run.last.drawn_curves, run.last.curves);
    assert_eq!(run.last.drawn_vertices, run.last.needed);
    // Statuses are never older than one already seen.
    for pair in run.statuses.windows(2) {
        assert!(pair[1].generation > pair[0].generation);
    }
    // The frame shows hair: pixels far from the background.
    let (w, h) = animated::SIZE;
    let lit = (0..w * h)
        .filter(|&i| {
            let [r, g, _, _] = pixel(&run.pixels, w, i % w, i / w);
            r > 60 && g > 30
        })
        .count();
    assert!(lit > 500, "{lit} pixels of hair");
}
