//! The perspective hair renderer: a [`Groom`] tessellated, built into ribbons (or, thin, drawn as lines) and shaded on the GPU, recorded into the app's frame.
//!
//! Like the curve renderer: [`HairRenderer::new`] builds the pipelines once for a kind of render
//! pass ([`RendererOptions`]: format, samples, depth), sharing the app's [`Tessellator`].
//! [`HairRenderer::prepare`] orders the strands back to front for the camera and uploads them; with
//! a pixel tolerance ([`HairScene::tolerance`]) they are tessellated adaptively, the capacity
//! counted exactly on the CPU so that nothing waits, and ribbons that follow the batch on the GPU.
//! [`HairRenderer::encode`] records the tessellation ([`Tessellator`]) and the ribbon expansion
//! ([`Ribbons`], camera-facing, or oriented by the groom's normals) into the caller's encoder;
//! [`HairRenderer::render`] draws the ribbons into the caller's render pass, one indexed strip per
//! strand from the indirect draw the ribbons write, depth-tested (where the pass has depth) and
//! blended back to front. [`HairRenderer::render_backdrop`] draws the picture's own background:
//! a vertical gradient and, where the groom has one, the head, a ray-traced sphere that writes its
//! depth. [`HairRenderer::render_image`] is the PNG path (one sample a pixel, `Depth32Float`).
//!
//! Anti-aliasing: ribbons thinner than [`HairStyle::min_width_px`] are widened to it in the vertex
//! shader and their alpha is scaled by true width / drawn width (so a strand never breaks into
//! dots and is as faint as it is thin). The PNG path draws one sample a pixel: under thousands of
//! overlapping strands their coverage is what the eye sees, and its picture is as near a
//! 16×-supersampled one as 4× multisampling's, in a third of the time on a software rasteriser;
//! the head's silhouette is filtered in its shader. In an app's multisampled pass the samples
//! smooth every edge. A groom whose every strand is at most `1/√2` pixel wide, on one sample a
//! pixel, facing the camera and sampled uniformly, is drawn as lines instead
//! ([`PreparedHair::drawn_as_lines`]): one line strip per strand straight from the tessellated
//! vertices, its coverage as alpha, with no ribbons made at all (the default picture's largest
//! saving), until its knots or camera move. Shading is Kajiya–Kay from the tangent, per vertex (see
//! `shaders/hair.wgsl`): diffuse `sin(T, L)`, two specular lobes `sqrt(1 − (T'·H)²)^p`, colour
//! from root to tip by the curve parameter `u`, or, where the groom has colours
//! ([`Groom::colours`]), the strand's own: its colour curves are tessellated with the strands
//! (the last attribute) and the vertex shader reads each vertex's colour and opacity.

use super::Groom;
use super::error::HairError;
use super::lines::{Lines, WIDEST_PX};
use super::pipelines::{Pipelines, pipelines};
use super::records::{Frame, MeshVertex};
use super::scene::HairScene;
use crate::gpu::Knot;
use crate::gpu::ribbons::{Eye, Facing, GpuRibbons, RibbonError, Ribbons};
use crate::gpu::scope::{Deferred, scoped};
use crate::gpu::{
    Batch, BatchError, CurveOrder, GpuCurves, GpuError, Tessellator, UploadOptions,
    adaptive_vertex_counts,
};
use crate::render::{RendererOptions, Target, render_offscreen_passes};
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

/// The most ribbon indices the PNG path draws in one render pass (about 23 000 strands of 45
/// vertices): a software rasteriser holds every triangle of a pass until it ends, about 70 bytes
/// of them per index here, so the default groom in one pass held 0.9 GB more than in four.
pub const PASS_INDICES: u64 = 1 << 21;
use crate::spline::Curve;
use glam::DVec3;

