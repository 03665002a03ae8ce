//! Ribbons of strands whose vertex counts the CPU knows: a uniform batch, or an adaptive one after a blocking run.

use super::plan::{plan, search_blocks};
use super::{Bound, Facing, GpuRibbons, RESTART, RibbonError, RibbonVertex, Ribbons};
use crate::gpu::dispatch::init;
use crate::gpu::records::{RibbonView, StrandRecord};
use crate::gpu::scope::scoped;
use crate::gpu::{GpuCurves, Tessellated};

impl Ribbons {
    /// Creates the ribbon and index buffers for the strands tessellated in `tessellated`, and the
    /// bind groups of its dispatches. Nothing is dispatched yet. For uniform sampling the
    /// strands' vertex counts are the batch's; adaptive curves get ribbons that follow their
    /// runs on the GPU ([`Ribbons::upload_following`]).
    pub fn upload(
        &self,
        device: &wgpu::Device,
        tessellated: &GpuCurves,
        facing: Facing<'_>,
    ) -> Result<GpuRibbons, RibbonError> {
        match tessellated.curve_ranges() {
            Some(ranges) => {
                let counts: Vec<u64> = ranges.iter().map(|r| r.len() as u64).collect();
                self.upload_strands(device, tessellated.tessellated(), &counts, facing)
            }
            None => self.upload_following(device, tessellated, facing),
        }
    }

    /// Creates the ribbons of tessellated strands after a run ([`crate::Tessellator::run`]):
    /// the strands' vertex counts are read back from it (this blocks). Run it again after a run
    /// that changes the counts (the ribbons' buffers depend on them), or use
    /// [`Ribbons::upload_following`], which reads nothing back.
    pub fn upload_read_back(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        tessellated: &GpuCurves,
        facing: Facing<'_>,
    ) -> Result<GpuRibbons, RibbonError> {
        let counts = tessellated.read_curve_vertex_counts(device, queue)?;
        self.upload_strands(device, tessellated.tessellated(), &counts, facing)
    }

    /// Creates the ribbons of strands whose tessellated vertices lie one strand after another in
    /// `tessellated`: strand `s` has `strand_vertices[s]` of them, and together they are all of
    /// its vertices. A strand without vertices draws nothing. [`Ribbons::upload`] (uniform)
    /// and [`Ribbons::upload_read_back`] are this for tessellated curves.
    pub fn upload_strands(
        &self,
        device: &wgpu::Device,
        tessellated: Tessellated<'_>,
        strand_vertices: &[u64],
        facing: Facing<'_>,
    ) -> Result<GpuRibbons, RibbonError> {
        self.errors.check()?;
        let (vertex_count, index_count, ribbon_bytes) =
            self.check_strands(tessellated, facing, strand_vertices)?;
        let strands = strand_records(strand_vertices);
        let (binding, align) = self.binding();
        let plan = plan(&strands, binding, align)?;
        let view_record = facing.view(uniform_count(&strands), vertex_count);
        let stride = self.params_stride();
        let (params, shapes) = self.dispatch_params(&plan);
        Ok(scoped(device, &self.errors, || {
            let buffers = StrandBuffers::new(
                device,
                &strands,
                vertex_count,
                &view_record,
                &params,
                (ribbon_bytes, index_count),
            );
            let normals = match facing {
                Facing::Normals(n) => n.buffer,
                // Bound but never read: the layout wants a buffer there.
                Facing::Camera(_) => tessellated.buffer,
            };
            let layout = self.pipeline.get_bind_group_layout(0);
            let dispatches = Bound {
                tessellated: tessellated.buffer,
                normals,
                strands: &buffers.strands,
                view: &buffers.view,
                params: &buffers.params,
                stride,
                vertices: &buffers.vertices,
                indices: &buffers.indices,
                search: &buffers.search,
            }
            .dispatches(device, &layout, &plan, shapes);
            GpuRibbons {
                vertices: buffers.vertices,
                indices: buffers.indices,
                draw: buffers.draw,
                view: buffers.view,
                view_record,
                vertex_count: 2 * vertex_count,
                index_count,
                dispatches,
                following: None,
            }
        })?)
    }

