//! Ribbons that follow an adaptive batch from run to run on the GPU, reading nothing back.
//!
//! An adaptive batch's counts change when its knots or tolerances do, and with them where each
//! strand's vertices are. [`Ribbons::upload_following`] sizes the ribbons for the batch's
//! capacity and plans windows over it by vertex, not by strand: vertex `g` writes ribbon records
//! `2g` and `2g + 1` and indices `2g + s` onwards, so the index window of vertices `a..b` lies
//! within `2a..2b + strands`, whatever the strands are. Every run, `strands_from_offsets`
//! (`shaders/ribbons.wgsl`) rebuilds the strand records, their search table and the indexed draw
//! from the batch's offsets, and every window is dispatched whole: a vertex outside the strands
//! drawn this run (past the run's total, or in a strand that did not fit the batch's capacity)
//! writes nothing. So the CPU needs no count, and one submission holds the run and the ribbons.
//! Once the batch has grown (its status's capacity is no longer the ribbons'), the ribbons draw
//! nothing: they were made for buffers the batch no longer writes.

use super::plan::{Window, align_down, gcd};
use super::{Bound, Facing, GpuRibbons, RESTART, RibbonError, RibbonVertex, Ribbons, WORKGROUP};
use crate::gpu::adaptive_state::AdaptiveCurves;
use crate::gpu::bindings::ribbons as b;
use crate::gpu::dispatch::{entry, grid, init, storage};
use crate::gpu::records::{RibbonView, SEARCH_BLOCK, StrandRecord};
use crate::gpu::scope::scoped;
use crate::gpu::{GpuCurves, GpuError};
use crate::spline::Vertex;

/// What following ribbons keep between runs.
#[derive(Debug)]
pub(super) struct Following {
    /// The adaptive vertex buffer the ribbons were made for (it is replaced when it grows).
    source: wgpu::Buffer,
    capacity: u64,
    strands: u64,
    strand_group: wgpu::BindGroup,
    strand_shape: [u32; 3],
    _buffers: Vec<wgpu::Buffer>,
}

