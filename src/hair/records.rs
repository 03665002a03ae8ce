//! The hair renderer's uniforms, the twin of `struct Frame` in `shaders/hair.wgsl` (checked by naga in `src/shaders.rs`).

/// The per-picture uniforms, 272 bytes.
///
/// Twin of `struct Frame` in `shaders/hair.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Frame {
    /// World to clip space.
    pub view_proj: [[f32; 4]; 4],
    /// Clip to world space, for the backdrop's view rays.
    pub inv_view_proj: [[f32; 4]; 4],
    /// `x, y, z`: the eye; `w`: the world size of a pixel at view depth 1.
    pub eye: [f32; 4],
    /// `x, y, z`: the unit direction towards the light; `w`: the narrowest ribbon drawn, pixels.
    pub light: [f32; 4],
    /// `r, g, b`: the colour at the root; `a`: the primary highlight's strength.
    pub root: [f32; 4],
    /// `r, g, b`: the colour at the tip; `a`: the secondary highlight's strength.
    pub tip: [f32; 4],
    /// The background at the top.
    pub sky_top: [f32; 4],
    /// The background at the bottom.
    pub sky_bottom: [f32; 4],
    /// `x, y, z`: the head's centre; `w`: its radius, 0 for none.
    pub head: [f32; 4],
    /// The head's colour.
    pub skin: [f32; 4],
    /// `x, y`: the target's size in pixels; `z`: the width of the head's edge filter, pixels (0 in
    /// a multisampled pass); `w`: 1 where the strands are drawn in their own colours (`colours`
    /// in `shaders/hair.wgsl`), 0 for the root-to-tip style.
    pub viewport: [f32; 4],
}

/// A vertex of an occluding mesh, 32 bytes. Twin of `struct MeshIn` in `shaders/hair.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct MeshVertex {
    /// `x, y, z`: the point in world space; `w`: 1.
    pub position: [f32; 4],
    /// `x, y, z`: its face's normal; `w`: 0.
    pub normal: [f32; 4],
}

impl MeshVertex {
    /// The vertex buffer layout of `vs_mesh`.
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: size_of::<MeshVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4],
    };
}
