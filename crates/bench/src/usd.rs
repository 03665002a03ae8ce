//! The `usd-load` rows: a groom read from a USD stage and tessellated, next to the tessellation of the same curves alone.
//!
//! The procedural groom (`hair::procedural`) is written once as exact Bézier `BasisCurves` in a
//! `.usda` stage (`formats::usd::stage_usda`), in a scratch folder removed after. Each run of
//! `usd-load` then opens and composes the stage, reads the curves into world space
//! (`formats::usd::read`), batches them at [`HAIR_SAMPLES`] samples a segment, uploads and
//! tessellates them on the GPU, waiting for the result; `usd-tessellate` does the same from the
//! curves already in memory, so that the difference is the reading. `bytes` are the stage's.

use super::{HAIR_SAMPLES, Row, time};
use matspline::formats::UsdOptions;
use matspline::formats::usd::{self, bezier_prim, stage_usda};
use matspline::gpu::headless::Headless;
use matspline::hair::{GroomOptions, procedural};
use matspline::{Batch, Curve, GpuError, Tessellator, UploadOptions, Vertex};

/// The two rows for a groom of `strands` strands.
pub fn rows(
    gpu: &Headless,
    tessellator: &Tessellator,
    strands: u64,
    runs: usize,
) -> Result<Vec<Row>, GpuError> {
    let fail = |what: String| GpuError::Validation(format!("the usd rows: {what}"));
    let groom = procedural(&GroomOptions {
        strands: strands as usize,
        ..Default::default()
    });
    let prim = bezier_prim("hair", &groom.strands).map_err(|e| fail(e.to_string()))?;
    let text = stage_usda(&[prim]).map_err(|e| fail(e.to_string()))?;
    let dir = std::env::temp_dir().join(format!("matspline-bench-usd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| fail(e.to_string()))?;
    let path = dir.join("groom.usda");
    let result = (|| {
        std::fs::write(&path, &text).map_err(|e| fail(e.to_string()))?;
        let tessellate = |curves: &[Curve]| -> Result<u64, GpuError> {
            let batch = Batch::uniform(curves, HAIR_SAMPLES)?;
            let mut resident =
                tessellator.upload(&gpu.device, &batch, &UploadOptions::uniform())?;
            tessellator.run(&gpu.device, &gpu.queue, &mut resident)?;
            Ok(batch.vertex_count())
        };
        let read = || -> Result<Vec<Curve>, GpuError> {
            let prims =
                usd::read(&path, &UsdOptions::default()).map_err(|e| fail(e.to_string()))?;
            Ok(prims.into_iter().flat_map(|p| p.curves).collect())
        };
        let curves = read()?;
        let segments: u64 = curves
            .iter()
            .map(|c| c.segment_count().map(|n| n as u64))
            .sum::<Result<u64, _>>()
            .map_err(|e| fail(e.to_string()))?;
        let mut vertices = 0;
        let mut failure = None;
        let loaded = time(runs, || match read().and_then(|c| tessellate(&c)) {
            Ok(v) => vertices = v,
            Err(e) => failure = Some(e),
        });
        let alone = time(runs, || {
            if let Err(e) = tessellate(&curves) {
                failure = Some(e);
            }
        });
        if let Some(e) = failure {
            return Err(e);
        }
        let row = |name: &str, bytes: u64, median_s: f64| Row {
            name: name.into(),
            basis: "bezier",
            segments,
            samples: HAIR_SAMPLES,
            vertices,
            bytes,
            median_s,
            vertices_per_s: vertices as f64 / median_s,
            bytes_per_s: bytes as f64 / median_s,
            timing: "wall",
            tolerance: None,
            strands: Some(strands),
            knots: Some(curves.iter().map(|c| c.knots.len() as u64).sum()),
            peak_rss_bytes: None,
        };
        let written = vertices * Vertex::SIZE as u64;
        Ok(vec![
            row("usd-load", text.len() as u64, loaded),
            row("usd-tessellate", written, alone),
        ])
    })();
    let _ = std::fs::remove_dir_all(&dir);
    result
}
