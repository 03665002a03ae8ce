//! Ribbons: strips built on the GPU around tessellated strands, camera-facing or oriented by normals, ready to draw.
//!
//! [`Ribbons`] holds the compute pipeline of `shaders/ribbons.wgsl`; [`Ribbons::upload`] binds it to
//! a tessellated batch ([`GpuBatch`]) and creates the outputs once, a [`GpuRibbons`]:
//!
//! - a vertex buffer (`VERTEX | STORAGE | COPY_SRC | COPY_DST`) of two [`RibbonVertex`] records per
//!   tessellated vertex `k`: record `2k` is the centre − ½·w·side, record `2k + 1` the centre +
//!   ½·w·side, where `w` is the interpolated width and side is `normalize(cross(tangent, view))`
//!   (the view runs from the eye to the vertex), or `normalize(cross(tangent, normal))` for
//!   ribbons oriented by a normal per knot;
//! - an index buffer (`INDEX | STORAGE | COPY_SRC | COPY_DST`) of `u32`: each strand's strip
//!   `2k, 2k + 1, 2k + 2, …` followed by the restart index [`RESTART`], so one `draw_indexed` with
//!   `PrimitiveTopology::TriangleStrip` and `strip_index_format: Some(IndexFormat::Uint32)` draws
//!   every strand ([`RibbonVertex::LAYOUT`] is the vertex buffer's layout).
//!
//! Each frame, [`GpuRibbons::set_eye`] moves the eye and [`Ribbons::encode`] (after the
//! tessellation, in the same or a later command buffer) rebuilds the ribbons. The geometry is
//! exact: a renderer that wants no strand thinner than a pixel widens it in its vertex shader
//! (as [`crate::hair::renderer`] does), so this buffer stays testable against the definition above.

use crate::gpu::adaptive::GpuAdaptive;
use crate::gpu::batch::Batch;
use crate::gpu::tessellator::{GpuBatch, GpuError, Tessellated, grid, read_mapped, scoped};
use glam::Vec3;
use wgpu::util::DeviceExt;

/// Invocations per workgroup; twin of `@workgroup_size` in `shaders/ribbons.wgsl`.
const WORKGROUP: u32 = 256;

/// Batch vertices per entry of the strand search table; twin of `SEARCH_BLOCK` in
/// `shaders/ribbons.wgsl`.
const SEARCH_BLOCK: u64 = 256;

/// The index that ends one strand's triangle strip (WebGPU's restart index for `Uint32`).
pub const RESTART: u32 = u32::MAX;

/// One ribbon vertex, 48 bytes.
///
/// Twin of `struct RibbonVertex` in `shaders/ribbons.wgsl`.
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

/// One strand of the batch, 16 bytes.
///
/// Twin of `struct StrandRecord` in `shaders/ribbons.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct StrandRecord {
    /// The strand's first tessellated vertex in the batch.
    pub first_vertex: u32,
    /// Its tessellated vertices.
    pub vertex_count: u32,
    /// Its strip's first index, `2·first_vertex` plus the strands with vertices before it (each
    /// ends in a restart; a strand without vertices has no strip).
    pub first_index: u32,
    /// Padding to WGSL's 16-byte struct alignment.
    pub _pad: u32,
}

/// The view the ribbons face, 32 bytes.
///
/// Twin of `struct RibbonView` in `shaders/ribbons.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct RibbonView {
    /// `w = 1`: the eye point (a perspective view); `w = 0`: the direction the eye looks along.
    pub eye: [f32; 4],
    /// 1 where the sides come from the normals' batch, 0 for camera-facing ribbons.
    pub oriented: u32,
    /// Every strand's vertex count where all are the same (the shader then divides instead of
    /// searching), else 0.
    pub uniform_count: u32,
    /// Padding to WGSL's 16-byte struct alignment.
    pub _pad: [u32; 2],
}

