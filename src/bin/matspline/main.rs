//! The `matspline` command line (`docs/cli.md`): exit status 2 for bad input and 1 for other failures.

mod bench;
mod figure1;
mod output;

use clap::{Parser, Subcommand};
use matspline::formats::knot_file;
use matspline::gpu::headless;
use matspline::gpu::ribbons::RibbonError;
use matspline::hair::{self, HairRenderer, HairScene};
use matspline::render::{Renderer, RendererOptions};
use matspline::spline::analysis::{self, Analysis};
use matspline::spline::{bezier, reference};
use matspline::{Basis, Batch, Curve, Ends, GpuError, Tessellator, Vertex};
use output::Format;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Duff's local matrix splines: bases, analysis and tessellation.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    /// Without a command: `figure1 -o figure1.png`.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Render the memo's Figure 1 (four spline families through six knots) to PNG.
    Figure1 {
        /// The PNG to write.
        #[arg(short, long, default_value = "figure1.png")]
        output: PathBuf,
        /// Width in pixels.
        #[arg(long, default_value_t = 1200, value_parser = parse_pixels)]
        width: u32,
        /// Height in pixels.
        #[arg(long, default_value_t = 900, value_parser = parse_pixels)]
        height: u32,
        /// Adaptive sampling within this many pixels, instead of 48 samples per segment.
        #[arg(long, value_name = "PIXELS", value_parser = parse_tolerance)]
        tolerance: Option<f64>,
    },
    /// Render a scene file (curves, styles, panels: see README) to PNG.
    Render {
        /// The scene, JSON.
        scene: PathBuf,
        /// The PNG to write (default: the scene's name with `.png`, in the current folder).
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Render hair to PNG: a procedural groom (or a strand file) tessellated on the GPU into
    /// ribbons, drawn in perspective with depth and Kajiya–Kay highlights.
    Hair {
        /// The PNG to write.
        #[arg(short, long, default_value = "hair.png")]
        output: PathBuf,
        /// How many strands the procedural groom grows.
        #[arg(long, default_value_t = DEFAULT_STRANDS, value_parser = parse_strands, conflicts_with = "strands_file")]
        strands: usize,
        /// The procedural groom's seed: the same seed gives the same picture.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Draw the strands of this file instead: a JSON or CSV knot file, or the USD-like layout
        /// `{"curveVertexCounts", "points", "widths"}` (see README).
        #[arg(long)]
        strands_file: Option<PathBuf>,
        /// The basis of strands that name none.
        #[arg(long, default_value = "catmull-rom")]
        basis: String,
        /// The end mode of strands that name none.
        #[arg(long, default_value = "pinned", value_parser = parse_ends)]
        ends: Ends,
        /// Samples per segment.
        #[arg(long, default_value_t = 4, value_parser = parse_hair_samples)]
        samples: u32,
        /// Adaptive sampling instead: every strand within this many pixels of its curve on screen.
        #[arg(long, value_name = "PIXELS", conflicts_with = "samples", value_parser = parse_tolerance)]
        tolerance: Option<f64>,
        /// Width in pixels.
        #[arg(long, default_value_t = 1200, value_parser = parse_pixels)]
        width: u32,
        /// Height in pixels.
        #[arg(long, default_value_t = 900, value_parser = parse_pixels)]
        height: u32,
    },
    /// Run the throughput benchmark and print its table (see BENCHMARKS.md).
    Bench {
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// A few seconds' worth of small sizes, to check that it runs.
        #[arg(long)]
        quick: bool,
    },
    /// Print a basis matrix (rows for t³ t² t 1), or its M-spline parameters.
    Matrix {
        /// The basis, such as `cardinal(c=0.3)`.
        spec: String,
        /// Print the M-spline parameters `i s g t d` instead (an error where the basis has none).
        #[arg(long)]
        as_m: bool,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Print the properties of a basis, proved from its matrix.
    Analyze {
        /// The basis, such as `tspline(t1=0.25)`.
        spec: String,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Write the vertices of the curves in a knot file.
    Tessellate {
        #[command(flatten)]
        input: Input,
        /// Samples per segment.
        #[arg(long, default_value_t = 16, value_parser = parse_samples)]
        samples: u32,
        /// Instead of --samples: as many samples per segment as keep the polyline within TOL of
        /// the curve (world units).
        #[arg(long, value_name = "TOL", conflicts_with = "samples", value_parser = parse_tolerance)]
        tolerance: Option<f64>,
        /// Use the f64 CPU reference instead of the GPU.
        #[arg(long)]
        cpu: bool,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Csv)]
        format: Format,
        /// Output file (standard output if absent).
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Write the curves as exact cubic Bézier SVG paths.
    Svg {
        #[command(flatten)]
        input: Input,
        /// Output file (standard output if absent).
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
}

/// The knot file and the defaults for curves that do not name their own basis or ends.
#[derive(clap::Args)]
struct Input {
    /// The basis of curves that do not name one.
    #[arg(long)]
    basis: Option<String>,
    /// The knot file, JSON or CSV.
    #[arg(long)]
    knots: PathBuf,
    /// The end mode of curves that do not name one.
    #[arg(long, default_value = "open", value_parser = parse_ends)]
    ends: Ends,
}

fn parse_pixels(s: &str) -> Result<u32, String> {
    match s.parse::<u32>() {
        Ok(n) if (16..=16384).contains(&n) => Ok(n),
        _ => Err(format!("`{s}` is not a size from 16 to 16384 pixels")),
    }
}

fn parse_tolerance(s: &str) -> Result<f64, String> {
    // The GPU counts in f32: a tolerance must be one it counts with as the CPU does.
    match s.parse::<f64>() {
        Ok(t) if t > 0.0 && matspline::Tolerance::World(t).is_valid() => Ok(t),
        _ => Err(format!(
            "`{s}` is not a tolerance from about 1.4e-20 to 2.2e12 (the GPU counts in f32)"
        )),
    }
}

/// `matspline hair`'s strands by default: the most that render in under 30 s on lavapipe here (README).
const DEFAULT_STRANDS: usize = 100_000;

fn parse_strands(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if (1..=10_000_000).contains(&n) => Ok(n),
        _ => Err(format!("`{s}` is not a strand count from 1 to 10 000 000")),
    }
}

fn parse_hair_samples(s: &str) -> Result<u32, String> {
    match s.parse::<u32>() {
        Ok(n) if (1..=64).contains(&n) => Ok(n),
        _ => Err(format!("`{s}` is not a sample count from 1 to 64")),
    }
}

fn parse_samples(s: &str) -> Result<u32, String> {
    match s.parse::<u32>() {
        Ok(0) => Err("samples per segment must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(_) => Err(format!(
            "`{s}` is not a whole number of samples from 1 to 4294967295"
        )),
    }
}

