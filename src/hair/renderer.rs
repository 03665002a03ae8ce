//! The perspective hair renderer: a [`Groom`] tessellated, built into ribbons and shaded on the GPU, and its PNG path.
//!
//! [`HairRenderer::new`] builds the pipelines once for a target format. [`HairRenderer::prepare`]
//! orders the strands back to front for the camera, batches and uploads them (or, with a pixel
//! tolerance, [`HairScene::tolerance`], tessellates them adaptively at once, normals at the
//! strands' counts: [`HairScene::world_tolerances`] turns the pixels into world units for the
//! perspective camera);
//! [`HairRenderer::encode`] records the tessellation ([`Tessellator`]), the ribbon expansion
//! ([`Ribbons`], camera-facing, or oriented by the groom's normals) and one 4× multisampled pass
//! with a `Depth32Float` depth buffer that resolves into the caller's view:
//!
//! - the backdrop, a full-screen triangle shaded per sample: a vertical gradient and, where the
//!   groom has one, the head, a ray-traced sphere that writes its depth;
//! - the ribbons, one indexed triangle strip per strand, depth-tested, blended back to front.
//!
//! Anti-aliasing: ribbons thinner than [`HairStyle::min_width_px`] are widened to it in the vertex
//! shader and their alpha is scaled by true width / drawn width (so a strand never breaks into
//! dots and is as faint as it is thin), and the 4× multisampling smooths every edge. Shading is
//! Kajiya–Kay from the tangent (see `shaders/hair.wgsl`): diffuse `sin(T, L)`, two specular lobes
//! `sqrt(1 − (T'·H)²)^p`, colour from root to tip by the curve parameter `u`.

use crate::gpu::adaptive::GpuAdaptive;
use crate::gpu::batch::{Batch, BatchError};
use crate::gpu::ribbons::{Eye, Facing, GpuRibbons, RibbonError, RibbonVertex, Ribbons};
use crate::gpu::tessellator::{GpuBatch, GpuError, Tessellator, scoped};
use crate::hair::Groom;
use crate::spline::Curve;
use crate::spline::flatten::Tolerance;
use glam::{DMat4, DVec3, DVec4};

/// MSAA samples: WebGPU guarantees 4× for `Rgba8Unorm` and `Depth32Float`.
pub const SAMPLES: u32 = 4;

/// The depth buffer's format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The per-picture uniforms, 272 bytes.
///
/// Twin of `struct Frame` in `shaders/hair.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Frame {
    /// World to clip space.
    pub view_proj: [[f32; 4]; 4],
    /// Clip to world space, for the backdrop's view rays.
    pub inv_view_proj: [[f32; 4]; 4],
    /// `x, y, z`: the eye; `w`: the world size of a pixel at view depth 1.
    pub eye: [f32; 4],
    /// `x, y, z`: the unit direction towards the light; `w`: the narrowest ribbon drawn, pixels.
    pub light: [f32; 4],
    /// `r, g, b`: the colour at the root; `a`: the primary highlight's strength.
    pub root: [f32; 4],
    /// `r, g, b`: the colour at the tip; `a`: the secondary highlight's strength.
    pub tip: [f32; 4],
    /// The background at the top.
    pub sky_top: [f32; 4],
    /// The background at the bottom.
    pub sky_bottom: [f32; 4],
    /// `x, y, z`: the head's centre; `w`: its radius, 0 for none.
    pub head: [f32; 4],
    /// The head's colour.
    pub skin: [f32; 4],
    /// `x, y`: the target's size in pixels.
    pub viewport: [f32; 4],
}

/// A perspective camera, `y` up by default.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Where it is.
    pub eye: DVec3,
    /// What it looks at.
    pub target: DVec3,
    /// Which way is up.
    pub up: DVec3,
    /// The vertical field of view, degrees.
    pub fov_y: f64,
    /// The near plane's distance.
    pub near: f64,
    /// The far plane's distance.
    pub far: f64,
}

impl Camera {
    /// A camera that frames the box `lo..hi` from `direction` (from the box's centre towards the
    /// eye): [`Camera::fit`] to the box's corners.
    pub fn framing(lo: DVec3, hi: DVec3, direction: DVec3, aspect: f64) -> Camera {
        let corners = (0..8).map(|i| {
            DVec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        });
        Camera::fit(lo, hi, corners, direction, aspect)
    }