/// The depth buffer's format of the PNG path.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The pipelines, for one kind of render pass; create once per device.
///
/// ```
/// # if std::env::var_os("MATSPLINE_SKIP_GPU_TESTS").is_some() { return Ok(()); }
/// use matspline::hair::{GroomOptions, HairRenderer, HairScene, procedural};
/// use matspline::{Tessellator, gpu::headless};
/// use glam::DVec4;
/// let gpu = headless::device()?;
/// let tessellator = Tessellator::new(&gpu.device)?;
/// let renderer = HairRenderer::new(&gpu.device, &tessellator, HairRenderer::png_options())?;
/// let groom = procedural(&GroomOptions { strands: 200, ..Default::default() });
/// let scene = HairScene::framing(&groom, 120, 90, 4);
/// let prepared = renderer.prepare(&gpu.device, &gpu.queue, &groom, &scene)?;
/// let still = renderer.image(&gpu.device, &gpu.queue, &prepared)?;
/// // A gust: every strand's knots, in the groom's own order (the renderer draws them sorted).
/// let blown: Vec<DVec4> = groom.strands.iter().flat_map(|s| &s.knots)
///     .map(|k| *k + DVec4::new(0.1 * k.y, 0.0, 0.0, 0.0)).collect();
/// prepared.write_knots(&gpu.queue, &blown)?;
/// let moved = renderer.image(&gpu.device, &gpu.queue, &prepared)?;
/// assert_eq!(still.dimensions(), (120, 90));
/// assert!(still != moved);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct HairRenderer {
    tessellator: Tessellator,
    ribbons: Ribbons,
    pipelines: Pipelines,
    options: RendererOptions,
    errors: Deferred,
}

/// A groom uploaded for a scene, ready to draw any number of times.
#[derive(Debug)]
pub struct PreparedHair {
    /// The strands (and normals, as attribute 0) in drawing order, retessellated by every
    /// [`HairRenderer::encode`]: uniformly, or adaptively at counts the CPU knows (the buffers
    /// hold them exactly, and the ribbons follow the batch on the GPU).
    strands_on_gpu: GpuCurves,
    /// The groom's strand drawn `k`th ([`back_to_front`]).
    drawn: Vec<usize>,
    /// Where each groom strand lies in the drawing order, for knot writes in the groom's order.
    places: CurveOrder,
    ribbons: GpuRibbons,
    frame_buffer: wgpu::Buffer,
    group: wgpu::BindGroup,
    /// The occluding meshes' triangles (three vertices each), and how many vertices.
    meshes: Option<(wgpu::Buffer, u32)>,
    /// Whether the strands are drawn in the groom's own colours.
    coloured: bool,
    /// The attributes' roles: whether attribute 0 is the normals (the ribbons face along
    /// them) and which attribute is the colours, to make the ribbons and bindings again when the
    /// strands grow.
    normals: bool,
    colour_attribute: Option<usize>,
    /// The camera the ribbons face (where there are no normals): the scene's, as last set.
    eye: glam::Vec3,
    width: u32,
    height: u32,
    samples: u32,
    /// The ribbons' indices in runs of whole strands, at most [`PASS_INDICES`] each (the PNG
    /// path's render passes).
    passes: Vec<Range<u32>>,
    /// The strands as lines, where they are thin enough ([`super::lines`]).
    lines: Option<Lines>,
    /// Set once ribbons are wanted instead of the lines (the knots or the camera moved, or the
    /// ribbons were asked for): every encode from then on makes them.
    ribbons_wanted: AtomicBool,
    /// Whether the last [`HairRenderer::encode`] left lines to draw rather than ribbons.
    encoded_lines: AtomicBool,
    strands: usize,
    vertices: u64,
}

/// The strands' order from the farthest to the nearest (by the distance of their middle knot).
pub fn back_to_front(groom: &Groom, eye: DVec3) -> Vec<usize> {
    let key: Vec<f64> = groom
        .strands
        .iter()
        .map(|c| {
            c.knots
                .get(c.knots.len() / 2)
                .map_or(0.0, |k| k.truncate().distance_squared(eye))
        })
        .collect();
    let mut order: Vec<usize> = (0..groom.strands.len()).collect();
    order.sort_by(|&a, &b| key[b].total_cmp(&key[a]));
    order
}

