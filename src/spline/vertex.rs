//! The 32-byte vertex record that the CPU reference and the GPU write, and `tessellate --format bin` stores.

use super::reference::RefVertex;

/// One tessellated vertex: 32 bytes, little-endian `f32` (`docs/conventions.md`).
///
/// Twin of `struct Vertex` in `shaders/shared.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// `x, y, z` of `S_i(t)`, and `w` = the interpolated width.
    pub position: [f32; 4],
    /// `x, y, z` of `dS_i/dt`, and `w` = `(i + t)/n`, the curve parameter in `[0, 1]`.
    pub tangent: [f32; 4],
}

impl Vertex {
    /// The size of one record in bytes.
    pub const SIZE: usize = std::mem::size_of::<Vertex>();

    /// The vertex attributes of a render pipeline that reads tessellated vertices: location 0
    /// `position` and location 1 `tangent`, both `Float32x4`.
    #[cfg(feature = "gpu")]
    pub const ATTRIBUTES: [wgpu::VertexAttribute; 2] =
        wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4];

    /// The layout of a tessellated vertex buffer for a render pipeline (`GpuCurves::vertices`).
    #[cfg(feature = "gpu")]
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: Vertex::SIZE as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &Vertex::ATTRIBUTES,
    };
}

impl From<&RefVertex> for Vertex {
    /// Rounds a reference vertex to the `f32` record.
    fn from(v: &RefVertex) -> Vertex {
        let p = v.position.as_vec4();
        let d = v.tangent.as_vec3();
        Vertex {
            position: p.to_array(),
            tangent: [d.x, d.y, d.z, v.u as f32],
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn record_is_32_bytes() {
        assert_eq!(super::Vertex::SIZE, 32);
    }
}
