//! An exclusive prefix sum of `u32`s on the GPU, for any length (`shaders/scan.wgsl`): the adaptive
//! path's offsets, and [`crate::Tessellator::prefix_sum`] on its own.

use super::bindings::scan as b;
use super::dispatch::{entry, grid, init, storage};
use super::pipelines::Pipelines;
use super::records::{SCAN_THREADS, ScanParams};

/// The levels of one scan: level 0 holds the values (and then their prefix sums), each further
/// level the block totals of the one below, and a last one-value level the grand total.
#[derive(Debug)]
pub(crate) struct Scan {
    pub(crate) levels: Vec<wgpu::Buffer>,
    groups: Vec<(wgpu::BindGroup, [u32; 3], [u32; 3])>,
    _params: wgpu::Buffer,
}

impl Scan {
    /// The levels for `length` values, with `extra` usages on each level's buffer.
    pub(crate) fn new(device: &wgpu::Device, pipelines: &Pipelines, length: u64) -> Scan {
        let limits = device.limits();
        let mut lengths = vec![length.max(1)];
        let block = pipelines.scan_block;
        while *lengths.last().expect("one level") > block {
            lengths.push(lengths.last().expect("one level").div_ceil(block));
        }
        let per_row = limits.max_compute_workgroups_per_dimension;
        let rw = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let mut levels: Vec<wgpu::Buffer> = lengths
            .iter()
            .map(|&len| storage(device, "matspline scan level", len * 4, rw))
            .collect();
        levels.push(storage(device, "matspline scan total", 4, rw));
        // One parameter slot per level, at the uniform offset alignment.
        let stride = (limits.min_uniform_buffer_offset_alignment as usize).max(16);
        let mut bytes = vec![0u8; stride * lengths.len()];
        let mut shapes = Vec::new();
        for (l, &len) in lengths.iter().enumerate() {
            let blocks = grid(len, block as u32, per_row);
            let adds = grid(len, SCAN_THREADS, per_row);
            let p = ScanParams {
                length: len as u32,
                groups_x: blocks[0],
                add_groups_x: adds[0],
                _pad: 0,
            };
            bytes[l * stride..][..16].copy_from_slice(bytemuck::bytes_of(&p));
            shapes.push((blocks, adds));
        }
        let params = init(
            device,
            "matspline scan params",
            &bytes,
            wgpu::BufferUsages::UNIFORM,
        );
        let groups = shapes
            .into_iter()
            .enumerate()
            .map(|(l, (blocks, adds))| {
                let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("matspline scan level"),
                    layout: &pipelines.scan_layout,
                    entries: &[
                        entry(b::DATA, levels[l].as_entire_binding()),
                        entry(b::SUMS, levels[l + 1].as_entire_binding()),
                        entry(
                            b::PARAMS,
                            wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                buffer: &params,
                                offset: (l * stride) as u64,
                                size: wgpu::BufferSize::new(16),
                            }),
                        ),
                    ],
                });
                (group, blocks, adds)
            })
            .collect();
        Scan {
            levels,
            groups,
            _params: params,
        }
    }

    /// The buffer that holds the values and, after the scan, their prefix sums.
    pub(crate) fn values(&self) -> &wgpu::Buffer {
        &self.levels[0]
    }

    /// Records the scan: blocks at every level, then block offsets added back from the top down.
    pub(crate) fn encode(&self, pass: &mut wgpu::ComputePass<'_>, pipelines: &Pipelines) {
        pass.set_pipeline(&pipelines.scan_blocks);
        for (group, [x, y, z], _) in &self.groups {
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(*x, *y, *z);
        }
        pass.set_pipeline(&pipelines.add_offsets);
        for (group, _, [x, y, z]) in self.groups.iter().rev().skip(1) {
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(*x, *y, *z);
        }
    }
}
