//! The records the renderer's shaders read, each the twin of a WGSL struct (checked by naga in `src/shaders.rs`).

/// Invocations per workgroup of `prep` in `shaders/lines.wgsl`.
pub(crate) const PREP_WORKGROUP: u32 = 64;

/// The canvas size uniform, 16 bytes. Twin of `struct Canvas` in `shaders/shared.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Canvas {
    /// Pixels.
    pub size: [f32; 2],
    /// Padding.
    pub _pad: [f32; 2],
}

/// One label's quad, 48 bytes. Twin of `struct Glyphs` in `shaders/marks.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Glyphs {
    /// `x0, y0, x1, y1` in pixels.
    pub rect: [f32; 4],
    /// `u0, v0, u1, v1` in the atlas.
    pub uv: [f32; 4],
    /// Straight RGBA.
    pub colour: [f32; 4],
}

/// One vertex of the renderer's line list, 32 bytes.
///
/// Twin of `struct LineVertex` in `shaders/lines.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct LineVertex {
    /// Pixels.
    pub pos: [f32; 2],
    /// Arc length from the start of the line, pixels.
    pub s: f32,
    /// Index into the styles.
    pub style: u32,
    /// Previous kept vertex or [`NONE`].
    pub prev: u32,
    /// Next kept vertex or [`NONE`].
    pub next: u32,
    /// Padding.
    pub _pad: [u32; 2],
}

/// The "no vertex" index of [`LineVertex::prev`] and [`LineVertex::next`].
pub(crate) const NONE: u32 = u32::MAX;

/// The pixel transform and style of one tessellated curve, 32 bytes.
///
/// Its vertices are not here: `prep` reads them from the curve's draw (`Draws::curves`), which an
/// adaptive run rewrites whenever the knots move. Twin of `struct PrepCurve` in
/// `shaders/lines.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct PrepCurve {
    /// The curve's index in the batch: its draw record.
    pub curve: u32,
    /// Style index.
    pub style: u32,
    /// The line vertex of tessellated vertex 0: the overlays come first.
    pub line_base: u32,
    /// Padding.
    pub _pad: u32,
    /// `(scale_x, scale_y, offset_x, offset_y)`.
    pub transform: [f32; 4],
}

/// One `wgpu::util::DrawIndirectArgs`, as the shaders read and write it (16 bytes).
///
/// Twin of `struct DrawArgs` in `shaders/shared.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct DrawArgs {
    /// Vertices per instance.
    pub vertex_count: u32,
    /// Instances.
    pub instance_count: u32,
    /// First vertex.
    pub first_vertex: u32,
    /// First instance.
    pub first_instance: u32,
}

/// A stroke style on the GPU, 48 bytes.
///
/// Twin of `struct Style` in `shaders/lines.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct StyleRecord {
    /// Straight RGBA.
    pub colour: [f32; 4],
    /// `on, off, on, off`; `on = 0` is solid.
    pub dash: [f32; 4],
    /// Width in pixels.
    pub width: f32,
    /// Padding.
    pub _pad: [f32; 3],
}

/// A knot dot, 32 bytes.
///
/// Twin of `struct Dot` in `shaders/marks.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Dot {
    /// Pixels.
    pub centre: [f32; 2],
    /// Pixels.
    pub radius: f32,
    /// Padding.
    pub _pad: f32,
    /// Straight RGBA.
    pub colour: [f32; 4],
}
