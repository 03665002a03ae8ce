//! The offscreen renderer: a [`Picture`] tessellated on the GPU and drawn into a caller's texture view,
//! and the PNG path on top of it.
//!
//! [`Renderer::new`] builds the pipelines once for a target format. [`Renderer::prepare`] lays a
//! picture out and uploads it (glyphon's prepare/render split); [`Renderer::encode`] records, into
//! the caller's encoder, the tessellation, the line preparation (pixels, arc length) and one 4×
//! multisampled render pass that resolves into the caller's view. [`Renderer::render_image`]
//! does all of it into a texture of its own and reads the pixels back.

use crate::gpu::batch::Batch;
use crate::gpu::tessellator::{GpuBatch, GpuError, Tessellator};
use crate::render::offscreen::render_offscreen;
use crate::render::picture::{Dot, LineVertex, Picture, StyleRecord};
use crate::render::text;
use wgpu::util::DeviceExt;

/// MSAA samples: WebGPU guarantees 4× for every renderable format we use.
pub const SAMPLES: u32 = 4;

/// The canvas size uniform, 16 bytes.
///
/// Twin of `struct Canvas` in `shaders/lines.wgsl` and `shaders/marks.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct Canvas {
    size: [f32; 2],
    _pad: [f32; 2],
}

/// One label's quad, 48 bytes.
///
/// Twin of `struct Glyphs` in `shaders/marks.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct Glyphs {
    rect: [f32; 4],
    uv: [f32; 4],
    colour: [f32; 4],
}

/// The pipelines, for one target format; create once per device.
#[derive(Debug)]
pub struct Renderer {
    tessellator: Tessellator,
    prep: wgpu::ComputePipeline,
    lines: wgpu::RenderPipeline,
    dots: wgpu::RenderPipeline,
    text: wgpu::RenderPipeline,
    sampler: wgpu::Sampler,
    format: wgpu::TextureFormat,
}

/// A picture's curves on the GPU.
#[derive(Debug)]
enum Tessellated {
    Uniform(Box<GpuBatch>),
    Adaptive(Box<crate::gpu::adaptive::GpuAdaptive>),
}

impl Tessellated {
    fn vertices(&self) -> &wgpu::Buffer {
        match self {
            Tessellated::Uniform(b) => b.vertices(),
            Tessellated::Adaptive(b) => b.vertices(),
        }
    }
}

/// A picture uploaded and ready to draw, any number of times.
#[derive(Debug)]
pub struct Prepared {
    tessellated: Option<Tessellated>,
    prep_group: Option<wgpu::BindGroup>,
    prep_curves: u32,
    line_group: wgpu::BindGroup,
    line_count: u32,
    text_group: wgpu::BindGroup,
    dots_group: wgpu::BindGroup,
    dot_count: u32,
    label_count: u32,
    msaa: wgpu::TextureView,
    width: u32,
    height: u32,
    background: wgpu::Color,
}

fn premultiplied_blend() -> Option<wgpu::BlendState> {
    Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING)
}