/// Windows over `capacity` vertices of `strands` strands, by vertex range (not whole strands, as
/// the uniform plan makes them), each binding at most `binding` bytes from an offset aligned to
/// `align` bytes.
fn plan(capacity: u64, strands: u64, binding: u64, align: u64) -> Result<Vec<Window>, RibbonError> {
    let (ts, rs) = (Vertex::SIZE as u64, RibbonVertex::SIZE as u64);
    let index_capacity = 2 * capacity + strands;
    // Window starts at multiples of `step` vertices keep every buffer's offset aligned.
    let step = [ts, 2 * rs]
        .into_iter()
        .map(|size| align / gcd(size, align))
        .fold(1, |a, b| a / gcd(a, b) * b);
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
        let first_index = align_down(2 * start, 4, align);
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
    /// Creates ribbons that follow `tessellated` from run to run: record [`Ribbons::encode`]
    /// after every run of the batch ([`crate::Tessellator::encode`] or
    /// [`crate::Tessellator::run`]) and draw with [`GpuRibbons::draw`]; nothing is read
    /// back and nothing made anew. They are sized for the batch's buffers as they are: after the
    /// batch grows ([`crate::Tessellator::grow`]) they must be made again
    /// ([`GpuRibbons::follow`] says so). Normals, for [`Facing::Normals`], must be one of the
    /// batch's attributes ([`GpuCurves::attribute`]), which grow with it.
    pub fn upload_following(
        &self,
        device: &wgpu::Device,
        tessellated: &GpuCurves,
        facing: Facing<'_>,
    ) -> Result<GpuRibbons, RibbonError> {
        self.errors.check()?;
        let tessellated = followable(tessellated, facing)?;
        let source = tessellated.vertices();
        let capacity = tessellated.capacity();
        let strands = tessellated.curve_count() as u64;
        let (ribbon_bytes, index_bytes) =
            check_sizes(capacity, strands, self.limits.max_buffer_size)?;
        let (binding, align) = self.binding();
        let windows = plan(capacity, strands, binding, align)?;
        let view_record = facing.view(0, capacity);
        let stride = self.params_stride();
        let per_row = self.limits.max_compute_workgroups_per_dimension.max(1);
        let strand_shape = grid(strands, WORKGROUP, per_row);
        // Every window is dispatched whole; the shader skips the vertices this run did not make.
        let (params, shapes) = self.dispatch_params(&windows);
        Ok(scoped(device, &self.errors, || {
            let buffers = FollowingBuffers::new(
                device,
                tessellated,
                &view_record,
                &params,
                ribbon_bytes,
                index_bytes,
            );
            let strand_group = self.strand_group(device, tessellated, &buffers);
            let normals = match facing {
                Facing::Normals(n) => n.buffer,
                // Bound but never read: the layout wants a buffer there.
                Facing::Camera(_) => source,
            };
            let layout = self.pipeline.get_bind_group_layout(0);
            let dispatches = Bound {
                tessellated: source,
                normals,
                strands: &buffers.strands,
                view: &buffers.view,
                params: &buffers.params,
                stride,
                vertices: &buffers.vertices,
                indices: &buffers.indices,
                search: &buffers.search,
            }
            .dispatches(device, &layout, &windows, shapes);
            let FollowingBuffers {
                strands: strand_buffer,
                search,
                first_segments,
                view,
                params,
                vertices,
                indices,
                draw,
            } = buffers;
            GpuRibbons {
                following: Some(Box::new(Following {
                    source: source.clone(),
                    capacity,
                    strands,
                    strand_group,
                    strand_shape,
                    _buffers: vec![strand_buffer, search, first_segments, params],
                })),
                vertices,
                indices,
                draw,
                view,
                view_record,
                vertex_count: 0,
                index_count: 0,
                dispatches,
            }
        })?)
    }

    /// The strand pass's bind group: it rebuilds the strands, their search table and the draw
    /// from the batch's offsets every run.
    fn strand_group(
        &self,
        device: &wgpu::Device,
        tessellated: &AdaptiveCurves,
        buffers: &FollowingBuffers,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("matspline ribbon strands"),
            layout: &self.strands_pipeline.get_bind_group_layout(0),
            entries: &[
                entry(b::VIEW, buffers.view.as_entire_binding()),
                entry(b::OFFSETS, tessellated.offsets().as_entire_binding()),
                entry(
                    b::FIRST_SEGMENTS,
                    buffers.first_segments.as_entire_binding(),
                ),
                entry(b::STRANDS_OUT, buffers.strands.as_entire_binding()),
                entry(b::BLOCKS_OUT, buffers.search.as_entire_binding()),
                entry(b::DRAW, buffers.draw.as_entire_binding()),
                entry(b::BATCH_STATUS, tessellated.status().as_entire_binding()),
            ],
        })
    }
}

/// The adaptive batch of `tessellated`, if ribbons can follow it with `facing`: normals must
/// grow with the batch, so they must be one of its attributes.
fn followable<'a>(
    tessellated: &'a GpuCurves,
    facing: Facing<'_>,
) -> Result<&'a AdaptiveCurves, RibbonError> {
    let tessellated = tessellated
        .as_adaptive()
        .ok_or(GpuError::NotAdaptive("runs for ribbons to follow"))?;
    if let Facing::Normals(n) = facing
        && !(0..tessellated.attribute_count())
            .any(|a| tessellated.attribute_vertices(a) == Some(n.buffer))
    {
        return Err(RibbonError::ForeignNormals);
    }
    Ok(tessellated)
}

/// The buffers following ribbons make, sized for the batch's capacity: grouped so that making
/// them reads apart from binding them.
struct FollowingBuffers {
    strands: wgpu::Buffer,
    search: wgpu::Buffer,
    first_segments: wgpu::Buffer,
    view: wgpu::Buffer,
    params: wgpu::Buffer,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    draw: wgpu::Buffer,
}

