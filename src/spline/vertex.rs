//! The 32-byte vertex record that the GPU writes and `tessellate --format bin` stores.

use crate::spline::reference::RefVertex;

/// One tessellated vertex, DESIGN.md's layout: 32 bytes, little-endian `f32`.
///
/// Twin of `struct Vertex` in `shaders/tessellate.wgsl`; keep the two in step.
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