impl Renderer {
    /// Builds the pipelines for targets of `format` (`Rgba8Unorm` for PNG output).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Result<Renderer, GpuError> {
        let tessellator = Tessellator::new(device)?;
        let scoped = device.push_error_scope(wgpu::ErrorFilter::Validation);
        // The two shader files, validated by naga in this crate's tests.
        let lines_module =
            device.create_shader_module(wgpu::include_wgsl!("../../shaders/lines.wgsl"));
        let marks_module =
            device.create_shader_module(wgpu::include_wgsl!("../../shaders/marks.wgsl"));
        let prep = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("matspline line prep"),
            layout: None,
            module: &lines_module,
            entry_point: Some("prep"),
            compilation_options: Default::default(),
            cache: None,
        });
        let quad_pipeline = |label, module: &wgpu::ShaderModule, vs, fs| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: None,
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: None,
                multisample: wgpu::MultisampleState {
                    count: SAMPLES,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: premultiplied_blend(),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let lines = quad_pipeline("matspline lines", &lines_module, "vs_line", "fs_line");
        let dots = quad_pipeline("matspline dots", &marks_module, "vs_dot", "fs_dot");
        let text = quad_pipeline("matspline text", &marks_module, "vs_text", "fs_text");
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("matspline text"),
            mag_filter: wgpu::FilterMode::Nearest,
            min_filter: wgpu::FilterMode::Nearest,
            ..Default::default()
        });
        if let Some(e) = pollster::block_on(scoped.pop()) {
            return Err(GpuError::Validation(e.to_string()));
        }
        Ok(Renderer {
            tessellator,
            prep,
            lines,
            dots,
            text,
            sampler,
            format,
        })
    }

    /// Lays `picture` out and uploads it: the curves' batch, line records, styles, dots and the
    /// text atlas. Curves without segments are bad input, reported as [`GpuError::Batch`].
    pub fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        picture: &Picture,
    ) -> Result<Prepared, GpuError> {
        let layout = picture.layout().map_err(|source| {
            GpuError::Batch(crate::gpu::batch::BatchError::Curve { index: 0, source })
        })?;
        let vertex_count: u64 = layout.prep.iter().map(|p| p.count as u64).sum();
        let tessellated = match (layout.curves.is_empty(), layout.world_tolerance) {
            (true, _) => None,
            (false, None) => {
                let batch = Batch::uniform(&layout.curves, picture.samples)?;
                let resident = self.tessellator.upload(device, &batch)?;
                Some(Tessellated::Uniform(Box::new(resident)))
            }
            (false, Some(t)) => {
                // A picture's knots do not move: tessellate adaptively once, now.
                let mut batch = self
                    .tessellator
                    .upload_adaptive(device, &layout.curves, t)?;
                self.tessellator.run_adaptive(device, queue, &mut batch)?;
                Some(Tessellated::Adaptive(Box::new(batch)))
            }
        };
        let atlas = text::rasterise(&layout.labels);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let storage = |label, bytes: &[u8], extra| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: if bytes.is_empty() { &[0; 64] } else { bytes },
                usage: wgpu::BufferUsages::STORAGE | extra,
            })
        };
        // The line buffer: the CPU's overlays first, then room for every tessellated vertex.
        let line_count = layout.overlay.len() as u64 + vertex_count;
        let line_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("matspline line vertices"),
            size: (line_count.max(1) * size_of::<LineVertex>() as u64).max(64),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&line_buffer, 0, bytemuck::cast_slice(&layout.overlay));
        let styles = storage(
            "matspline styles",
            bytemuck::cast_slice::<StyleRecord, u8>(&layout.styles),
            wgpu::BufferUsages::empty(),
        );
        let canvas = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("matspline canvas"),
            contents: bytemuck::bytes_of(&Canvas {
                size: [picture.width as f32, picture.height as f32],
                _pad: [0.0; 2],
            }),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let prep_buffer = storage(
            "matspline prep curves",
            bytemuck::cast_slice(&layout.prep),
            wgpu::BufferUsages::empty(),
        );
        let prep_group = tessellated.as_ref().map(|b| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("matspline prep"),
                layout: &self.prep.get_bind_group_layout(0),
                entries: &[
                    entry(0, b.vertices().as_entire_binding()),
                    entry(1, prep_buffer.as_entire_binding()),
                    entry(2, line_buffer.as_entire_binding()),
                ],
            })
        });
        let line_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("matspline lines"),
            layout: &self.lines.get_bind_group_layout(0),
            entries: &[
                entry(3, line_buffer.as_entire_binding()),
                entry(4, styles.as_entire_binding()),
                entry(5, canvas.as_entire_binding()),
            ],
        });
        let dots = storage(
            "matspline dots",
            bytemuck::cast_slice::<Dot, u8>(&layout.dots),
            wgpu::BufferUsages::empty(),
        );
        let glyphs: Vec<Glyphs> = atlas
            .quads
            .iter()
            .map(|&(rect, uv, colour)| Glyphs { rect, uv, colour })
            .collect();
        let labels = storage(
            "matspline labels",
            bytemuck::cast_slice(&glyphs),
            wgpu::BufferUsages::empty(),
        );
        let atlas_texture = device.create_texture_with_data(
            queue,
            &wgpu::TextureDescriptor {
                label: Some("matspline text atlas"),
                size: wgpu::Extent3d {
                    width: atlas.width,
                    height: atlas.height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::R8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            &atlas.coverage,
        );
        let atlas_view = atlas_texture.create_view(&Default::default());
        let text_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("matspline text"),
            layout: &self.text.get_bind_group_layout(0),
            entries: &[
                entry(0, canvas.as_entire_binding()),
                entry(2, labels.as_entire_binding()),
                entry(3, wgpu::BindingResource::TextureView(&atlas_view)),
                entry(4, wgpu::BindingResource::Sampler(&self.sampler)),
            ],
        });
        let dots_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("matspline dots"),
            layout: &self.dots.get_bind_group_layout(0),
            entries: &[
                entry(0, canvas.as_entire_binding()),
                entry(1, dots.as_entire_binding()),
            ],
        });
        let msaa = device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("matspline msaa"),
                size: wgpu::Extent3d {
                    width: picture.width,
                    height: picture.height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: SAMPLES,
                dimension: wgpu::TextureDimension::D2,
                format: self.format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default());
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation(e.to_string()));
        }
        let [r, g, b, a] = picture.background.map(f64::from);
        Ok(Prepared {
            tessellated,
            prep_group,
            prep_curves: layout.prep.len() as u32,
            line_group,
            line_count: line_count as u32,
            text_group,
            dots_group,
            dot_count: layout.dots.len() as u32,
            label_count: glyphs.len() as u32,
            msaa,
            width: picture.width,
            height: picture.height,
            background: wgpu::Color {
                r: r * a,
                g: g * a,
                b: b * a,
                a,
            },
        })
    }

    /// Records the picture into `encoder`: tessellation, line preparation, then one multisampled
    /// pass resolved into `target` (a single-sample view of the renderer's format, of the
    /// picture's size).
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        prepared: &Prepared,
        target: &wgpu::TextureView,
    ) {
        if let (Some(t), Some(group)) = (&prepared.tessellated, &prepared.prep_group) {
            // The curves' vertices (adaptive ones were written by `prepare`), then their pixel
            // positions and arc lengths.
            if let Tessellated::Uniform(batch) = t {
                self.tessellator.encode(encoder, batch);
            }
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("matspline line prep"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.prep);
            pass.set_bind_group(0, group, &[]);
            pass.dispatch_workgroups(prepared.prep_curves.div_ceil(64), 1, 1);
        }
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("matspline picture"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &prepared.msaa,
                depth_slice: None,
                resolve_target: Some(target),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(prepared.background),
                    store: wgpu::StoreOp::Discard,
                },
            })],
            ..Default::default()
        });
        // Lines (one quad per segment), then knot dots, then text on top.
        if prepared.line_count > 1 {
            pass.set_pipeline(&self.lines);
            pass.set_bind_group(0, &prepared.line_group, &[]);
            pass.draw(0..6, 0..prepared.line_count);
        }
        if prepared.dot_count > 0 {
            pass.set_pipeline(&self.dots);
            pass.set_bind_group(0, &prepared.dots_group, &[]);
            pass.draw(0..6, 0..prepared.dot_count);
        }
        if prepared.label_count > 0 {
            pass.set_pipeline(&self.text);
            pass.set_bind_group(0, &prepared.text_group, &[]);
            pass.draw(0..6, 0..prepared.label_count);
        }
    }

    /// Renders `picture` into a texture of its own and reads it back as an RGBA image.
    pub fn render_image(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        picture: &Picture,
    ) -> Result<image::RgbaImage, GpuError> {
        let prepared = self.prepare(device, queue, picture)?;
        render_offscreen(
            device,
            queue,
            self.format,
            (picture.width, picture.height),
            |encoder, view| self.encode(encoder, &prepared, view),
        )
    }
}

impl Prepared {
    /// The picture's size in pixels: the size the target view must have.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
}

fn entry(binding: u32, resource: wgpu::BindingResource<'_>) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource }
}
