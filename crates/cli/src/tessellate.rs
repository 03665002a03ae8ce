//! `matspline tessellate` and `matspline svg`: curves from a knot file, written as vertices or SVG.
//!
//! The GPU path streams: curves are cut into batches the device takes whole ([`Batch::split`]),
//! and each batch's vertices go to the output a piece at a time as they come back, so the run
//! holds one batch's output on the device and a 64 MiB piece on the host, never the whole output
//! twice. The CPU path writes the `f64` reference's vertices one by one.

use crate::origins::Origins;
use crate::usd_out::{self, StageFlags};
use crate::vertices::{self, Chunks, Format, RefWriter, Sites};
use crate::{Failure, Input, Outcome, bad, budget, family, gpu_start, io, pipeline_cache, timings};
use matspline::formats::usd::StageFormat;
use matspline::formats::{Colour, knot_file};
use matspline::gpu::{StreamOptions, UploadOptions};
use matspline::spline::{Tolerance, bezier, flatten, reference};
use matspline::wgpu;
use matspline::{Batch, Curve, GpuError, Tessellator, Vertex};
use std::ops::Range;
use std::path::Path;

/// How `tessellate` samples: a uniform `S`, or a tolerance.
#[derive(Clone, Copy)]
pub enum Sampling {
    Uniform(u32),
    Tolerance(Tolerance),
}

impl Sampling {
    /// The flag that chose it, for messages.
    fn flag(self) -> String {
        match self {
            Sampling::Uniform(s) => format!("--samples {s}"),
            Sampling::Tolerance(t) => format!("--tolerance {}", t.world()),
        }
    }

    /// The library's upload options for it, with adaptive buffers of `vertices`.
    fn upload_options<'a>(self, vertices: u64) -> UploadOptions<'a> {
        match self {
            Sampling::Uniform(_) => UploadOptions::uniform(),
            Sampling::Tolerance(t) => UploadOptions::adaptive(t).with_capacity(vertices),
        }
    }
}

/// The most of a knot file a run reads: a quarter of the memory it may take (its JSON parses into
/// several times its size), at most 1 GiB.
fn read_limit() -> u64 {
    (budget::available() / 4).min(matspline::formats::READ_LIMIT)
}

/// Loads the knot file and gives every curve its basis and ends, checking that each has segments.
pub fn curves(input: &Input) -> Result<Vec<Curve>, Failure> {
    Ok(curves_with_origins(input)?
        .into_iter()
        .map(|(c, _)| c)
        .collect())
}

/// One prim's worth of curves for a USD output: its name, the curves, each one's family spec and
/// colour.
struct PrimCurves {
    name: String,
    curves: Vec<Curve>,
    origins: Vec<String>,
    families: Vec<Option<String>>,
    colours: Vec<Option<Colour>>,
}

impl PrimCurves {
    /// Its curves' origins in `file`, for messages.
    fn named(&self, file: &Path) -> Origins {
        Origins::listed(file.display().to_string(), self.origins.clone())
    }
}

/// [`curves`] in runs of the prim each came from (the last name of the prim path a USD stage's
/// reader gives each curve), or one run, `curves`, for a knot file: what a USD output writes one
/// prim each.
fn curves_by_prim(input: &Input) -> Result<Vec<PrimCurves>, Failure> {
    let mut out: Vec<(Option<String>, PrimCurves)> = Vec::new();
    for l in load(input)? {
        match out.last_mut() {
            Some((p, run)) if *p == l.prim => {
                run.curves.push(l.curve);
                run.origins.push(l.origin);
                run.families.push(l.family);
                run.colours.push(l.colour);
            }
            _ => {
                let name = l
                    .prim
                    .as_deref()
                    .and_then(|p| p.rsplit('/').next())
                    .filter(|n| !n.is_empty())
                    .unwrap_or("curves")
                    .to_string();
                let run = PrimCurves {
                    name,
                    curves: vec![l.curve],
                    origins: vec![l.origin],
                    families: vec![l.family],
                    colours: vec![l.colour],
                };
                out.push((l.prim, run));
            }
        }
    }
    Ok(out.into_iter().map(|(_, run)| run).collect())
}

