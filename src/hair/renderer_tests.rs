//! The hair renderer's own tests: its index runs, and its PNG path against the app's path.

use super::*;
use crate::hair::{GroomOptions, procedural};

/// The headless device, or `None` where there is no adapter and `MATSPLINE_SKIP_GPU_TESTS=1`.
fn gpu() -> Option<crate::gpu::headless::Headless> {
    match crate::gpu::headless::device() {
        Ok(gpu) => Some(gpu),
        Err(_) if std::env::var("MATSPLINE_SKIP_GPU_TESTS").as_deref() == Ok("1") => None,
        Err(e) => panic!("no GPU adapter (MATSPLINE_SKIP_GPU_TESTS=1 skips): {e}"),
    }
}

/// The picture the app's path makes of `prepared`: its compute work, then the backdrop and one
/// indirect draw of the ribbons, in one render pass.
fn app_image(
    gpu: &crate::gpu::headless::Headless,
    r: &HairRenderer,
    prepared: &PreparedHair,
) -> image::RgbaImage {
    let target = Target::new(&gpu.device, r.options, prepared.size()).unwrap();
    render_offscreen_passes(
        &gpu.device,
        &gpu.queue,
        &r.errors,
        &target,
        wgpu::Color::BLACK,
        |encoder| r.encode(encoder, prepared),
        1,
        |_, pass| {
            r.render_backdrop(pass, prepared);
            r.render(pass, prepared);
        },
    )
    .unwrap()
}

/// How many pixels of `a` and `b` differ.
fn differing(a: &image::RgbaImage, b: &image::RgbaImage) -> usize {
    a.pixels().zip(b.pixels()).filter(|(x, y)| x != y).count()
}

/// Runs of whole strands, within the limit, for the ribbons (two indices a vertex and a restart)
/// and for the lines (one and a restart).
#[test]
fn index_runs_are_whole_strands_within_the_limit() {
    let vertices = [45, 45, 3, 2_000_000, 1, 45];
    for (per_vertex, expected_runs) in [(2, 3), (1, 1)] {
        let runs = index_runs(&vertices, per_vertex);
        // Strand starts: per_vertex·(vertices before) + strands before.
        let mut starts = vec![0u64];
        for &v in &vertices {
            starts.push(starts.last().unwrap() + per_vertex * v + 1);
        }
        assert_eq!(runs.first().unwrap().start, 0);
        assert_eq!(runs.last().unwrap().end as u64, *starts.last().unwrap());
        for pair in runs.windows(2) {
            assert_eq!(pair[0].end, pair[1].start);
        }
        for r in &runs {
            assert!(starts.contains(&(r.start as u64)) && starts.contains(&(r.end as u64)));
            // Within the limit, unless a strand alone is larger.
            let strands = starts
                .iter()
                .filter(|&&s| s > r.start as u64 && s <= r.end as u64)
                .count();
            assert!(r.len() as u64 <= PASS_INDICES || strands == 1, "{r:?}");
        }
        // As ribbons the 2 000 000-vertex strand is a run of its own and the small ones share
        // theirs; as lines all fit one.
        assert_eq!(runs.len(), expected_runs, "{runs:?}");
        assert!(index_runs(&[], per_vertex).is_empty());
    }
}

/// A groom of more indices than one pass draws: the passes make the picture one pass makes, as
/// lines (its strands are thin) and as ribbons.
#[test]
fn a_picture_in_several_passes_is_the_picture_in_one() {
    let Some(gpu) = gpu() else { return };
    let groom = procedural(&GroomOptions {
        strands: 50_000,
        ..Default::default()
    });
    let tessellator = Tessellator::new(&gpu.device).unwrap();
    let r = HairRenderer::new(&gpu.device, &tessellator, HairRenderer::png_options()).unwrap();
    let scene = HairScene::framing(&groom, 160, 120, 4);
    let prepared = r.prepare(&gpu.device, &gpu.queue, &groom, &scene).unwrap();
    assert!(prepared.drawn_as_lines());
    let passes = prepared.lines.as_ref().map(|l| l.passes.len());
    assert!(passes > Some(1), "{passes:?}");
    let several = r.image(&gpu.device, &gpu.queue, &prepared).unwrap();
    let differ = differing(&app_image(&gpu, &r, &prepared), &several);
    assert_eq!(differ, 0, "as lines, {differ} pixels differ");
    // As ribbons.
    let _ = prepared.ribbons();
    assert!(prepared.passes.len() > 1, "{:?}", prepared.passes);
    let several = r.image(&gpu.device, &gpu.queue, &prepared).unwrap();
    let differ = differing(&app_image(&gpu, &r, &prepared), &several);
    assert_eq!(differ, 0, "as ribbons, {differ} pixels differ");
}

