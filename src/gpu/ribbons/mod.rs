//! Ribbons: strips built on the GPU around tessellated strands, camera-facing or oriented by normals, ready to draw.
//!
//! [`Ribbons`] holds the compute pipelines of `shaders/ribbons.wgsl`; [`Ribbons::upload`] binds
//! them to tessellated curves ([`crate::GpuCurves`]) and makes the outputs once, a [`GpuRibbons`]:
//!
//! - a vertex buffer (`VERTEX | STORAGE | COPY_SRC | COPY_DST`) of two [`RibbonVertex`] records per
//!   tessellated vertex `k`: record `2k` is the centre − ½·w·side, record `2k + 1` the centre +
//!   ½·w·side, where `w` is the interpolated width and side is `normalize(cross(tangent, view))`
//!   (the view runs from the eye to the vertex), or `normalize(cross(tangent, normal))` for
//!   ribbons oriented by a normal per knot;
//! - an index buffer (`INDEX | STORAGE | COPY_SRC | COPY_DST`) of `u32`: each strand's strip
//!   `2k, 2k + 1, 2k + 2, …` followed by the restart index [`RESTART`], so one indexed draw
//!   with `PrimitiveTopology::TriangleStrip` and `strip_index_format: Some(IndexFormat::Uint32)`
//!   draws every strand ([`RibbonVertex::LAYOUT`] is the vertex buffer's layout);
//! - the draw's arguments in an `INDIRECT` buffer ([`GpuRibbons::draw`]), so that
//!   `draw_indexed_indirect` draws what the last expansion made, whoever knows how much that was.
//!
//! Each frame, [`GpuRibbons::set_eye`] moves the eye and [`Ribbons::encode`] (after the
//! tessellation, in the same or a later command buffer) rebuilds the ribbons. Ribbons that follow
//! an adaptive batch ([`Ribbons::upload_following`]) rebuild their strand records from its
//! offsets on the GPU every run and write their own draw, reading nothing back. The geometry is
//! exact: a renderer that wants no strand thinner than a pixel widens it in its vertex shader (as
//! the hair renderer does), so this buffer stays testable against the definition above.

mod following;
mod plan;
mod upload;

use crate::gpu::bindings::ribbons as b;
use crate::gpu::dispatch::window;
use crate::gpu::readback::read_chunks;
use crate::gpu::records::{RIBBON_WORKGROUP, RibbonView};
use crate::gpu::scope::{Deferred, scoped};
use crate::gpu::{GpuError, Tessellated};
use glam::Vec3;

pub use crate::gpu::records::RESTART;

/// One ribbon vertex, 48 bytes. Twin of `struct RibbonVertex` in `shaders/ribbons.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct RibbonVertex {
    /// `x, y, z`: the ribbon's edge, the tessellated centre ∓ ½·w·side; `w`: `u`, the curve parameter.
    pub position: [f32; 4],
    /// `x, y, z`: the unit tangent (the analytic derivative, normalised); `w`: the signed half
    /// width, −½·w on the first edge (even records) and +½·w on the second (odd records).
    pub tangent: [f32; 4],
    /// The unit side vector, perpendicular to the tangent and to the view (or the normal).
    pub side: [f32; 3],
    /// The strand's index in the batch.
    pub strand: u32,
}

impl RibbonVertex {
    /// The size of one record in bytes.
    pub const SIZE: usize = size_of::<RibbonVertex>();

    /// The vertex attributes: locations 0 `position` and 1 `tangent` (`Float32x4`), 2 `side`
    /// (`Float32x3`) and 3 `strand` (`Uint32`).
    pub const ATTRIBUTES: [wgpu::VertexAttribute; 4] =
        wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x3, 3 => Uint32];

    /// The layout of the ribbon vertex buffer for a render pipeline.
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: RibbonVertex::SIZE as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &RibbonVertex::ATTRIBUTES,
    };

    /// The tessellated centre this edge was built around.
    pub fn centre(&self) -> Vec3 {
        Vec3::from_slice(&self.position[..3]) - self.tangent[3] * Vec3::from(self.side)
    }
}

/// Where the eye is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Eye {
    /// A perspective view from this point: the view direction differs per vertex.
    Point(Vec3),
    /// An orthographic view along this direction.
    Direction(Vec3),
}

impl Eye {
    fn record(self) -> [f32; 4] {
        match self {
            Eye::Point(p) => p.extend(1.0).to_array(),
            Eye::Direction(d) => d.extend(0.0).to_array(),
        }
    }
}

