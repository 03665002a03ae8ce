//! Ribbons that follow an adaptive batch from run to run on the GPU, reading nothing back.
//!
//! An adaptive batch's counts change when its knots or tolerances do, and with them where each
//! strand's vertices are. [`Ribbons::upload_following`] sizes the ribbons for the batch's vertex
//! buffer as it is (its capacity, not this run's total) and plans windows over it by vertex, not by
//! strand: vertex `g` writes ribbon records `2g` and `2g + 1` and indices `2g + s` onwards, so the
//! index window of vertices `a..b` lies within `2a..2b + strands`, whatever the strands are. Each
//! run, `strands_from_offsets` (`shaders/ribbons.wgsl`) rebuilds the strand records and their search
//! table from the scan's offsets, and [`GpuRibbons::follow`] sets the dispatches to the run's total,
//! which the CPU knows from [`crate::Tessellator::run_adaptive`].

use super::{
    Bound, Facing, GpuRibbons, RibbonDispatch, RibbonError, RibbonVertex, RibbonView, Ribbons,
    SEARCH_BLOCK, StrandRecord, WORKGROUP, Window, entry,
};
use crate::gpu::adaptive::GpuAdaptive;
use crate::gpu::tessellator::{grid, scoped};
use crate::spline::Vertex;
use wgpu::util::DeviceExt;

/// What following ribbons keep between runs.
#[derive(Debug)]
pub(super) struct Following {
    /// The adaptive vertex buffer the ribbons were made for (it is replaced when it grows).
    source: wgpu::Buffer,
    capacity: u64,
    strands: u64,
    strand_group: wgpu::BindGroup,
    strand_shape: [u32; 3],
    params: wgpu::Buffer,
    stride: usize,
    per_row: u32,
    windows: Vec<Window>,
    groups: Vec<wgpu::BindGroup>,
}

/// Windows over `capacity` vertices of `strands` strands, by vertex range (not whole strands, as
/// [`super::plan`] makes them), each binding at most `binding` bytes from
/// an offset aligned to `align` bytes.
fn plan(capacity: u64, strands: u64, binding: u64, align: u64) -> Result<Vec<Window>, RibbonError> {
    let (ts, rs) = (Vertex::SIZE as u64, RibbonVertex::SIZE as u64);
    let index_capacity = 2 * capacity + strands;
    // Window starts at multiples of `step` vertices keep every buffer's offset aligned.
    let step = [ts, 2 * rs]
        .into_iter()
        .map(|size| align / super::gcd(size, align))
        .fold(1, |a, b| a / super::gcd(a, b) * b);
    // Indices: 2 a vertex, up to one restart a strand, and up to an alignment's worth before.
    let by_index = (binding / 4).saturating_sub(strands + align / 4) / 2;
    let len = (binding / ts).min(binding / (2 * rs)).min(by_index) / step * step;
    if len == 0 {
        return Err(RibbonError::TooLarge {
            bytes: (strands + align / 4 + 2 * step) * 4,
            max: binding,
        });
    }
    let mut out = Vec::new();
    let mut start = 0;
    while start < capacity.max(1) {
        let n = len.min(capacity.max(1) - start);
        let first_index = super::align_down(2 * start, 4, align);
        out.push(Window {
            first_vertex: start,
            vertex_count: n,
            tess: (start, n),
            ribbon: (2 * start, 2 * n),
            index: (
                first_index,
                (2 * (start + n) + strands).min(index_capacity) - first_index,
            ),
        });
        start += n;
    }
    Ok(out)
}

