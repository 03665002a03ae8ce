//! The `matspline` command line (`docs/cli.md`): exit status 2 for bad input and 1 for other failures.

use matspline_bench as bench;
mod budget;
mod closed_stdout;
mod edit;
mod gpu_start;
mod io;
mod missing_arcs;
mod ordered;
mod origins;
mod output;
mod per_knot;
mod pictures;
mod pipeline_cache;
mod tessellate;
mod timings;
mod usd_out;
mod vertices;

use clap::{Parser, Subcommand};
use matspline::gpu::ribbons::RibbonError;
use matspline::spline::analysis::{self, Analysis};
use matspline::{Basis, Curve, Ends, GpuError};
use missing_arcs::MissingArcsFlag;
use std::path::PathBuf;
use std::process::ExitCode;
use tessellate::Sampling;
use vertices::Format;

/// Duff's local matrix splines: bases, analysis and tessellation.
#[derive(Parser)]
// clap's own `help` command takes every word after it for a command name, so that
// `matspline help --help` was an error (status 2); ours has help of its own, as every command does.
#[command(version, about, disable_help_subcommand = true)]
struct Cli {
    /// Without a command: `figure1 -o figure1.png`.
    #[command(subcommand)]
    command: Option<Command>,
}

// Every flag that takes a number takes a negative one as its value (`--time -5`), not as a flag:
// `allow_negative_numbers` on the whole numbers, `allow_hyphen_values` on the reals (clap's number
// test knows neither `-inf` nor `-.5`), so that their parsers say what is wrong with them.
#[derive(Subcommand)]
enum Command {
    /// Render the memo's Figure 1 (four spline families through six knots) to PNG.
    Figure1 {
        /// The PNG to write.
        #[arg(short, long, default_value = "figure1.png", value_parser = io::output_parser())]
        output: PathBuf,
        /// Width in pixels.
        #[arg(long, default_value_t = 1200, allow_negative_numbers = true, value_parser = parse_pixels)]
        width: u32,
        /// Height in pixels.
        #[arg(long, default_value_t = 900, allow_negative_numbers = true, value_parser = parse_pixels)]
        height: u32,
        /// Adaptive sampling within this many pixels, instead of 48 samples per segment.
        #[arg(long, value_name = "PIXELS", allow_hyphen_values = true, value_parser = parse_tolerance)]
        tolerance: Option<f64>,
    },
    /// Render a scene file (curves, styles, panels: see README) to PNG.
    Render {
        /// The scene, JSON.
        scene: PathBuf,
        /// The PNG to write (default: the scene's name with `.png`, in the current folder).
        #[arg(short, long, value_parser = io::output_parser())]
        output: Option<PathBuf>,
    },
    /// Render hair to PNG: a procedural groom (or a strand file) tessellated on the GPU into
    /// ribbons, drawn in perspective with depth and Kajiya–Kay highlights.
    Hair {
        /// The PNG to write.
        #[arg(short, long, default_value = "hair.png", value_parser = io::output_parser())]
        output: PathBuf,
        /// How many strands the procedural groom grows.
        #[arg(long, default_value_t = DEFAULT_STRANDS, allow_negative_numbers = true, value_parser = parse_strands, conflicts_with = "strands_file")]
        strands: usize,
        /// The procedural groom's seed: the same seed gives the same picture.
        #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
        seed: u64,
        /// Draw the strands of this file instead: a USD stage (.usd, .usda, .usdc, .usdz, its Mesh
        /// prims drawn as what hides the hair), a .hair file, a JSON or CSV knot file, or the
        /// USD-like layout `{"curveVertexCounts", "points", "widths"}` (see docs/file-formats.md).
        #[arg(long)]
        strands_file: Option<PathBuf>,
        /// USD strand files only: evaluate time-sampled values at this time code.
        #[arg(long, allow_hyphen_values = true, value_parser = parse_time, requires = "strands_file")]
        time: Option<f64>,
        /// USD strand files only: read only the prims at or below this path.
        #[arg(long, value_name = "PATH", requires = "strands_file")]
        prim: Option<String>,
        /// USD strand files only: a composition arc (sublayer, reference, payload) whose layer cannot be read
        /// (missing, a folder, a FIFO or device, too large, not USD) is an error (`error`, status 2)
        /// or one warning line per arc (`warn`), the stage read without it.
        #[arg(long, value_enum, default_value_t = MissingArcsFlag::Error, requires = "strands_file")]
        missing_arcs: MissingArcsFlag,
        /// The basis of strands that name none.
        #[arg(long, default_value = "catmull-rom")]
        basis: String,
        /// The end mode of strands that name none.
        #[arg(long, default_value = "pinned", value_parser = parse_ends)]
        ends: Ends,
        /// Samples per segment.
        #[arg(long, default_value_t = 4, allow_negative_numbers = true, value_parser = parse_hair_samples)]
        samples: u32,
        /// Adaptive sampling instead: every strand within this many pixels of its curve on screen.
        #[arg(long, value_name = "PIXELS", conflicts_with = "samples", allow_hyphen_values = true, value_parser = parse_tolerance)]
        tolerance: Option<f64>,
        /// Width in pixels.
        #[arg(long, default_value_t = 1200, allow_negative_numbers = true, value_parser = parse_pixels)]
        width: u32,
        /// Height in pixels.
        #[arg(long, default_value_t = 900, allow_negative_numbers = true, value_parser = parse_pixels)]
        height: u32,
        /// The procedural groom's stiffness at the root, 0 to 1: Kochanek–Bartels tension from
        /// this at the root to 0 at the tip, on the basis's own knot conditions.
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true, value_parser = parse_stiffness, conflicts_with = "strands_file")]
        root_stiffness: f64,
    },
    /// Run the throughput benchmark and print its table (see BENCHMARKS.md).
    Bench {
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// A few seconds' worth of small sizes, to check that it runs.
        #[arg(long)]
        quick: bool,
        /// Another build of matspline: its commands are timed too, turn about with this one's,
        /// in rows `cli-…@baseline`.
        #[arg(long, value_name = "PATH")]
        baseline: Option<std::path::PathBuf>,
        /// Only one group of rows: gpu, adaptive, cpu, per-knot, hair, usd or cli.
        #[arg(long, value_name = "GROUP", value_parser = clap::builder::PossibleValuesParser::new(bench::GROUPS))]
        only: Option<String>,
    },
    /// Print a basis matrix (rows for t³ t² t 1), or its M-spline parameters; with --knots,
    /// each segment's matrix of the curves of a knot file (whose knots may carry parameters).
    Matrix {
        /// The basis, such as `cardinal(c=0.3)` (with --knots: of curves that name none).
        #[arg(required_unless_present = "knots")]
        spec: Option<String>,
        /// Print the M-spline parameters `i s g t d` instead (an error where the basis has none).
        #[arg(long, conflicts_with = "knots")]
        as_m: bool,
        #[command(flatten)]
        curves: CurvesOf,
        /// With --knots: only this segment's matrix (of every curve that has it).
        #[arg(
            long,
            allow_negative_numbers = true,
            value_name = "N",
            requires = "knots"
        )]
        segment: Option<usize>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Print the properties of a basis, proved from its matrix; with --knots, how each curve of
    /// a knot file joins at each knot (C0, C1, G1 and its ratio).
    Analyze {
        /// The basis, such as `tspline(t1=0.25)` (with --knots: of curves that name none).
        #[arg(required_unless_present = "knots")]
        spec: Option<String>,
        #[command(flatten)]
        curves: CurvesOf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Write the vertices of the curves in a knot file.
    Tessellate {
        #[command(flatten)]
        input: Input,
        /// Samples per segment.
        #[arg(long, default_value_t = 16, allow_negative_numbers = true, value_parser = parse_samples)]
        samples: u32,
        /// Instead of --samples: as many samples per segment as keep the polyline within TOL of
        /// the curve (world units).
        #[arg(long, value_name = "TOL", conflicts_with = "samples", allow_hyphen_values = true, value_parser = parse_tolerance)]
        tolerance: Option<f64>,
        /// Use the f64 CPU reference instead of the GPU.
        #[arg(long)]
        cpu: bool,
        /// Output format.
        #[arg(long, value_enum, default_value_t = OutFormat::Csv)]
        format: OutFormat,
        /// Output file (standard output if absent; a binary USD stage is not written to a
        /// terminal).
        #[arg(short, long, value_parser = io::output_parser())]
        output: Option<PathBuf>,
        #[command(flatten)]
        stage: usd_out::StageFlags,
    },
    /// Write the curves as exact cubic Bézier SVG paths.
    Svg {
        #[command(flatten)]
        input: Input,
        /// Output file (standard output if absent).
        #[arg(short, long, value_parser = io::output_parser())]
        output: Option<PathBuf>,
    },
    /// Write the curves as a USD stage of exact cubic Bézier BasisCurves (widths included), for
    /// any USD renderer.
    Usd {
        #[command(flatten)]
        input: Input,
        /// The stage to write: `.usda` (text), `.usdc` or `.usd` (binary), `.usdz` (a package
        /// holding one `.usdc`).
        #[arg(short, long, value_parser = io::output_parser())]
        output: PathBuf,
        #[command(flatten)]
        stage: usd_out::StageFlags,
    },
    /// Edit a knot file in the browser: serve a page on 127.0.0.1 and print its URL (with its
    /// secret token) as the first line; Ctrl-C ends it (status 130). See docs/editor.md.
    Edit {
        /// The JSON knot file to edit; Save writes it (created on the first save if missing).
        #[arg(default_value = "knots.json")]
        path: PathBuf,
        /// The port on 127.0.0.1 (default: a free one).
        #[arg(long, default_value_t = 0)]
        port: u16,
    },
    /// Print this message or the help of the given command.
    Help {
        /// The command whose help to print.
        command: Option<String>,
    },
}