impl HairRenderer {
    /// Builds the pipelines for passes described by `options` (with a depth format, the ribbons
    /// are depth-tested and write depth), tessellating with `tessellator` (a clone of the app's).
    /// Does not block.
    pub fn new(
        device: &wgpu::Device,
        tessellator: &Tessellator,
        options: RendererOptions,
    ) -> Result<HairRenderer, HairError> {
        tessellator.check_errors()?;
        let cache = tessellator.pipeline_cache();
        let ribbons = Ribbons::with_pipeline_cache(device, cache)?;
        let errors = Deferred::default();
        let pipelines = scoped(device, &errors, || pipelines(device, options, cache))?;
        Ok(HairRenderer {
            tessellator: tessellator.clone(),
            ribbons,
            pipelines,
            options,
            errors,
        })
    }

    /// The PNG path's pass: `Rgba8Unorm`, one sample a pixel (strands are drawn with their
    /// coverage as alpha, the head's edge filtered in its shader), with a [`DEPTH_FORMAT`] depth
    /// buffer.
    pub fn png_options() -> RendererOptions {
        RendererOptions::new(wgpu::TextureFormat::Rgba8Unorm).with_depth_stencil(DEPTH_FORMAT)
    }

    /// The pass this renderer draws into.
    pub fn options(&self) -> RendererOptions {
        self.options
    }

