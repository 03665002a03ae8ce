//! The `cli-*` rows: whole commands as a user runs them, timed from spawn to exit, with their peak memory.
//!
//! - `cli-bin`, `cli-csv`: `matspline tessellate --format bin|csv -o FILE` on a knot file of the
//!   helix (reading the knots, the device, the tessellation, writing the file, new each run);
//!   `cli-bin-cpu` and `cli-csv-cpu` the same with `--cpu`. Their `bytes` are the file's. The
//!   commands keep their compiled pipelines in a cache folder of their own (`XDG_CACHE_HOME`) that
//!   lasts from run to run, as a user's does: `cli-bin` is a second run; `cli-bin-first` is the
//!   same command with an empty cache folder each run, a user's very first.
//! - `cli-read-csv`: `tessellate --samples 1 --cpu --format bin` of the `cli-bin` knot file: the
//!   reading, and one vertex a segment made and written (a sixteenth of `cli-bin-cpu`'s). Its
//!   `bytes` are the knot file's.
//! - `cli-read-usdc`, `cli-read-usda`: the same command on the `cli-hair` groom written as exact
//!   Bézier `BasisCurves` in a binary and a text stage, as another tool writes them (without
//!   matspline's record of its curves): opening, composing and reading the stage, and one vertex
//!   a segment. Their `bytes` are the stage's.
//! - `cli-hair`: `matspline hair -o FILE.png`, the default groom and picture (in the full run): the
//!   groom grown, sorted, tessellated, drawn (as lines: its strands are thinner than 1/√2 px) and written. Its `bytes` are the
//!   PNG's.
//!
//! With a baseline (`matspline bench --baseline PATH`, another build of matspline), each command
//! is also run by it, alternating run for run with this build's so that both meet the same
//! minutes of a noisy machine: rows `NAME@baseline`.

use super::{HAIR_SAMPLES, Options, Row, median, row, workload};
use matspline::formats::usd::{self, StageFormat, StageOptions};
use matspline::hair::{GroomOptions, procedural};
use matspline::{Basis, GpuError};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// One command to time.
struct Job {
    name: String,
    args: Vec<OsString>,
    output: PathBuf,
    /// The file whose size is the row's `bytes`: the output, or the input a reading row reads.
    measured: PathBuf,
    /// Whether each run starts with an empty pipeline cache (a first run) rather than the cache
    /// the runs before left.
    first_run: bool,
    /// The row it makes, from the median time.
    row: Box<dyn Fn(f64) -> Row>,
}

/// The arguments, as `OsString`s.
fn args<S: Into<OsString>>(words: impl IntoIterator<Item = S>) -> Vec<OsString> {
    words.into_iter().map(Into::into).collect()
}

/// A row of `segments` segments at one sample each (the reading rows).
fn one_sample(name: &str, basis: &'static str, segments: u64, t: f64) -> Row {
    let mut r = row(name, basis, segments, t, "wall");
    r.samples = 1;
    r.vertices = segments + 1;
    r.vertices_per_s = r.vertices as f64 / t;
    r
}