    /// A camera with a 30° field of view that looks at the centre of the box `lo..hi` from
    /// `direction` (towards the eye), as near as it can while every one of `points` stays in view
    /// with a 4% margin, with near and far planes around the box.
    pub fn fit(
        lo: DVec3,
        hi: DVec3,
        points: impl IntoIterator<Item = DVec3>,
        direction: DVec3,
        aspect: f64,
    ) -> Camera {
        let fov_y: f64 = 30.0;
        let centre = 0.5 * (lo + hi);
        let back = direction.normalize_or(DVec3::Z);
        let up = if back.cross(DVec3::Y).length() > 1e-6 {
            DVec3::Y
        } else {
            DVec3::Z
        };
        let right = up.cross(back).normalize();
        let up_c = back.cross(right);
        let tan_v = (fov_y.to_radians() / 2.0).tan() / 1.04;
        let tan_h = tan_v * aspect;
        // A point p (from the centre) is in view from distance d when |p·right| ≤ (d − p·back)·tan_h,
        // and likewise upwards.
        let mut distance: f64 = 1e-9;
        for q in points {
            let p = q - centre;
            distance = distance
                .max(p.dot(back) + p.dot(right).abs() / tan_h)
                .max(p.dot(back) + p.dot(up_c).abs() / tan_v);
        }
        let radius = (0.5 * (hi - lo).length()).max(1e-9);
        // No points, or all in one place: stand off by the box's size instead.
        let distance = distance.max(1.05 * radius);
        Camera {
            eye: centre + back * distance,
            target: centre,
            up,
            fov_y,
            near: (distance - radius * 1.5).max(distance * 1e-3),
            far: distance + radius * 1.5,
        }
    }

    /// World to clip space for a target of this aspect ratio (width / height), wgpu's depth range 0..1.
    pub fn view_proj(&self, aspect: f64) -> DMat4 {
        // Right-handed, looking down −z in view space (glam 0.34 has no projection helpers).
        let f = (self.target - self.eye).normalize_or(-DVec3::Z);
        let s = f.cross(self.up).normalize_or(DVec3::X);
        let u = s.cross(f);
        let view = DMat4::from_cols(
            DVec4::new(s.x, u.x, -f.x, 0.0),
            DVec4::new(s.y, u.y, -f.y, 0.0),
            DVec4::new(s.z, u.z, -f.z, 0.0),
            DVec4::new(-s.dot(self.eye), -u.dot(self.eye), f.dot(self.eye), 1.0),
        );
        // clip.w is the view depth, and depth runs 0 at the near plane to 1 at the far one.
        let h = 1.0 / (self.fov_y.to_radians() / 2.0).tan();
        let r = self.far / (self.near - self.far);
        let proj = DMat4::from_cols(
            DVec4::new(h / aspect, 0.0, 0.0, 0.0),
            DVec4::new(0.0, h, 0.0, 0.0),
            DVec4::new(0.0, 0.0, r, -1.0),
            DVec4::new(0.0, 0.0, r * self.near, 0.0),
        );
        proj * view
    }
}

/// Colours and the narrowest ribbon; RGB in `[0, 1]`, written to the image as given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HairStyle {
    /// The colour at the root.
    pub root: [f32; 3],
    /// The colour at the tip.
    pub tip: [f32; 3],
    /// The primary (light-coloured) and secondary (hair-coloured) highlights' strengths.
    pub highlights: [f32; 2],
    /// The background's top and bottom.
    pub background: [[f32; 3]; 2],
    /// The head's colour.
    pub skin: [f32; 3],
    /// Ribbons thinner than this many pixels are drawn this wide, fainter by the difference.
    pub min_width_px: f32,
}

impl Default for HairStyle {
    fn default() -> Self {
        HairStyle {
            root: [0.13, 0.07, 0.035],
            tip: [0.62, 0.42, 0.22],
            highlights: [0.5, 0.22],
            background: [[0.16, 0.17, 0.2], [0.045, 0.045, 0.055]],
            skin: [0.42, 0.29, 0.22],
            min_width_px: 1.0,
        }
    }
}