    /// Orders `groom`'s strands back to front for the scene's camera, batches them at
    /// `scene.samples` samples per segment (or, with `scene.tolerance`, for adaptive tessellation
    /// within that many pixels, normals at the strands' counts) and uploads everything the picture
    /// needs. Nothing is dispatched and nothing waits. Strands without segments are bad input,
    /// reported as [`GpuError::Batch`] naming the strand by its place in the groom.
    pub fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        groom: &Groom,
        scene: &HairScene,
    ) -> Result<PreparedHair, HairError> {
        self.errors.check()?;
        let order = back_to_front(groom, scene.camera.eye);
        let strands: Vec<Curve> = order.iter().map(|&n| groom.strands[n].clone()).collect();
        let in_order = |cs: &Vec<Curve>| -> Vec<Curve> {
            order.iter().filter_map(|&n| cs.get(n).cloned()).collect()
        };
        let normals: Option<Vec<Curve>> = groom.normals.as_ref().map(in_order);
        let colours: Option<Vec<Curve>> = groom.colours.as_ref().map(in_order);
        let eye = Facing::Camera(Eye::Point(scene.camera.eye.as_vec3()));
        // Errors name a strand by its place in the groom, not in the drawing order.
        let (strands_on_gpu, ribbons, counts) = self
            .upload_strands(
                device,
                &strands,
                [normals.as_deref(), colours.as_deref()],
                scene,
                eye,
            )
            .map_err(|e| from_ribbons(in_groom(&order, e)))?;
        // The colours are the last attribute, after the normals where there are any.
        let colour_attribute = colours
            .is_some()
            .then(|| strands_on_gpu.attribute_count() - 1);
        let vertices = counts.iter().sum();
        let passes = index_runs(&counts, 2);
        let samples = self.options.sample_count;
        // Lines where they carry each strand's coverage exactly (src/hair/lines.rs): one sample a
        // pixel, strands facing the camera, sampled uniformly (the counts fixed), widened to no
        // more than a pixel, and none wider than `WIDEST_PX` at its nearest.
        let thin = samples == 1
            && normals.is_none()
            && !strands_on_gpu.is_adaptive()
            && scene.style.min_width_px <= 1.0
            && scene
                .widest_strand_px(&strands)
                .is_some_and(|w| w <= WIDEST_PX);
        let lines = match thin {
            true => scoped(device, &self.errors, || {
                Lines::new(device, &counts, index_runs(&counts, 1))
            })?,
            false => None,
        };
        let coloured = colour_attribute.is_some();
        let frame = scene.frame(groom.head, samples, coloured);
        let meshes = occluder_vertices(device, &groom.meshes)?;
        let meshes = scoped(device, &self.errors, || {
            meshes.map(|v| {
                use wgpu::util::DeviceExt;
                let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("matspline hair occluders"),
                    contents: bytemuck::cast_slice(&v),
                    usage: wgpu::BufferUsages::VERTEX,
                });
                (buffer, v.len() as u32)
            })
        })?;
        let (frame_buffer, group) = scoped(device, &self.errors, || {
            let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("matspline hair frame"),
                size: size_of::<Frame>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            queue.write_buffer(&frame_buffer, 0, bytemuck::bytes_of(&frame));
            let group = self.frame_group(device, &frame_buffer, &strands_on_gpu, colour_attribute);
            (frame_buffer, group)
        })?;
        let knot_counts: Vec<usize> = groom.strands.iter().map(|s| s.knots.len()).collect();
        // back_to_front orders every strand once: a permutation.
        let places = CurveOrder::new(&knot_counts, &order).unwrap_or_default();
        Ok(PreparedHair {
            strands_on_gpu,
            drawn: order,
            places,
            ribbons,
            frame_buffer,
            group,
            meshes,
            coloured,
            normals: normals.is_some(),
            colour_attribute,
            eye: scene.camera.eye.as_vec3(),
            width: scene.width,
            height: scene.height,
            samples,
            passes,
            lines,
            ribbons_wanted: AtomicBool::new(false),
            encoded_lines: AtomicBool::new(false),
            strands: strands.len(),
            vertices,
        })
    }

    /// The strands (in drawing order), their normals and their colours on the GPU (attributes
    /// in that order, those given), sampled as `scene` says, their ribbons, and each strand's
    /// vertices.
    fn upload_strands(
        &self,
        device: &wgpu::Device,
        strands: &[Curve],
        [normals, colours]: [Option<&[Curve]>; 2],
        scene: &HairScene,
        eye: Facing<'static>,
    ) -> Result<(GpuCurves, GpuRibbons, Vec<u64>), RibbonError> {
        let tolerance = scene.world_tolerances(strands).map_err(GpuError::from)?;
        let attributes: Vec<&[Curve]> = normals.into_iter().chain(colours).collect();
        let (batch, counts, options) = match &tolerance {
            None => {
                let batch = Batch::uniform(strands, scene.samples).map_err(GpuError::from)?;
                let counts = batch
                    .curve_ranges()
                    .iter()
                    .map(|r| r.len() as u64)
                    .collect();
                (batch, counts, UploadOptions::uniform())
            }
            Some(t) => {
                // The CPU's counts are the GPU's: the buffers hold the groom exactly.
                let counts = adaptive_vertex_counts(strands, t)?;
                let vertices = counts.iter().sum();
                let batch = Batch::uniform(strands, 1).map_err(GpuError::from)?;
                let options = UploadOptions::adaptive_per_curve(t).with_capacity(vertices);
                (batch, counts, options)
            }
        };
        let options = options.with_attributes(&attributes);
        let curves = self.tessellator.upload(device, &batch, &options)?;
        let facing = match normals.and_then(|_| curves.attribute(0)) {
            Some(n) => Facing::Normals(n),
            None => eye,
        };
        let ribbons = self.ribbons.upload(device, &curves, facing)?;
        Ok((curves, ribbons, counts))
    }

    /// Records the groom's compute work into `encoder`, before the render pass that draws it:
    /// the strands' tessellation (uniform or adaptive) and the ribbons.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, prepared: &PreparedHair) {
        self.encode_as(encoder, prepared, prepared.drawn_as_lines());
    }

    /// [`HairRenderer::encode`], making the ribbons unless the strands are drawn as `lines`
    /// (which need nothing but the tessellated strands).
    fn encode_as(&self, encoder: &mut wgpu::CommandEncoder, prepared: &PreparedHair, lines: bool) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("matspline hair"),
            timestamp_writes: None,
        });
        self.tessellator
            .encode_pass(&mut pass, &prepared.strands_on_gpu);
        if !lines {
            self.ribbons.encode_pass(&mut pass, &prepared.ribbons);
        }
        prepared.encoded_lines.store(lines, Ordering::Release);
    }

    /// Records the picture's own background into the caller's render pass: the gradient, the
    /// head and the groom's occluding meshes (which write their depth, so the hair behind them
    /// is hidden). Draw it first.
    pub fn render_backdrop(&self, pass: &mut wgpu::RenderPass<'_>, prepared: &PreparedHair) {
        pass.set_bind_group(0, &prepared.group, &[]);
        pass.set_pipeline(&self.pipelines.backdrop);
        pass.draw(0..3, 0..1);
        if let Some((buffer, n)) = &prepared.meshes {
            pass.set_pipeline(&self.pipelines.mesh);
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..*n, 0..1);
        }
    }

    /// Records the ribbons' draw into the caller's render pass (of [`HairRenderer::options`]).
    pub fn render(&self, pass: &mut wgpu::RenderPass<'_>, prepared: &PreparedHair) {
        match &prepared.lines {
            Some(lines) if prepared.encoded_lines.load(Ordering::Acquire) => {
                let all = lines.passes.first().map_or(0, |r| r.start)
                    ..lines.passes.last().map_or(0, |r| r.end);
                self.draw_lines(pass, prepared, lines, all);
            }
            _ => {
                self.bind_ribbons(pass, prepared);
                pass.draw_indexed_indirect(prepared.ribbons.draw(), 0);
            }
        }
    }

    /// Records the strands' lines `indices` into the caller's render pass.
    fn draw_lines(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        prepared: &PreparedHair,
        lines: &Lines,
        indices: Range<u32>,
    ) {
        let strands = &prepared.strands_on_gpu;
        pass.set_bind_group(0, &prepared.group, &[]);
        pass.set_pipeline(&self.pipelines.lines);
        pass.set_vertex_buffer(0, strands.vertices().slice(strands.vertex_offset()..));
        pass.set_vertex_buffer(1, lines.strands.slice(..));
        pass.set_index_buffer(lines.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(indices, 0, 0..1);
    }

    /// The ribbons' pipeline, uniforms and buffers.
    fn bind_ribbons(&self, pass: &mut wgpu::RenderPass<'_>, prepared: &PreparedHair) {
        pass.set_bind_group(0, &prepared.group, &[]);
        pass.set_pipeline(&self.pipelines.ribbons);
        pass.set_vertex_buffer(0, prepared.ribbons.vertices().slice(..));
        pass.set_index_buffer(
            prepared.ribbons.indices().slice(..),
            wgpu::IndexFormat::Uint32,
        );
    }

    /// Renders `groom` into a texture of its own and reads it back as an RGBA image. Blocks. The
    /// renderer's options must be an `Rgba8Unorm` pass ([`HairRenderer::png_options`]).
    pub fn render_image(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        groom: &Groom,
        scene: &HairScene,
    ) -> Result<image::RgbaImage, HairError> {
        let prepared = self.prepare(device, queue, groom, scene)?;
        self.image(device, queue, &prepared)
    }

    /// Renders a prepared groom into a texture of its own and reads it back as an RGBA image.
    /// Blocks. An adaptive groom is run once first, to learn where this pose's strands lie
    /// among the ribbons' indices (moved knots change its counts); as in every frame, a pose that
    /// needs more vertices than the groom was prepared with draws the strands that fit.
    pub fn image(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &PreparedHair,
    ) -> Result<image::RgbaImage, HairError> {
        let target = Target::new(device, self.options, prepared.size())?;
        // The strands in runs of whole strands, a render pass each, in the order they are drawn:
        // as lines, or as ribbons.
        let lines = prepared
            .lines
            .as_ref()
            .filter(|_| prepared.drawn_as_lines());
        let posed;
        let runs = match (lines, prepared.strands_on_gpu.is_adaptive()) {
            (Some(lines), _) => &lines.passes,
            (None, false) => &prepared.passes,
            (None, true) => {
                posed = self.posed_runs(device, queue, prepared)?;
                &posed
            }
        };
        Ok(render_offscreen_passes(
            device,
            queue,
            &self.errors,
            &target,
            wgpu::Color::BLACK,
            |encoder| self.encode_as(encoder, prepared, lines.is_some()),
            runs.len(),
            |k, pass| {
                if k == 0 {
                    self.render_backdrop(pass, prepared);
                }
                match (runs.get(k), lines) {
                    (Some(run), Some(lines)) => self.draw_lines(pass, prepared, lines, run.clone()),
                    (Some(run), None) => {
                        self.bind_ribbons(pass, prepared);
                        pass.draw_indexed(run.clone(), 0, 0..1);
                    }
                    (None, _) => {}
                }
            },
        )?)
    }

    /// The hair pipelines' bind group: the frame's uniform and the strands' colour attribute
    /// (or a stand-in where there is none).
    fn frame_group(
        &self,
        device: &wgpu::Device,
        frame_buffer: &wgpu::Buffer,
        strands: &GpuCurves,
        colour_attribute: Option<usize>,
    ) -> wgpu::BindGroup {
        let record = size_of::<crate::Vertex>() as u64;
        // Without colours the shader reads none, but the binding must hold a buffer.
        let none = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("matspline hair no colours"),
            size: record,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        // The whole buffer from its first vertex: an adaptive batch counts its vertices
        // only when it runs, after this.
        let colours = match colour_attribute.and_then(|a| strands.attribute(a)) {
            Some(t) if t.buffer.size().saturating_sub(t.offset) >= record => wgpu::BufferBinding {
                buffer: t.buffer,
                offset: t.offset,
                size: None,
            },
            _ => none.as_entire_buffer_binding(),
        };
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("matspline hair frame"),
            layout: &self.pipelines.ribbons.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: crate::gpu::bindings::hair::FRAME,
                    resource: frame_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: crate::gpu::bindings::hair::COLOURS,
                    resource: wgpu::BindingResource::Buffer(colours),
                },
            ],
        })
    }

    /// Makes an adaptive groom's buffers hold `capacity` vertices, and its ribbons and bindings
    /// follow them: for a pose that needs more vertices than it was prepared with (its
    /// [`GpuCurves::status`] reports the overflow, and until it grows only the strands that fit
    /// are drawn). New buffers: record [`HairRenderer::encode`] before drawing it again.
    /// Uniformly sampled strands hold their vertices exactly ([`GpuError::NotAdaptive`]).
    pub fn grow(
        &self,
        device: &wgpu::Device,
        prepared: &mut PreparedHair,
        capacity: u64,
    ) -> Result<(), HairError> {
        self.errors.check()?;
        self.tessellator
            .grow(device, &mut prepared.strands_on_gpu, capacity)?;
        let strands = &prepared.strands_on_gpu;
        let facing = match strands.attribute(0).filter(|_| prepared.normals) {
            Some(n) => Facing::Normals(n),
            None => Facing::Camera(Eye::Point(prepared.eye)),
        };
        prepared.ribbons = self.ribbons.upload(device, strands, facing)?;
        prepared.group = scoped(device, &self.errors, || {
            self.frame_group(
                device,
                &prepared.frame_buffer,
                strands,
                prepared.colour_attribute,
            )
        })?;
        Ok(())
    }

    /// The index runs of an adaptive groom's strands as its knots are now: one run recorded and
    /// waited for, its per-strand counts read back. The strands that did not fit (a zero count,
    /// from the first of them on) are left out: their indices were not written.
    fn posed_runs(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &PreparedHair,
    ) -> Result<Vec<Range<u32>>, HairError> {
        scoped(device, &self.errors, || {
            let mut encoder = device.create_command_encoder(&Default::default());
            self.encode(&mut encoder, prepared);
            queue.submit([encoder.finish()]);
        })?;
        let counts: Vec<u64> = prepared
            .strands_on_gpu
            .read_curve_draws(device, queue)?
            .iter()
            .map(|d| d.vertex_count)
            .take_while(|&n| n > 0)
            .collect();
        Ok(index_runs(&counts, 2))
    }
}

