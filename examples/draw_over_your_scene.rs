//! A wgpu app's frame with matspline in it: the app's device, the app's render pass (its clear
//! colour, a shape of its own), and matspline's curves drawn over them in the same pass.
//!
//! matspline shares the app's device through one `Tessellator`; its `Renderer` is built for the
//! app's pass (format, 4× multisampling), records its compute work into the app's encoder
//! (`encode`) and its draws into the app's pass (`render`), with no pass, clear or submission of
//! its own. The frame is rendered offscreen and saved as `draw_over_your_scene.png`.
//!
//! Run with `cargo run --example draw_over_your_scene`.

use matspline::glam::DVec4;
use matspline::render::{
    LineStyle, Panel, Picture, PlotCurve, Prepared, Renderer, RendererOptions,
};
use matspline::{Basis, Curve, Ends, Tessellator, wgpu};
use std::io::Write as _;

/// The frame's size.
pub const SIZE: (u32, u32) = (640, 400);
/// The app's clear colour.
pub const CLEAR: [f64; 4] = [0.90, 0.93, 0.97, 1.0];
/// The colour of the app's own shape (a triangle under the curves' middle).
pub const SHAPE: [f32; 4] = [0.95, 0.80, 0.20, 1.0];
/// The app's target format, and its sample count.
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const SAMPLES: u32 = 4;

// The app's own shader: one triangle, in clip space.
const SHADER: &str = r#"
@vertex
fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let p = array(vec2(-0.55, -0.75), vec2(0.55, -0.75), vec2(0.0, 0.65));
    return vec4<f32>(p[i], 0.0, 1.0);
}

@fragment
fn fs() -> @location(0) vec4<f32> {
    return vec4<f32>(0.95, 0.80, 0.20, 1.0);
}
"#;

/// The curves: one set of knots through three bases, as a picture of one panel that fills the
/// frame (the picture is in pixels; its background is the app's to draw, not matspline's).
pub fn picture() -> Picture {
    let knots: Vec<DVec4> = [
        (-3.0, -1.0),
        (-2.0, 1.5),
        (-0.5, -1.2),
        (0.5, 1.4),
        (2.0, -1.3),
        (3.0, 1.0),
    ]
    .iter()
    .map(|&(x, y)| DVec4::new(x, y, 0.0, 1.0))
    .collect();
    let styled = |basis: Basis, colour: [f32; 4], label: &str| PlotCurve {
        curve: Curve::new(knots.clone(), basis, Ends::Pinned),
        style: LineStyle {
            colour,
            width: 3.0,
            dash: Vec::new(),
        },
        label: Some(label.into()),
    };
    Picture {
        width: SIZE.0,
        height: SIZE.1,
        background: [0.0; 4],
        samples: 32,
        tolerance: None,
        panels: vec![Panel {
            rect: [0.0, 0.0, SIZE.0 as f32, SIZE.1 as f32],
            title: Some("your scene, matspline's curves".into()),
            curves: vec![
                styled(Basis::bspline(), [0.10, 0.35, 0.80, 1.0], "B-spline"),
                styled(Basis::catmull_rom(), [0.80, 0.10, 0.20, 1.0], "Catmull-Rom"),
                styled(
                    Basis::tspline(0.2, 1.0).expect("a t-spline"),
                    [0.10, 0.55, 0.25, 1.0],
                    "t-spline, t1 = 0.2",
                ),
            ],
            show_knots: true,
            show_polygon: false,
            frame: false,
            ui_scale: 1.0,
        }],
    }
}

/// Renders one frame on the app's device and reads it back as RGBA rows.
pub fn frame(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
    // 1. matspline on the app's device: one tessellator (shared by every renderer of the app),
    //    and a curve renderer made for the app's pass.
    let tessellator = Tessellator::new(device)?;
    let options = RendererOptions::new(FORMAT).with_sample_count(SAMPLES);
    let renderer = Renderer::new(device, &tessellator, options)?;
    let prepared = renderer.prepare(device, queue, &picture())?;

    // 2. The app's own pipeline and targets: a multisampled one drawn into, a plain one it
    //    resolves to and the frame is copied out of.
    let triangle = triangle_pipeline(device);
    let msaa = app_target(device, SAMPLES, wgpu::TextureUsages::RENDER_ATTACHMENT);
    let resolved = app_target(
        device,
        1,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
    );
    let msaa_view = msaa.create_view(&Default::default());
    let resolved_view = resolved.create_view(&Default::default());

    // 3. One encoder: matspline's compute work first, then the app's pass, which holds the app's
    //    clear, the app's triangle and matspline's curves, in that order.
    let mut encoder = device.create_command_encoder(&Default::default());
    renderer.encode(&mut encoder, &prepared);
    let views = (&msaa_view, &resolved_view);
    draw_pass(&mut encoder, views, &triangle, &renderer, &prepared);

    // 4. Read the frame back, the app's own business.
    read_back(device, queue, encoder, &resolved)
}

