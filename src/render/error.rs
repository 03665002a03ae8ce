//! The render layer's errors: the GPU's, and what only pictures can get wrong.

use super::text::TextError;
use crate::gpu::GpuError;
use crate::spline::CurveError;

/// Why a picture cannot be prepared, drawn or moved.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// The GPU failed, or the curves are not a batch.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// A picture read back from a colour target that is not RGBA8 (`render_image` writes RGBA8
    /// images; the renderer's options name another format).
    #[error(
        "render_image reads back RGBA8 pictures, but the renderer draws {0:?}; make it with Rgba8Unorm or Rgba8UnormSrgb (RendererOptions::png())"
    )]
    ImageFormat(wgpu::TextureFormat),
    /// A picture that cannot be laid out: a curve without segments, or a count past what the
    /// GPU's 32-bit indices address.
    #[error("the picture cannot be laid out: {0}")]
    Layout(#[from] CurveError),
    /// The picture's text cannot be rasterised into an atlas this device holds.
    #[error("the picture's text cannot be drawn: {0}")]
    Text(#[from] TextError),
}