/// `e` naming a strand by its place in the groom, not in the drawing order (`order[k]` is the
/// groom's strand drawn `k`th).
fn in_groom(order: &[usize], e: RibbonError) -> RibbonError {
    match e {
        RibbonError::Gpu(GpuError::Batch(BatchError::Curve { index, source })) => {
            RibbonError::Gpu(GpuError::Batch(BatchError::Curve {
                index: order.get(index).copied().unwrap_or(index),
                source,
            }))
        }
        RibbonError::Gpu(GpuError::Batch(BatchError::OutOfF32 { index, what })) => {
            RibbonError::Gpu(GpuError::Batch(BatchError::OutOfF32 {
                index: order.get(index).copied().unwrap_or(index),
                what,
            }))
        }
        RibbonError::StrandTooLong {
            strand,
            vertices,
            max,
        } => RibbonError::StrandTooLong {
            strand: order.get(strand).copied().unwrap_or(strand),
            vertices,
            max,
        },
        other => other,
    }
}

/// A ribbon error as the hair layer's: the GPU's own failures as [`HairError::Gpu`].
fn from_ribbons(e: RibbonError) -> HairError {
    match e {
        RibbonError::Gpu(g) => HairError::Gpu(g),
        other => HairError::Ribbon(other),
    }
}