/// The app's pipeline for its own shape: one triangle, multisampled as the pass is.
fn triangle_pipeline(device: &wgpu::Device) -> wgpu::RenderPipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("app triangle"),
        source: wgpu::ShaderSource::Wgsl(SHADER.into()),
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("app triangle"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs"),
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
            module: &module,
            entry_point: Some("fs"),
            compilation_options: Default::default(),
            targets: &[Some(FORMAT.into())],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The frame's extent, `SIZE` by one layer.
fn extent() -> wgpu::Extent3d {
    wgpu::Extent3d {
        width: SIZE.0,
        height: SIZE.1,
        depth_or_array_layers: 1,
    }
}

/// A frame-sized `FORMAT` texture of `samples` samples per pixel, for `usage`.
fn app_target(device: &wgpu::Device, samples: u32, usage: wgpu::TextureUsages) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("app target"),
        size: extent(),
        mip_level_count: 1,
        sample_count: samples,
        dimension: wgpu::TextureDimension::D2,
        format: FORMAT,
        usage,
        view_formats: &[],
    })
}

/// Records the app's pass into `views` (multisampled, resolved): the app's clear, its triangle,
/// then matspline's curves over both, which fill the pass's viewport (the picture's size here).
fn draw_pass(
    encoder: &mut wgpu::CommandEncoder,
    (msaa_view, resolved_view): (&wgpu::TextureView, &wgpu::TextureView),
    triangle: &wgpu::RenderPipeline,
    renderer: &Renderer,
    prepared: &Prepared,
) {
    let [r, g, b, a] = CLEAR;
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("app pass"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: msaa_view,
            depth_slice: None,
            resolve_target: Some(resolved_view),
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                store: wgpu::StoreOp::Discard,
            },
        })],
        ..Default::default()
    });
    pass.set_pipeline(triangle);
    pass.draw(0..3, 0..1);
    renderer.render(&mut pass, prepared);
}

/// Copies `resolved` out at the end of `encoder`'s work (rows padded to 256 bytes), submits it
/// all once, waits, and returns the frame's RGBA rows without the padding.
fn read_back(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    mut encoder: wgpu::CommandEncoder,
    resolved: &wgpu::Texture,
) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
    let row = SIZE.0 * 4;
    let padded =
        row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("app read-back"),
        size: (padded * SIZE.1) as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        resolved.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: None,
            },
        },
        extent(),
    );
    queue.submit([encoder.finish()]);
    let slice = readback.slice(..);
    slice.map_async(wgpu::MapMode::Read, |_| {});
    device.poll(wgpu::PollType::wait_indefinitely())?;
    let data = slice.get_mapped_range()?;
    let mut pixels = Vec::with_capacity((row * SIZE.1) as usize);
    for line in data.chunks(padded as usize) {
        pixels.extend_from_slice(&line[..row as usize]);
    }
    Ok(pixels)
}

/// The app's device: any adapter (lavapipe works), with the limits matspline asks for.
pub fn device() -> Result<(wgpu::Device, wgpu::Queue), Box<dyn std::error::Error>> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::PRIMARY,
        ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
    });
    let adapter = pollster::block_on(instance.request_adapter(&Default::default()))?;
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("app"),
        required_limits: Tessellator::required_limits(),
        ..Default::default()
    }))?;
    Ok((device, queue))
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (device, queue) = device()?;
    let pixels = frame(&device, &queue)?;
    let image = image::RgbaImage::from_raw(SIZE.0, SIZE.1, pixels).ok_or("a whole frame")?;
    image.save("draw_over_your_scene.png")?;
    let _ = writeln!(std::io::stdout().lock(), "wrote draw_over_your_scene.png");
    Ok(())
}
