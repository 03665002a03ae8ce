//! The records the GPU reads and writes, each the twin of a WGSL struct (checked by naga in `src/shaders.rs`).
//!
//! These are the crate's internal layout: apps see [`crate::Vertex`], [`RibbonVertex`],
//! [`crate::gpu::AdaptiveStatus`] and wgpu's own indirect-draw records, never these.

#[cfg(test)]
pub(crate) use super::ribbons::RibbonVertex;

/// Invocations per workgroup of `main`, `count`, `write_adaptive` and `finish_adaptive` in
/// `shaders/tessellate.wgsl`.
pub(crate) const WORKGROUP: u32 = 256;

/// Invocations per workgroup of `extend` in `shaders/tessellate.wgsl`.
pub(crate) const EXTEND_WORKGROUP: u32 = 64;

/// Invocations of a workgroup of `shaders/scan.wgsl` (`THREADS` there).
pub(crate) const SCAN_THREADS: u32 = 256;

/// Invocations per workgroup of the pass that plans the adaptive write windows (one a window).
pub(crate) const PLAN_WORKGROUP: u32 = 64;

/// Invocations per workgroup of `shaders/ribbons.wgsl`.
pub(crate) const RIBBON_WORKGROUP: u32 = 256;

/// Entries of every search table cover blocks of this many segments, points or vertices
/// (`SEARCH_BLOCK` in `shaders/shared.wgsl`).
pub(crate) const SEARCH_BLOCK: u64 = 256;

/// The index that ends one strip of an indexed strip draw: WebGPU's restart index for `Uint32`
/// (`RESTART` in `shaders/shared.wgsl`).
pub const RESTART: u32 = u32::MAX;

/// One curve on the GPU, 48 bytes. Twin of `struct CurveRecord` in `shaders/tessellate.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct CurveRecord {
    /// Index of the curve's first knot in the batch's knot buffer.
    pub first_knot: u32,
    /// The curve's knot count `m`.
    pub knot_count: u32,
    /// Index into the batch's bases.
    pub basis: u32,
    /// 0 open, 1 pinned, 2 closed.
    pub ends: u32,
    /// Index of the curve's vertex 0 in the output (uniform sampling).
    pub first_vertex: u32,
    /// Samples per segment `S` (uniform sampling).
    pub samples: u32,
    /// Segments `n`.
    pub segments: u32,
    /// Index of the curve's segment 0 in the batch.
    pub first_segment: u32,
    /// Index of the curve's first control point in the batch's extended knot sequence.
    pub first_point: u32,
    /// The curve's control points, `(n − 1)·step + 4`.
    pub point_count: u32,
    /// Adaptive tessellation's `64·tol²` for this curve ([`crate::Tolerance::limit`]); 0 in a
    /// batch for uniform sampling.
    pub limit: f32,
    /// For a curve with per-knot conditions, where the extended conditions begin in the control
    /// points' buffer (two elements per control point, [`crate::spline::per_knot::record_f32`]);
    /// [`NO_CONDITIONS`] for a curve of one basis.
    pub conditions: u32,
}

/// [`CurveRecord::conditions`] of a curve whose segments all take its basis's rows
/// (`NO_CONDITIONS` in `shaders/tessellate.wgsl`).
pub(crate) const NO_CONDITIONS: u32 = u32::MAX;

/// One distinct basis on the GPU, 112 bytes. Twin of `struct BasisRecord` in `shaders/tessellate.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct BasisRecord {
    /// `rows[j]` is row `j` of `M` (the knot weights of `t^(3−j)`), stored as WGSL matrix column `j`.
    pub rows: [[f32; 4]; 4],
    /// The start phantom's weights of `K₀, K₁, K₂`, and `w = 1` where the basis has one.
    pub pin_start: [f32; 4],
    /// The end phantom's weights of `K_{m−1}, K_{m−2}, K_{m−3}`, and `w = 1` where it exists.
    pub pin_end: [f32; 4],
    /// The basis's step.
    pub step: u32,
    /// Padding to WGSL's 16-byte struct alignment.
    pub _pad: [u32; 3],
}