/// The occluders' triangles as vertices with their face normals (none: `None`), checked against
/// what one vertex buffer of the device holds.
fn occluder_vertices(
    device: &wgpu::Device,
    meshes: &[crate::formats::Triangles],
) -> Result<Option<Vec<MeshVertex>>, HairError> {
    let triangles: u64 = meshes.iter().map(|m| m.triangles.len() as u64).sum();
    if triangles == 0 {
        return Ok(None);
    }
    let bytes = triangles.saturating_mul(3 * size_of::<MeshVertex>() as u64);
    let max = device.limits().max_buffer_size;
    if bytes > max {
        return Err(GpuError::TooLarge { bytes, max }.into());
    }
    let mut out = Vec::with_capacity(3 * triangles as usize);
    for (k, m) in meshes.iter().enumerate() {
        if let Some(i) = m
            .triangles
            .iter()
            .flatten()
            .find(|&&i| i as usize >= m.points.len())
        {
            return Err(HairError::MeshIndex {
                mesh: k,
                index: *i,
                points: m.points.len(),
            });
        }
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.points[i as usize]);
            let n = (b - a).cross(c - a).normalize_or_zero();
            for p in [a, b, c] {
                out.push(MeshVertex {
                    position: p.as_vec3().extend(1.0).to_array(),
                    normal: n.as_vec3().extend(0.0).to_array(),
                });
            }
        }
    }
    Ok(Some(out))
}

