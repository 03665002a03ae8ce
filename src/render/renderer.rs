//! The curve renderer: a [`Picture`] tessellated on the GPU and drawn into a render pass the caller owns.
//!
//! In the manner of glyphon: [`Renderer::new`] builds the pipelines once, for the pass it will
//! draw into ([`RendererOptions`]: target format, sample count, depth-stencil format), sharing
//! the app's [`Tessellator`]. [`Renderer::prepare`] lays a picture out and uploads it (it may
//! allocate). [`Renderer::encode`] records the compute work (tessellation, and the lines' pixels
//! and arc lengths) into the caller's encoder, before its render pass; [`Renderer::render`]
//! records the draws into the caller's render pass: no pass of its own, no clear, no depth
//! writes, so the curves go over whatever the app drew. [`Renderer::render_image`] does all of it
//! into a texture of its own and reads the pixels back (the PNG path).
//!
//! The picture's pixel coordinates fill the pass's viewport: set a viewport of the picture's size
//! to place it 1:1 ([`Prepared::size`]).

use super::error::RenderError;
use super::offscreen::{Target, render_offscreen_passes};
use super::picture::{Layout, Picture};
use super::records::{Canvas, Dot, DrawArgs, Glyphs, LineVertex, PREP_WORKGROUP, StyleRecord};
use super::text;
use crate::gpu::bindings::{lines, marks, shared};
use crate::gpu::dispatch::{entry, init};
use crate::gpu::scope::{Deferred, scoped};
use crate::gpu::{Batch, BatchError, GpuCurves, GpuError, Knot, Tessellator, UploadOptions};

/// The render pass a renderer draws into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct RendererOptions {
    /// The colour target's format.
    pub format: wgpu::TextureFormat,
    /// The pass's sample count (1, or 4 for multisampling).
    pub sample_count: u32,
    /// The pass's depth-stencil format, where it has one (the curves neither test nor write depth).
    pub depth_stencil: Option<wgpu::TextureFormat>,
}

impl RendererOptions {
    /// A single-sampled pass of `format`, without depth.
    pub fn new(format: wgpu::TextureFormat) -> RendererOptions {
        RendererOptions {
            format,
            sample_count: 1,
            depth_stencil: None,
        }
    }

    /// These options with `count` samples.
    pub fn with_sample_count(mut self, count: u32) -> RendererOptions {
        self.sample_count = count;
        self
    }

    /// These options with a depth-stencil attachment of `format`.
    pub fn with_depth_stencil(mut self, format: wgpu::TextureFormat) -> RendererOptions {
        self.depth_stencil = Some(format);
        self
    }

    /// The PNG path's pass: `Rgba8Unorm`, 4× multisampled (WebGPU guarantees 4× for it).
    pub fn png() -> RendererOptions {
        RendererOptions::new(wgpu::TextureFormat::Rgba8Unorm).with_sample_count(4)
    }
}

/// The pipelines, for one kind of render pass; create once per device.
///
/// ```
/// # if std::env::var_os("MATSPLINE_SKIP_GPU_TESTS").is_some() { return Ok(()); }
/// use matspline::render::{LineStyle, Panel, Picture, PlotCurve, Renderer, RendererOptions};
/// use matspline::{Basis, Curve, Ends, Tessellator, gpu::headless};
/// use glam::DVec4;
/// let gpu = headless::device()?;
/// let tessellator = Tessellator::new(&gpu.device)?;
/// let renderer = Renderer::new(&gpu.device, &tessellator, RendererOptions::png())?;
/// let knots: Vec<DVec4> = (0..6).map(|i| DVec4::new(i as f64, (i % 2) as f64, 0.0, 1.0)).collect();
/// let picture = Picture {
///     width: 160,
///     height: 120,
///     background: [1.0; 4],
///     samples: 16,
///     tolerance: None,
///     panels: vec![Panel {
///         rect: [0.0, 0.0, 160.0, 120.0],
///         title: None,
///         curves: vec![PlotCurve {
///             curve: Curve::new(knots.clone(), Basis::catmull_rom(), Ends::Pinned),
///             style: LineStyle { colour: [0.0, 0.0, 0.0, 1.0], width: 2.0, dash: Vec::new() },
///             label: None,
///         }],
///         show_knots: false,
///         show_polygon: false,
///         frame: false,
///         ui_scale: 1.0,
///     }],
/// };
/// let mut prepared = renderer.prepare(&gpu.device, &gpu.queue, &picture)?;
/// let before = renderer.image(&gpu.device, &gpu.queue, &mut prepared)?;
/// // Animate: move the curve's knots without preparing again.
/// let moved: Vec<DVec4> = knots.iter().map(|k| *k + DVec4::new(0.0, 0.3 * k.x.sin(), 0.0, 0.0)).collect();
/// prepared.write_knots(&gpu.queue, &moved)?;
/// let after = renderer.image(&gpu.device, &gpu.queue, &mut prepared)?;
/// assert_eq!(before.dimensions(), (160, 120));
/// assert!(before != after);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct Renderer {
    tessellator: Tessellator,
    prep: wgpu::ComputePipeline,
    lines: wgpu::RenderPipeline,
    dots: wgpu::RenderPipeline,
    text: wgpu::RenderPipeline,
    sampler: wgpu::Sampler,
    options: RendererOptions,
    errors: Deferred,
}

