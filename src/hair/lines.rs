//! Thin strands drawn as lines: one line strip per strand, its coverage its alpha, for a groom whose every strand is at most [`WIDEST_PX`] wide.
//!
//! A strand `w` pixels wide (`w < 1`) covers, in each pixel column it crosses (row, where it runs
//! more up than across), `w·ℓ/m` of a pixel, `ℓ/m ∈ [1, √2]` its length on screen per pixel of
//! its major axis. The rasteriser draws a line one pixel per step of its major axis, so a line
//! with that fraction as its alpha carries the strand's ink, as a ribbon widened to a pixel with
//! alpha `w` does, from half the vertices and half the primitives (one line a segment where the
//! ribbon has two triangles), straight from the tessellated strands: no ribbon pass and no ribbon
//! buffers (two 48-byte vertices and two indices per tessellated vertex, untouched). Up to
//! `w = 1/√2` the fraction stays at most 1, so no strand is drawn fainter than it is. On lavapipe
//! this is the default picture's largest saving (BENCHMARKS.md, "The hair command").
//!
//! The lines are for one sample a pixel (the PNG path), uniformly sampled strands that face the
//! camera (no normals), and a style that widens strands to at most a pixel: elsewhere, and once
//! the knots or the camera move (the widths on screen are then unknown), ribbons are drawn.

use std::ops::Range;

/// The widest a strand may be, in pixels at its nearest, for the groom to be drawn as lines: `1/√2`,
/// where a diagonal strand's coverage per column reaches a whole pixel.
pub const WIDEST_PX: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// The index value that ends a strip.
const RESTART: u32 = u32::MAX;

/// A groom's lines: the indices of its strips and each vertex's strand.
#[derive(Debug)]
pub(super) struct Lines {
    /// For each strand, its tessellated vertices' indices and the restart index.
    pub indices: wgpu::Buffer,
    /// For each tessellated vertex, its strand's place in the drawing order (the shading's
    /// per-strand variation, as the ribbons carry it).
    pub strands: wgpu::Buffer,
    /// The indices in runs of whole strands, at most [`super::PASS_INDICES`] each: a render pass
    /// each on the PNG path.
    pub passes: Vec<Range<u32>>,
}

impl Lines {
    /// The lines of strands of `counts` tessellated vertices each, in drawing order, their
    /// indices in `passes`. `None` where there are no vertices, or their indices would not fit
    /// `u32` (the ribbons, which take more, report that).
    pub fn new(device: &wgpu::Device, counts: &[u64], passes: Vec<Range<u32>>) -> Option<Lines> {
        use wgpu::util::DeviceExt;
        let vertices: u64 = counts.iter().sum();
        let total = vertices.checked_add(counts.len() as u64)?;
        if vertices == 0 || total >= RESTART as u64 {
            return None;
        }
        let mut indices = Vec::with_capacity(total as usize);
        let mut strands = Vec::with_capacity(vertices as usize);
        let mut next = 0u32;
        for (strand, &count) in counts.iter().enumerate() {
            // Both fit: `total` does.
            let (strand, count) = (strand as u32, count as u32);
            indices.extend(next..next + count);
            indices.push(RESTART);
            strands.extend(std::iter::repeat_n(strand, count as usize));
            next += count;
        }
        let buffer = |label, contents: &[u32], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(contents),
                usage,
            })
        };
        Some(Lines {
            indices: buffer("matspline hair lines", &indices, wgpu::BufferUsages::INDEX),
            strands: buffer(
                "matspline hair line strands",
                &strands,
                wgpu::BufferUsages::VERTEX,
            ),
            passes,
        })
    }

    /// The per-vertex strand buffer's layout: location 2, after the tessellated vertex's two.
    pub const STRAND_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: 4,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![2 => Uint32],
    };
}
