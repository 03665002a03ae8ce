//! GPU tessellation with wgpu: batches laid out on the CPU, uniform and adaptive tessellation on your device, ribbons.
//!
//! The library borrows the app's `wgpu::Device` and `Queue` and creates no instance or adapter of
//! its own ([`headless`] makes a device for tools and tests).

pub(crate) mod adaptive;
pub(crate) mod batch;
pub mod headless;
pub mod ribbons;
pub(crate) mod tessellator;

pub use adaptive::GpuAdaptive;
pub use batch::{Batch, BatchError};
pub use tessellator::{GpuBatch, GpuError, Tessellated, Tessellator};