/// A picture uploaded and ready to draw, any number of times, and moved by knot writes between
/// draws.
#[derive(Debug)]
pub struct Prepared {
    curves: Option<GpuCurves>,
    lines: Lines,
    inputs: LineInputs,
    prep_curves: u32,
    text_group: wgpu::BindGroup,
    dots_group: wgpu::BindGroup,
    dot_count: u32,
    label_count: u32,
    width: u32,
    height: u32,
    background: wgpu::Color,
}

/// What the line buffer is made from, kept so that it can be made again for adaptive curves that
/// grew ([`Renderer::grow`]): the CPU's overlays, the curves' prep records, styles and canvas.
#[derive(Debug)]
struct LineInputs {
    overlay: Vec<LineVertex>,
    prep: wgpu::Buffer,
    styles: wgpu::Buffer,
    canvas: wgpu::Buffer,
}

/// The line buffer (overlays, then room for every vertex the curves' buffers hold), the bind
/// groups of the prep pass (where there are curves) and of the line draw, and the line draw's
/// indirect arguments, which prep writes every run (where there are curves).
#[derive(Debug)]
struct Lines {
    prep_group: Option<wgpu::BindGroup>,
    line_group: wgpu::BindGroup,
    line_draw: Option<wgpu::Buffer>,
}

impl Renderer {
    /// Builds the pipelines for passes described by `options`, tessellating with `tessellator`
    /// (a clone of the app's: they share their pipelines). Does not block.
    pub fn new(
        device: &wgpu::Device,
        tessellator: &Tessellator,
        options: RendererOptions,
    ) -> Result<Renderer, RenderError> {
        tessellator.check_errors()?;
        let errors = Deferred::default();
        let (prep, lines, dots, text, sampler) = scoped(device, &errors, || {
            let lines_module =
                crate::shaders::module(device, "matspline lines", crate::shaders::LINES);
            let marks_module =
                crate::shaders::module(device, "matspline marks", crate::shaders::MARKS);
            let prep = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("matspline line prep"),
                layout: None,
                module: &lines_module,
                entry_point: Some("prep"),
                compilation_options: Default::default(),
                cache: tessellator.pipeline_cache(),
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
                    // Drawn over the app's content: no depth test, no depth write.
                    depth_stencil: options.depth_stencil.map(|format| wgpu::DepthStencilState {
                        format,
                        depth_write_enabled: Some(false),
                        depth_compare: Some(wgpu::CompareFunction::Always),
                        stencil: Default::default(),
                        bias: Default::default(),
                    }),
                    multisample: wgpu::MultisampleState {
                        count: options.sample_count,
                        ..Default::default()
                    },
                    fragment: Some(wgpu::FragmentState {
                        module,
                        entry_point: Some(fs),
                        compilation_options: Default::default(),
                        targets: &[Some(wgpu::ColorTargetState {
                            format: options.format,
                            blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                            write_mask: wgpu::ColorWrites::ALL,
                        })],
                    }),
                    multiview_mask: None,
                    cache: tessellator.pipeline_cache(),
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
            (prep, lines, dots, text, sampler)
        })?;
        Ok(Renderer {
            tessellator: tessellator.clone(),
            prep,
            lines,
            dots,
            text,
            sampler,
            options,
            errors,
        })
    }

