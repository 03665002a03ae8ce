//! GPU tessellation with wgpu: batches laid out on the CPU, uniform and adaptive tessellation on your device, ribbons.
//!
//! The crate borrows the app's `wgpu::Device` and `Queue` and creates no instance, adapter or
//! device of its own ([`headless`] makes one for tools and tests). The steps, each a type:
//!
//! 1. [`Tessellator::new`] checks the device against [`Tessellator::required_limits`] and compiles
//!    the pipelines, once per device (clones share them).
//! 2. [`Batch::uniform`] lays curves out on the CPU (knots, curve and basis records as offsets),
//!    [`Batch::split`] in as many batches as the device's limits need.
//! 3. [`Tessellator::upload`] makes a batch's buffers: a [`GpuBatch`]. Adaptive batches
//!    ([`Tessellator::upload_adaptive`]) choose each segment's samples on the GPU: a [`GpuAdaptive`].
//! 4. [`Tessellator::encode`] (and [`Tessellator::encode_adaptive`]) record the work into the
//!    app's encoder; the output is a vertex buffer of [`crate::Vertex`]es
//!    ([`crate::Vertex::LAYOUT`]), with per-curve ranges, strip indices and indirect draws.
//! 5. [`ribbons`] builds camera-facing or oriented strips around tessellated strands.
//!
//! Nothing of steps 1–5 blocks. The conveniences that do ([`Tessellator::run`],
//! [`Tessellator::run_adaptive`], the `read_*` methods) say so; they are for tools and tests.
//! Every error is a [`GpuError`], never a panic.

pub(crate) mod adaptive;
mod batch;
pub(crate) mod dispatch;
mod error;
pub mod headless;
mod knots;
pub(crate) mod readback;
pub(crate) mod records;
pub mod ribbons;
mod scan;
pub(crate) mod scope;
pub(crate) mod tessellator;

pub use adaptive::{
    AdaptiveDraws, AdaptiveOptions, AdaptiveStatus, GpuAdaptive, StatusReadback,
    adaptive_vertex_count, adaptive_vertex_counts,
};
pub use batch::{Batch, BatchError, BatchLimits};
pub use error::GpuError;
pub use knots::Knot;
pub use records::RESTART;
pub use tessellator::{GpuBatch, StripIndices, Tessellated, Tessellator, TessellatorOptions};