/// The uniform parameters of one dispatch, 32 bytes.
///
/// Twin of `struct RibbonDispatch` in `shaders/ribbons.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct RibbonDispatch {
    /// Batch vertex of invocation 0.
    pub first_vertex: u32,
    /// How many vertices (invocations).
    pub vertex_count: u32,
    /// Batch vertex at element 0 of the bound tessellated (and normals) window.
    pub tess_base: u32,
    /// Ribbon vertex at element 0 of the bound ribbon window.
    pub ribbon_base: u32,
    /// Index at element 0 of the bound index window.
    pub index_base: u32,
    /// Invocations per row of a 2D dispatch.
    pub row_pitch: u32,
    /// Padding to WGSL's 16-byte struct alignment.
    pub _pad: [u32; 2],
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
    /// shape, vertex for vertex: `side = normalize(cross(tangent, normal))`. For a uniform
    /// batch, the [`GpuBatch::tessellated`] normals' batch at the same samples; for an adaptive
    /// one, the [`GpuAdaptive::attribute`] of the normals uploaded with it. Their vertex count
    /// must be the strands'.
    Normals(Tessellated<'a>),
}

/// Why ribbons cannot be built.
#[derive(Debug, thiserror::Error)]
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
        "the normals of ribbons that follow an adaptive batch must be one of its attributes (GpuAdaptive::attribute)"
    )]
    ForeignNormals,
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

mod following;

/// The ribbon pipeline; create it once per device.
#[derive(Debug)]
pub struct Ribbons {
    pipeline: wgpu::ComputePipeline,
    /// `strands_from_offsets`, for ribbons that follow an adaptive batch.
    strands_pipeline: wgpu::ComputePipeline,
    limits: wgpu::Limits,
    /// The largest window bound per dispatch, in bytes.
    window_limit: u64,
}

/// Ribbons of one tessellated batch: the output buffers and one bind group per dispatch.
#[derive(Debug)]
pub struct GpuRibbons {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    view: wgpu::Buffer,
    view_record: RibbonView,
    vertex_count: u64,
    index_count: u64,
    dispatches: Vec<(wgpu::BindGroup, [u32; 3])>,
    /// For ribbons that follow an adaptive batch ([`Ribbons::upload_following`]).
    following: Option<Box<following::Following>>,
}

/// A dispatch's vertices, and the windows of the buffers they touch: whole strands for
/// [`plan`], a range of the capacity for ribbons that follow an adaptive batch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Window {
    first_vertex: u64,
    vertex_count: u64,
    /// Window starts, in elements of each buffer, and lengths.
    tess: (u64, u64),
    ribbon: (u64, u64),
    index: (u64, u64),
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// The largest element index `≤ e` whose byte offset (`size` bytes an element) is a multiple of `align`.
fn align_down(e: u64, size: u64, align: u64) -> u64 {
    let lcm = size / gcd(size, align) * align;
    e * size / lcm * lcm / size
}

/// Splits the strands into runs whose tessellated vertices, ribbon vertices and indices each fit
/// in `binding` bytes from an aligned start.
fn plan(strands: &[StrandRecord], binding: u64, align: u64) -> Result<Vec<Window>, RibbonError> {
    let (ts, rs, is) = (32u64, RibbonVertex::SIZE as u64, 4u64);
    let mut out = Vec::new();
    let mut s = 0;
    while s < strands.len() {
        let fv = strands[s].first_vertex as u64;
        let fi = strands[s].first_index as u64;
        let bases = (
            align_down(fv, ts, align),
            align_down(2 * fv, rs, align),
            align_down(fi, is, align),
        );
        let fits = |end_vertex: u64, end_index: u64| {
            (end_vertex - bases.0) * ts <= binding
                && (2 * end_vertex - bases.1) * rs <= binding
                && (end_index - bases.2) * is <= binding
        };
        let end_of = |r: &StrandRecord| {
            let ev = r.first_vertex as u64 + r.vertex_count as u64;
            let restart = u64::from(r.vertex_count > 0);
            (
                ev,
                r.first_index as u64 + 2 * r.vertex_count as u64 + restart,
            )
        };
        let mut e = s;
        while e < strands.len() {
            let (ev, ei) = end_of(&strands[e]);
            if !fits(ev, ei) {
                break;
            }
            e += 1;
        }
        if e == s {
            return Err(RibbonError::StrandTooLong {
                strand: s,
                vertices: strands[s].vertex_count as u64,
                max: binding,
            });
        }
        let (ev, ei) = end_of(&strands[e - 1]);
        out.push(Window {
            first_vertex: fv,
            vertex_count: ev - fv,
            tess: (bases.0, ev - bases.0),
            ribbon: (bases.1, 2 * ev - bases.1),
            index: (bases.2, ei - bases.2),
        });
        s = e;
    }
    Ok(out)
}

