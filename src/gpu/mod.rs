//! GPU tessellation with wgpu: batches laid out on the CPU, uniform and adaptive tessellation on your device, ribbons.
//!
//! The crate borrows the app's `wgpu::Device` and `Queue` and creates no instance, adapter or
//! device of its own ([`headless`] makes one for tools and tests). The steps, each a type:
//!
//! 1. [`Tessellator::new`] checks the device against [`Tessellator::required_limits`] and compiles
//!    the pipelines, once per device (clones share them).
//! 2. [`Batch::uniform`] lays curves out on the CPU (knots, curve and basis records as offsets),
//!    [`Batch::split`] in as many batches as the device's limits need.
//! 3. [`Tessellator::upload`] makes a batch's buffers as [`UploadOptions`] say: [`GpuCurves`],
//!    sampled uniformly or adaptively (each segment's samples chosen on the GPU), with
//!    attributes and strip indices; one type whatever the sampling.
//! 4. [`Tessellator::encode`] records the work into the app's encoder; the output is a vertex
//!    buffer of [`crate::Vertex`]es ([`crate::Vertex::LAYOUT`]), with indirect draws
//!    ([`GpuCurves::draws`]) and a status ([`AdaptiveStatus`], read without waiting by a
//!    [`StatusReadback`]). Knot writes ([`GpuCurves::write_knots`] and its kin) move the curves
//!    between runs.
//! 5. [`ribbons`] builds camera-facing or oriented strips around tessellated strands.
//!
//! Nothing of steps 1–5 blocks. The conveniences that do ([`Tessellator::run`],
//! the `read_*` methods) say so; they are for tools and tests.
//! Every error is a [`GpuError`], never a panic.

pub(crate) mod adaptive;
mod adaptive_bind;
mod adaptive_state;
mod batch;
pub(crate) mod bindings;
mod curves;
pub(crate) mod dispatch;
mod error;
pub mod headless;
mod inputs;
mod knots;
mod options;
#[cfg(feature = "hair")]
mod order;
mod output;
pub(crate) mod pipelines;
pub(crate) mod readback;
pub(crate) mod records;
pub mod ribbons;
mod scan;
pub(crate) mod scope;
mod status;
mod stream;
pub(crate) mod tessellator;
mod uniform;

pub use adaptive::{adaptive_vertex_count, adaptive_vertex_counts};
pub use batch::{Batch, BatchError, BatchLimits};
pub use curves::GpuCurves;
pub use error::GpuError;
pub use knots::Knot;
pub use options::{OutputBuffer, Sampling, Tolerances, UploadOptions};
#[cfg(feature = "hair")]
pub(crate) use order::CurveOrder;
pub use output::{AdaptiveStatus, CurveDraw, Draws, Tessellated};
pub use records::RESTART;
pub use status::StatusReadback;
pub use stream::StreamOptions;
pub use tessellator::{Tessellator, TessellatorOptions};
