//! The hair layer's errors: the GPU's, the ribbons' and the render layer's, and what only grooms can get wrong.

use crate::gpu::GpuError;
use crate::gpu::ribbons::RibbonError;
use crate::render::RenderError;

/// Why a groom cannot be prepared or drawn.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HairError {
    /// The GPU failed, or the strands are not a batch (errors name a strand by its place in the
    /// groom).
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// The strands' ribbons cannot be built.
    #[error(transparent)]
    Ribbon(#[from] RibbonError),
    /// The picture cannot be drawn (its target, its read-back).
    #[error(transparent)]
    Render(#[from] RenderError),
    /// A mesh triangle that indexes a point the mesh does not have.
    #[error("mesh {mesh}: a triangle indexes point {index} of {points}")]
    MeshIndex {
        /// The mesh.
        mesh: usize,
        /// The index.
        index: u32,
        /// The mesh's points.
        points: usize,
    },
}