/// An adaptive groom moved to a pose of fewer vertices is drawn as that pose: the PNG path's runs
/// come from this pose's counts on the GPU, so no strand is cut between passes and nothing of the
/// pose drawn before (its indices and ribbon vertices are still in the buffers past the new
/// total) shows: the picture is the one the app's path (one indirect draw) makes.
#[test]
fn a_moved_adaptive_groom_is_drawn_as_its_new_pose() {
    let Some(gpu) = gpu() else { return };
    let (device, queue) = (&gpu.device, &gpu.queue);
    let groom = procedural(&GroomOptions {
        strands: 400,
        ..Default::default()
    });
    let tessellator = Tessellator::new(device).unwrap();
    let r = HairRenderer::new(device, &tessellator, HairRenderer::png_options()).unwrap();
    let mut scene = HairScene::framing(&groom, 160, 120, 4);
    scene.tolerance = Some(0.25);
    let prepared = r.prepare(device, queue, &groom, &scene).unwrap();
    assert!(prepared.curves().is_adaptive());
    let curled = r.image(device, queue, &prepared).unwrap();
    // Straightened: each strand a line from its root to its tip, which needs fewer vertices.
    let straight: Vec<glam::DVec4> = groom
        .strands
        .iter()
        .flat_map(|s| {
            let (a, b) = (s.knots[0], s.knots[s.knots.len() - 1]);
            let last = (s.knots.len() - 1) as f64;
            (0..s.knots.len()).map(move |k| a + (b - a) * (k as f64 / last))
        })
        .collect();
    prepared.write_knots(queue, &straight).unwrap();
    let image = r.image(device, queue, &prepared).unwrap();
    let drawn: u64 = prepared
        .curves()
        .read_curve_draws(device, queue)
        .unwrap()
        .iter()
        .map(|d| d.vertex_count)
        .sum();
    assert!(
        drawn < prepared.vertex_count(),
        "the straight pose must need fewer vertices: {drawn} of {}",
        prepared.vertex_count()
    );
    assert!(image != curled, "the move must show");
    let differ = differing(&app_image(&gpu, &r, &prepared), &image);
    assert_eq!(
        differ, 0,
        "{differ} pixels differ from the app's draw of the pose"
    );
}

/// An adaptive groom moved to a pose that needs more vertices than it was prepared with draws
/// the strands that fit and says so; grown, it draws every strand of the pose, as the app's path
/// does. Uniform strands have nothing to grow.
#[test]
fn an_adaptive_groom_grows_to_a_pose_that_needs_more() {
    let Some(gpu) = gpu() else { return };
    let (device, queue) = (&gpu.device, &gpu.queue);
    let groom = procedural(&GroomOptions {
        strands: 300,
        ..Default::default()
    });
    let tessellator = Tessellator::new(device).unwrap();
    let r = HairRenderer::new(device, &tessellator, HairRenderer::png_options()).unwrap();
    let mut scene = HairScene::framing(&groom, 160, 120, 4);
    scene.tolerance = Some(0.25);
    let mut prepared = r.prepare(device, queue, &groom, &scene).unwrap();
    // Crimped: a fine wave along every strand, which needs many more vertices.
    let crimped: Vec<glam::DVec4> = groom
        .strands
        .iter()
        .flat_map(|s| &s.knots)
        .enumerate()
        .map(|(k, p)| {
            let side = if k % 2 == 0 { 0.03 } else { -0.03 };
            *p + glam::DVec4::new(side, 0.0, side, 0.0)
        })
        .collect();
    prepared.write_knots(queue, &crimped).unwrap();
    r.image(device, queue, &prepared).unwrap();
    let status = prepared.curves().read_status(device, queue).unwrap();
    assert!(status.overflowed(), "{status:?}");
    assert!(status.drawn_curves < 300);
    r.grow(device, &mut prepared, status.needed).unwrap();
    let image = r.image(device, queue, &prepared).unwrap();
    let grown = prepared.curves().read_status(device, queue).unwrap();
    assert!(
        !grown.overflowed() && grown.drawn_curves == 300,
        "{grown:?}"
    );
    let differ = differing(&app_image(&gpu, &r, &prepared), &image);
    assert_eq!(
        differ, 0,
        "{differ} pixels differ from the app's draw of the grown pose"
    );
    // Uniform strands hold their vertices exactly.
    let mut uniform = r.prepare(
        device,
        queue,
        &groom,
        &HairScene::framing(&groom, 160, 120, 4),
    );
    let uniform = uniform.as_mut().unwrap();
    assert!(matches!(
        r.grow(device, uniform, 1 << 20),
        Err(HairError::Gpu(GpuError::NotAdaptive(_)))
    ));
}