/// What the ribbons face.
#[derive(Clone, Copy, Debug)]
pub enum Facing<'a> {
    /// The camera: `side = normalize(cross(tangent, view))`.
    Camera(Eye),
    /// The normals, tessellated from one normal per knot (in `x, y, z`) by curves of the same
    /// shape, vertex for vertex: `side = normalize(cross(tangent, normal))`. Best the
    /// [`crate::GpuCurves::attribute`] of the normals uploaded with the strands (for ribbons
    /// that follow adaptive runs it must be). Their vertex
    /// count must be the strands'.
    Normals(Tessellated<'a>),
}

impl Facing<'_> {
    fn view(&self, uniform_count: u32, capacity: u64) -> RibbonView {
        RibbonView {
            eye: match self {
                Facing::Camera(eye) => eye.record(),
                Facing::Normals(_) => [0.0, 0.0, -1.0, 0.0],
            },
            oriented: matches!(self, Facing::Normals(_)) as u32,
            uniform_count,
            capacity: capacity.min(u32::MAX as u64) as u32,
            _pad: 0,
        }
    }
}

/// Why ribbons cannot be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RibbonError {
    /// The GPU failed, or the strands are not a batch.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// The tessellated or normals' buffer does not hold the batch's vertices.
    #[error(
        "the {what} buffer holds {found} vertices but the strands have {expected}; tessellate the same curves (one normal per knot) with the same samples"
    )]
    Mismatch {
        /// `tessellated` or `normals'`.
        what: &'static str,
        /// The batch's vertex count.
        expected: u64,
        /// The buffer's.
        found: u64,
    },
    /// The ribbons or their indices do not fit in one buffer of this device.
    #[error(
        "the ribbons need {bytes} bytes, more than this device's largest buffer ({max} bytes); split the groom or use fewer samples"
    )]
    TooLarge {
        /// The size needed.
        bytes: u64,
        /// `max_buffer_size`, or what 32-bit indices address.
        max: u64,
    },
    /// The adaptive batch that ribbons follow has grown its vertex buffers since they were made.
    #[error(
        "the adaptive batch outgrew the ribbons that follow it ({capacity} vertices); upload them again"
    )]
    Outgrown {
        /// The vertices the ribbons were made for.
        capacity: u64,
    },
    /// Ribbons that follow an adaptive batch were given normals that are not its attribute.
    #[error(
        "the normals of ribbons that follow an adaptive batch must be one of its attributes (GpuCurves::attribute)"
    )]
    ForeignNormals,
    /// [`GpuRibbons::follow`] on ribbons that do not follow a batch.
    #[error(
        "these ribbons do not follow an adaptive batch (Ribbons::upload_following makes those)"
    )]
    NotFollowing,
    /// One strand's ribbon does not fit in one storage binding.
    #[error(
        "strand {strand} has {vertices} vertices, whose ribbon needs more than one storage binding of this device ({max} bytes); use fewer samples"
    )]
    StrandTooLong {
        /// The strand.
        strand: usize,
        /// Its tessellated vertices.
        vertices: u64,
        /// `max_storage_buffer_binding_size`.
        max: u64,
    },
}

/// The ribbon pipelines; create them once per device.
#[derive(Debug)]
pub struct Ribbons {
    pipeline: wgpu::ComputePipeline,
    /// `strands_from_offsets`, for ribbons that follow an adaptive batch.
    strands_pipeline: wgpu::ComputePipeline,
    limits: wgpu::Limits,
    /// The largest window bound per dispatch, in bytes.
    window_limit: u64,
    errors: Deferred,
}

/// Ribbons of one tessellated batch: the output buffers and one bind group per dispatch.
#[derive(Debug)]
pub struct GpuRibbons {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    /// One `DrawIndexedIndirectArgs`: written at upload, or by the strand pass of following ribbons.
    draw: wgpu::Buffer,
    view: wgpu::Buffer,
    view_record: RibbonView,
    vertex_count: u64,
    index_count: u64,
    dispatches: Vec<(wgpu::BindGroup, [u32; 3])>,
    /// For ribbons that follow an adaptive batch ([`Ribbons::upload_following`]).
    following: Option<Box<following::Following>>,
}

/// The buffers that every dispatch of one set of ribbons binds, whole or by window.
struct Bound<'a> {
    tessellated: &'a wgpu::Buffer,
    normals: &'a wgpu::Buffer,
    strands: &'a wgpu::Buffer,
    view: &'a wgpu::Buffer,
    /// One `RibbonDispatch` per dispatch, `stride` bytes apart.
    params: &'a wgpu::Buffer,
    stride: usize,
    vertices: &'a wgpu::Buffer,
    indices: &'a wgpu::Buffer,
    search: &'a wgpu::Buffer,
}