    /// The pass this renderer draws into.
    pub fn options(&self) -> RendererOptions {
        self.options
    }

    /// Lays `picture` out and uploads it: the curves' batch (adaptive ones sized exactly, from
    /// the CPU's counts, which are the GPU's), line records, styles, dots and the text atlas.
    /// Nothing is dispatched and nothing waits. Curves without segments are bad input, reported
    /// as [`GpuError::Batch`].
    pub fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        picture: &Picture,
    ) -> Result<Prepared, RenderError> {
        self.errors.check()?;
        check_lines(device, picture)?;
        let layout = picture.layout()?;
        check_line_bytes(device, layout.overlay.len(), layout.vertices)?;
        let curves = self.upload_curves(device, &layout, picture.samples)?;
        let max = device.limits().max_texture_dimension_2d;
        let atlas = text::rasterise(&layout.labels, max).map_err(RenderError::Text)?;
        let glyphs: Vec<Glyphs> = atlas
            .quads
            .iter()
            .map(|&(rect, uv, colour)| Glyphs { rect, uv, colour })
            .collect();
        let background = premultiplied(picture.background);
        let (inputs, lines, text_group, dots_group) = scoped(device, &self.errors, || {
            let inputs = line_inputs(device, picture, &layout);
            let lines = self.bind_lines(device, queue, &inputs, curves.as_ref());
            let (text_group, dots_group) =
                self.bind_marks(device, queue, &inputs.canvas, &layout.dots, &glyphs, &atlas);
            (inputs, lines, text_group, dots_group)
        })?;
        Ok(Prepared {
            curves,
            lines,
            inputs,
            prep_curves: layout.prep.len() as u32,
            text_group,
            dots_group,
            dot_count: layout.dots.len() as u32,
            label_count: glyphs.len() as u32,
            width: picture.width,
            height: picture.height,
            background,
        })
    }

    /// The line buffer, with the overlays written at its start and room after them for every
    /// vertex `curves` can hold, and its bind groups.
    fn bind_lines(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        inputs: &LineInputs,
        curves: Option<&GpuCurves>,
    ) -> Lines {
        let line_count = inputs.overlay.len() as u64 + curves.map_or(0, GpuCurves::capacity);
        let line_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("matspline line vertices"),
            size: (line_count.max(1) * size_of::<LineVertex>() as u64).max(64),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&line_buffer, 0, bytemuck::cast_slice(&inputs.overlay));
        // Until the first prep, the lines are the overlays alone.
        let line_draw = curves.map(|_| {
            let overlays = DrawArgs {
                vertex_count: 6,
                instance_count: inputs.overlay.len() as u32,
                ..Default::default()
            };
            init(
                device,
                "matspline line draw",
                bytemuck::bytes_of(&overlays),
                wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT,
            )
        });
        let prep_group = curves.zip(line_draw.as_ref()).map(|(c, line_draw)| {
            let draws = c.draws();
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("matspline prep"),
                layout: &self.prep.get_bind_group_layout(0),
                entries: &[
                    entry(shared::TESSELLATED, c.vertices().as_entire_binding()),
                    entry(lines::PREP_CURVES, inputs.prep.as_entire_binding()),
                    entry(lines::PREP_OUT, line_buffer.as_entire_binding()),
                    entry(lines::CURVE_DRAWS, draws.curves.as_entire_binding()),
                    entry(lines::ALL_DRAW, draws.all.as_entire_binding()),
                    entry(lines::LINE_DRAW, line_draw.as_entire_binding()),
                ],
            })
        });
        let line_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("matspline lines"),
            layout: &self.lines.get_bind_group_layout(0),
            entries: &[
                entry(lines::LINES, line_buffer.as_entire_binding()),
                entry(lines::STYLES, inputs.styles.as_entire_binding()),
                entry(shared::CANVAS, inputs.canvas.as_entire_binding()),
            ],
        });
        Lines {
            prep_group,
            line_group,
            line_draw,
        }
    }

    /// Uploads the layout's curves, at `samples` (uniform) or for adaptive tessellation in
    /// buffers of the layout's vertices, the CPU's exact count; `None` for a picture without
    /// curves.
    fn upload_curves(
        &self,
        device: &wgpu::Device,
        layout: &Layout,
        samples: u32,
    ) -> Result<Option<GpuCurves>, RenderError> {
        if layout.curves.is_empty() {
            return Ok(None);
        }
        // Adaptive curves are laid out at one sample a segment (the GPU chooses theirs), in
        // buffers of the CPU's exact count, which is the GPU's.
        let (options, samples) = match layout.world_tolerance {
            None => (UploadOptions::uniform(), samples),
            Some(t) => (UploadOptions::adaptive(t).with_capacity(layout.vertices), 1),
        };
        let batch = Batch::uniform(&layout.curves, samples).map_err(GpuError::from)?;
        Ok(Some(self.tessellator.upload(device, &batch, &options)?))
    }

    /// The text's and the knot dots' buffers and bind groups: the glyph quads and their atlas,
    /// the dots, each over the picture's canvas.
    fn bind_marks(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        canvas: &wgpu::Buffer,
        dots: &[Dot],
        glyphs: &[Glyphs],
        atlas: &text::Atlas,
    ) -> (wgpu::BindGroup, wgpu::BindGroup) {
        let storage = |label, bytes: &[u8]| init(device, label, bytes, wgpu::BufferUsages::STORAGE);
        let dots = storage("matspline dots", bytemuck::cast_slice::<Dot, u8>(dots));
        let labels = storage("matspline labels", bytemuck::cast_slice(glyphs));
        let atlas_texture = wgpu::util::DeviceExt::create_texture_with_data(
            device,
            queue,
            &wgpu::TextureDescriptor {
                label: Some("matspline text atlas"),
                size: wgpu::Extent3d {
                    width: atlas.width.max(1),
                    height: atlas.height.max(1),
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
                entry(shared::CANVAS, canvas.as_entire_binding()),
                entry(marks::LABELS, labels.as_entire_binding()),
                entry(
                    marks::ATLAS,
                    wgpu::BindingResource::TextureView(&atlas_view),
                ),
                entry(
                    marks::ATLAS_SAMPLER,
                    wgpu::BindingResource::Sampler(&self.sampler),
                ),
            ],
        });
        let dots_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("matspline dots"),
            layout: &self.dots.get_bind_group_layout(0),
            entries: &[
                entry(shared::CANVAS, canvas.as_entire_binding()),
                entry(marks::DOTS, dots.as_entire_binding()),
            ],
        });
        (text_group, dots_group)
    }

    /// Records the picture's compute work into `encoder`, before the render pass that draws it:
    /// the curves' tessellation (adaptive curves too: every run the same, with no CPU wait), then
    /// their pixel positions and arc lengths.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, prepared: &Prepared) {
        let (Some(curves), Some(group)) = (&prepared.curves, &prepared.lines.prep_group) else {
            return;
        };
        self.tessellator.encode(encoder, curves);
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("matspline line prep"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.prep);
        pass.set_bind_group(0, group, &[]);
        pass.dispatch_workgroups(prepared.prep_curves.div_ceil(PREP_WORKGROUP), 1, 1);
    }

    /// Records the picture's draws into the caller's render pass (of [`Renderer::options`]):
    /// lines, then knot dots, then text, blended over what the pass holds.
    pub fn render(&self, pass: &mut wgpu::RenderPass<'_>, prepared: &Prepared) {
        let lines = &prepared.lines;
        let overlays = prepared.inputs.overlay.len() as u32;
        if lines.line_draw.is_some() || overlays > 1 {
            pass.set_pipeline(&self.lines);
            pass.set_bind_group(0, &lines.line_group, &[]);
            match &lines.line_draw {
                // As many lines as this run's curves made (prep writes the count).
                Some(args) => pass.draw_indirect(args, 0),
                None => pass.draw(0..6, 0..overlays),
            }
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

    /// Makes adaptive curves' buffers, and the lines drawn from them, hold `capacity` vertices:
    /// for a picture whose moved knots need more vertices than it was prepared with (its
    /// [`GpuCurves::status`] reports the overflow, and until it grows only the curves that fit
    /// are drawn). New buffers: record [`Renderer::encode`] before drawing it again. Uniformly
    /// sampled pictures hold their vertices exactly ([`GpuError::NotAdaptive`]).
    pub fn grow(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &mut Prepared,
        capacity: u64,
    ) -> Result<(), RenderError> {
        self.errors.check()?;
        let Some(curves) = prepared.curves.as_mut() else {
            return Err(GpuError::NotAdaptive("capacity to grow").into());
        };
        if !curves.is_adaptive() {
            return Err(GpuError::NotAdaptive("capacity to grow").into());
        }
        check_line_bytes(device, prepared.inputs.overlay.len(), capacity)?;
        self.tessellator.grow(device, curves, capacity)?;
        let curves = prepared.curves.as_ref();
        prepared.lines = scoped(device, &self.errors, || {
            self.bind_lines(device, queue, &prepared.inputs, curves)
        })?;
        Ok(())
    }

    /// Renders `picture` into a texture of its own, on its background, and reads it back as an
    /// RGBA image. Blocks. The renderer's options must be a single-sampled or multisampled
    /// `Rgba8Unorm` pass without depth ([`RendererOptions::png`]).
    pub fn render_image(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        picture: &Picture,
    ) -> Result<image::RgbaImage, RenderError> {
        let mut prepared = self.prepare(device, queue, picture)?;
        self.image(device, queue, &mut prepared)
    }

    /// [`Renderer::render_image`] of a picture already prepared (and perhaps moved since, by
    /// knot writes). Blocks. Where moved adaptive curves need more vertices than the picture's
    /// buffers hold, it grows them (a quarter more than needed) and draws again, so the image
    /// always holds every curve.
    pub fn image(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &mut Prepared,
    ) -> Result<image::RgbaImage, RenderError> {
        let image = self.draw_image(device, queue, prepared)?;
        let Some(curves) = prepared.curves.as_ref().filter(|c| c.is_adaptive()) else {
            return Ok(image);
        };
        let status = curves.read_status(device, queue)?;
        if !status.overflowed() {
            return Ok(image);
        }
        let capacity = status.needed.saturating_add(status.needed / 4);
        self.grow(device, queue, prepared, capacity)?;
        self.draw_image(device, queue, prepared)
    }

    /// One offscreen frame of `prepared`: its compute work and draws, read back. Blocks.
    fn draw_image(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &Prepared,
    ) -> Result<image::RgbaImage, RenderError> {
        let target = Target::new(device, self.options, prepared.size())?;
        Ok(render_offscreen_passes(
            device,
            queue,
            &self.errors,
            &target,
            prepared.background,
            |encoder| self.encode(encoder, prepared),
            1,
            |_, pass| self.render(pass, prepared),
        )?)
    }
}

impl Prepared {
    /// The picture's curves on the GPU (`None` for a picture without curves): their vertices,
    /// draws and status, for an app's own passes. Curve `c` is the picture's `c`th, panel after
    /// panel.
    pub fn curves(&self) -> Option<&GpuCurves> {
        self.curves.as_ref()
    }

    /// Moves every curve: `knots` are the picture's knots, curve after curve (panel after panel)
    /// with the same counts, written before the next [`Renderer::encode`]. The lines follow; each
    /// panel's view (its map to pixels) and the CPU's overlays (control polygons, knot dots,
    /// frames, text) stay as prepared. Each knot must be a finite `f32` within the batch's
    /// bound, and nothing is written unless all are. A picture drawn to a pixel tolerance is
    /// tessellated again on the GPU at its new knots, to the same tolerance in world units; where
    /// that needs more vertices than it was prepared with, only the curves that fit are drawn
    /// until it grows ([`Renderer::grow`]; [`Renderer::image`] grows it itself).
    pub fn write_knots<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        knots: &[K],
    ) -> Result<(), RenderError> {
        match &self.curves {
            Some(c) => Ok(c.write_knots(queue, knots)?),
            None if knots.is_empty() => Ok(()),
            None => Err(GpuError::KnotCount {
                expected: 0,
                found: knots.len(),
            }
            .into()),
        }
    }

    /// Moves curve `curve` (its own knot count).
    pub fn write_curve_knots<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        curve: usize,
        knots: &[K],
    ) -> Result<(), RenderError> {
        match &self.curves {
            Some(c) => Ok(c.write_curve_knots(queue, curve, knots)?),
            None => Err(GpuError::NoCurve { curve, curves: 0 }.into()),
        }
    }

    /// Replaces `knots.len()` knots from knot `first` (numbered curve after curve).
    pub fn write_knot_range<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        first: usize,
        knots: &[K],
    ) -> Result<(), RenderError> {
        match &self.curves {
            Some(c) => Ok(c.write_knot_range(queue, first, knots)?),
            None => Err(no_knots(first, knots.len()).into()),
        }
    }

    /// Records the same write into the caller's encoder through its staging belt, ordered with
    /// its other commands (finish the belt before submitting).
    pub fn encode_knot_range<K: Knot>(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        belt: &mut wgpu::util::StagingBelt,
        first: usize,
        knots: &[K],
    ) -> Result<(), RenderError> {
        match &self.curves {
            Some(c) => Ok(c.encode_knot_range(encoder, belt, first, knots)?),
            None => Err(no_knots(first, knots.len()).into()),
        }
    }

    /// The picture's size in pixels: the viewport it is drawn for.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The picture's background, premultiplied: what [`Renderer::render_image`] clears to.
    pub fn background(&self) -> wgpu::Color {
        self.background
    }
}