/// `tessellate --format`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum OutFormat {
    /// Header `curve,segment,t,x,y,z,w,dx,dy,dz,u`, one line per vertex.
    Csv,
    /// The same fields, as an array of objects.
    Json,
    /// The 32-byte GPU records, nothing else.
    Bin,
    /// A USD stage, text: the vertices as `linear` BasisCurves with their widths.
    Usda,
    /// The same USD stage, binary (a crate file).
    Usdc,
    /// The same USD stage as a `.usdz` package holding one `.usdc`.
    Usdz,
}

/// `matrix` and `analyze` of the curves in a knot file.
#[derive(clap::Args)]
struct CurvesOf {
    /// A knot file (JSON, CSV or USD) whose curves to print, each knot with its own parameters
    /// where the file gives them.
    #[arg(long)]
    knots: Option<PathBuf>,
    /// With --knots: the end mode of curves that do not name one.
    #[arg(long, default_value = "open", value_parser = parse_ends)]
    ends: Ends,
    /// With --knots, a composition arc (sublayer, reference, payload) whose layer cannot be read
    /// (missing, a folder, a FIFO or device, too large, not USD) is an error (`error`, status 2)
    /// or one warning line per arc (`warn`), the stage read without it.
    #[arg(long, value_enum, default_value_t = MissingArcsFlag::Error, requires = "knots")]
    missing_arcs: MissingArcsFlag,
}