/// `--time`, `--prim` and `--missing-arcs warn` are for USD stages only: an input error on any
/// other file.
pub fn usd_flags(path: &Path, usd: &matspline::formats::UsdOptions) -> Result<(), Failure> {
    if !matspline::formats::is_usd(path) && (usd.time.is_some() || usd.prim.is_some()) {
        return Err(bad(format!(
            "{}: --time and --prim are for USD stages (.usd, .usda, .usdc, .usdz)",
            path.display()
        )));
    }
    let warn = matches!(usd.missing_arcs, matspline::formats::MissingArcs::Warn(_));
    if !matspline::formats::is_usd(path) && warn {
        return Err(bad(format!(
            "{}: --missing-arcs is for USD stages (.usd, .usda, .usdc, .usdz)",
            path.display()
        )));
    }
    Ok(())
}

/// [`curves`], each with where the file has it (`line 14`, `/World/groom, curve 3`).
pub fn curves_with_origins(input: &Input) -> Result<Vec<(Curve, String)>, Failure> {
    Ok(load(input)?
        .into_iter()
        .map(|l| (l.curve, l.origin))
        .collect())
}

/// One curve as loaded: where the file has it, the USD prim it comes from (none for a knot
/// file), its family's spec (its own, or `--basis` where it names none) and its colour, where the
/// file gives one.
struct Loaded {
    curve: Curve,
    origin: String,
    prim: Option<String>,
    family: Option<String>,
    colour: Option<Colour>,
}

/// The knot file's curves ([`curves_with_origins`]), each with its prim and family.
fn load(input: &Input) -> Result<Vec<Loaded>, Failure> {
    let usd = matspline::formats::UsdOptions {
        time: input.time,
        prim: input.prim.clone(),
        missing_arcs: input.missing_arcs.options(),
    };
    usd_flags(&input.knots, &usd)?;
    let file = knot_file::load_with(&input.knots, read_limit(), &usd).map_err(bad)?;
    let default = input.basis.as_deref().map(family).transpose()?;
    let name = input.knots.display();
    file.into_iter()
        .map(|fc| {
            let origin = fc.origin.clone();
            let prim = fc.prim.clone();
            let family = match (&fc.family, fc.basis) {
                (Some(f), _) => Some(f.to_spec()),
                (None, None) => default.as_ref().map(|d| d.to_spec()),
                (None, Some(_)) => None,
            };
            let colour = fc.colour.clone();
            if fc.basis.is_none() && default.is_none() {
                return Err(bad(format!(
                    "{name}: {origin} names no basis and --basis is not given"
                )));
            }
            let curve = fc
                .into_curve(default.as_ref(), input.ends)
                .map_err(|e| bad(format!("{name}: {e}")))?;
            curve
                .segment_count()
                .map_err(|e| bad(format!("{name}: {origin}: {e}")))?;
            Ok(Loaded {
                curve,
                origin,
                prim,
                family,
                colour,
            })
        })
        .collect()
}

/// Each curve's sample count per segment, counted on the CPU (for a tolerance, exactly as the
/// GPU counts), and the total vertices.
fn plan_counts(curves: &[Curve], sampling: Sampling) -> Result<(Vec<Vec<u32>>, u128), Failure> {
    let counts: Vec<Vec<u32>> = match sampling {
        Sampling::Uniform(s) => curves
            .iter()
            .map(|c| c.segment_count().map(|n| vec![s; n]).map_err(bad))
            .collect::<Result<_, _>>()?,
        Sampling::Tolerance(t) => curves
            .iter()
            .map(|c| flatten::counts(c, t).map_err(bad))
            .collect::<Result<_, _>>()?,
    };
    let total = counts
        .iter()
        .map(|c| c.iter().map(|&n| n as u128).sum::<u128>() + 1)
        .sum();
    Ok((counts, total))
}

