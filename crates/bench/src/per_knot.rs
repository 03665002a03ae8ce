//! The `gpu-per-knot` rows: knots with their own Kochanek–Bartels keys against the uniform path, turn about, at the same size.
//!
//! Both tessellate the benchmark's helix at [`SAMPLES`] per segment: once as one Catmull-Rom
//! basis (`gpu-per-knot@uniform`), once with every key its own tension, continuity and bias
//! (`gpu-per-knot`), whose shader builds each segment's matrix from its two knots' conditions.
//! The two are timed in alternating rounds, so that the machine's drift between minutes falls on
//! both alike; the row's median is the median of its rounds' medians.

use super::{Row, SAMPLES, Timestamps, chunking, median, row, time_passes, workload};
use matspline::gpu::headless::Headless;
use matspline::spline::per_knot::KnotConditions;
use matspline::{Basis, Batch, Curve, GpuError, Tessellator, UploadOptions};

/// Rounds of each, alternating.
const ROUNDS: usize = 3;

/// The helix of `segments` segments with a key per knot whose tension, continuity and bias sweep
/// along it (every segment's matrix differs from its neighbours').
pub fn keyed(segments: u64) -> Curve {
    let c = workload(&Basis::catmull_rom(), segments);
    let conditions = (0..c.knots.len())
        .map(|k| {
            let a = k as f64 * 0.013;
            KnotConditions::kochanek_bartels(
                0.5 * a.sin(),
                0.3 * (1.7 * a).cos(),
                0.4 * (0.6 * a).sin(),
            )
        })
        .collect();
    Curve::per_knot(c.knots, conditions, c.ends).expect("finite keys, one per knot")
}

/// The rows for each of `sizes`.
pub fn rows(
    gpu: &Headless,
    tessellator: &Tessellator,
    stamps: Option<&Timestamps>,
    sizes: &[u64],
    runs: usize,
) -> Result<Vec<Row>, GpuError> {
    let limits = gpu.device.limits();
    let max_output = limits.max_buffer_size.min(1 << 30);
    let mut rows = Vec::new();
    for &n in sizes {
        let (chunk, passes) = chunking(n, max_output);
        let uniform = Batch::uniform(&[workload(&Basis::catmull_rom(), chunk)], SAMPLES)?;
        let keyed = Batch::uniform(&[keyed(chunk)], SAMPLES)?;
        let resident = [
            tessellator.upload(&gpu.device, &uniform, &UploadOptions::uniform())?,
            tessellator.upload(&gpu.device, &keyed, &UploadOptions::uniform())?,
        ];
        let mut medians = [Vec::new(), Vec::new()];
        let mut stamped = [true, true];
        for _ in 0..ROUNDS {
            for (k, batch) in resident.iter().enumerate() {
                let (stamp, wall) = time_passes(gpu, stamps, runs, |pass| {
                    for _ in 0..passes {
                        tessellator.encode_pass(pass, batch);
                    }
                })?;
                stamped[k] &= stamp.is_some();
                medians[k].push(stamp.unwrap_or(wall));
            }
        }
        let segments = chunk * passes;
        for (k, (name, basis)) in [
            ("gpu-per-knot@uniform", "catmull-rom"),
            ("gpu-per-knot", "kochanek-bartels"),
        ]
        .into_iter()
        .enumerate()
        {
            let timing = if stamped[k] { "timestamp" } else { "wall" };
            rows.push(row(name, basis, segments, median(&mut medians[k]), timing));
        }
    }
    Ok(rows)
}