/// What to draw the groom as: the canvas, the camera, the light and the style.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HairScene {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples per segment of every strand (unless `tolerance` is set).
    pub samples: u32,
    /// Adaptive tessellation instead: every strand's centre line within this many pixels of the
    /// curve on screen ([`HairScene::world_tolerances`] says how that becomes world units).
    pub tolerance: Option<f32>,
    /// The camera.
    pub camera: Camera,
    /// The unit direction towards the (distant) light.
    pub light: DVec3,
    /// Colours.
    pub style: HairStyle,
}

impl HairScene {
    /// A scene that frames `groom` on a `width × height` canvas from behind on the right, slightly
    /// above (the procedural groom's face is towards `+z`), lit from the upper left of the camera.
    pub fn framing(groom: &Groom, width: u32, height: u32, samples: u32) -> HairScene {
        let (lo, hi) = groom.bounds();
        let aspect = width as f64 / height.max(1) as f64;
        // Fitted to the knots (and the head), which fill the picture better than their box.
        let direction = DVec3::new(1.0, 0.35, -0.55);
        let knots = groom
            .strands
            .iter()
            .flat_map(|c| &c.knots)
            .map(|k| k.truncate());
        let head = groom.head.into_iter().flat_map(|(c, r)| {
            [DVec3::X, DVec3::Y, DVec3::Z]
                .into_iter()
                .flat_map(move |a| [c + a * r, c - a * r])
        });
        let camera = Camera::fit(lo, hi, knots.chain(head), direction, aspect);
        let forward = (camera.target - camera.eye).normalize();
        let right = forward.cross(camera.up).normalize();
        let light = (-0.55 * right + 0.75 * camera.up - 0.55 * forward).normalize();
        HairScene {
            width,
            height,
            samples,
            tolerance: None,
            camera,
            light,
            style: HairStyle::default(),
        }
    }

    /// The world tolerance of each of `strands` that keeps it within [`HairScene::tolerance`]
    /// pixels on screen (`None` without one), for this camera.
    ///
    /// A point at view depth `z` and off-axis image position `p` (in units of the focal length)
    /// projects through `(x/z, y/z)`, whose Jacobian has norm `√(1 + |p|²) / z`; so within the
    /// picture, where `|p| ≤ tan(fov/2)·√(1 + aspect²)` (the corner), a world distance `d` at depth
    /// at least `z` spans at most `f·d·√(1 + |p|²)/(z − d)` pixels (`f` the focal length in
    /// pixels, `z − d` the nearest the displaced point can be). A strand's nearest depth `z` is
    /// taken over its exact Bézier control points, whose convex hull holds the curve (and every
    /// polyline through its points), and is at least the near plane (nearer is clipped). Solving
    /// `f·d·k/(z − d) = tol` gives `d = tol·z / (f·k + tol)`: far strands get coarser tolerances
    /// than near ones, and a strand wholly outside the near and far planes, which is never drawn,
    /// gets one sample a segment. This bounds the centre lines; a ribbon's edges add the
    /// interpolated width, which is not a distance on the curve. A strand without segments is an
    /// error that names it, and so is a tolerance that is not positive and finite.
    pub fn world_tolerances(
        &self,
        strands: &[Curve],
    ) -> Result<Option<Vec<Tolerance>>, BatchError> {
        let Some(pixels) = self.tolerance else {
            return Ok(None);
        };
        if !(pixels > 0.0 && pixels.is_finite()) {
            return Err(BatchError::Tolerance(pixels as f64));
        }
        let forward = (self.camera.target - self.camera.eye).normalize_or(-DVec3::Z);
        let tan = (self.camera.fov_y.to_radians() / 2.0).tan();
        let focal = self.height.max(1) as f64 / (2.0 * tan);
        let aspect = self.width as f64 / self.height.max(1) as f64;
        let k = (1.0 + tan * tan * (1.0 + aspect * aspect)).sqrt();
        let (near, far) = (self.camera.near, self.camera.far);
        let mut out = Vec::with_capacity(strands.len());
        for (index, c) in strands.iter().enumerate() {
            let beziers = crate::spline::bezier::curve_to_beziers(c)
                .map_err(|source| BatchError::Curve { index, source })?;
            let (nearest, farthest) =
                beziers
                    .iter()
                    .flatten()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                        let z = (p.truncate() - self.camera.eye).dot(forward);
                        (lo.min(z), hi.max(z))
                    });
            out.push(if farthest < near || nearest > far {
                // Clipped whole, never drawn: a tolerance far above any strand's size, one sample
                // a segment (and still one the GPU counts with exactly, Tolerance::is_valid).
                Tolerance::World(1e12)
            } else {
                Tolerance::Pixels {
                    pixels: pixels as f64,
                    pixels_per_unit: (focal * k + pixels as f64) / nearest.max(near),
                }
            });
        }
        Ok(Some(out))
    }

    fn frame(&self, head: Option<(DVec3, f64)>) -> Frame {
        let aspect = self.width as f64 / self.height.max(1) as f64;
        let vp = self.camera.view_proj(aspect);
        let m = |m: DMat4| m.as_mat4().to_cols_array_2d();
        let rgb = |c: [f32; 3], a: f32| [c[0], c[1], c[2], a];
        let pixel = 2.0 * (self.camera.fov_y.to_radians() / 2.0).tan() / self.height.max(1) as f64;
        let (centre, radius) = head.unwrap_or((DVec3::ZERO, 0.0));
        let s = &self.style;
        Frame {
            view_proj: m(vp),
            inv_view_proj: m(vp.inverse()),
            eye: self.camera.eye.as_vec3().extend(pixel as f32).to_array(),
            light: self
                .light
                .normalize_or(DVec3::Y)
                .as_vec3()
                .extend(s.min_width_px)
                .to_array(),
            root: rgb(s.root, s.highlights[0]),
            tip: rgb(s.tip, s.highlights[1]),
            sky_top: rgb(s.background[0], 1.0),
            sky_bottom: rgb(s.background[1], 1.0),
            head: centre.as_vec3().extend(radius as f32).to_array(),
            skin: rgb(s.skin, 1.0),
            viewport: [self.width as f32, self.height as f32, 0.0, 0.0],
        }
    }
}