/// Help and version go to stdout with status 0; a bad command line is one paragraph and status 2.
fn usage_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        let _ = e.print();
        return ExitCode::from(
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                2
            } else {
                0
            },
        );
    }
    // clap's layout is several paragraphs; keep its words, drop the usage block, make one paragraph.
    let text = e.render().to_string();
    let words: Vec<&str> = text
        .lines()
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .map(|l| l.trim().trim_start_matches("error: "))
        .filter(|l| !l.is_empty())
        .collect();
    eprintln!("matspline: {}; see `matspline --help`", words.join(" "));
    ExitCode::from(2)
}

fn parse_ends(s: &str) -> Result<Ends, String> {
    s.parse()
        .map_err(|e: matspline::spline::UnknownEnds| e.to_string())
}

/// A failure, classified by the exit statuses of `docs/cli.md`.
enum Failure {
    /// Bad input: exit status 2.
    Input(String),
    /// Anything else: exit status 1.
    Other(String),
}

type Outcome = Result<(), Failure>;

fn bad(msg: impl ToString) -> Failure {
    Failure::Input(msg.to_string())
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    let command = cli.command.unwrap_or(Command::Figure1 {
        output: PathBuf::from("figure1.png"),
        width: 1200,
        height: 900,
        tolerance: None,
    });
    let result = match command {
        Command::Figure1 {
            output,
            width,
            height,
            tolerance,
        } => figure1(&output, width, height, tolerance),
        Command::Render { scene, output } => render(&scene, output),
        Command::Hair {
            output,
            strands,
            seed,
            strands_file,
            basis,
            ends,
            samples,
            tolerance,
            width,
            height,
        } => hair(HairArgs {
            output,
            strands,
            seed,
            strands_file,
            basis,
            ends,
            samples,
            tolerance,
            width,
            height,
        }),
        Command::Bench { json, quick } => bench(json, quick),
        Command::Matrix { spec, as_m, json } => matrix(&spec, as_m, json),
        Command::Analyze { spec, json } => analyze(&spec, json),
        Command::Tessellate {
            input,
            samples,
            tolerance,
            cpu,
            format,
            output,
        } => {
            let sampling = match tolerance {
                Some(t) => Sampling::Tolerance(matspline::Tolerance::World(t)),
                None => Sampling::Uniform(samples),
            };
            tessellate(&input, sampling, cpu, format, output.as_deref())
        }
        Command::Svg { input, output } => svg(&input, output.as_deref()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(msg)) => {
            eprintln!("matspline: {msg}");
            ExitCode::from(2)
        }
        Err(Failure::Other(msg)) => {
            eprintln!("matspline: {msg}");
            ExitCode::from(1)
        }
    }
}

