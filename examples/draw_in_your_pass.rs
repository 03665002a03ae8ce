//! A wgpu app's view of matspline: your device, our tessellation, your render pass.
//!
//! The app creates its own instance, adapter and device, asks matspline to tessellate a batch of
//! curves into a vertex buffer on that device, and draws the buffer with its own pipeline, here as
//! line strips into an offscreen texture that is saved as `draw_in_your_pass.ppm` (a
//! binary PPM, written by hand: a `gpu`-only app has no image crate).
//!
//! Run with `cargo run --example draw_in_your_pass`.

use matspline::glam::DVec4;
use matspline::{Basis, Batch, Curve, Ends, GpuCurves, Tessellator, UploadOptions, Vertex, wgpu};
use std::io::Write as _;

const SIZE: u32 = 512;

// The app's own shader: matspline's 32-byte vertex (position, tangent) in, a colour per curve out.
const SHADER: &str = r#"
struct View { scale: vec2<f32>, offset: vec2<f32>, colour: vec4<f32> }
@group(0) @binding(0) var<uniform> view: View;

@vertex
fn vs(@location(0) position: vec4<f32>, @location(1) tangent: vec4<f32>) -> @builtin(position) vec4<f32> {
    return vec4<f32>(position.xy * view.scale + view.offset, 0.0, 1.0);
}

@fragment
fn fs() -> @location(0) vec4<f32> {
    return view.colour;
}
"#;

/// The target's format, which the app's pipeline draws in.
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // 1. The app's own device (any adapter; lavapipe works).
    let (device, queue) = app_device()?;

    // 2. Curves: the same five knots through three bases.
    let curves = curves()?;

    // 3. matspline borrows the device: pipeline once, buffers once, one dispatch.
    let tessellator = Tessellator::new(&device)?;
    let batch = Batch::uniform(&curves, 32)?;
    let gpu_batch = tessellator.upload(&device, &batch, &UploadOptions::uniform())?;
    let mut encoder = device.create_command_encoder(&Default::default());
    tessellator.encode(&mut encoder, &gpu_batch);

    // 4. The app's render pipeline reads the output buffer as a vertex buffer, in its own pass.
    let pipeline = app_pipeline(&device);
    let groups = curve_groups(&device, &pipeline, curves.len());
    let target = app_target(&device);
    let view = target.create_view(&Default::default());
    draw_curves(&mut encoder, &view, &pipeline, &gpu_batch, &groups);

    // 5. Read the picture back and save it.
    let ppm = read_back_ppm(&device, &queue, encoder, &target)?;
    std::fs::write("draw_in_your_pass.ppm", &ppm)?;
    let _ = writeln!(
        std::io::stdout().lock(),
        "drew {} vertices of {} curves to draw_in_your_pass.ppm",
        gpu_batch.vertex_count(),
        curves.len()
    );
    Ok(())
}

/// The app's own instance, adapter and device; matspline only borrows them.
fn app_device() -> Result<(wgpu::Device, wgpu::Queue), Box<dyn std::error::Error>> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::PRIMARY,
        ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
    });
    let adapter = pollster::block_on(instance.request_adapter(&Default::default()))?;
    Ok(pollster::block_on(
        adapter.request_device(&Default::default()),
    )?)
}

/// The curves: the same five knots through three bases (B-spline, Catmull-Rom, a t-spline), so
/// that the picture shows how the basis alone changes the shape.
fn curves() -> Result<Vec<Curve>, Box<dyn std::error::Error>> {
    let knots: Vec<DVec4> = [
        (-0.8, -0.6),
        (-0.4, 0.7),
        (0.0, -0.2),
        (0.4, 0.7),
        (0.8, -0.6),
    ]
    .iter()
    .map(|&(x, y)| DVec4::new(x, y, 0.0, 1.0))
    .collect();
    let bases = [
        Basis::bspline(),
        Basis::catmull_rom(),
        Basis::tspline(0.2, 1.0)?,
    ];
    Ok(bases
        .iter()
        .map(|b| Curve::new(knots.clone(), *b, Ends::Pinned))
        .collect())
}