impl Bound<'_> {
    /// The bind group of dispatch `n`, over the given windows (start and length, in elements) of
    /// the tessellated (and normals'), ribbon and index buffers.
    fn group(
        &self,
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        n: usize,
        tess: (u64, u64),
        ribbon: (u64, u64),
        index: (u64, u64),
    ) -> wgpu::BindGroup {
        use crate::gpu::dispatch::entry;
        let vertex = crate::Vertex::SIZE as u64;
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("matspline ribbons"),
            layout,
            entries: &[
                entry(
                    b::TESSELLATED,
                    window(self.tessellated, tess.0, tess.1, vertex),
                ),
                entry(b::NORMALS, window(self.normals, tess.0, tess.1, vertex)),
                entry(b::STRANDS, self.strands.as_entire_binding()),
                entry(b::VIEW, self.view.as_entire_binding()),
                entry(
                    b::PARAMS,
                    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: self.params,
                        offset: (n * self.stride) as u64,
                        size: wgpu::BufferSize::new(
                            size_of::<crate::gpu::records::RibbonDispatch>() as u64,
                        ),
                    }),
                ),
                entry(
                    b::RIBBONS,
                    window(self.vertices, ribbon.0, ribbon.1, RibbonVertex::SIZE as u64),
                ),
                entry(b::INDICES, window(self.indices, index.0, index.1, 4)),
                entry(b::BLOCKS, self.search.as_entire_binding()),
            ],
        })
    }

    /// Every dispatch's bind group and shape, one per window: shared by both kinds of upload.
    fn dispatches(
        &self,
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        windows: &[plan::Window],
        shapes: Vec<[u32; 3]>,
    ) -> Vec<(wgpu::BindGroup, [u32; 3])> {
        windows
            .iter()
            .zip(shapes)
            .enumerate()
            .map(|(n, (w, shape))| {
                let group = self.group(device, layout, n, w.tess, w.ribbon, w.index);
                (group, shape)
            })
            .collect()
    }
}

impl Ribbons {
    /// Compiles the pipelines on `device`, reading its limits for splitting large batches. Does
    /// not block.
    pub fn new(device: &wgpu::Device) -> Result<Ribbons, RibbonError> {
        Self::with_pipeline_cache(device, None)
    }

    /// [`Ribbons::new`], compiling through `cache` (see
    /// [`crate::gpu::TessellatorOptions::pipeline_cache`]).
    pub fn with_pipeline_cache(
        device: &wgpu::Device,
        cache: Option<&wgpu::PipelineCache>,
    ) -> Result<Ribbons, RibbonError> {
        crate::gpu::tessellator::check_limits(
            &device.limits(),
            &crate::Tessellator::required_limits(),
        )?;
        let errors = Deferred::default();
        let (pipeline, strands_pipeline) = scoped(device, &errors, || {
            let module =
                crate::shaders::module(device, "matspline ribbons", crate::shaders::RIBBONS);
            let compute = |label, entry_point| {
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(label),
                    layout: None,
                    module: &module,
                    entry_point: Some(entry_point),
                    compilation_options: Default::default(),
                    cache,
                })
            };
            (
                compute("matspline ribbons", "main"),
                compute("matspline ribbon strands", "strands_from_offsets"),
            )
        })?;
        Ok(Ribbons {
            pipeline,
            strands_pipeline,
            limits: device.limits(),
            window_limit: device.limits().max_storage_buffer_binding_size,
            errors,
        })
    }

    /// Caps every window bound per dispatch at `bytes` (never above the device's limit), so that
    /// tests can exercise the split of large batches on small ones.
    pub fn with_binding_limit(mut self, bytes: u64) -> Ribbons {
        self.window_limit = self.window_limit.min(bytes);
        self
    }

    /// The binding size the plans use, and the offset alignment.
    fn binding(&self) -> (u64, u64) {
        (
            self.window_limit
                .min(self.limits.max_storage_buffer_binding_size),
            (self.limits.min_storage_buffer_offset_alignment as u64).max(1),
        )
    }

    /// Uniform slots for `count` dispatches: the stride between them.
    fn params_stride(&self) -> usize {
        (self.limits.min_uniform_buffer_offset_alignment as usize)
            .max(size_of::<crate::gpu::records::RibbonDispatch>())
    }

    /// One dispatch record per window, each at its own uniform offset ([`Ribbons::params_stride`]),
    /// and each window's workgroup grid.
    fn dispatch_params(&self, windows: &[plan::Window]) -> (Vec<u8>, Vec<[u32; 3]>) {
        use crate::gpu::dispatch::grid;
        use crate::gpu::records::RibbonDispatch;
        let stride = self.params_stride();
        let per_row = self.limits.max_compute_workgroups_per_dimension.max(1);
        let mut params = vec![0u8; stride * windows.len().max(1)];
        let shapes = windows
            .iter()
            .enumerate()
            .map(|(n, w)| {
                let [x, y, _] = grid(w.vertex_count, WORKGROUP, per_row);
                let p = RibbonDispatch {
                    first_vertex: w.first_vertex as u32,
                    vertex_count: w.vertex_count as u32,
                    tess_base: w.tess.0 as u32,
                    ribbon_base: w.ribbon.0 as u32,
                    index_base: w.index.0 as u32,
                    row_pitch: x * WORKGROUP,
                    _pad: [0; 2],
                };
                params[n * stride..][..size_of::<RibbonDispatch>()]
                    .copy_from_slice(bytemuck::bytes_of(&p));
                [x, y, 1]
            })
            .collect();
        (params, shapes)
    }

    /// Records the ribbon expansion into the caller's encoder, as one compute pass. Record it after
    /// the tessellation of the batch (wgpu orders the two).
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, ribbons: &GpuRibbons) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("matspline ribbons"),
            timestamp_writes: None,
        });
        self.encode_pass(&mut pass, ribbons);
    }

    /// Records the ribbon expansion into a compute pass the caller has begun (after the
    /// tessellation's dispatches: each dispatch sees the writes of those before it).
    pub fn encode_pass(&self, pass: &mut wgpu::ComputePass<'_>, ribbons: &GpuRibbons) {
        if let Some(f) = &ribbons.following {
            // The strand records, their search table and the draw, from this run's offsets.
            pass.set_pipeline(&self.strands_pipeline);
            let (group, [x, y, z]) = f.strand_pass();
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(x, y, z);
        }
        pass.set_pipeline(&self.pipeline);
        for (group, [x, y, z]) in &ribbons.dispatches {
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(*x, *y, *z);
        }
    }
}