/// The `cli-*` rows, in a scratch folder removed after.
pub fn rows(options: &Options) -> Result<Vec<Row>, GpuError> {
    let dir = std::env::temp_dir().join(format!("matspline-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| fail(e.to_string()))?;
    let result = jobs(options, &dir).and_then(|jobs| run(options, &jobs, &dir));
    let _ = std::fs::remove_dir_all(&dir);
    result
}

fn fail(what: String) -> GpuError {
    GpuError::Validation(format!("the cli rows: {what}"))
}

/// The commands, with their knot files written into `dir`.
fn jobs(options: &Options, dir: &Path) -> Result<Vec<Job>, GpuError> {
    let mut jobs = Vec::new();
    let (bin_segments, csv_segments) = options.cli_segments;
    for (format, segments) in [("bin", bin_segments), ("csv", csv_segments)] {
        let knots = dir.join(format!("helix-{segments}.csv"));
        let curve = workload(&Basis::bspline(), segments);
        let text: String = curve
            .knots
            .iter()
            .map(|k| format!("{:?},{:?},{:?}\n", k.x, k.y, k.z))
            .collect();
        std::fs::write(&knots, text).map_err(|e| fail(e.to_string()))?;
        let runs: &[(&str, bool, bool)] = match format {
            "bin" => &[
                ("", false, false),
                ("-first", false, true),
                ("-cpu", true, false),
            ],
            _ => &[("", false, false), ("-cpu", true, false)],
        };
        for &(suffix, cpu, first_run) in runs {
            let name = format!("cli-{format}{suffix}");
            let mut args = args(["tessellate", "--basis", "bspline", "--samples", "16"]);
            args.extend(["--format".into(), format.into(), "--knots".into()]);
            args.push(knots.clone().into());
            if cpu {
                args.push("--cpu".into());
            }
            let row_name = name.clone();
            let output = dir.join(format!("{name}.{format}"));
            jobs.push(Job {
                measured: output.clone(),
                output,
                name,
                args,
                first_run,
                row: Box::new(move |t| row(&row_name, "bspline", segments, t, "wall")),
            });
        }
        if format == "bin" {
            let mut args = args(["tessellate", "--basis", "bspline", "--samples", "1"]);
            args.extend(["--cpu", "--format", "bin", "--knots"].map(OsString::from));
            args.push(knots.clone().into());
            jobs.push(Job {
                name: "cli-read-csv".into(),
                args,
                output: dir.join("cli-read-csv.bin"),
                measured: knots,
                first_run: false,
                row: Box::new(move |t| one_sample("cli-read-csv", "bspline", segments, t)),
            });
        }
    }
    // The hair row's groom, as the stages a pipeline's tools write it to: exact Bézier curves
    // without matspline's record of its own curves (which a build that reads it reads besides,
    // so builds with and without that reading would not read the same).
    let groom = procedural(&GroomOptions {
        strands: options.cli_hair.0,
        ..Default::default()
    });
    let prim = usd::bezier_prim("hair", &groom.strands)
        .map_err(|e| fail(e.to_string()))?
        .without_record();
    let segments: u64 = groom
        .strands
        .iter()
        .map(|c| c.segment_count().map(|n| n as u64))
        .sum::<Result<u64, _>>()
        .map_err(|e| fail(e.to_string()))?;
    for format in [StageFormat::Usdc, StageFormat::Usda] {
        let ext = match format {
            StageFormat::Usda => "usda",
            _ => "usdc",
        };
        let stage = dir.join(format!("groom.{ext}"));
        let bytes = usd::stage(
            std::slice::from_ref(&prim),
            &StageOptions::default(),
            format,
        )
        .map_err(|e| fail(e.to_string()))?;
        std::fs::write(&stage, bytes).map_err(|e| fail(e.to_string()))?;
        let name = format!("cli-read-{ext}");
        let mut args = args(["tessellate", "--samples", "1", "--cpu", "--format", "bin"]);
        args.extend(["--knots".into(), stage.clone().into()]);
        let row_name = name.clone();
        let strands = groom.strands.len() as u64;
        let knots: u64 = groom.strands.iter().map(|c| c.knots.len() as u64).sum();
        jobs.push(Job {
            output: dir.join(format!("{name}.bin")),
            name,
            args,
            measured: stage,
            first_run: false,
            row: Box::new(move |t| {
                let mut r = one_sample(&row_name, "bezier", segments, t);
                r.strands = Some(strands);
                r.knots = Some(knots);
                r
            }),
        });
    }
    let (strands, width, height) = options.cli_hair;
    let mut args = args(["hair", "--strands"]);
    args.extend([strands.to_string(), "--width".into(), width.to_string()].map(OsString::from));
    args.extend(["--height".into(), height.to_string()].map(OsString::from));
    jobs.push(Job {
        name: "cli-hair".into(),
        args,
        output: dir.join("cli-hair.png"),
        measured: dir.join("cli-hair.png"),
        first_run: false,
        row: Box::new(move |t| {
            // The procedural groom's strands: pinned, so a segment fewer than their knots.
            let knots = GroomOptions::default().knots as u64;
            let segments = strands as u64 * (knots - 1);
            let vertices = segments * HAIR_SAMPLES as u64 + strands as u64;
            let mut r = row("cli-hair", "catmull-rom", segments, t, "wall");
            r.samples = HAIR_SAMPLES;
            r.vertices = vertices;
            r.vertices_per_s = vertices as f64 / t;
            r.strands = Some(strands as u64);
            r.knots = Some(strands as u64 * knots);
            r
        }),
    });
    Ok(jobs)
}

/// Runs every job (and the baseline's) once to warm up and `options.runs` times more, the
/// builds taking turns, and makes their rows.
fn run(options: &Options, jobs: &[Job], dir: &Path) -> Result<Vec<Row>, GpuError> {
    let Some(ours) = options.program.as_deref() else {
        return Ok(Vec::new());
    };
    let builds: Vec<(&Path, &str)> = std::iter::once((ours, ""))
        .chain(options.baseline.as_deref().map(|b| (b, "@baseline")))
        .collect();
    let mut rows = Vec::new();
    for job in jobs {
        let mut times = vec![Vec::new(); builds.len()];
        let mut peaks = vec![None; builds.len()];
        let mut bytes = vec![0; builds.len()];
        for run in 0..=options.runs.max(1) {
            for (b, &(exe, _)) in builds.iter().enumerate() {
                // Each build keeps its own pipeline cache, so that neither reads the other's.
                let cache = dir.join(format!("cache-{b}"));
                if job.first_run {
                    let _ = std::fs::remove_dir_all(&cache);
                }
                let (t, peak) = spawn(exe, job, &cache)?;
                if run > 0 {
                    times[b].push(t);
                    peaks[b] = peaks[b].max(peak);
                }
                bytes[b] = std::fs::metadata(&job.measured)
                    .map_err(|e| fail(format!("{}: {e}", job.measured.display())))?
                    .len();
            }
        }
        for (b, &(_, suffix)) in builds.iter().enumerate() {
            let t = median(&mut times[b]);
            let mut r = (job.row)(t);
            r.name = format!("{}{suffix}", job.name);
            r.bytes = bytes[b];
            r.bytes_per_s = r.bytes as f64 / t;
            r.peak_rss_bytes = peaks[b];
            rows.push(r);
        }
    }
    Ok(rows)
}

/// Runs `exe` on the job to a new output file: the wall-clock seconds from spawn to exit, and its
/// peak resident memory where `/proc` reports it (its high-water mark, read every 2 ms until it
/// exits). Its cache folder (`XDG_CACHE_HOME`) is `cache`.
fn spawn(exe: &Path, job: &Job, cache: &Path) -> Result<(f64, Option<u64>), GpuError> {
    // A new file each run, as a user's first run writes (a file replaced is also synced to the
    // disk: about a second a GB more, on either path).
    let _ = std::fs::remove_file(&job.output);
    let start = Instant::now();
    let mut child = Command::new(exe)
        .args(&job.args)
        .arg("-o")
        .arg(&job.output)
        .env("XDG_CACHE_HOME", cache)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| fail(format!("{}: {e}", exe.display())))?;
    let status = format!("/proc/{}/status", child.id());
    let mut peak = None;
    let exit = loop {
        match child.try_wait() {
            Ok(Some(exit)) => break exit,
            Ok(None) => {}
            Err(e) => return Err(fail(e.to_string())),
        }
        if let Some(hwm) = high_water_mark(&status) {
            peak = peak.max(Some(hwm));
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let t = start.elapsed().as_secs_f64();
    if !exit.success() {
        let mut err = String::new();
        if let Some(mut e) = child.stderr.take() {
            use std::io::Read;
            let _ = e.read_to_string(&mut err);
        }
        return Err(fail(format!(
            "{} {:?}: {exit}: {}",
            exe.display(),
            job.args,
            err.trim()
        )));
    }
    Ok((t, peak))
}

/// `VmHWM` of a `/proc/PID/status`, bytes.
fn high_water_mark(status: &str) -> Option<u64> {
    let text = std::fs::read_to_string(status).ok()?;
    let line = text.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_high_water_mark_is_read_from_proc() {
        if !std::path::Path::new("/proc/self/status").exists() {
            return;
        }
        let own = super::high_water_mark("/proc/self/status").expect("VmHWM");
        assert!(own > 1 << 20, "{own} bytes");
        assert_eq!(super::high_water_mark("/proc/self/no-such-file"), None);
    }
}
