//! The few GPU internals a tool measuring the tessellator from outside needs (the benchmark's store ceiling): not part of the stable API.
//!
//! The benchmark runs a kernel of its own with the tessellator's dispatch shape, parameters and
//! output bindings, to measure what the adapter can store at all. Rather than keeping copies of
//! the crate's records, shader preamble and dispatch arithmetic (which could drift from the real
//! ones unnoticed), it takes them from here. Hidden from the docs: these may change in any release.

/// The uniform parameters of one dispatch (16 bytes); the Rust twin of `struct DispatchParams` in
/// `shaders/shared.wgsl`, checked against it through naga.
pub use crate::gpu::records::DispatchParams;

/// The workgroup grid for `invocations` invocations in workgroups of `workgroup`: one row, or
/// rows of `per_row` workgroups (a shader finds its invocation as `id.x + id.y · row_pitch`).
pub use crate::gpu::dispatch::grid;

/// Invocations per workgroup of the tessellator's uniform kernel (its `@workgroup_size`).
pub const WORKGROUP: u32 = crate::gpu::records::WORKGROUP;

/// The binding of the tessellator's `params: DispatchParams` uniform.
pub const PARAMS_BINDING: u32 = crate::gpu::bindings::tessellate::PARAMS;

/// The binding of the tessellator's output window, `out: array<Vertex>`.
pub const OUT_BINDING: u32 = crate::gpu::bindings::tessellate::OUT;

/// `shaders/shared.wgsl`: the records (`Vertex`, `DispatchParams`, …) and constants every shader
/// of the crate starts with (WGSL has no includes).
pub const SHARED_WGSL: &str = include_str!("../shaders/shared.wgsl");

/// `source` after [`SHARED_WGSL`], as the crate composes its own shaders.
pub fn compose(source: &str) -> String {
    format!("{SHARED_WGSL}\n{source}")
}
