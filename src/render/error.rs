//! The render layer's errors: the GPU's, and what only pictures can get wrong.

use crate::gpu::GpuError;

/// Why a picture cannot be prepared, drawn or moved.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// The GPU failed, or the curves are not a batch.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// Knot writes on a picture whose curves are sampled adaptively: the line pass reads each
    /// curve's vertices where the counts of [`crate::render::Renderer::prepare`] put them, so
    /// moved knots (new counts) need the picture prepared again.
    #[error(
        "the picture's curves are sampled adaptively, at counts fixed when it was prepared; prepare it again to move them, or draw it with uniform samples"
    )]
    AdaptiveKnots,
}