/// `matspline tessellate`.
pub fn tessellate(
    input: &Input,
    sampling: Sampling,
    cpu: bool,
    format: Format,
    path: Option<&Path>,
) -> Outcome {
    let (curves, origins): (Vec<Curve>, Vec<String>) =
        curves_with_origins(input)?.into_iter().unzip();
    timings::phase("read the knots");
    let origins = Origins::listed(input.knots.display().to_string(), origins);
    let (counts, total) = plan_counts(&curves, sampling)?;
    timings::phase("counted the vertices");
    let output_bytes = total * Vertex::SIZE as u128;
    // An output larger than the memory the run may take is refused before anything is made
    // (the command line's contract), with the size it would have needed.
    budget::check(
        output_bytes,
        &format!("{} ({total} vertices of output)", sampling.flag()),
    )?;
    let mut out = io::Output::open(path)?;
    let written = if cpu {
        write_cpu(format, out.writer(), &curves, sampling)
    } else {
        let gpu = gpu_start::device(true)?;
        timings::phase("started the device");
        let kept = pipeline_cache::Kept::open(&gpu);
        let tessellator =
            Tessellator::with_options(&gpu.device, kept.options(gpu.tessellator_options()))
                .map_err(|e| origins.gpu(e, true))?;
        timings::phase("made the tessellator");
        let limits = tessellator.batch_limits();
        // The device holds two 32 MiB windows of a uniform batch's output (a whole adaptive
        // batch's output), the host a 64 MiB piece of it.
        let device_output = match sampling {
            Sampling::Uniform(_) => 64 << 20,
            Sampling::Tolerance(_) => output_bytes.min(limits.buffer as u128),
        };
        let held = device_output + (64 << 20);
        budget::check(
            held + curves
                .iter()
                .map(|c| c.knots.len() as u128 * 96)
                .sum::<u128>(),
            &format!("{} ({total} vertices)", sampling.flag()),
        )?;
        // Batched before anything is written: a curve the GPU cannot take is refused, naming
        // its file and origin, with nothing on standard output.
        let parts = split(&curves, sampling, &tessellator, &origins)?;
        timings::phase("laid out the batches");
        let written = write_gpu(
            format,
            &mut out,
            (&parts, &counts),
            sampling,
            (&gpu.device, &gpu.queue, &tessellator),
            &origins,
        )?;
        // The pipelines are compiled: kept for the next run.
        kept.keep();
        written
    };
    timings::phase("tessellated and wrote the vertices");
    let done = out.finish(written);
    timings::phase("finished the output");
    done
}

/// The reference's vertices, curve by curve: for a uniform `S`, made on every core a block at a
/// time ([`ordered::write_blocks`]), byte for byte what one vertex after another writes.
fn write_cpu(
    format: Format,
    out: &mut dyn std::io::Write,
    curves: &[Curve],
    sampling: Sampling,
) -> std::io::Result<()> {
    vertices::begin(format, out)?;
    match sampling {
        Sampling::Uniform(s) => {
            let samplers = curves
                .iter()
                .map(|c| reference::Uniform::new(c, s))
                .collect::<Result<Vec<_>, _>>()
                .map_err(std::io::Error::other)?;
            vertices::write_reference(format, out, &samplers)?;
        }
        Sampling::Tolerance(t) => {
            let mut writer = RefWriter::new(format);
            for (n, c) in curves.iter().enumerate() {
                for v in reference::adaptive(c, t).map_err(std::io::Error::other)? {
                    writer.write(out, n, &v)?;
                }
            }
        }
    }
    vertices::end(format, out)
}