/// The app's line-strip pipeline, reading matspline's output buffer as its vertex buffer.
fn app_pipeline(device: &wgpu::Device) -> wgpu::RenderPipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("app shader"),
        source: wgpu::ShaderSource::Wgsl(SHADER.into()),
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("app lines"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs"),
            compilation_options: Default::default(),
            // matspline's 32-byte vertices: position (with the width) and tangent (with u).
            buffers: &[Some(Vertex::LAYOUT)],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::LineStrip,
            ..Default::default()
        },
        depth_stencil: None,
        multisample: Default::default(),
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

/// One bind group per curve over one uniform buffer: a slot per curve (scale, offset, colour) at
/// the device's offset alignment, so that each curve is drawn in its own colour.
fn curve_groups(
    device: &wgpu::Device,
    pipeline: &wgpu::RenderPipeline,
    count: usize,
) -> Vec<wgpu::BindGroup> {
    let stride = device.limits().min_uniform_buffer_offset_alignment as usize;
    let colours = [
        [0.1, 0.3, 0.9, 1.0],
        [0.9, 0.2, 0.1, 1.0],
        [0.1, 0.6, 0.2, 1.0],
    ];
    let mut uniforms = vec![0u8; stride * count];
    for (n, colour) in colours.iter().enumerate() {
        let view: [f32; 8] = [
            1.0, 1.0, 0.0, 0.0, colour[0], colour[1], colour[2], colour[3],
        ];
        uniforms[n * stride..][..32].copy_from_slice(bytemuck::cast_slice(&view));
    }
    let uniform_buffer = wgpu::util::DeviceExt::create_buffer_init(
        device,
        &wgpu::util::BufferInitDescriptor {
            label: Some("app views"),
            contents: &uniforms,
            usage: wgpu::BufferUsages::UNIFORM,
        },
    );
    (0..count)
        .map(|n| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &pipeline.get_bind_group_layout(0),
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &uniform_buffer,
                        offset: (n * stride) as u64,
                        size: wgpu::BufferSize::new(32),
                    }),
                }],
            })
        })
        .collect()
}

/// The offscreen texture the app draws into and copies the picture out of.
fn app_target(device: &wgpu::Device) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("app target"),
        size: wgpu::Extent3d {
            width: SIZE,
            height: SIZE,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// The app's own pass: one line strip per curve, over that curve's vertex range
/// (`UploadOptions::with_strip_indices` and `GpuCurves::draws` would draw them all in one
/// indexed draw instead).
fn draw_curves(
    encoder: &mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    pipeline: &wgpu::RenderPipeline,
    gpu_batch: &GpuCurves,
    groups: &[wgpu::BindGroup],
) {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("app pass"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                store: wgpu::StoreOp::Store,
            },
        })],
        ..Default::default()
    });
    pass.set_pipeline(pipeline);
    pass.set_vertex_buffer(0, gpu_batch.vertices().slice(..));
    for (range, group) in gpu_batch.curve_ranges().unwrap_or(&[]).iter().zip(groups) {
        pass.set_bind_group(0, group, &[]);
        pass.draw(range.clone(), 0..1);
    }
}

/// Copies `target` out at the end of `encoder`'s work (rows padded to 256 bytes), submits it all
/// once, waits, and returns the picture as a binary PPM: a text header, then each pixel's red,
/// green and blue.
fn read_back_ppm(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    mut encoder: wgpu::CommandEncoder,
    target: &wgpu::Texture,
) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
    let padded = (SIZE * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
        * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("app read-back"),
        size: (padded * SIZE) as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        target.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: None,
            },
        },
        target.size(),
    );
    queue.submit([encoder.finish()]);
    readback
        .slice(..)
        .map_async(wgpu::MapMode::Read, |r| r.expect("map"));
    device.poll(wgpu::PollType::wait_indefinitely())?;
    let data = readback.slice(..).get_mapped_range()?;
    let mut ppm = format!("P6\n{SIZE} {SIZE}\n255\n").into_bytes();
    for row in data.chunks(padded as usize) {
        for px in row[..(SIZE * 4) as usize].chunks_exact(4) {
            ppm.extend_from_slice(&px[..3]);
        }
    }
    Ok(ppm)
}