impl Ribbons {
    /// Creates ribbons that follow `tessellated` from run to run: after each
    /// [`crate::Tessellator::run_adaptive`], call [`GpuRibbons::follow`] and record
    /// [`Ribbons::encode`], and the ribbons are those of that run's counts, with nothing read back
    /// and nothing made anew. They are sized for the batch's vertex buffers as they are: a run that
    /// grows them makes `follow` return [`RibbonError::Outgrown`], and the ribbons must be made
    /// again. Normals, for [`Facing::Normals`], must be one of the batch's attributes
    /// ([`GpuAdaptive::attribute`]), which grow with it ([`RibbonError::ForeignNormals`] else).
    pub fn upload_following(
        &self,
        device: &wgpu::Device,
        tessellated: &GpuAdaptive,
        facing: Facing<'_>,
    ) -> Result<GpuRibbons, RibbonError> {
        let source = tessellated.vertices();
        let capacity = source.size() / Vertex::SIZE as u64;
        let strands = tessellated.curve_count() as u64;
        // Normals must grow with the batch: they are one of its attributes.
        if let Facing::Normals(n) = facing
            && !(0..tessellated.attribute_count())
                .any(|a| tessellated.attribute_vertices(a) == n.buffer)
        {
            return Err(RibbonError::ForeignNormals);
        }
        let (ribbon_bytes, index_bytes) = (
            2 * capacity * RibbonVertex::SIZE as u64,
            (2 * capacity + strands) * 4,
        );
        let max = self.limits.max_buffer_size;
        for bytes in [ribbon_bytes, index_bytes] {
            if bytes > max {
                return Err(RibbonError::TooLarge { bytes, max });
            }
        }
        // Indices are u32 and the largest one is the restart index.
        if 2 * capacity + strands >= super::RESTART as u64 {
            return Err(RibbonError::TooLarge {
                bytes: ribbon_bytes,
                max: super::RESTART as u64 / 2 * RibbonVertex::SIZE as u64,
            });
        }
        let binding = self
            .window_limit
            .min(self.limits.max_storage_buffer_binding_size);
        let align = (self.limits.min_storage_buffer_offset_alignment as u64).max(1);
        let windows = plan(capacity, strands, binding, align)?;
        let view_record = RibbonView {
            eye: match facing {
                Facing::Camera(eye) => eye.record(),
                Facing::Normals(_) => [0.0, 0.0, -1.0, 0.0],
            },
            oriented: matches!(facing, Facing::Normals(_)) as u32,
            uniform_count: 0,
            _pad: [0; 2],
        };
        let stride = (self.limits.min_uniform_buffer_offset_alignment as usize)
            .max(size_of::<RibbonDispatch>());
        let per_row = self.limits.max_compute_workgroups_per_dimension.max(1);
        let strand_shape = grid(strands, WORKGROUP, per_row);
        Ok(scoped(device, || {
            let storage = |label, size: u64, usage| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: size.max(16),
                    usage,
                    mapped_at_creation: false,
                })
            };
            let copy = wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST;
            let strand_buffer = storage(
                "matspline ribbon strands",
                strands * size_of::<StrandRecord>() as u64,
                wgpu::BufferUsages::STORAGE,
            );
            let search = storage(
                "matspline ribbon strand search",
                (capacity.div_ceil(SEARCH_BLOCK) + 1) * 4,
                wgpu::BufferUsages::STORAGE,
            );
            let first_segments = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("matspline ribbon first segments"),
                contents: bytemuck::cast_slice(tessellated.curve_first_segments()),
                usage: wgpu::BufferUsages::STORAGE,
            });
            let view = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("matspline ribbon view"),
                contents: bytemuck::bytes_of(&view_record),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            });
            let params = storage(
                "matspline ribbon dispatches",
                (stride * windows.len()) as u64,
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            );
            let vertices = storage(
                "matspline ribbon vertices",
                ribbon_bytes,
                wgpu::BufferUsages::VERTEX | copy,
            );
            let indices = storage(
                "matspline ribbon indices",
                index_bytes,
                wgpu::BufferUsages::INDEX | copy,
            );
            let strand_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("matspline ribbon strands"),
                layout: &self.strands_pipeline.get_bind_group_layout(0),
                entries: &[
                    entry(8, tessellated.offsets().as_entire_binding()),
                    entry(9, first_segments.as_entire_binding()),
                    entry(10, strand_buffer.as_entire_binding()),
                    entry(11, search.as_entire_binding()),
                ],
            });
            let normals = match facing {
                Facing::Normals(n) => n.buffer,
                // Bound but never read: the layout wants a buffer there.
                Facing::Camera(_) => source,
            };
            let layout = self.pipeline.get_bind_group_layout(0);
            let bound = Bound {
                tessellated: source,
                normals,
                strands: &strand_buffer,
                view: &view,
                params: &params,
                stride,
                vertices: &vertices,
                indices: &indices,
                search: &search,
            };
            let groups = windows
                .iter()
                .enumerate()
                .map(|(n, w)| bound.group(device, &layout, n, w.tess, w.ribbon, w.index))
                .collect();
            GpuRibbons {
                vertices,
                indices,
                view,
                view_record,
                vertex_count: 0,
                index_count: 0,
                dispatches: Vec::new(),
                following: Some(Box::new(Following {
                    source: source.clone(),
                    capacity,
                    strands,
                    strand_group,
                    strand_shape,
                    params,
                    stride,
                    per_row,
                    windows,
                    groups,
                })),
            }
        })?)
    }
}

