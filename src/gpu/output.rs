//! What a tessellation leaves on the GPU for an app: the vertices, the draws, and the status of the last run.

use super::records::StatusRecord;

/// Tessellated vertices on the GPU, as the passes that read them take them: [`crate::Vertex`]
/// records from the start of a buffer, and how many there are ([`crate::GpuCurves::tessellated`]
/// and [`crate::GpuCurves::attribute`]).
#[derive(Clone, Copy, Debug)]
pub struct Tessellated<'a> {
    /// The buffer, `STORAGE` (and `VERTEX`).
    pub buffer: &'a wgpu::Buffer,
    /// How many vertices it holds from [`Tessellated::offset`].
    pub vertex_count: u64,
    /// The byte offset of its first vertex in the buffer: 0, but where the curves write into a
    /// buffer of the app's ([`crate::gpu::OutputBuffer`]).
    pub offset: u64,
}

/// Buffers an app draws tessellated curves with, whatever their sampling: all `INDIRECT` (and
/// `STORAGE`). Adaptive runs write them on the GPU at the end of every run; uniform ones are
/// written once, at upload, since their counts never change.
#[derive(Clone, Copy, Debug)]
pub struct Draws<'a> {
    /// One `wgpu::util::DrawIndirectArgs` per curve, 16 bytes apart: `draw_indirect(curves, 16·c)`
    /// draws curve `c` (nothing where it did not fit). [`crate::GpuCurves::read_curve_draws`]
    /// reads them back as [`CurveDraw`]s.
    pub curves: &'a wgpu::Buffer,
    /// One `DrawIndirectArgs` for every vertex drawn (points, or a custom pipeline's own strips).
    pub all: &'a wgpu::Buffer,
    /// One `wgpu::util::DrawIndexedIndirectArgs` for [`Draws::strip_indices`]: every drawn curve
    /// as a line strip.
    pub strips: &'a wgpu::Buffer,
    /// The strip indices, where the curves were uploaded with them
    /// ([`crate::UploadOptions::strip_indices`]): each curve's vertices, then
    /// [`crate::gpu::RESTART`] (use `PrimitiveTopology::LineStrip` with
    /// `strip_index_format: Some(IndexFormat::Uint32)`).
    pub strip_indices: Option<&'a wgpu::Buffer>,
}

/// One curve's draw as the GPU wrote it ([`Draws::curves`]): its vertices in the output.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CurveDraw {
    /// The curve's first vertex in the output.
    pub first_vertex: u64,
    /// Its vertices: 0 where it was not drawn (it did not fit the output).
    pub vertex_count: u64,
}

impl CurveDraw {
    /// The record's size on the GPU, bytes (a `wgpu::util::DrawIndirectArgs`).
    pub const SIZE: u64 = 16;

    /// The draws of every curve from a copy of [`Draws::curves`] (whole records only).
    pub fn from_bytes(bytes: &[u8]) -> Vec<CurveDraw> {
        bytes
            .chunks_exact(Self::SIZE as usize)
            .map(|r| {
                let word = |k: usize| {
                    u32::from_le_bytes([r[4 * k], r[4 * k + 1], r[4 * k + 2], r[4 * k + 3]]) as u64
                };
                CurveDraw {
                    vertex_count: word(0),
                    first_vertex: word(2),
                }
            })
            .collect()
    }

    /// The vertices as a range of the output.
    pub fn range(&self) -> std::ops::Range<u64> {
        self.first_vertex..self.first_vertex + self.vertex_count
    }
}

/// What a run made, written by the GPU at the end of every adaptive run (and once, at upload, for
/// uniform sampling, whose every run makes the same).
///
/// Read it with [`crate::gpu::StatusReadback`] (asynchronously, as a frame loop does), or
/// [`crate::GpuCurves::read_status`] (blocking). The GPU's record is 32 bytes of `u32`s
/// ([`AdaptiveStatus::SIZE`]); here every count is a `u64`, as everywhere an app sees one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AdaptiveStatus {
    /// The vertices the whole batch needed this run (`u32::MAX`: at least that many; the GPU
    /// counts in `u32` and saturates).
    pub needed: u64,
    /// The vertices the output buffers hold.
    pub capacity: u64,
    /// Whether `needed > capacity`: the curves from `drawn_curves` on were not written.
    pub overflow: bool,
    /// The curves written and drawn: the first `drawn_curves` of the batch.
    pub drawn_curves: u64,
    /// Their vertices.
    pub drawn_vertices: u64,
    /// The curves of the batch.
    pub curves: u64,
    /// Runs so far, counting this one (wrapping), so that a read-back can tell a new status from
    /// an old one.
    pub generation: u32,
}

impl AdaptiveStatus {
    /// The GPU record's size in bytes.
    pub const SIZE: u64 = size_of::<StatusRecord>() as u64;

    /// Whether the run needed more vertices than the buffers hold (and drew only a prefix of
    /// its curves).
    pub fn overflowed(&self) -> bool {
        self.overflow
    }

    /// The status from the GPU record's bytes, as copied from [`crate::GpuCurves::status`];
    /// `None` where there are fewer than [`AdaptiveStatus::SIZE`].
    pub fn from_bytes(bytes: &[u8]) -> Option<AdaptiveStatus> {
        let r: StatusRecord =
            bytemuck::try_pod_read_unaligned(bytes.get(..Self::SIZE as usize)?).ok()?;
        Some(r.into())
    }
}

impl From<StatusRecord> for AdaptiveStatus {
    fn from(r: StatusRecord) -> AdaptiveStatus {
        AdaptiveStatus {
            needed: r.needed.into(),
            capacity: r.capacity.into(),
            overflow: r.overflow != 0,
            drawn_curves: r.drawn_curves.into(),
            drawn_vertices: r.drawn_vertices.into(),
            curves: r.curves.into(),
            generation: r.generation,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_read_back_as_their_fields() {
        let raw: Vec<u32> = vec![7, 1, 3, 0, 0, 0, 5, 2, 9, 9];
        let draws = CurveDraw::from_bytes(bytemuck::cast_slice(&raw));
        // Two whole records; the half record after them is not one.
        assert_eq!(
            draws,
            [
                CurveDraw {
                    vertex_count: 7,
                    first_vertex: 3
                },
                CurveDraw {
                    vertex_count: 0,
                    first_vertex: 5
                }
            ]
        );
        assert_eq!(draws[0].range(), 3..10);
        let status = [10u32, 8, 1, 2, 8, 3, 4, 0];
        let s = AdaptiveStatus::from_bytes(bytemuck::cast_slice(&status)).unwrap();
        assert!(s.overflowed() && s.needed == 10 && s.capacity == 8 && s.generation == 4);
        assert!(AdaptiveStatus::from_bytes(&[0; 31]).is_none());
    }
}