/// The strand search table of `shaders/ribbons.wgsl`: for every block of [`SEARCH_BLOCK`] vertices
/// the strand that holds the block's first vertex, then the last strand. With many short strands
/// of different lengths (an adaptive groom) a vertex then searches a few strands, not all of them.
fn search_blocks(strands: &[StrandRecord], vertices: u64) -> Vec<u32> {
    let blocks = vertices.div_ceil(SEARCH_BLOCK);
    let mut out = Vec::with_capacity(blocks as usize + 1);
    let mut s = 0usize;
    for b in 0..blocks {
        let key = b * SEARCH_BLOCK;
        while s + 1 < strands.len() && strands[s + 1].first_vertex as u64 <= key {
            s += 1;
        }
        out.push(s as u32);
    }
    out.push(strands.len().saturating_sub(1) as u32);
    out
}

/// The buffers that every dispatch of one set of ribbons binds, whole or by window.
struct Bound<'a> {
    tessellated: &'a wgpu::Buffer,
    normals: &'a wgpu::Buffer,
    strands: &'a wgpu::Buffer,
    view: &'a wgpu::Buffer,
    /// One [`RibbonDispatch`] per dispatch, `stride` bytes apart.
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
        let vertex = crate::Vertex::SIZE as u64;
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("matspline ribbons"),
            layout,
            entries: &[
                entry(0, window(self.tessellated, tess, vertex)),
                entry(1, window(self.normals, tess, vertex)),
                entry(2, self.strands.as_entire_binding()),
                entry(3, self.view.as_entire_binding()),
                entry(
                    4,
                    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: self.params,
                        offset: (n * self.stride) as u64,
                        size: wgpu::BufferSize::new(size_of::<RibbonDispatch>() as u64),
                    }),
                ),
                entry(5, window(self.vertices, ribbon, RibbonVertex::SIZE as u64)),
                entry(6, window(self.indices, index, 4)),
                entry(7, self.search.as_entire_binding()),
            ],
        })
    }
}

fn entry(binding: u32, resource: wgpu::BindingResource<'_>) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource }
}

fn window<'a>(
    buffer: &'a wgpu::Buffer,
    (start, len): (u64, u64),
    size: u64,
) -> wgpu::BindingResource<'a> {
    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
        buffer,
        offset: start * size,
        size: wgpu::BufferSize::new(len.max(1) * size),
    })
}