/// The index ranges of runs of whole strands, at most [`PASS_INDICES`] each (or one strand,
/// where a strand alone has more), where a strand of `v` vertices takes `per_vertex·v` indices
/// and a restart: 2 for the ribbons ([`crate::gpu::ribbons`]' layout), 1 for the lines.
fn index_runs(vertices: &[u64], per_vertex: u64) -> Vec<Range<u32>> {
    let mut runs = Vec::new();
    let (mut start, mut end) = (0u64, 0u64);
    for &v in vertices {
        let next = end + per_vertex * v + 1;
        if next - start > PASS_INDICES && end > start {
            runs.push(start as u32..end as u32);
            start = end;
        }
        end = next;
    }
    if end > start {
        runs.push(start as u32..end as u32);
    }
    runs
}

impl PreparedHair {
    /// From now on, ribbons: the knots or the camera moved (the strands' widths on screen are no
    /// longer known), or the ribbons were asked for.
    fn want_ribbons(&self) {
        self.ribbons_wanted.store(true, Ordering::Release);
    }

    /// Whether the strands are drawn as lines (one line strip per strand, its coverage its alpha),
    /// which a groom gets where every strand is at most `1/√2` pixel wide on one sample a pixel
    /// (see [`HairRenderer`]), until its knots or camera move or its ribbons are asked for.
    pub fn drawn_as_lines(&self) -> bool {
        self.lines.is_some() && !self.ribbons_wanted.load(Ordering::Acquire)
    }

    /// The scene's size in pixels: the viewport it is drawn for.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The strands drawn.
    pub fn strand_count(&self) -> usize {
        self.strands
    }

    /// The tessellated vertices (each gives two ribbon vertices).
    pub fn vertex_count(&self) -> u64 {
        self.vertices
    }

    /// The tessellated strands ([`crate::Vertex`] records, [`PreparedHair::vertex_count`] of
    /// them), strand after strand in the back-to-front order of [`back_to_front`]: written by
    /// each [`HairRenderer::encode`].
    pub fn vertices(&self) -> &wgpu::Buffer {
        self.strands_on_gpu.vertices()
    }