    /// Checks strands of `strand_vertices` vertices against their tessellated vertices (and
    /// normals) and the device: their vertex, index and ribbon byte counts.
    fn check_strands(
        &self,
        tessellated: Tessellated<'_>,
        facing: Facing<'_>,
        strand_vertices: &[u64],
    ) -> Result<(u64, u64, u64), RibbonError> {
        // Saturating: a sum past any buffer is refused below as a mismatch.
        let vertex_count = strand_vertices
            .iter()
            .fold(0u64, |a, &c| a.saturating_add(c));
        let normals = match facing {
            Facing::Normals(n) => Some(n),
            Facing::Camera(_) => None,
        };
        for (what, t) in [("tessellated", Some(tessellated)), ("normals'", normals)] {
            let Some(t) = t else { continue };
            // Ribbons read their strands from the buffer's start.
            if t.offset != 0 {
                return Err(crate::GpuError::Output(
                    "ribbons read tessellated vertices from the start of their buffer",
                )
                .into());
            }
            // The count must be the strands', and the buffer must hold it.
            let held = t.buffer.size() / crate::Vertex::SIZE as u64;
            if t.vertex_count != vertex_count || held < vertex_count {
                return Err(RibbonError::Mismatch {
                    what,
                    expected: vertex_count,
                    found: t.vertex_count.min(held),
                });
            }
        }
        let drawn = strand_vertices.iter().filter(|&&c| c > 0).count() as u64;
        let index_count = 2 * vertex_count + drawn;
        let ribbon_bytes = 2 * vertex_count * RibbonVertex::SIZE as u64;
        let max = self.limits.max_buffer_size;
        for bytes in [ribbon_bytes, index_count * 4] {
            if bytes > max {
                return Err(RibbonError::TooLarge { bytes, max });
            }
        }
        // Indices are u32 and the largest one is the restart index.
        if index_count >= RESTART as u64 {
            return Err(RibbonError::TooLarge {
                bytes: ribbon_bytes,
                max: RESTART as u64 / 2 * RibbonVertex::SIZE as u64,
            });
        }
        Ok((vertex_count, index_count, ribbon_bytes))
    }
}

/// Each strand's record: its first vertex and first index, strand after strand (a strand without
/// vertices has no restart). The counts' total is below `RESTART / 2` (checked by
/// `check_strands`), so each fits a `u32`.
fn strand_records(strand_vertices: &[u64]) -> Vec<StrandRecord> {
    let (mut first_vertex, mut restarts) = (0u32, 0u32);
    strand_vertices
        .iter()
        .map(|&count| {
            // Every count fits: their total is below RESTART / 2, checked above.
            let count = count as u32;
            let r = StrandRecord {
                first_vertex,
                vertex_count: count,
                first_index: 2 * first_vertex + restarts,
                _pad: 0,
            };
            first_vertex += count;
            restarts += u32::from(count > 0);
            r
        })
        .collect()
}

/// The vertex count every strand shares, or 0 where they differ (or there are none): the view
/// record tells the shader so.
fn uniform_count(strands: &[StrandRecord]) -> u32 {
    match strands.first() {
        Some(f) if strands.iter().all(|s| s.vertex_count == f.vertex_count) => f.vertex_count,
        _ => 0,
    }
}

/// The buffers of ribbons over strands the CPU knows: grouped so that making them reads apart
/// from binding them.
struct StrandBuffers {
    strands: wgpu::Buffer,
    search: wgpu::Buffer,
    view: wgpu::Buffer,
    params: wgpu::Buffer,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    draw: wgpu::Buffer,
}

impl StrandBuffers {
    /// Creates them, in the order the upload always has, with the draw of `index_count` indices
    /// written already (`sizes` is the ribbons' bytes and their index count).
    fn new(
        device: &wgpu::Device,
        strands: &[StrandRecord],
        vertex_count: u64,
        view_record: &RibbonView,
        params: &[u8],
        (ribbon_bytes, index_count): (u64, u64),
    ) -> StrandBuffers {
        let draw_args = wgpu::util::DrawIndexedIndirectArgs {
            index_count: index_count as u32,
            instance_count: 1,
            first_index: 0,
            base_vertex: 0,
            first_instance: 0,
        };
        let copy = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST;
        StrandBuffers {
            strands: init(
                device,
                "matspline ribbon strands",
                bytemuck::cast_slice(strands),
                wgpu::BufferUsages::STORAGE,
            ),
            search: init(
                device,
                "matspline ribbon strand search",
                bytemuck::cast_slice(&search_blocks(strands, vertex_count)),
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
            vertices: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("matspline ribbon vertices"),
                size: ribbon_bytes.max(RibbonVertex::SIZE as u64),
                usage: wgpu::BufferUsages::VERTEX | copy,
                mapped_at_creation: false,
            }),
            indices: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("matspline ribbon indices"),
                size: (index_count * 4).max(4).next_multiple_of(4),
                usage: wgpu::BufferUsages::INDEX | copy,
                mapped_at_creation: false,
            }),
            draw: init(
                device,
                "matspline ribbon draw",
                bytemuck::bytes_of(&draw_args),
                wgpu::BufferUsages::INDIRECT | copy,
            ),
        }
    }
}
