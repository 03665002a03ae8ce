//! Dispatch shapes and their uniform parameters: what every pass of the crate shares.

use super::records::DispatchParams;
use wgpu::util::DeviceExt;

/// The workgroup grid for `invocations` invocations in workgroups of `workgroup`: one row, or
/// several of `per_row` workgroups where one dimension cannot hold them all (a shader finds its
/// invocation as `id.x + id.y · per_row · workgroup`).
pub fn grid(invocations: u64, workgroup: u32, per_row: u32) -> [u32; 3] {
    let groups = invocations.div_ceil(workgroup as u64) as u32;
    let per_row = per_row.max(1);
    if groups <= per_row {
        [groups, 1, 1]
    } else {
        [per_row, groups.div_ceil(per_row), 1]
    }
}

/// A bind group entry.
pub(crate) fn entry(binding: u32, resource: wgpu::BindingResource<'_>) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource }
}

/// `len` elements of `size` bytes of `buffer` from element `start`, as a binding (at least one
/// element: empty bindings are invalid).
pub(crate) fn window(
    buffer: &wgpu::Buffer,
    start: u64,
    len: u64,
    size: u64,
) -> wgpu::BindingResource<'_> {
    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
        buffer,
        offset: start * size,
        size: wgpu::BufferSize::new(len.max(1) * size),
    })
}

/// The least a buffer holds: bindings may be neither empty nor smaller than their largest
/// record (`BasisRecord`, 112 bytes).
const MIN_BYTES: u64 = 256;

/// A storage buffer of `bytes` bytes (at least [`MIN_BYTES`]).
pub(crate) fn storage(
    device: &wgpu::Device,
    label: &str,
    bytes: u64,
    extra: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes
            .max(MIN_BYTES)
            .next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT),
        usage: wgpu::BufferUsages::STORAGE | extra,
        mapped_at_creation: false,
    })
}

/// A buffer holding `contents` (or [`MIN_BYTES`] zero bytes where it is empty).
pub(crate) fn init(
    device: &wgpu::Device,
    label: &str,
    contents: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: if contents.is_empty() {
            &[0; MIN_BYTES as usize]
        } else {
            contents
        },
        usage,
    })
}

/// Dispatch parameters, one uniform slot per dispatch at the device's offset alignment, and the
/// 2D shape of each.
pub(crate) struct Params {
    bytes: Vec<u8>,
    stride: usize,
    per_row: u32,
}

impl Params {
    pub(crate) fn new(limits: &wgpu::Limits, slots: usize) -> Params {
        let stride =
            (limits.min_uniform_buffer_offset_alignment as usize).max(size_of::<DispatchParams>());
        Params {
            bytes: vec![0; stride * slots.max(1)],
            stride,
            per_row: limits.max_compute_workgroups_per_dimension.max(1),
        }
    }

    /// Fills slot `n` for `count` invocations from `first`, returning the workgroup grid: more
    /// workgroups than one dimension holds become a second dimension.
    pub(crate) fn put(
        &mut self,
        n: usize,
        first: u64,
        count: u64,
        window_vertex: u64,
        workgroup: u32,
    ) -> [u32; 3] {
        let shape = grid(count, workgroup, self.per_row);
        let p = DispatchParams {
            first_segment: first as u32,
            segment_count: count as u32,
            window_vertex: window_vertex as u32,
            row_pitch: shape[0] * workgroup,
        };
        self.bytes[n * self.stride..][..size_of::<DispatchParams>()]
            .copy_from_slice(bytemuck::bytes_of(&p));
        shape
    }

    /// One slot per dispatch of `plan`, and each dispatch's workgroup grid.
    pub(crate) fn for_plan(
        limits: &wgpu::Limits,
        plan: &[super::batch::Dispatch],
        workgroup: u32,
    ) -> (Params, Vec<[u32; 3]>) {
        let mut params = Params::new(limits, plan.len());
        let shapes = plan
            .iter()
            .enumerate()
            .map(|(n, d)| {
                params.put(
                    n,
                    d.first_segment,
                    d.segment_count,
                    d.window_vertex,
                    workgroup,
                )
            })
            .collect();
        (params, shapes)
    }

    /// The parameters as a uniform buffer.
    pub(crate) fn buffer(&self, device: &wgpu::Device, label: &str) -> wgpu::Buffer {
        init(device, label, &self.bytes, wgpu::BufferUsages::UNIFORM)
    }

    /// Slot `n` of `buffer`, as a binding.
    pub(crate) fn slot<'a>(&self, buffer: &'a wgpu::Buffer, n: usize) -> wgpu::BindingResource<'a> {
        wgpu::BindingResource::Buffer(wgpu::BufferBinding {
            buffer,
            offset: (n * self.stride) as u64,
            size: wgpu::BufferSize::new(size_of::<DispatchParams>() as u64),
        })
    }
}
