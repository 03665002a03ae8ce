//! The adaptive path's compute pipelines (count, plan, write, finish, and the prefix sum's two), built once per [`crate::Tessellator`].
//!
//! They live apart from the passes that record them (`adaptive.rs`, `scan.rs`) so that each of
//! those depends on this file and not on the other.

use super::bindings::scan;
use super::records::SCAN_THREADS;

/// Values each scan invocation sums serially, by default; twin of `RUN` in `shaders/scan.wgsl`.
pub(crate) const SCAN_RUN: u32 = 32;

/// The adaptive pipelines, made on the first adaptive upload of a [`crate::Tessellator`].
#[derive(Clone, Debug)]
pub(crate) struct Pipelines {
    pub(crate) extend: wgpu::ComputePipeline,
    pub(crate) count: wgpu::ComputePipeline,
    pub(crate) plan: wgpu::ComputePipeline,
    pub(crate) write: wgpu::ComputePipeline,
    pub(crate) finish: wgpu::ComputePipeline,
    pub(crate) scan_blocks: wgpu::ComputePipeline,
    pub(crate) add_offsets: wgpu::ComputePipeline,
    pub(crate) scan_layout: wgpu::BindGroupLayout,
    /// Values one `scan_blocks` workgroup scans.
    pub(crate) scan_block: u64,
}

impl Pipelines {
    pub(crate) fn new(
        device: &wgpu::Device,
        tessellate: &wgpu::ShaderModule,
        extend: &wgpu::ComputePipeline,
        scan_run: u32,
        cache: Option<&wgpu::PipelineCache>,
    ) -> Pipelines {
        let run = [("RUN", scan_run as f64)];
        let compute = |label, module: &wgpu::ShaderModule, entry_point, layout, scan: bool| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout,
                module,
                entry_point: Some(entry_point),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: if scan { &run } else { &[] },
                    ..Default::default()
                },
                cache,
            })
        };
        // The two scan entry points share one explicit layout, so one bind group serves both.
        let buffer = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let rw = wgpu::BufferBindingType::Storage { read_only: false };
        let scan_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("matspline scan"),
            entries: &[
                buffer(scan::DATA, rw),
                buffer(scan::SUMS, rw),
                buffer(scan::PARAMS, wgpu::BufferBindingType::Uniform),
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("matspline scan"),
            bind_group_layouts: &[Some(&scan_layout)],
            immediate_size: 0,
        });
        let scan = crate::shaders::module(device, "matspline scan", crate::shaders::SCAN);
        Pipelines {
            extend: extend.clone(),
            count: compute("matspline count", tessellate, "count", None, false),
            plan: compute(
                "matspline plan adaptive windows",
                tessellate,
                "plan_adaptive_windows",
                None,
                false,
            ),
            write: compute(
                "matspline write adaptive",
                tessellate,
                "write_adaptive",
                None,
                false,
            ),
            finish: compute(
                "matspline finish adaptive",
                tessellate,
                "finish_adaptive",
                None,
                false,
            ),
            scan_blocks: compute(
                "matspline scan blocks",
                &scan,
                "scan_blocks",
                Some(&layout),
                true,
            ),
            add_offsets: compute(
                "matspline add offsets",
                &scan,
                "add_offsets",
                Some(&layout),
                true,
            ),
            scan_layout,
            scan_block: SCAN_THREADS as u64 * scan_run.max(1) as u64,
        }
    }
}