/// The GPU's vertices, batch by batch, streamed into the output as they come back (in place
/// where the device's outputs are mappable). The outer `Result` is the run's (a GPU failure), the
/// inner the output's (a write failure).
fn write_gpu(
    format: Format,
    out: &mut io::Output,
    (parts, counts): (&[Batch], &[Vec<u32>]),
    sampling: Sampling,
    gpu: (&wgpu::Device, &wgpu::Queue, &Tessellator),
    origins: &Origins,
) -> Result<std::io::Result<()>, Failure> {
    let sink = out.writer();
    if let Err(e) = vertices::begin(format, sink) {
        return Ok(Err(e));
    }
    let mut chunks = Chunks::new(format);
    let mut sites: Option<(Range<usize>, Sites)> = None;
    let mut failed: Option<std::io::Error> = None;
    on_gpu((parts, counts), sampling, gpu, origins, |range, chunk| {
        if sites.as_ref().is_none_or(|(r, _)| r != range) {
            sites = Some((
                range.clone(),
                Sites::new(&counts[range.clone()], range.start),
            ));
        }
        let (_, at) = sites.as_mut().expect("made above");
        if let Err(e) = chunks.write(sink, at, chunk) {
            failed = Some(e);
        }
        failed.is_none()
    })?;
    if let Some(e) = failed {
        return Ok(Err(e));
    }
    Ok(vertices::end(format, sink))
}

/// `curves` cut into batches the device takes whole (as many curves as one buffer of the device
/// holds); a curve the GPU cannot take is an error naming it by `origins`.
fn split(
    curves: &[Curve],
    sampling: Sampling,
    tessellator: &Tessellator,
    origins: &Origins,
) -> Result<Vec<Batch>, Failure> {
    let samples = match sampling {
        Sampling::Uniform(s) => s,
        // The parts of an adaptive run are cut like a uniform batch of one sample a segment:
        // the inputs are the same; each part's output is sized from the CPU's counts.
        Sampling::Tolerance(_) => 1,
    };
    Batch::split(curves, samples, tessellator.batch_limits())
        .map_err(|e| origins.gpu(GpuError::Batch(e), true))
}

/// Tessellates the `parts` ([`split`]) on the GPU batch by batch, handing each batch's vertices to
/// `consume(curves of the batch, piece)` as they come back, in order; stops after the batch in
/// which `consume` returns `false`. For a tolerance, each batch's output is sized from the CPU's
/// `counts`, which the GPU must match.
fn on_gpu(
    (parts, counts): (&[Batch], &[Vec<u32>]),
    sampling: Sampling,
    (device, queue, tessellator): (&wgpu::Device, &wgpu::Queue, &Tessellator),
    origins: &Origins,
    mut consume: impl FnMut(&Range<usize>, &[Vertex]) -> bool,
) -> Result<(), Failure> {
    for part in parts {
        let range = part.first_curve()..part.first_curve() + part.curve_count();
        let mut going = true;
        let mut each = |chunk: &[Vertex]| {
            if going {
                going = consume(&range, chunk);
            }
        };
        // The CPU's count, which the GPU's must match (for a tolerance, the output's size).
        let vertices: u64 = counts[range.clone()]
            .iter()
            .map(|c| c.iter().map(|&n| n as u64).sum::<u64>() + 1)
            .sum();
        let total = match sampling {
            // Streamed through two windows of 32 MiB: the device holds the inputs and those, not
            // the whole output (nor does it zero and fault in memory for all of it).
            Sampling::Uniform(_) => tessellator
                .stream(device, queue, part, StreamOptions::default(), &mut each)
                .map_err(|e| origins.gpu(e, true))?,
            Sampling::Tolerance(_) => {
                let mut gpu = tessellator
                    .upload(device, part, &sampling.upload_options(vertices))
                    .map_err(|e| origins.gpu(e, true))?;
                let total = tessellator
                    .run(device, queue, &mut gpu)
                    .map_err(|e| origins.gpu(e, true))?;
                if total == vertices {
                    gpu.read_vertices_with(device, queue, &mut each)
                        .map_err(|e| origins.gpu(e, true))?;
                }
                total
            }
        };
        timings::phase("tessellated and wrote a batch");
        if total != vertices {
            return Err(Failure::Other(format!(
                "the GPU counted {total} vertices where the CPU counts {vertices}; this is a bug"
            )));
        }
        if !going {
            break;
        }
    }
    Ok(())
}

