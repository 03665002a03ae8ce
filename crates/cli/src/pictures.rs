//! The commands that render PNGs: `figure1`, `render` and `hair`.
//!
//! Every size is checked before work starts: the canvas against the device's largest texture and
//! buffer, and what the textures, the read-back and the picture will hold against the memory the
//! run may take; what cannot be done is an input error naming the flag or key. The PNG is written
//! atomically ([`io::write_png`]).

use crate::origins::Origins;
use crate::{Outcome, bad, basis, budget, family, gpu_start, io, pipeline_cache, timings};
use matspline::formats::knot_file;
use matspline::gpu::headless::Headless;
use matspline::gpu::ribbons::RibbonVertex;
use matspline::hair::{self, HairRenderer, HairScene};
use matspline::render::{Picture, Renderer, RendererOptions};
use matspline::{Ends, Tessellator};
use std::path::{Path, PathBuf};

/// Bytes a `w × h` picture takes on its way to a PNG: the resolved texture, its multisampled
/// twin (4×) and, with depth, a 4× depth buffer, the read-back, the image, and the PNG itself.
fn picture_bytes(w: u32, h: u32, depth: bool) -> u128 {
    let pixels = w as u128 * h as u128;
    let bytes = 4 * pixels;
    bytes * (1 + 4 + 1 + 1 + 1) + if depth { 4 * bytes } else { 0 }
}

/// Refuses a canvas the device cannot make or the run cannot hold, naming `--width/--height`
/// (`what`).
fn check_canvas(gpu: &Headless, w: u32, h: u32, depth: bool, what: &str) -> Outcome {
    let max = gpu.device.limits().max_texture_dimension_2d;
    if w > max || h > max {
        return Err(bad(format!(
            "{what} {w}×{h} is larger than this GPU's largest texture, {max}×{max}"
        )));
    }
    budget::check(
        picture_bytes(w, h, depth),
        &format!("a picture of {w}×{h} pixels ({what})"),
    )
}

/// A GPU failure while rendering `picture` (such as `a picture of 800×600 pixels
/// (--width/--height)`): one the device could not hold is an input error naming it; one that
/// names a curve names it by `origins`.
fn canvas_failure(e: matspline::GpuError, picture: &str, origins: &Origins) -> crate::Failure {
    match e {
        matspline::GpuError::OutOfMemory(_) | matspline::GpuError::TooLarge { .. } => bad(format!(
            "{picture} is more than this GPU can hold ({e}); ask for less"
        )),
        other => origins.gpu(other, false),
    }
}

/// A render failure while drawing `picture`: the GPU's as [`canvas_failure`]'s, a picture that
/// cannot be laid out (or its text drawn) bad input, the rest the machine's.
fn render_failure(
    e: matspline::render::RenderError,
    picture: &str,
    origins: &Origins,
) -> crate::Failure {
    use matspline::render::RenderError;
    match e {
        RenderError::Gpu(e) => canvas_failure(e, picture, origins),
        RenderError::Layout(_) | RenderError::Text(_) => bad(e),
        other => crate::Failure::Other(other.to_string()),
    }
}

/// A hair renderer's failure while drawing `picture`: each layer's as its own.
fn hair_failure(e: matspline::hair::HairError, picture: &str, origins: &Origins) -> crate::Failure {
    use matspline::hair::HairError;
    match e {
        HairError::Gpu(e) => canvas_failure(e, picture, origins),
        HairError::Ribbon(e) => origins.ribbon(e),
        HairError::Render(e) => render_failure(e, picture, origins),
        other => bad(other),
    }
}

/// Renders `picture` on the headless device and writes the PNG; errors name a curve by
/// `origins`.
fn save_png(picture: &Picture, path: &Path, what: &str, origins: &Origins) -> Outcome {
    io::write_png(path, &render_image(picture, what, origins)?)
}

/// `picture` rendered on the headless device, as every picture command renders it (`what`: the
/// flags or keys that sized it, for messages; errors name a curve by `origins`).
pub fn render_image(
    picture: &Picture,
    what: &str,
    origins: &Origins,
) -> Result<image::RgbaImage, crate::Failure> {
    let gpu = gpu_start::device(false)?;
    check_canvas(&gpu, picture.width, picture.height, false, what)?;
    let kept = pipeline_cache::Kept::open(&gpu);
    let tessellator = Tessellator::with_options(&gpu.device, kept.options(Default::default()))
        .map_err(|e| origins.gpu(e, false))?;
    let (w, h) = (picture.width, picture.height);
    let canvas = format!("a picture of {w}×{h} pixels ({what})");
    let renderer = Renderer::new(&gpu.device, &tessellator, RendererOptions::png())
        .map_err(|e| render_failure(e, &canvas, origins))?;
    let image = renderer
        .render_image(&gpu.device, &gpu.queue, picture)
        .map_err(|e| render_failure(e, &canvas, origins))?;
    kept.keep();
    Ok(image)
}