impl GpuRibbons {
    /// Moves the eye of camera-facing ribbons, for the next [`Ribbons::encode`].
    pub fn set_eye(&mut self, queue: &wgpu::Queue, eye: Eye) {
        self.view_record.eye = eye.record();
        queue.write_buffer(&self.view, 0, bytemuck::bytes_of(&self.view_record));
    }

    /// The ribbon vertices, [`RibbonVertex`] records: two per tessellated vertex.
    pub fn vertices(&self) -> &wgpu::Buffer {
        &self.vertices
    }

    /// The strips' `u32` indices, [`RESTART`] after each strand.
    pub fn indices(&self) -> &wgpu::Buffer {
        &self.indices
    }

    /// The `wgpu::util::DrawIndexedIndirectArgs` of the last expansion (`INDIRECT`):
    /// `draw_indexed_indirect(draw, 0)` draws every strand made, which for ribbons that follow
    /// an adaptive batch only the GPU knows.
    pub fn draw(&self) -> &wgpu::Buffer {
        &self.draw
    }

    /// How many ribbon vertices: twice the tessellated vertices (for following ribbons, as of the
    /// last [`GpuRibbons::follow`]).
    pub fn vertex_count(&self) -> u64 {
        self.vertex_count
    }

    /// How many indices: two per tessellated vertex and one restart per strand with vertices (for
    /// following ribbons, as of the last [`GpuRibbons::follow`]).
    pub fn index_count(&self) -> u64 {
        self.index_count
    }

    /// How many dispatches the expansion takes (one per window of the buffers).
    pub fn dispatch_count(&self) -> usize {
        self.dispatches.len()
    }

    /// Copies the ribbon vertices back to host memory. Blocks.
    pub fn read_vertices(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<RibbonVertex>, GpuError> {
        read_back(
            device,
            queue,
            &self.vertices,
            self.vertex_count * RibbonVertex::SIZE as u64,
        )
    }

    /// Copies the indices back to host memory. Blocks.
    pub fn read_indices(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<u32>, GpuError> {
        read_back(device, queue, &self.indices, self.index_count * 4)
    }
}

fn read_back<T: bytemuck::Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    buffer: &wgpu::Buffer,
    bytes: u64,
) -> Result<Vec<T>, GpuError> {
    let mut out = Vec::new();
    // Pieces of whole records: a record split across two pieces would be lost.
    let record = size_of::<T>() as u64;
    read_chunks(device, queue, buffer, 0, bytes, record, |b| {
        out.extend_from_slice(&bytemuck::pod_collect_to_vec::<u8, T>(b))
    })?;
    Ok(out)
}

/// The workgroup size every ribbon dispatch is shaped for.
const WORKGROUP: u32 = RIBBON_WORKGROUP;