impl FollowingBuffers {
    /// Creates them, in the order the upload always has, for `tessellated`'s capacity and strands.
    fn new(
        device: &wgpu::Device,
        tessellated: &AdaptiveCurves,
        view_record: &RibbonView,
        params: &[u8],
        ribbon_bytes: u64,
        index_bytes: u64,
    ) -> FollowingBuffers {
        let capacity = tessellated.capacity();
        let strands = tessellated.curve_count() as u64;
        let copy = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        FollowingBuffers {
            strands: storage(
                device,
                "matspline ribbon strands",
                strands * size_of::<StrandRecord>() as u64,
                wgpu::BufferUsages::empty(),
            ),
            search: storage(
                device,
                "matspline ribbon strand search",
                (capacity.div_ceil(SEARCH_BLOCK) + 1) * 4,
                wgpu::BufferUsages::empty(),
            ),
            first_segments: init(
                device,
                "matspline ribbon first segments",
                bytemuck::cast_slice(tessellated.curve_first_segments()),
                wgpu::BufferUsages::STORAGE,
            ),
            view: init(
                device,
                "matspline ribbon view",
                bytemuck::bytes_of(view_record),
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            ),
            params: init(
                device,
                "matspline ribbon dispatches",
                params,
                wgpu::BufferUsages::UNIFORM,
            ),
            vertices: storage(
                device,
                "matspline ribbon vertices",
                ribbon_bytes,
                wgpu::BufferUsages::VERTEX | copy,
            ),
            indices: storage(
                device,
                "matspline ribbon indices",
                index_bytes,
                wgpu::BufferUsages::INDEX | copy,
            ),
            draw: storage(
                device,
                "matspline ribbon draw",
                size_of::<wgpu::util::DrawIndexedIndirectArgs>() as u64,
                wgpu::BufferUsages::INDIRECT | copy,
            ),
        }
    }
}

impl Following {
    /// The strand pass's bind group and workgroups.
    pub(super) fn strand_pass(&self) -> (&wgpu::BindGroup, [u32; 3]) {
        (&self.strand_group, self.strand_shape)
    }
}

impl GpuRibbons {
    /// For ribbons made by [`Ribbons::upload_following`]: checks that they still fit `tessellated`,
    /// the batch they follow, and takes its last run's total as the CPU knows it
    /// ([`GpuCurves::vertex_count`]) for [`GpuRibbons::vertex_count`] and
    /// [`GpuRibbons::index_count`]. Drawing needs none of this: the GPU writes
    /// [`GpuRibbons::draw`] itself. After the batch grew, [`RibbonError::Outgrown`]: the ribbons
    /// stop (no dispatches, an empty draw, so nothing stale is drawn) and must be made again.
    pub fn follow(
        &mut self,
        queue: &wgpu::Queue,
        tessellated: &GpuCurves,
    ) -> Result<(), RibbonError> {
        let tessellated = tessellated
            .as_adaptive()
            .ok_or(GpuError::NotAdaptive("runs for ribbons to follow"))?;
        let f = self.following.as_ref().ok_or(RibbonError::NotFollowing)?;
        self.vertex_count = 0;
        self.index_count = 0;
        if !tessellated.same_vertices(&f.source) {
            let capacity = f.capacity;
            self.dispatches.clear();
            self.following = None;
            queue.write_buffer(
                &self.draw,
                0,
                bytemuck::bytes_of(&wgpu::util::DrawIndexedIndirectArgs::default()),
            );
            return Err(RibbonError::Outgrown { capacity });
        }
        if !tessellated.has_run() && tessellated.segment_count() > 0 {
            return Err(crate::GpuError::NotRun.into());
        }
        let total = tessellated.vertex_count();
        self.vertex_count = 2 * total;
        self.index_count = if total > 0 { 2 * total + f.strands } else { 0 };
        Ok(())
    }
}

/// Ribbons for `capacity` vertices of `strands` strands fit buffers of `max` bytes, and their
/// indices `u32`s below the restart index: their ribbon and index bytes.
fn check_sizes(capacity: u64, strands: u64, max: u64) -> Result<(u64, u64), RibbonError> {
    let (ribbon_bytes, index_bytes) = (
        2 * capacity * RibbonVertex::SIZE as u64,
        (2 * capacity + strands) * 4,
    );
    for bytes in [ribbon_bytes, index_bytes] {
        if bytes > max {
            return Err(RibbonError::TooLarge { bytes, max });
        }
    }
    // Indices are u32 and the largest one is the restart index.
    if 2 * capacity + strands >= RESTART as u64 {
        return Err(RibbonError::TooLarge {
            bytes: ribbon_bytes,
            max: RESTART as u64 / 2 * RibbonVertex::SIZE as u64,
        });
    }
    Ok((ribbon_bytes, index_bytes))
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