/// The error of a knot range written to a picture without curves.
fn no_knots(first: usize, count: usize) -> GpuError {
    GpuError::KnotRange {
        first,
        end: first.saturating_add(count),
        knots: 0,
    }
}

/// Refuses a picture whose line vertices (`overlays` and `vertices` tessellated) would not fit
/// one storage binding, or be more than 32-bit indices address.
fn check_line_bytes(
    device: &wgpu::Device,
    overlays: usize,
    vertices: u64,
) -> Result<(), RenderError> {
    let binding = device.limits().max_storage_buffer_binding_size;
    let count = (overlays as u64).saturating_add(vertices);
    let lines = line_bytes(count);
    if lines > binding || count > u32::MAX as u64 {
        return Err(GpuError::InputTooLarge {
            what: "line vertices (the curves, polygons and frames)",
            bytes: lines,
            max: binding,
        }
        .into());
    }
    Ok(())
}

/// The inputs of the line buffer: the overlays, the prep records, the styles and the canvas.
fn line_inputs(device: &wgpu::Device, picture: &Picture, layout: &Layout) -> LineInputs {
    let storage = |label, bytes: &[u8]| init(device, label, bytes, wgpu::BufferUsages::STORAGE);
    LineInputs {
        overlay: layout.overlay.clone(),
        // An empty storage binding is not allowed: `init` pads to a record.
        prep: storage("matspline prep curves", bytemuck::cast_slice(&layout.prep)),
        styles: storage(
            "matspline styles",
            bytemuck::cast_slice::<StyleRecord, u8>(&layout.styles),
        ),
        canvas: init(
            device,
            "matspline canvas",
            bytemuck::bytes_of(&Canvas {
                size: [picture.width as f32, picture.height as f32],
                _pad: [0.0; 2],
            }),
            wgpu::BufferUsages::UNIFORM,
        ),
    }
}