/// Bytes a vertex of `tessellate --format usda|usdc|usdz` takes at the run's peak: the prims'
/// points and widths, the stage openusd builds of them, and its bytes, whose buffer grows by
/// doubling. Measured as the process's `VmPeak` less its start, at 1.6 M, 6.4 M and 16 M
/// vertices: `.usda` 87, 119 and 150 bytes a vertex (its text is 44 bytes a vertex: a buffer
/// doubled at the worst moment holds 44 more), `.usdc` 58 at most (16 bytes of file a vertex),
/// `.usdz` 86; each with a margin for the doubling and a quarter more.
fn usd_bytes_per_vertex(format: StageFormat) -> u128 {
    match format {
        StageFormat::Usda => USDA_BYTES_PER_VERTEX,
        StageFormat::Usdc => USDC_BYTES_PER_VERTEX,
        StageFormat::Usdz => USDZ_BYTES_PER_VERTEX,
    }
}

const USDA_BYTES_PER_VERTEX: u128 = 200;
const USDC_BYTES_PER_VERTEX: u128 = 100;
const USDZ_BYTES_PER_VERTEX: u128 = 140;

/// Bytes a knot of `matspline usd` takes at the run's peak: its Bézier control points, widths and
/// round-trip record, as values and as the stage's bytes. Measured by bisecting `ulimit -v` at
/// 100 000 and 400 000 knots: 800 bytes a knot for `.usda`, 630 for `.usdc`, 700 for `.usdz`;
/// rounded up by a quarter.
const USD_BYTES_PER_KNOT: u128 = 1024;

/// `tessellate --format usda|usdc|usdz`: the vertices as `linear` BasisCurves, one prim per input
/// prim (or one, `curves`, for a knot file), each curve's vertices a polyline with their widths.
/// The whole output is held (as the stage's bytes).
pub fn tessellate_usd(
    input: &Input,
    sampling: Sampling,
    cpu: bool,
    path: Option<&Path>,
    format: StageFormat,
    stage: &StageFlags,
) -> Outcome {
    use matspline::formats::usd::linear_prim;
    let format = usd_out::format_for(path, Some(format))?;
    let groups = curves_by_prim(input)?;
    let curves: Vec<Curve> = groups
        .iter()
        .flat_map(|g| g.curves.iter().cloned())
        .collect();
    let (counts, total) = plan_counts(&curves, sampling)?;
    // Held as polylines, as prims, as openusd's stage and as its bytes: refused before any of it
    // is made where the run cannot hold it.
    let need = total * usd_bytes_per_vertex(format);
    let what = format!("{} ({total} vertices as a USD stage)", sampling.flag());
    budget::check(need, &what)?;
    let polylines = if cpu {
        cpu_polylines(&curves, sampling)?
    } else {
        let origins = groups.iter().flat_map(|g| g.origins.iter().cloned());
        let origins = Origins::listed(input.knots.display().to_string(), origins.collect());
        gpu_polylines(&curves, &counts, sampling, &origins, (need, &what))?
    };
    drop(curves);
    // One prim per input prim, its curves' polylines in order.
    let mut prims = Vec::with_capacity(groups.len());
    let mut first = 0;
    for g in &groups {
        let lines = &polylines[first..first + g.curves.len()];
        let prim = linear_prim(&g.name, lines, None);
        prims.push(prim.map_err(|e| g.named(&input.knots).usd(e))?);
        first += g.curves.len();
    }
    // The prims hold what the stage needs: the polylines go before openusd makes its copy.
    drop(polylines);
    usd_out::write_stage(path, &prims, format, stage)
}