    /// Copies the tessellated strands back to host memory (they are written by
    /// [`HairRenderer::encode`], so read them after a picture). Blocks.
    pub fn read_vertices(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<crate::Vertex>, GpuError> {
        self.strands_on_gpu.read_status(device, queue)?;
        self.strands_on_gpu.read_vertices(device, queue)
    }

    /// The strands on the GPU, in drawing order ([`PreparedHair::drawing_order`]): their
    /// draws, status and vertices, for an app's own passes.
    pub fn curves(&self) -> &GpuCurves {
        &self.strands_on_gpu
    }

    /// The groom's strand drawn `k`th, for each `k`: the renderer's own back-to-front order.
    /// Knot writes take the groom's order and need none of this.
    pub fn drawing_order(&self) -> &[usize] {
        &self.drawn
    }

    /// Moves every strand: `knots` are the groom's knots, strand after strand in the groom's own
    /// order (the same counts), written before the next [`HairRenderer::encode`]. Each must be a
    /// finite `f32` within the groom's bound; nothing is written unless all are.
    pub fn write_knots<K: Knot>(&self, queue: &wgpu::Queue, knots: &[K]) -> Result<(), GpuError> {
        self.want_ribbons();
        let expected = self.places.knot_count();
        if knots.len() != expected {
            return Err(GpuError::KnotCount {
                expected,
                found: knots.len(),
            });
        }
        self.write_knot_range(queue, 0, knots)
    }

    /// Moves groom strand `strand` (its own knot count).
    pub fn write_strand_knots<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        strand: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        self.want_ribbons();
        let place = self.places.place(strand)?;
        self.strands_on_gpu.write_curve_knots(queue, place, knots)
    }

    /// Replaces `knots.len()` knots from knot `first`, numbered strand after strand in the
    /// groom's own order (a run may span strands).
    pub fn write_knot_range<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        first: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        self.want_ribbons();
        self.strands_on_gpu
            .write_ordered(queue, &self.places, first, knots)
    }

    /// Records the same write into the caller's encoder through its staging belt, ordered with
    /// its other commands (finish the belt before submitting).
    pub fn encode_knot_range<K: Knot>(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        belt: &mut wgpu::util::StagingBelt,
        first: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        self.want_ribbons();
        self.strands_on_gpu
            .encode_ordered(encoder, belt, &self.places, first, knots)
    }

    /// Replaces the groom's normals' knots (one per strand knot, in the groom's order), where
    /// it was prepared with normals ([`GpuError::NoAttribute`] otherwise).
    pub fn write_normals<K: Knot>(&self, queue: &wgpu::Queue, knots: &[K]) -> Result<(), GpuError> {
        let expected = self.places.knot_count();
        if knots.len() != expected {
            return Err(GpuError::KnotCount {
                expected,
                found: knots.len(),
            });
        }
        self.strands_on_gpu
            .write_attribute_ordered(queue, 0, &self.places, 0, knots)
    }

    /// The ribbons, for reading back or drawing elsewhere (made by every encode from now on,
    /// where the strands were drawn as lines).
    pub fn ribbons(&self) -> &GpuRibbons {
        self.want_ribbons();
        &self.ribbons
    }

    /// Moves the camera (the next [`HairRenderer::encode`] uses it): the ribbons turn to the new
    /// eye. The strands keep the back-to-front order of the camera they were prepared for, and
    /// adaptive strands its tolerances (a strand that camera did not see keeps one sample a
    /// segment): prepare again for a camera that comes much nearer.
    pub fn set_scene(
        &mut self,
        queue: &wgpu::Queue,
        scene: &HairScene,
        head: Option<(DVec3, f64)>,
    ) {
        queue.write_buffer(
            &self.frame_buffer,
            0,
            bytemuck::bytes_of(&scene.frame(head, self.samples, self.coloured)),
        );
        self.want_ribbons();
        self.eye = scene.camera.eye.as_vec3();
        self.ribbons.set_eye(queue, Eye::Point(self.eye));
    }
}

#[cfg(test)]
#[path = "renderer_tests.rs"]
mod tests;
