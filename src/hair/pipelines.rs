//! The hair renderer's render pipelines: the backdrop, the occluding meshes, the ribbons and the thin strands' lines, sharing one bind group layout (the frame's uniform and the strands' colours).

use super::lines::Lines;
use super::records::{Frame, MeshVertex};
use crate::gpu::ribbons::RibbonVertex;
use crate::render::RendererOptions;

/// The hair renderer's render pipelines.
#[derive(Debug)]
pub(super) struct Pipelines {
    /// The gradient and the ray-traced head.
    pub backdrop: wgpu::RenderPipeline,
    /// The groom's occluding meshes.
    pub mesh: wgpu::RenderPipeline,
    /// The strands as ribbons: one indexed triangle strip per strand.
    pub ribbons: wgpu::RenderPipeline,
    /// Thin strands as lines ([`super::lines`]): one indexed line strip per strand, from the
    /// tessellated vertices and each vertex's strand.
    pub lines: wgpu::RenderPipeline,
}

/// The hair renderer's render pipelines, for passes `options` describes, sharing one layout (the
/// frame's uniform), compiled through `cache`.
pub(super) fn pipelines(
    device: &wgpu::Device,
    options: RendererOptions,
    cache: Option<&wgpu::PipelineCache>,
) -> Pipelines {
    let module = crate::shaders::module(device, "matspline hair", crate::shaders::HAIR);
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("matspline hair frame"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: crate::gpu::bindings::hair::FRAME,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(size_of::<Frame>() as u64),
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: crate::gpu::bindings::hair::COLOURS,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only: true },
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(size_of::<crate::Vertex>() as u64),
                },
                count: None,
            },
        ],
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("matspline hair"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline =
        |label, vs, fs, buffers: &[Option<wgpu::VertexBufferLayout>], primitive, compare, blend| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers,
                },
                primitive,
                depth_stencil: options.depth_stencil.map(|format| wgpu::DepthStencilState {
                    format,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: options.sample_count,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: options.format,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache,
            })
        };
    let backdrop = pipeline(
        "matspline hair backdrop",
        "vs_backdrop",
        "fs_backdrop",
        &[],
        wgpu::PrimitiveState::default(),
        wgpu::CompareFunction::Always,
        None,
    );
    let mesh = pipeline(
        "matspline hair occluders",
        "vs_mesh",
        "fs_mesh",
        &[Some(MeshVertex::LAYOUT)],
        wgpu::PrimitiveState::default(),
        wgpu::CompareFunction::Less,
        None,
    );
    let strips = |topology| wgpu::PrimitiveState {
        topology,
        strip_index_format: Some(wgpu::IndexFormat::Uint32),
        ..Default::default()
    };
    let ribbons = pipeline(
        "matspline hair ribbons",
        "vs_hair",
        "fs_hair",
        &[Some(RibbonVertex::LAYOUT)],
        strips(wgpu::PrimitiveTopology::TriangleStrip),
        wgpu::CompareFunction::Less,
        Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
    );
    let lines = pipeline(
        "matspline hair lines",
        "vs_hair_line",
        "fs_hair",
        &[Some(crate::Vertex::LAYOUT), Some(Lines::STRAND_LAYOUT)],
        strips(wgpu::PrimitiveTopology::LineStrip),
        wgpu::CompareFunction::Less,
        Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
    );
    Pipelines {
        backdrop,
        mesh,
        ribbons,
        lines,
    }
}