/// Each curve's vertices as the `f64` reference makes them.
fn cpu_polylines(curves: &[Curve], sampling: Sampling) -> Result<Vec<Vec<glam::DVec4>>, Failure> {
    curves
        .iter()
        .map(|c| {
            match sampling {
                Sampling::Uniform(s) => {
                    reference::uniform(c, s).map(|vs| vs.map(|v| v.position).collect())
                }
                Sampling::Tolerance(t) => {
                    reference::adaptive(c, t).map(|vs| vs.into_iter().map(|v| v.position).collect())
                }
            }
            .map_err(bad)
        })
        .collect()
}

/// Each curve's vertices as the GPU makes them, `counts` the CPU's (which the GPU's must match);
/// errors name the curve by `origins`. The run's memory `need` (for `what`) is checked again
/// once the driver has started.
fn gpu_polylines(
    curves: &[Curve],
    counts: &[Vec<u32>],
    sampling: Sampling,
    origins: &Origins,
    (need, what): (u128, &str),
) -> Result<Vec<Vec<glam::DVec4>>, Failure> {
    let gpu = gpu_start::device(true)?;
    // Again with the driver started, which maps hundreds of MB (lavapipe): the stage must still fit.
    budget::check(need, what)?;
    let kept = pipeline_cache::Kept::open(&gpu);
    let tessellator =
        Tessellator::with_options(&gpu.device, kept.options(gpu.tessellator_options()))
            .map_err(|e| origins.gpu(e, true))?;
    let parts = split(curves, sampling, &tessellator, origins)?;
    let mut all: Vec<Vertex> = Vec::new();
    let device = (&gpu.device, &gpu.queue, &tessellator);
    on_gpu((&parts, counts), sampling, device, origins, |_, chunk| {
        all.extend_from_slice(chunk);
        true
    })?;
    kept.keep();
    let mut at = 0;
    counts
        .iter()
        .map(|c| {
            let n = c.iter().map(|&n| n as usize).sum::<usize>() + 1;
            let line = all
                .get(at..at + n)
                .map(|vs| {
                    vs.iter()
                        .map(|v| glam::Vec4::from_array(v.position).as_dvec4())
                        .collect()
                })
                .ok_or_else(|| Failure::Other("the GPU returned too few vertices".into()));
            at += n;
            line
        })
        .collect()
}

/// `matspline usd`: the curves as exact Bézier `BasisCurves`, one prim per input prim (or one,
/// `curves`, for a knot file), each with matspline's round-trip record of its curves and their
/// families, as the stage format `path`'s extension names.
pub fn usd(input: &Input, path: &Path, stage: &StageFlags) -> Outcome {
    use matspline::formats::usd::bezier_prim_with;
    let format = usd_out::format_for(Some(path), None)?;
    let groups = curves_by_prim(input)?;
    let knots: u128 = groups
        .iter()
        .flat_map(|g| &g.curves)
        .map(|c| c.knots.len() as u128)
        .sum();
    budget::check(
        knots * USD_BYTES_PER_KNOT,
        &format!("{knots} knots as a USD stage of exact Bézier curves"),
    )?;
    let prims = groups
        .iter()
        .map(|g| {
            bezier_prim_with(&g.name, &g.curves, &g.families)
                .and_then(|p| p.with_colours(&g.curves, &g.colours))
                .map_err(|e| g.named(&input.knots).usd(e))
        })
        .collect::<Result<Vec<_>, _>>()?;
    usd_out::write_stage(Some(path), &prims, format, stage)
}

/// `matspline svg`.
pub fn svg(input: &Input, path: Option<&Path>) -> Outcome {
    let curves = curves(input)?;
    let text = bezier::to_svg(&curves).map_err(bad)?;
    let mut out = io::Output::open(path)?;
    let written = out.writer().write_all(text.as_bytes());
    out.finish(written)
}