fn basis(spec: &str) -> Result<Basis, Failure> {
    spec.parse()
        .map_err(|e| bad(format!("basis `{spec}`: {e}")))
}

fn matrix(spec: &str, as_m: bool, json: bool) -> Outcome {
    let b = basis(spec)?;
    let text = if as_m {
        let p = analysis::m_spline(&b)
            .map_err(|why| bad(format!("`{spec}` is not an M-spline: {why}")))?;
        if json {
            serde_json::to_string(&p).expect("plain numbers serialise")
        } else {
            p.to_spec()
        }
    } else if json {
        serde_json::json!({"basis": spec, "step": b.step(), "matrix": b.matrix()}).to_string()
    } else {
        output::matrix_table(spec, &b)
    };
    print(&text)
}

fn analyze(spec: &str, json: bool) -> Outcome {
    let a: Analysis = analysis::analyze(&basis(spec)?);
    let text = if json {
        serde_json::to_string_pretty(&a).expect("plain values serialise")
    } else {
        output::analysis_table(&a)
    };
    print(&text)
}

/// Loads the knot file and gives every curve its basis and ends, checking that each has segments.
fn curves(input: &Input) -> Result<Vec<Curve>, Failure> {
    let file = knot_file::load(&input.knots).map_err(bad)?;
    let default_basis = input.basis.as_deref().map(basis).transpose()?;
    let name = input.knots.display();
    file.into_iter()
        .map(|fc| {
            let b = match (fc.basis, default_basis) {
                (Some(b), _) | (None, Some(b)) => b,
                (None, None) => {
                    return Err(bad(format!(
                        "{name}: {} names no basis and --basis is not given",
                        fc.origin
                    )));
                }
            };
            let curve = Curve::new(fc.knots, b, fc.ends.unwrap_or(input.ends));
            curve
                .segment_count()
                .map_err(|e| bad(format!("{name}: {}: {e}", fc.origin)))?;
            Ok(curve)
        })
        .collect()
}

/// How `tessellate` samples: a uniform `S`, or a tolerance.
#[derive(Clone, Copy)]
enum Sampling {
    Uniform(u32),
    Tolerance(matspline::Tolerance),
}

/// Each curve's vertex counts per segment (uniform: `S` each), checked before anything large is
/// allocated against the memory this machine has free.
fn plan_counts(curves: &[Curve], sampling: Sampling) -> Result<Vec<Vec<u32>>, Failure> {
    let counts: Vec<Vec<u32>> = match sampling {
        Sampling::Uniform(s) => {
            let samples = s;
            let mut total: u128 = 0;
            for c in curves {
                total += c.segment_count().map_err(bad)? as u128 * s as u128 + 1;
            }
            check_size(total, &format!("--samples {samples}"))?;
            curves
                .iter()
                .map(|c| vec![s; c.segment_count().expect("checked by curves()")])
                .collect()
        }
        Sampling::Tolerance(t) => {
            let counts: Vec<Vec<u32>> = curves
                .iter()
                .map(|c| matspline::spline::flatten::counts(c, t).map_err(bad))
                .collect::<Result<_, _>>()?;
            let total: u128 = counts
                .iter()
                .map(|c| c.iter().map(|&n| n as u128).sum::<u128>() + 1)
                .sum();
            check_size(total, &format!("--tolerance {}", t.world()))?;
            counts
        }
    };
    Ok(counts)
}