/// The pipelines, for one target format; create once per device.
#[derive(Debug)]
pub struct HairRenderer {
    tessellator: Tessellator,
    ribbons: Ribbons,
    backdrop: wgpu::RenderPipeline,
    hair: wgpu::RenderPipeline,
    format: wgpu::TextureFormat,
}

/// A groom uploaded for a scene, ready to draw any number of times.
#[derive(Debug)]
pub struct PreparedHair {
    strands_on_gpu: Strands,
    ribbons: GpuRibbons,
    frame_buffer: wgpu::Buffer,
    group: wgpu::BindGroup,
    msaa: wgpu::TextureView,
    depth: wgpu::TextureView,
    width: u32,
    height: u32,
    strands: usize,
    vertices: u64,
}

/// The tessellated strands (and normals) behind a [`PreparedHair`].
#[derive(Debug)]
enum Strands {
    /// Retessellated by every [`HairRenderer::encode`].
    Uniform {
        batch: GpuBatch,
        normals: Option<Box<GpuBatch>>,
    },
    /// Tessellated once, by [`HairRenderer::prepare`]: the ribbons' buffers depend on the counts.
    Adaptive(GpuAdaptive),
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
    /// Builds the pipelines for targets of `format` (`Rgba8Unorm` for PNG output).
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
    ) -> Result<HairRenderer, RibbonError> {
        let tessellator = Tessellator::new(device)?;
        let ribbons = Ribbons::new(device)?;
        let (backdrop, hair) = scoped(device, || {
            // The shader, validated by naga in this crate's tests.
            let module =
                device.create_shader_module(wgpu::include_wgsl!("../../shaders/hair.wgsl"));
            let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("matspline hair frame"),
                entries: &[wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: wgpu::BufferSize::new(size_of::<Frame>() as u64),
                    },
                    count: None,
                }],
            });
            let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("matspline hair"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let pipeline = |label,
                            vs,
                            fs,
                            buffers: &[Option<wgpu::VertexBufferLayout>],
                            primitive,
                            depth: wgpu::DepthStencilState,
                            blend| {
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
                    depth_stencil: Some(depth),
                    multisample: wgpu::MultisampleState {
                        count: SAMPLES,
                        ..Default::default()
                    },
                    fragment: Some(wgpu::FragmentState {
                        module: &module,
                        entry_point: Some(fs),
                        compilation_options: Default::default(),
                        targets: &[Some(wgpu::ColorTargetState {
                            format,
                            blend,
                            write_mask: wgpu::ColorWrites::ALL,
                        })],
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            };
            let depth = |compare| wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(compare),
                stencil: Default::default(),
                bias: Default::default(),
            };
            let backdrop = pipeline(
                "matspline hair backdrop",
                "vs_backdrop",
                "fs_backdrop",
                &[],
                wgpu::PrimitiveState::default(),
                depth(wgpu::CompareFunction::Always),
                None,
            );
            let hair = pipeline(
                "matspline hair ribbons",
                "vs_hair",
                "fs_hair",
                &[Some(RibbonVertex::LAYOUT)],
                wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleStrip,
                    strip_index_format: Some(wgpu::IndexFormat::Uint32),
                    ..Default::default()
                },
                depth(wgpu::CompareFunction::Less),
                Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
            );
            (backdrop, hair)
        })?;
        Ok(HairRenderer {
            tessellator,
            ribbons,
            backdrop,
            hair,
            format,
        })
    }

    /// Orders `groom`'s strands back to front for the scene's camera, batches them at
    /// `scene.samples` samples per segment (or, with `scene.tolerance`, tessellates them
    /// adaptively now, normals at the strands' counts) and uploads everything the picture needs.
    /// Strands without segments are bad input, reported as [`GpuError::Batch`].
    pub fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        groom: &Groom,
        scene: &HairScene,
    ) -> Result<PreparedHair, RibbonError> {
        let order = back_to_front(groom, scene.camera.eye);
        let strands: Vec<_> = order.iter().map(|&n| groom.strands[n].clone()).collect();
        let normals: Option<Vec<_>> = groom
            .normals
            .as_ref()
            .map(|ns| order.iter().map(|&n| ns[n].clone()).collect());
        let eye = Facing::Camera(Eye::Point(scene.camera.eye.as_vec3()));
        // Errors name a strand by its place in the groom, not in the drawing order.
        let in_groom = |e: RibbonError| match e {
            RibbonError::Gpu(GpuError::Batch(BatchError::Curve { index, source })) => {
                RibbonError::Gpu(GpuError::Batch(BatchError::Curve {
                    index: order.get(index).copied().unwrap_or(index),
                    source,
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
        };
        let tessellated = || -> Result<(Strands, GpuRibbons, u64), RibbonError> {
            let tolerance = scene.world_tolerances(&strands).map_err(GpuError::from)?;
            Ok(match tolerance {
                None => {
                    let batch = Batch::uniform(&strands, scene.samples).map_err(GpuError::from)?;
                    let gpu_batch = self.tessellator.upload(device, &batch)?;
                    let normals = match &normals {
                        Some(ns) => {
                            let nb = Batch::uniform(ns, scene.samples).map_err(GpuError::from)?;
                            Some(Box::new(self.tessellator.upload(device, &nb)?))
                        }
                        None => None,
                    };
                    let facing = match &normals {
                        Some(n) => Facing::Normals(n.tessellated()),
                        None => eye,
                    };
                    let ribbons = self.ribbons.upload(device, &batch, &gpu_batch, facing)?;
                    let uniform = Strands::Uniform {
                        batch: gpu_batch,
                        normals,
                    };
                    (uniform, ribbons, batch.vertex_count())
                }
                Some(t) => {
                    let attributes: Vec<&[Curve]> = normals.iter().map(|n| n.as_slice()).collect();
                    let mut a = self.tessellator.upload_adaptive_per_curve(
                        device,
                        &strands,
                        &t,
                        &attributes,
                    )?;
                    let total = self.tessellator.run_adaptive(device, queue, &mut a)?;
                    let facing = match normals {
                        Some(_) => Facing::Normals(a.attribute(0)),
                        None => eye,
                    };
                    let ribbons = self.ribbons.upload_adaptive(device, queue, &a, facing)?;
                    (Strands::Adaptive(a), ribbons, total)
                }
            })
        };
        let (strands_on_gpu, ribbons, vertices) = tessellated().map_err(in_groom)?;
        let frame = scene.frame(groom.head);
        let (w, h) = (scene.width, scene.height);
        let (frame_buffer, group, msaa, depth) = scoped(device, || {
            let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("matspline hair frame"),
                size: size_of::<Frame>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            queue.write_buffer(&frame_buffer, 0, bytemuck::bytes_of(&frame));
            let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("matspline hair frame"),
                layout: &self.hair.get_bind_group_layout(0),
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame_buffer.as_entire_binding(),
                }],
            });
            let attachment = |label, format| {
                device
                    .create_texture(&wgpu::TextureDescriptor {
                        label: Some(label),
                        size: wgpu::Extent3d {
                            width: w,
                            height: h,
                            depth_or_array_layers: 1,
                        },
                        mip_level_count: 1,
                        sample_count: SAMPLES,
                        dimension: wgpu::TextureDimension::D2,
                        format,
                        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                        view_formats: &[],
                    })
                    .create_view(&Default::default())
            };
            let msaa = attachment("matspline hair msaa", self.format);
            let depth = attachment("matspline hair depth", DEPTH_FORMAT);
            (frame_buffer, group, msaa, depth)
        })?;
        Ok(PreparedHair {
            strands_on_gpu,
            ribbons,
            frame_buffer,
            group,
            msaa,
            depth,
            width: w,
            height: h,
            strands: strands.len(),
            vertices,
        })
    }

    /// Records the picture into `encoder`: tessellation, ribbons, then one multisampled pass with
    /// depth, resolved into `target` (a single-sample view of the renderer's format, of the
    /// scene's size).
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        prepared: &PreparedHair,
        target: &wgpu::TextureView,
    ) {
        if let Strands::Uniform { batch, normals } = &prepared.strands_on_gpu {
            self.tessellator.encode(encoder, batch);
            if let Some(n) = normals {
                self.tessellator.encode(encoder, n);
            }
        }
        self.ribbons.encode(encoder, &prepared.ribbons);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("matspline hair"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &prepared.msaa,
                depth_slice: None,
                resolve_target: Some(target),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Discard,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &prepared.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        pass.set_bind_group(0, &prepared.group, &[]);
        // The backdrop first: the background everywhere, and the head with its depth.
        pass.set_pipeline(&self.backdrop);
        pass.draw(0..3, 0..1);
        pass.set_pipeline(&self.hair);
        pass.set_vertex_buffer(0, prepared.ribbons.vertices().slice(..));
        pass.set_index_buffer(
            prepared.ribbons.indices().slice(..),
            wgpu::IndexFormat::Uint32,
        );
        pass.draw_indexed(0..prepared.ribbons.index_count() as u32, 0, 0..1);
    }

    /// Renders `groom` into a texture of its own and reads it back as an RGBA image.
    pub fn render_image(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        groom: &Groom,
        scene: &HairScene,
    ) -> Result<image::RgbaImage, RibbonError> {
        let prepared = self.prepare(device, queue, groom, scene)?;
        self.image(device, queue, &prepared)
    }

    /// Renders a prepared groom into a texture of its own and reads it back as an RGBA image.
    pub fn image(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &PreparedHair,
    ) -> Result<image::RgbaImage, RibbonError> {
        Ok(crate::render::offscreen::render_offscreen(
            device,
            queue,
            self.format,
            prepared.size(),
            |encoder, view| self.encode(encoder, prepared, view),
        )?)
    }
}

impl PreparedHair {
    /// The scene's size in pixels: the size the target view must have.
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
    /// each [`HairRenderer::encode`] for uniform sampling, once by `prepare` for a tolerance.
    pub fn vertices(&self) -> &wgpu::Buffer {
        match &self.strands_on_gpu {
            Strands::Uniform { batch, .. } => batch.vertices(),
            Strands::Adaptive(a) => a.vertices(),
        }
    }

    /// Copies the tessellated strands back to host memory (waits for the GPU; uniform strands
    /// are written by [`HairRenderer::encode`], so read them after a picture).
    pub fn read_vertices(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<crate::Vertex>, GpuError> {
        match &self.strands_on_gpu {
            Strands::Uniform { batch, .. } => batch.read_vertices(device, queue),
            Strands::Adaptive(a) => a.read_vertices(device, queue),
        }
    }

    /// The ribbons, for reading back or drawing elsewhere.
    pub fn ribbons(&self) -> &GpuRibbons {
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
            bytemuck::bytes_of(&scene.frame(head)),
        );
        self.ribbons
            .set_eye(queue, Eye::Point(scene.camera.eye.as_vec3()));
    }
}