impl Following {
    /// The strand pass's bind group and workgroups.
    pub(super) fn strand_pass(&self) -> (&wgpu::BindGroup, [u32; 3]) {
        (&self.strand_group, self.strand_shape)
    }
}

impl GpuRibbons {
    /// Sets ribbons made by [`Ribbons::upload_following`] to the last run of `tessellated`, the
    /// batch they follow, for the next [`Ribbons::encode`]: its total, known on the CPU, decides
    /// the dispatches and the counts to draw. Call it after every run. [`RibbonError::Outgrown`]
    /// where the run grew the batch's buffers; [`crate::GpuError::NotRun`] before its first run;
    /// after an error the ribbons draw nothing until a `follow` succeeds.
    ///
    /// # Panics
    ///
    /// If these ribbons were not made to follow a batch.
    pub fn follow(
        &mut self,
        queue: &wgpu::Queue,
        tessellated: &GpuAdaptive,
    ) -> Result<(), RibbonError> {
        // Until this run is followed, nothing is drawn: not the previous run's ribbons either.
        self.dispatches.clear();
        self.vertex_count = 0;
        self.index_count = 0;
        let f = self
            .following
            .as_ref()
            .expect("ribbons made by Ribbons::upload_following");
        if *tessellated.vertices() != f.source {
            return Err(RibbonError::Outgrown {
                capacity: f.capacity,
            });
        }
        let total = tessellated.vertex_count();
        if total == 0 && tessellated.segment_count() > 0 {
            return Err(crate::GpuError::NotRun.into());
        }
        let mut bytes = vec![0u8; f.stride * f.windows.len()];
        let mut dispatches = Vec::new();
        for (n, (w, group)) in f.windows.iter().zip(&f.groups).enumerate() {
            let count = total.saturating_sub(w.first_vertex).min(w.vertex_count);
            let [x, y, _] = grid(count, WORKGROUP, f.per_row);
            let p = RibbonDispatch {
                first_vertex: w.first_vertex as u32,
                vertex_count: count as u32,
                tess_base: w.tess.0 as u32,
                ribbon_base: w.ribbon.0 as u32,
                index_base: w.index.0 as u32,
                row_pitch: x * WORKGROUP,
                _pad: [0; 2],
            };
            bytes[n * f.stride..][..size_of::<RibbonDispatch>()]
                .copy_from_slice(bytemuck::bytes_of(&p));
            if count > 0 {
                dispatches.push((group.clone(), [x, y, 1]));
            }
        }
        queue.write_buffer(&f.params, 0, &bytes);
        self.dispatches = dispatches;
        self.vertex_count = 2 * total;
        self.index_count = if total > 0 { 2 * total + f.strands } else { 0 };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_cover_the_capacity_and_every_index_of_their_vertices() {
        for (capacity, strands, binding, align) in [
            (10_000u64, 300u64, 1u64 << 20, 256u64),
            (10_000, 300, 16_384, 256),
            (777, 50, 8_192, 64),
            (5, 2, 4_096, 256),
        ] {
            let windows = plan(capacity, strands, binding, align).unwrap();
            let mut next = 0;
            for w in &windows {
                assert_eq!(w.first_vertex, next);
                next += w.vertex_count;
                for ((start, len), size) in [(w.tess, 32), (w.ribbon, 48), (w.index, 4)] {
                    assert_eq!(start * size % align, 0, "{w:?}");
                    assert!(len * size <= binding, "{w:?}");
                }
                // Vertex g of the window writes indices 2g + s .. 2g + s + 2, s < strands.
                assert!(w.index.0 <= 2 * w.first_vertex);
                let last = 2 * (w.first_vertex + w.vertex_count - 1) + strands + 2;
                assert!(w.index.0 + w.index.1 >= last.min(2 * capacity + strands));
            }
            assert_eq!(next, capacity);
            assert!(windows.len() > 1 || binding == 1 << 20 || capacity == 5);
        }
        assert!(plan(10, 5_000, 4_096, 256).is_err());
    }
}