/// The clear colour: the picture's background, premultiplied by its alpha as the pass blends.
fn premultiplied(background: [f32; 4]) -> wgpu::Color {
    let [r, g, b, a] = background.map(f64::from);
    wgpu::Color {
        r: r * a,
        g: g * a,
        b: b * a,
        a,
    }
}

/// Checks every curve of `picture` (an error names it by its place in the picture, panel after
/// panel) and, at uniform samples, that the lines they become fit one storage binding: refused
/// before the layout and its uploads where they cannot be.
fn check_lines(device: &wgpu::Device, picture: &Picture) -> Result<(), RenderError> {
    let mut uniform_vertices = 0u64;
    for (index, pc) in picture.panels.iter().flat_map(|p| &p.curves).enumerate() {
        let n = pc
            .curve
            .segment_count()
            .map_err(|source| GpuError::Batch(BatchError::Curve { index, source }))?;
        uniform_vertices = uniform_vertices
            .saturating_add((n as u64).saturating_mul(picture.samples as u64))
            .saturating_add(1);
    }
    // The lines the curves become are read in one storage binding: refused before the layout
    // and its uploads where they cannot be.
    let binding = device.limits().max_storage_buffer_binding_size;
    if picture.tolerance.is_none() && line_bytes(uniform_vertices) > binding {
        return Err(GpuError::InputTooLarge {
            what: "line vertices (the curves at the picture's samples)",
            bytes: line_bytes(uniform_vertices),
            max: binding,
        }
        .into());
    }
    Ok(())
}

/// The bytes of `vertices` line vertices (saturating: a count past memory is refused, not wrapped).
fn line_bytes(vertices: u64) -> u64 {
    vertices.saturating_mul(size_of::<LineVertex>() as u64)
}