/// Refuses an output larger than the memory this machine has free.
fn check_size(total: u128, what: &str) -> Result<(), Failure> {
    let bytes = total * matspline::Vertex::SIZE as u128;
    let budget = output::memory_available();
    if bytes > budget as u128 {
        return Err(bad(format!(
            "{what} asks for {total} vertices, {} of output, more than the {} of memory available",
            output::human_bytes(bytes),
            output::human_bytes(budget as u128)
        )));
    }
    Ok(())
}

fn tessellate(
    input: &Input,
    sampling: Sampling,
    cpu: bool,
    format: Format,
    path: Option<&Path>,
) -> Outcome {
    let curves = curves(input)?;
    let counts = plan_counts(&curves, sampling)?;
    let gpu = if cpu {
        None
    } else {
        Some(gpu_tessellate(&curves, sampling)?)
    };
    let mut out = output::open(path).map_err(Failure::Other)?;
    let mut writer = output::VertexWriter::new(format);
    let run = (|| -> std::io::Result<()> {
        writer.begin(&mut out)?;
        let mut first = 0;
        for (n, (c, counts)) in curves.iter().zip(&counts).enumerate() {
            match &gpu {
                Some(vertices) => {
                    // Vertex k of the curve, numbered as docs/conventions.md says, from the per-segment counts.
                    let sites = counts.iter().enumerate().flat_map(|(i, &s)| {
                        let last = usize::from(i + 1 == counts.len());
                        (0..s as usize + last).map(move |j| (i, j as f64 / s as f64))
                    });
                    let len = counts.iter().map(|&s| s as usize).sum::<usize>() + 1;
                    for (site, v) in sites.zip(&vertices[first..first + len]) {
                        writer.write_gpu(&mut out, n, site, v)?;
                    }
                    first += len;
                }
                None => match sampling {
                    Sampling::Uniform(s) => {
                        for v in reference::uniform(c, s).expect("checked by curves()") {
                            writer.write_ref(&mut out, n, &v)?;
                        }
                    }
                    Sampling::Tolerance(t) => {
                        for v in reference::adaptive(c, t).expect("checked by curves()") {
                            writer.write_ref(&mut out, n, &v)?;
                        }
                    }
                },
            }
        }
        writer.end(&mut out)?;
        out.flush()
    })();
    Ok(output::finish(run, path)?)
}

/// Tessellates on the headless device: a real GPU if there is one, else lavapipe.
fn gpu_tessellate(curves: &[Curve], sampling: Sampling) -> Result<Vec<Vertex>, Failure> {
    let gpu = headless::device().map_err(gpu_failure)?;
    let tessellator = Tessellator::new(&gpu.device).map_err(gpu_failure)?;
    let (device, queue) = (&gpu.device, &gpu.queue);
    match sampling {
        Sampling::Uniform(samples) => {
            let batch = Batch::uniform(curves, samples).map_err(bad)?;
            tessellator
                .tessellate(device, queue, &batch)
                .map_err(gpu_failure)
        }
        Sampling::Tolerance(t) => {
            let mut batch = tessellator
                .upload_adaptive(device, curves, t)
                .map_err(gpu_failure)?;
            tessellator
                .run_adaptive(device, queue, &mut batch)
                .map_err(gpu_failure)?;
            batch.read_vertices(device, queue).map_err(gpu_failure)
        }
    }
}

/// Outputs too large for the device are bad input; everything else is a failure of the machine.
fn gpu_failure(e: GpuError) -> Failure {
    match e {
        GpuError::TooLarge { .. } | GpuError::Batch(_) => bad(e),
        GpuError::NoAdapter => Failure::Other(format!(
            "{e}, or pass --cpu to use the f64 CPU reference instead"
        )),
        other => Failure::Other(other.to_string()),
    }
}