/// The uniform parameters of one dispatch, 16 bytes. Twin of `struct DispatchParams` in
/// `shaders/shared.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct DispatchParams {
    /// Batch segment (or point, or vertex) of invocation 0.
    pub first_segment: u32,
    /// How many invocations the dispatch covers.
    pub segment_count: u32,
    /// Output vertex index of the bound window's element 0.
    pub window_vertex: u32,
    /// Invocations per row of a 2D dispatch.
    pub row_pitch: u32,
}

/// The adaptive passes' parameters, 16 bytes. Twin of `struct AdaptiveParams` in
/// `shaders/tessellate.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct AdaptiveParams {
    /// The most samples a segment gets.
    pub max_samples: u32,
    /// The vertices every target's buffer holds.
    pub capacity: u32,
    /// Vertices between the starts of consecutive write windows: segment `g` is written by the
    /// window whose start is the last multiple of this at or before its first vertex.
    pub window_stride: u32,
    /// Bit 0: this target writes the strip indices (the curves' own target, where the batch has them).
    pub flags: u32,
}

/// The parameters of the pass that plans the adaptive write windows on the GPU, 16 bytes. Twin of
/// `struct WindowPlanParams` in `shaders/tessellate.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct WindowPlanParams {
    /// The batch's segments.
    pub segments: u32,
    /// The write windows.
    pub windows: u32,
    /// Vertices between the windows' starts ([`AdaptiveParams::window_stride`]).
    pub stride: u32,
    /// The most workgroups a dispatch has in one dimension.
    pub per_row: u32,
}

/// Twin of `struct ScanParams` in `shaders/scan.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct ScanParams {
    /// Values in the level.
    pub length: u32,
    /// `scan_blocks`: workgroups per row of its grid.
    pub groups_x: u32,
    /// `add_offsets`: workgroups per row of its grid.
    pub add_groups_x: u32,
    /// Padding.
    pub _pad: u32,
}

/// One strand of a ribbon batch, 16 bytes. Twin of `struct StrandRecord` in `shaders/ribbons.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct StrandRecord {
    /// The strand's first tessellated vertex in the batch.
    pub first_vertex: u32,
    /// Its tessellated vertices (0: it draws nothing).
    pub vertex_count: u32,
    /// Its strip's first index, `2·first_vertex` plus the strands before it (each ends in a restart).
    pub first_index: u32,
    /// Padding.
    pub _pad: u32,
}

/// The view ribbons face, 32 bytes. Twin of `struct RibbonView` in `shaders/ribbons.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct RibbonView {
    /// `w = 1`: the eye point (a perspective view); `w = 0`: the direction the eye looks along.
    pub eye: [f32; 4],
    /// 1 where the sides come from the normals, 0 for camera-facing ribbons.
    pub oriented: u32,
    /// Every strand's vertex count where all are the same (the shader then divides instead of
    /// searching), else 0.
    pub uniform_count: u32,
    /// The tessellated vertices the ribbons are sized for: strands that end past it are not drawn.
    pub capacity: u32,
    /// Padding.
    pub _pad: u32,
}

/// The uniform parameters of one ribbon dispatch, 32 bytes. Twin of `struct RibbonDispatch` in
/// `shaders/ribbons.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct RibbonDispatch {
    /// Batch vertex of invocation 0.
    pub first_vertex: u32,
    /// How many vertices (invocations).
    pub vertex_count: u32,
    /// Batch vertex at element 0 of the bound tessellated (and normals) window.
    pub tess_base: u32,
    /// Ribbon vertex at element 0 of the bound ribbon window.
    pub ribbon_base: u32,
    /// Index at element 0 of the bound index window.
    pub index_base: u32,
    /// Invocations per row of a 2D dispatch.
    pub row_pitch: u32,
    /// Padding.
    pub _pad: [u32; 2],
}

/// What an adaptive run made, as the GPU writes it: 32 bytes of `u32`s, read by apps as a
/// [`crate::gpu::AdaptiveStatus`]. Twin of `struct AdaptiveStatus` in `shaders/shared.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct StatusRecord {
    pub needed: u32,
    pub capacity: u32,
    pub overflow: u32,
    pub drawn_curves: u32,
    pub drawn_vertices: u32,
    pub curves: u32,
    pub generation: u32,
    pub _pad: u32,
}