/// `matspline figure1`.
pub fn figure1(path: &Path, width: u32, height: u32, tolerance: Option<f64>) -> Outcome {
    let mut picture = matspline::render::figure1::picture(width, height);
    picture.tolerance = tolerance.map(|t| t as f32);
    save_png(&picture, path, "--width/--height", &Origins::unknown())?;
    io::say(&format!(
        "wrote {} ({width}×{height}): Duff's Figure 1",
        path.display()
    ))
}

/// `matspline render`.
pub fn render(scene: &Path, output: Option<PathBuf>) -> Outcome {
    let limit = (budget::available() / 4).min(matspline::formats::READ_LIMIT);
    let picture = matspline::render::scene::load_limited(scene, limit).map_err(bad)?;
    let path = output.unwrap_or_else(|| {
        PathBuf::from(scene.file_stem().unwrap_or_default()).with_extension("png")
    });
    save_png(
        &picture,
        &path,
        &format!("{}: width/height", scene.display()),
        &scene_origins(scene, &picture),
    )?;
    io::say(&format!(
        "wrote {} ({}×{}) from {}",
        path.display(),
        picture.width,
        picture.height,
        scene.display()
    ))
}

/// The curves of a scene's picture as the renderer numbers them (panel after panel), each named
/// by its panel and its place there (a knot file's curves each one place).
fn scene_origins(scene: &Path, picture: &Picture) -> Origins {
    let names = picture
        .panels
        .iter()
        .enumerate()
        .flat_map(|(p, panel)| {
            let title = panel
                .title
                .as_deref()
                .map(|t| format!(" (`{t}`)"))
                .unwrap_or_default();
            (0..panel.curves.len()).map(move |c| format!("panel {p}{title}, curve {c}"))
        })
        .collect();
    Origins::listed(scene.display().to_string(), names)
}

/// `matspline hair`'s arguments.
pub struct HairArgs {
    pub output: PathBuf,
    pub strands: usize,
    pub seed: u64,
    pub strands_file: Option<PathBuf>,
    pub usd: matspline::formats::UsdOptions,
    pub basis: String,
    pub ends: Ends,
    pub samples: u32,
    pub tolerance: Option<f64>,
    pub width: u32,
    pub height: u32,
    pub root_stiffness: f64,
}

/// Bytes a tessellated strand vertex costs on the way to the picture: its 32-byte record, two
/// 48-byte ribbon vertices and two 4-byte indices.
const HAIR_BYTES_PER_VERTEX: u128 = 32 + 2 * 48 + 2 * 4;

/// Refuses `vertices` strand vertices where their ribbons cannot fit the device's largest buffer
/// or the run's memory; `what` says where they come from.
fn check_strand_vertices(gpu: &Headless, vertices: u128, what: &str) -> Outcome {
    let max = gpu.device.limits().max_buffer_size as u128;
    let ribbon_bytes = vertices * 2 * RibbonVertex::SIZE as u128;
    if ribbon_bytes > max {
        return Err(bad(format!(
            "{what}: {vertices} vertices make {} of ribbons, more than this GPU's largest buffer ({}); use fewer strands or samples",
            budget::human_bytes(ribbon_bytes),
            budget::human_bytes(max)
        )));
    }
    budget::check(
        vertices * HAIR_BYTES_PER_VERTEX,
        &format!("{what} ({vertices} vertices)"),
    )
}

/// The groom of `--strands-file path`, what it is (for the closing line), and its strands' origins
/// in the file.
fn groom_of_file(
    path: &Path,
    a: &HairArgs,
) -> Result<(hair::Groom, String, Origins), crate::Failure> {
    let limit = (budget::available() / 4).min(matspline::formats::READ_LIMIT);
    crate::tessellate::usd_flags(path, &a.usd)?;
    let file = hair::load_with(path, limit, &a.usd).map_err(bad)?;
    // The groom's strands are the file's curves, in order.
    let names = file.curves.iter().map(|c| c.origin.clone()).collect();
    let origins = Origins::listed(path.display().to_string(), names);
    let groom = file
        .into_groom(&family(&a.basis)?, a.ends)
        .map_err(|problem| {
            bad(knot_file::KnotFileError {
                path: path.display().to_string(),
                problem,
            })
        })?;
    let what = format!("{} strands from {}", groom.strands.len(), path.display());
    Ok((groom, what, origins))
}