fn figure1(path: &Path, width: u32, height: u32, tolerance: Option<f64>) -> Outcome {
    let mut picture = figure1::picture(width, height);
    picture.tolerance = tolerance.map(|t| t as f32);
    save_png(&picture, path)?;
    println!(
        "wrote {} ({width}×{height}): Duff's Figure 1",
        path.display()
    );
    Ok(())
}

/// `matspline hair`'s arguments.
struct HairArgs {
    output: PathBuf,
    strands: usize,
    seed: u64,
    strands_file: Option<PathBuf>,
    basis: String,
    ends: Ends,
    samples: u32,
    tolerance: Option<f64>,
    width: u32,
    height: u32,
}

/// Bytes a tessellated strand vertex costs on the way to the picture: its 32-byte record, two
/// 48-byte ribbon vertices and two 4-byte indices.
const HAIR_BYTES_PER_VERTEX: u128 = 32 + 2 * 48 + 2 * 4;

fn hair(a: HairArgs) -> Outcome {
    let started = std::time::Instant::now();
    let b = basis(&a.basis)?;
    let budget = output::memory_available() as u128;
    let (groom, what) = match &a.strands_file {
        Some(path) => {
            let file = hair::load(path).map_err(bad)?;
            let groom = file.into_groom(b, a.ends).map_err(|problem| {
                bad(knot_file::KnotFileError {
                    path: path.display().to_string(),
                    problem,
                })
            })?;
            let what = format!("{} strands from {}", groom.strands.len(), path.display());
            (groom, what)
        }
        None => {
            let options = hair::GroomOptions {
                strands: a.strands,
                seed: a.seed,
                basis: b,
                ends: a.ends,
                ..Default::default()
            };
            // Refuse before growing anything a groom whose picture could not fit in memory (with a
            // tolerance, at least one sample per segment).
            let samples = if a.tolerance.is_some() { 1 } else { a.samples };
            let per_strand = (options.knots as u128 + 2) * samples as u128 + 1;
            let bytes = a.strands as u128
                * (per_strand * HAIR_BYTES_PER_VERTEX + options.knots as u128 * 96);
            if bytes > budget {
                return Err(bad(format!(
                    "--strands {} needs about {} of memory, more than the {} available",
                    a.strands,
                    output::human_bytes(bytes),
                    output::human_bytes(budget)
                )));
            }
            let groom = hair::procedural(&options);
            (groom, format!("{} strands, seed {}", a.strands, a.seed))
        }
    };
    let mut scene = HairScene::framing(&groom, a.width, a.height, a.samples);
    scene.tolerance = a.tolerance.map(|t| t as f32);
    // The CPU's adaptive counts are the GPU's, so the vertices are known before the GPU is asked.
    let (vertices, sampling) = match scene.world_tolerances(&groom.strands).map_err(bad)? {
        Some(ts) => {
            let mut vertices: u128 = 0;
            for (c, &t) in groom.strands.iter().zip(&ts) {
                let counts = matspline::spline::flatten::counts(c, t).map_err(bad)?;
                vertices += counts.iter().map(|&n| n as u128).sum::<u128>() + 1;
            }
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
    let bytes = vertices * HAIR_BYTES_PER_VERTEX;
    if bytes > budget {
        return Err(bad(format!(
            "{vertices} vertices at {sampling} need {} of memory, more than the {} available",
            output::human_bytes(bytes),
            output::human_bytes(budget)
        )));
    }
    let gpu = headless::device().map_err(gpu_failure)?;
    let limits = gpu.device.limits();
    let ribbon_bytes = vertices * 2 * matspline::gpu::ribbons::RibbonVertex::SIZE as u128;
    if ribbon_bytes > limits.max_buffer_size as u128 {
        return Err(bad(format!(
            "{vertices} vertices make {} of ribbons, more than this GPU's largest buffer ({}); use fewer strands or samples",
            output::human_bytes(ribbon_bytes),
            output::human_bytes(limits.max_buffer_size as u128)
        )));
    }
    let max = limits.max_texture_dimension_2d;
    if a.width > max || a.height > max {
        return Err(bad(format!(
            "{}×{} pixels is larger than this GPU's largest texture, {max}×{max}",
            a.width, a.height
        )));
    }
    let tessellator = Tessellator::new(&gpu.device).map_err(gpu_failure)?;
    let renderer = HairRenderer::new(&gpu.device, &tessellator, HairRenderer::png_options())
        .map_err(ribbon_failure)?;
    let image = renderer
        .render_image(&gpu.device, &gpu.queue, &groom, &scene)
        .map_err(ribbon_failure)?;
    image
        .save_with_format(&a.output, image::ImageFormat::Png)
        .map_err(|e| Failure::Other(format!("cannot write {}: {e}", a.output.display())))?;
    println!(
        "wrote {} ({}×{}): {what}, {vertices} vertices at {sampling}, in {:.1} s",
        a.output.display(),
        a.width,
        a.height,
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Ribbon errors: sizes are bad input (a groom whose knots overflow one storage binding too), the
/// GPU's own failures are [`gpu_failure`]'s.
fn ribbon_failure(e: RibbonError) -> Failure {
    match e {
        RibbonError::Gpu(e @ GpuError::InputTooLarge { .. }) => bad(e),
        RibbonError::Gpu(e) => gpu_failure(e),
        other => bad(other),
    }
}

fn bench(json: bool, quick: bool) -> Outcome {
    let gpu = headless::device().map_err(gpu_failure)?;
    let options = if quick {
        bench::Options::quick()
    } else {
        bench::Options::full()
    };
    if !cfg!(feature = "peers") {
        eprintln!(
            "matspline: this build has no peers; `cargo run --release --features peers -- bench` adds their rows"
        );
    }
    eprintln!("{} ({}): measuring…", gpu.info.name, gpu.info.driver_info);
    let report = bench::run(&gpu, &options, |r| {
        if !json {
            eprintln!("  {}", output::bench_line(r));
        }
    })
    .map_err(gpu_failure)?;
    let text = if json {
        serde_json::to_string_pretty(&report).expect("plain values serialise")
    } else {
        output::bench_table(&report)
    };
    print(&text)
}

fn render(scene: &Path, output: Option<PathBuf>) -> Outcome {
    let picture = matspline::render::scene::load(scene).map_err(bad)?;
    let path = output.unwrap_or_else(|| {
        PathBuf::from(scene.file_stem().unwrap_or_default()).with_extension("png")
    });
    save_png(&picture, &path)?;
    println!(
        "wrote {} ({}×{}) from {}",
        path.display(),
        picture.width,
        picture.height,
        scene.display()
    );
    Ok(())
}

/// Renders on the headless device and writes the PNG.
fn save_png(picture: &matspline::render::Picture, path: &Path) -> Outcome {
    let gpu = headless::device().map_err(gpu_failure)?;
    let max = gpu.device.limits().max_texture_dimension_2d;
    if picture.width > max || picture.height > max {
        return Err(bad(format!(
            "{}×{} pixels is larger than this GPU's largest texture, {max}×{max}",
            picture.width, picture.height
        )));
    }
    let tessellator = Tessellator::new(&gpu.device).map_err(gpu_failure)?;
    let renderer =
        Renderer::new(&gpu.device, &tessellator, RendererOptions::png()).map_err(gpu_failure)?;
    let image = renderer
        .render_image(&gpu.device, &gpu.queue, picture)
        .map_err(gpu_failure)?;
    image
        .save_with_format(path, image::ImageFormat::Png)
        .map_err(|e| Failure::Other(format!("cannot write {}: {e}", path.display())))
}

fn svg(input: &Input, path: Option<&Path>) -> Outcome {
    let curves = curves(input)?;
    let text = bezier::to_svg(&curves).map_err(bad)?;
    let mut out = output::open(path).map_err(Failure::Other)?;
    let run = out.write_all(text.as_bytes()).and_then(|()| out.flush());
    Ok(output::finish(run, path)?)
}

fn print(text: &str) -> Outcome {
    let mut out = std::io::stdout().lock();
    let run = writeln!(out, "{text}").and_then(|()| out.flush());
    Ok(output::finish(run, None)?)
}

impl From<output::WriteFailure> for Failure {
    fn from(e: output::WriteFailure) -> Self {
        Failure::Other(e.0)
    }
}