impl CurvesOf {
    /// The curves and where each is in the file, `spec` the basis of those that name none.
    fn load(&self, spec: Option<&str>) -> Result<Option<Vec<(Curve, String)>>, Failure> {
        let Some(knots) = &self.knots else {
            return Ok(None);
        };
        let input = Input {
            basis: spec.map(str::to_string),
            knots: knots.clone(),
            ends: self.ends,
            time: None,
            prim: None,
            missing_arcs: self.missing_arcs,
        };
        tessellate::curves_with_origins(&input).map(Some)
    }
}

/// The knot file and the defaults for curves that do not name their own basis or ends.
#[derive(clap::Args)]
struct Input {
    /// The basis of curves that do not name one.
    #[arg(long)]
    basis: Option<String>,
    /// The knot file: JSON, CSV, or a USD stage (`.usd`, `.usda`, `.usdc`, `.usdz`: its
    /// BasisCurves and HermiteCurves prims in world space, each naming its own basis).
    #[arg(long)]
    knots: PathBuf,
    /// The end mode of curves that do not name one.
    #[arg(long, default_value = "open", value_parser = parse_ends)]
    ends: Ends,
    /// USD only: evaluate time-sampled values at this time code (without it: default values, or
    /// the stage's start time where there are only time samples).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_time)]
    time: Option<f64>,
    /// USD only: read only the prims at or below this path, such as `/World/groom`.
    #[arg(long, value_name = "PATH")]
    prim: Option<String>,
    /// USD only: a composition arc (sublayer, reference, payload) whose layer cannot be read
    /// (missing, a folder, a FIFO or device, too large, not USD) is an error (`error`, status 2)
    /// or one warning line per arc (`warn`), the stage read without it.
    #[arg(long, value_enum, default_value_t = MissingArcsFlag::Error)]
    missing_arcs: MissingArcsFlag,
}