/// `matspline hair`.
pub fn hair(a: HairArgs) -> Outcome {
    let started = std::time::Instant::now();
    let b = basis(&a.basis)?;
    // The device first: its limits decide what a groom may be before anything is grown.
    let gpu = gpu_start::device(false)?;
    timings::phase("started the device");
    check_canvas(&gpu, a.width, a.height, true, "--width/--height")?;
    let (groom, what, origins) = match &a.strands_file {
        Some(path) => groom_of_file(path, &a)?,
        None => {
            let options = hair::GroomOptions {
                strands: a.strands,
                seed: a.seed,
                basis: b,
                ends: a.ends,
                root_stiffness: a.root_stiffness,
                ..Default::default()
            };
            if a.root_stiffness != 0.0 && matspline::spline::analysis::m_spline(&b).is_err() {
                return Err(bad(format!(
                    "--root-stiffness varies the basis's tension per knot, and `{}` has none (it is not an M-spline)",
                    a.basis
                )));
            }
            // Refuse before growing anything a groom whose picture could not be made (with a
            // tolerance, at least one sample per segment), and count the groom itself.
            let samples = if a.tolerance.is_some() { 1 } else { a.samples };
            let per_strand = (options.knots as u128 + 2) * samples as u128 + 1;
            let flag = format!("--strands {}", a.strands);
            check_strand_vertices(&gpu, a.strands as u128 * per_strand, &flag)?;
            budget::check(
                // 96 bytes a knot, and 48 more for its conditions where the strands are stiff.
                a.strands as u128
                    * options.knots as u128
                    * if a.root_stiffness != 0.0 { 144 } else { 96 },
                &format!("{flag} (the groom itself)"),
            )?;
            let groom = hair::procedural(&options);
            let what = format!("{} strands, seed {}", a.strands, a.seed);
            let origins =
                Origins::numbered(format!("{flag}, seed {}", a.seed), "strand", a.strands);
            (groom, what, origins)
        }
    };
    timings::phase("grew or read the groom");
    let mut scene = HairScene::framing(&groom, a.width, a.height, a.samples);
    scene.tolerance = a.tolerance.map(|t| t as f32);
    // The CPU's adaptive counts are the GPU's, so the vertices are known before the GPU is asked.
    let (vertices, sampling) = match scene.world_tolerances(&groom.strands).map_err(bad)? {
        Some(ts) => {
            let vertices =
                matspline::gpu::adaptive_vertex_count(&groom.strands, &ts).map_err(bad)? as u128;
            let px = a.tolerance.unwrap_or_default();
            let nearest = ts.iter().map(|t| t.world()).fold(f64::INFINITY, f64::min);
            (
                vertices,
                format!("--tolerance {px} ({nearest:.3e} world units at the nearest strand)"),
            )
        }
        None => {
            let mut vertices: u128 = 0;
            for c in &groom.strands {
                vertices += c.segment_count().map_err(bad)? as u128 * a.samples as u128 + 1;
            }
            (vertices, format!("--samples {}", a.samples))
        }
    };
    check_strand_vertices(&gpu, vertices, &sampling)?;
    let kept = pipeline_cache::Kept::open(&gpu);
    let tessellator = Tessellator::with_options(&gpu.device, kept.options(Default::default()))
        .map_err(|e| origins.gpu(e, false))?;
    let canvas = format!(
        "a picture of {}×{} pixels (--width/--height) with {vertices} ribbon vertices ({sampling})",
        a.width, a.height
    );
    let renderer = HairRenderer::new(&gpu.device, &tessellator, HairRenderer::png_options())
        .map_err(|e| hair_failure(e, &canvas, &origins))?;
    timings::phase("made the pipelines");
    let image = renderer
        .render_image(&gpu.device, &gpu.queue, &groom, &scene)
        .map_err(|e| hair_failure(e, &canvas, &origins))?;
    timings::phase("drew the picture");
    kept.keep();
    io::write_png(&a.output, &image)?;
    timings::phase("wrote the PNG");
    io::say(&format!(
        "wrote {} ({}×{}): {what}, {vertices} vertices at {sampling}, in {:.1} s",
        a.output.display(),
        a.width,
        a.height,
        started.elapsed().as_secs_f64()
    ))
}