impl Ribbons {
    /// Compiles the pipeline on `device`, reading its limits for splitting large batches.
    pub fn new(device: &wgpu::Device) -> Result<Ribbons, RibbonError> {
        Ok(scoped(device, || {
            // The shader, validated by naga in this crate's tests.
            let module =
                device.create_shader_module(wgpu::include_wgsl!("../../shaders/ribbons.wgsl"));
            let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("matspline ribbons"),
                layout: None,
                module: &module,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            });
            let strands_pipeline =
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("matspline ribbon strands"),
                    layout: None,
                    module: &module,
                    entry_point: Some("strands_from_offsets"),
                    compilation_options: Default::default(),
                    cache: None,
                });
            Ribbons {
                pipeline,
                strands_pipeline,
                limits: device.limits(),
                window_limit: device.limits().max_storage_buffer_binding_size,
            }
        })?)
    }

    /// Caps every window bound per dispatch at `bytes` (never above the device's limit), so that
    /// tests can exercise the split of large batches on small ones.
    pub fn with_binding_limit(mut self, bytes: u64) -> Ribbons {
        self.window_limit = self.window_limit.min(bytes);
        self
    }

    /// Creates the ribbon and index buffers for `batch`, tessellated into `tessellated`, and the
    /// bind groups of its dispatches. Nothing is dispatched yet.
    pub fn upload(
        &self,
        device: &wgpu::Device,
        batch: &Batch,
        tessellated: &GpuBatch,
        facing: Facing<'_>,
    ) -> Result<GpuRibbons, RibbonError> {
        let counts: Vec<u32> = batch
            .curves()
            .iter()
            .map(|c| c.segments * c.samples + 1)
            .collect();
        self.upload_strands(device, tessellated.tessellated(), &counts, facing)
    }

    /// Creates the ribbons of an adaptively tessellated groom after its
    /// [`crate::Tessellator::run_adaptive`]: the strands' vertex counts are read back from it. Run
    /// this again after a run that changes the counts (the ribbons' buffers depend on them).
    pub fn upload_adaptive(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        tessellated: &GpuAdaptive,
        facing: Facing<'_>,
    ) -> Result<GpuRibbons, RibbonError> {
        let counts = tessellated.read_curve_vertex_counts(device, queue)?;
        self.upload_strands(device, tessellated.tessellated(), &counts, facing)
    }

    /// Creates the ribbons of strands whose tessellated vertices lie one strand after another in
    /// `tessellated`: strand `s` has `strand_vertices[s]` of them, and together they are all of
    /// its vertices. A strand without vertices draws nothing. [`Ribbons::upload`] and
    /// [`Ribbons::upload_adaptive`] are this for a uniform and an adaptive batch.
    pub fn upload_strands(
        &self,
        device: &wgpu::Device,
        tessellated: Tessellated<'_>,
        strand_vertices: &[u32],
        facing: Facing<'_>,
    ) -> Result<GpuRibbons, RibbonError> {
        let vertex_count: u64 = strand_vertices.iter().map(|&c| c as u64).sum();
        let normals = match facing {
            Facing::Normals(n) => Some(n),
            Facing::Camera(_) => None,
        };
        for (what, t) in [("tessellated", Some(tessellated)), ("normals'", normals)] {
            let Some(t) = t else { continue };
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
        let (mut first_vertex, mut restarts) = (0u32, 0u32);
        let strands: Vec<StrandRecord> = strand_vertices
            .iter()
            .map(|&count| {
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
            .collect();
        let binding = self
            .window_limit
            .min(self.limits.max_storage_buffer_binding_size);
        let align = self.limits.min_storage_buffer_offset_alignment as u64;
        let plan = plan(&strands, binding, align.max(1))?;
        let uniform_count = match strands.first() {
            Some(f) if strands.iter().all(|s| s.vertex_count == f.vertex_count) => f.vertex_count,
            _ => 0,
        };
        let view_record = RibbonView {
            eye: match facing {
                Facing::Camera(eye) => eye.record(),
                Facing::Normals(_) => [0.0, 0.0, -1.0, 0.0],
            },
            oriented: matches!(facing, Facing::Normals(_)) as u32,
            uniform_count,
            _pad: [0; 2],
        };
        let stride = (self.limits.min_uniform_buffer_offset_alignment as usize)
            .max(size_of::<RibbonDispatch>());
        let mut params = vec![0u8; stride * plan.len().max(1)];
        let per_row = self.limits.max_compute_workgroups_per_dimension.max(1);
        let shapes: Vec<[u32; 3]> = plan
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
        Ok(scoped(device, || {
            let init = |label, contents: &[u8], usage| {
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents: if contents.is_empty() {
                        &[0; 16]
                    } else {
                        contents
                    },
                    usage,
                })
            };
            let strand_buffer = init(
                "matspline ribbon strands",
                bytemuck::cast_slice(&strands),
                wgpu::BufferUsages::STORAGE,
            );
            let search = init(
                "matspline ribbon strand search",
                bytemuck::cast_slice(&search_blocks(&strands, vertex_count)),
                wgpu::BufferUsages::STORAGE,
            );
            let view = init(
                "matspline ribbon view",
                bytemuck::bytes_of(&view_record),
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            );
            let params = init(
                "matspline ribbon dispatches",
                &params,
                wgpu::BufferUsages::UNIFORM,
            );
            let copy = wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST;
            let vertices = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("matspline ribbon vertices"),
                size: ribbon_bytes.max(RibbonVertex::SIZE as u64),
                usage: wgpu::BufferUsages::VERTEX | copy,
                mapped_at_creation: false,
            });
            let indices = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("matspline ribbon indices"),
                size: (index_count * 4).max(4),
                usage: wgpu::BufferUsages::INDEX | copy,
                mapped_at_creation: false,
            });
            let normals = match facing {
                Facing::Normals(n) => n.buffer,
                // Bound but never read: the layout wants a buffer there.
                Facing::Camera(_) => tessellated.buffer,
            };
            let layout = self.pipeline.get_bind_group_layout(0);
            let bound = Bound {
                tessellated: tessellated.buffer,
                normals,
                strands: &strand_buffer,
                view: &view,
                params: &params,
                stride,
                vertices: &vertices,
                indices: &indices,
                search: &search,
            };
            let dispatches = plan
                .iter()
                .zip(shapes)
                .enumerate()
                .map(|(n, (w, shape))| {
                    let group = bound.group(device, &layout, n, w.tess, w.ribbon, w.index);
                    (group, shape)
                })
                .collect();
            GpuRibbons {
                vertices,
                indices,
                view,
                view_record,
                vertex_count: 2 * vertex_count,
                index_count,
                dispatches,
                following: None,
            }
        })?)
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
            // The strand records and their search table, from this run's offsets.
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

    /// How many ribbon vertices: twice the tessellated vertices.
    pub fn vertex_count(&self) -> u64 {
        self.vertex_count
    }

    /// How many indices: two per tessellated vertex and one restart per strand with vertices.
    pub fn index_count(&self) -> u64 {
        self.index_count
    }

    /// How many dispatches the expansion takes (one per window of the buffers).
    pub fn dispatch_count(&self) -> usize {
        self.dispatches.len()
    }

    /// Copies the ribbon vertices back to host memory (waits for the GPU).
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

    /// Copies the indices back to host memory (waits for the GPU).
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
    if bytes == 0 {
        return Ok(Vec::new());
    }
    let staging = scoped(device, || {
        let staging = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("matspline ribbon read-back"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, bytes);
        queue.submit([encoder.finish()]);
        staging
    })?;
    read_mapped(device, &staging, bytemuck::pod_collect_to_vec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_are_the_wgsl_sizes() {
        assert_eq!(RibbonVertex::SIZE, 48);
        assert_eq!(size_of::<StrandRecord>(), 16);
        assert_eq!(size_of::<RibbonView>(), 32);
        assert_eq!(size_of::<RibbonDispatch>(), 32);
    }

    fn strands(counts: &[u32]) -> Vec<StrandRecord> {
        let mut fv = 0;
        counts
            .iter()
            .enumerate()
            .map(|(s, &c)| {
                let r = StrandRecord {
                    first_vertex: fv,
                    vertex_count: c,
                    first_index: 2 * fv + s as u32,
                    _pad: 0,
                };
                fv += c;
                r
            })
            .collect()
    }

    #[test]
    fn the_search_table_brackets_every_vertex_strand() {
        let s = strands(&[5, 300, 1, 1, 1, 700, 2, 256, 256, 3]);
        let total: u64 = s.iter().map(|r| r.vertex_count as u64).sum();
        let table = search_blocks(&s, total);
        assert_eq!(table.len() as u64, total.div_ceil(SEARCH_BLOCK) + 1);
        for g in 0..total {
            let owner = s.iter().rposition(|r| r.first_vertex as u64 <= g).unwrap();
            let b = (g / SEARCH_BLOCK) as usize;
            assert!(
                table[b] as usize <= owner && owner <= table[b + 1] as usize,
                "vertex {g}"
            );
        }
    }

    #[test]
    fn plans_cover_every_strand_within_aligned_windows() {
        let s = strands(&[5, 17, 3, 40, 9, 9, 9, 2, 31]);
        for (binding, align) in [
            (1 << 20, 256),
            (8192, 256),
            (6144, 64),
            (5000, 16),
            (4800, 32),
        ] {
            let plan = plan(&s, binding, align).unwrap();
            let mut next = 0;
            for w in &plan {
                assert_eq!(w.first_vertex, next);
                next += w.vertex_count;
                let end = w.first_vertex + w.vertex_count;
                for ((start, len), size) in [(w.tess, 32), (w.ribbon, 48), (w.index, 4)] {
                    assert_eq!(start * size % align, 0);
                    assert!(len * size <= binding);
                }
                assert!(w.tess.0 <= w.first_vertex && w.tess.0 + w.tess.1 >= end);
                assert!(w.ribbon.0 <= 2 * w.first_vertex && w.ribbon.0 + w.ribbon.1 >= 2 * end);
            }
            assert_eq!(next, 125);
            assert!(plan.len() > 1 || binding == 1 << 20);
        }
        assert!(matches!(
            plan(&s, 1000, 256),
            Err(RibbonError::StrandTooLong { strand: 1, .. })
        ));
    }
}