fn parse_time(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(t) if t.is_finite() => Ok(t),
        _ => Err(format!("`{s}` is not a finite time code")),
    }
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

fn parse_stiffness(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if (0.0..=1.0).contains(&x) => Ok(x),
        _ => Err(format!("`{s}` is not a stiffness from 0 to 1")),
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
        // Help goes to standard output; a closed or full one is no reason to panic, but a
        // failure (status 1) that says so.
        if let Err(f) = io::say(e.render().to_string().trim_end()) {
            return exit_code(Err(f));
        }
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
    io::warn(&format!(
        "matspline: {}; see `matspline --help`",
        words.join(" ")
    ));
    ExitCode::from(2)
}

fn parse_ends(s: &str) -> Result<Ends, String> {
    s.parse()
        .map_err(|e: matspline::spline::UnknownEnds| e.to_string())
}

/// A failure, classified by the exit statuses of `docs/cli.md`.
#[derive(Debug)]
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

/// `msg` as one paragraph: wgpu's and other multi-line messages on one line.
fn one_paragraph(msg: &str) -> String {
    msg.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn main() -> ExitCode {
    timings::start();
    io::remove_temporaries_on_signal();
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
    let code = exit_code(run(command));
    timings::phase("done");
    code
}

/// Runs one command: each to the module or function that does it.
fn run(command: Command) -> Outcome {
    match command {
        Command::Figure1 {
            output,
            width,
            height,
            tolerance,
        } => pictures::figure1(&output, width, height, tolerance),
        Command::Render { scene, output } => pictures::render(&scene, output),
        Command::Hair {
            output,
            strands,
            seed,
            strands_file,
            time,
            prim,
            missing_arcs,
            basis,
            ends,
            samples,
            tolerance,
            width,
            height,
            root_stiffness,
        } => pictures::hair(pictures::HairArgs {
            output,
            strands,
            seed,
            strands_file,
            usd: matspline::formats::UsdOptions {
                time,
                prim,
                missing_arcs: missing_arcs.options(),
            },
            basis,
            ends,
            samples,
            tolerance,
            width,
            height,
            root_stiffness,
        }),
        Command::Bench {
            json,
            quick,
            baseline,
            only,
        } => bench(json, quick, baseline, only),
        Command::Matrix {
            spec,
            as_m,
            curves,
            segment,
            json,
        } => matrix_command(spec, as_m, curves, segment, json),
        Command::Analyze { spec, curves, json } => analyze_command(spec, curves, json),
        Command::Tessellate {
            input,
            samples,
            tolerance,
            cpu,
            format,
            output,
            stage,
        } => tessellate_command(&input, samples, tolerance, cpu, format, output, stage),
        Command::Usd {
            input,
            output,
            stage,
        } => tessellate::usd(&input, &output, &stage),
        Command::Svg { input, output } => tessellate::svg(&input, output.as_deref()),
        Command::Edit { path, port } => edit::edit(path, port),
        Command::Help { command } => help(command.as_deref()),
    }
}

/// `matspline help [COMMAND]`: what `--help` prints, of the program or of one command.
fn help(command: Option<&str>) -> Outcome {
    // Named as the binary is (the package is `matspline-cli`), and built, so that a command's
    // usage line reads `matspline COMMAND`.
    let mut cli = <Cli as clap::CommandFactory>::command().bin_name("matspline");
    cli.build();
    let text = match command {
        None => cli.render_long_help(),
        Some(name) => match cli.find_subcommand_mut(name) {
            Some(c) => c.render_long_help(),
            None => {
                return Err(bad(format!(
                    "`{name}` is not a command; see `matspline --help`"
                )));
            }
        },
    };
    io::say(text.to_string().trim_end())
}

/// `matspline matrix`: the per-knot matrices of curves, or one basis's matrix.
fn matrix_command(
    spec: Option<String>,
    as_m: bool,
    curves: CurvesOf,
    segment: Option<usize>,
    json: bool,
) -> Outcome {
    match curves.load(spec.as_deref()) {
        Ok(Some(curves)) => per_knot::matrices(&curves, segment, json),
        Ok(None) => matrix(spec.as_deref().unwrap_or_default(), as_m, json),
        Err(e) => Err(e),
    }
}

/// `matspline analyze`: the joints of curves, or one basis's analysis.
fn analyze_command(spec: Option<String>, curves: CurvesOf, json: bool) -> Outcome {
    match curves.load(spec.as_deref()) {
        Ok(Some(curves)) => per_knot::joints(&curves, json),
        Ok(None) => analyze(spec.as_deref().unwrap_or_default(), json),
        Err(e) => Err(e),
    }
}

/// `matspline tessellate`: samples or a tolerance, written as vertices or as USDA.
fn tessellate_command(
    input: &Input,
    samples: u32,
    tolerance: Option<f64>,
    cpu: bool,
    format: OutFormat,
    output: Option<PathBuf>,
    stage: usd_out::StageFlags,
) -> Outcome {
    use matspline::formats::usd::StageFormat;
    let sampling = match tolerance {
        Some(t) => Sampling::Tolerance(matspline::Tolerance::World(t)),
        None => Sampling::Uniform(samples),
    };
    let vertices = |f| {
        if stage.given() {
            return Err(bad(
                "--up-axis and --meters-per-unit are for USD stages (--format usda, usdc or usdz)",
            ));
        }
        tessellate::tessellate(input, sampling, cpu, f, output.as_deref())
    };
    let usd = |f| tessellate::tessellate_usd(input, sampling, cpu, output.as_deref(), f, &stage);
    match format {
        OutFormat::Csv => vertices(Format::Csv),
        OutFormat::Json => vertices(Format::Json),
        OutFormat::Bin => vertices(Format::Bin),
        OutFormat::Usda => usd(StageFormat::Usda),
        OutFormat::Usdc => usd(StageFormat::Usdc),
        OutFormat::Usdz => usd(StageFormat::Usdz),
    }
}

/// The exit status of `result`, its failure warned on standard error first.
fn exit_code(result: Outcome) -> ExitCode {
    let (code, msg) = match result {
        Ok(()) => return ExitCode::SUCCESS,
        Err(Failure::Input(msg)) => (2, msg),
        Err(Failure::Other(msg)) => (1, msg),
    };
    // Whatever happens to standard error, the status says what happened.
    io::warn(&format!("matspline: {}", one_paragraph(&msg)));
    ExitCode::from(code)
}

fn basis(spec: &str) -> Result<Basis, Failure> {
    spec.parse()
        .map_err(|e| bad(format!("basis `{spec}`: {e}")))
}

/// `--basis SPEC` as a family and its values (what per-knot parameters override), checked to
/// make a basis.
fn family(spec: &str) -> Result<matspline::spline::spec::Parsed, Failure> {
    let parsed = matspline::spline::spec::parse_family(spec)
        .map_err(|e| bad(format!("basis `{spec}`: {e}")))?;
    parsed
        .basis()
        .map_err(|e| bad(format!("basis `{spec}`: {e}")))?;
    Ok(parsed)
}

fn matrix(spec: &str, as_m: bool, json: bool) -> Outcome {
    let b = basis(spec)?;
    let text = if as_m {
        let p = analysis::m_spline(&b)
            .map_err(|why| bad(format!("`{spec}` is not an M-spline: {why}")))?;
        if json {
            serde_json::to_string(&p).map_err(|e| Failure::Other(e.to_string()))?
        } else {
            p.to_spec()
        }
    } else if json {
        serde_json::json!({"basis": spec, "step": b.step(), "matrix": b.matrix()}).to_string()
    } else {
        output::matrix_table(spec, &b)
    };
    io::say(&text)
}

fn analyze(spec: &str, json: bool) -> Outcome {
    let a: Analysis = analysis::analyze(&basis(spec)?);
    let text = if json {
        serde_json::to_string_pretty(&a).map_err(|e| Failure::Other(e.to_string()))?
    } else {
        output::analysis_table(&a)
    };
    io::say(&text)
}

/// GPU failures: sizes and inputs the device cannot take are bad input (status 2), the machine's
/// own failures status 1. `cpu_hint`: the command has `--cpu`, which needs no GPU.
fn gpu_failure(e: GpuError, cpu_hint: bool) -> Failure {
    match e {
        GpuError::TooLarge { .. }
        | GpuError::InputTooLarge { .. }
        | GpuError::BindingTooSmall { .. }
        | GpuError::KnotNotFinite { .. } => bad(e),
        GpuError::Batch(ref b @ matspline::BatchError::OutOfF32 { .. }) if cpu_hint => {
            bad(format!("{b}; pass --cpu"))
        }
        GpuError::Batch(_) => bad(e),
        GpuError::OutOfMemory(_) => bad(format!(
            "{e}: the request is larger than this GPU can hold; ask for less"
        )),
        GpuError::NoAdapter if cpu_hint => Failure::Other(format!(
            "{e}, or pass --cpu to use the f64 CPU reference instead"
        )),
        other => Failure::Other(other.to_string()),
    }
}

/// Ribbon errors: sizes are bad input (a groom whose knots overflow one storage binding too), the
/// GPU's own failures are [`gpu_failure`]'s.
fn ribbon_failure(e: RibbonError) -> Failure {
    match e {
        RibbonError::Gpu(e) => gpu_failure(e, false),
        other => bad(other),
    }
}

fn bench(
    json: bool,
    quick: bool,
    baseline: Option<std::path::PathBuf>,
    only: Option<String>,
) -> Outcome {
    let gpu = gpu_start::device(false)?;
    let mut options = if quick {
        bench::Options::quick()
    } else {
        bench::Options::full()
    };
    if let Some(b) = &baseline {
        if !b.is_file() {
            return Err(bad(format!("--baseline {}: not a file", b.display())));
        }
    }
    options.baseline = baseline;
    options.only = only;
    options.program = Some(std::env::current_exe().map_err(|e| Failure::Other(e.to_string()))?);
    let note = |text: &str| {
        if io::warn(text) {
            Ok(())
        } else {
            Err(Failure::Other("cannot write to standard error".into()))
        }
    };
    note(&format!(
        "{} ({}): measuring…",
        gpu.info.name, gpu.info.driver_info
    ))?;
    let mut quiet = false;
    let report = bench::run(&gpu, &options, |r| {
        if !json && !quiet {
            quiet = !io::warn(&format!("  {}", output::bench_line(r)));
        }
    })
    .map_err(|e| gpu_failure(e, false))?;
    let text = if json {
        serde_json::to_string_pretty(&report).map_err(|e| Failure::Other(e.to_string()))?
    } else {
        output::bench_table(&report)
    };
    io::say(&text)
}
