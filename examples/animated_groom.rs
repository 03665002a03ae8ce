//! An animated groom, tessellated adaptively every frame in the app's own frame loop: one
//! submission a frame, no CPU wait and no read-back, and the overflow flag acted on when it
//! arrives.
//!
//! Each frame the app writes the strands' new knots, records matspline's adaptive run (counts,
//! scan, vertices, draws and status) and the ribbons that follow it into its encoder, draws the
//! ribbons with its own pipeline from the indirect draw the GPU wrote, copies the status into a
//! small read-back ring, and submits once. The buffers have a fixed capacity; a frame whose groom
//! needs more draws the strands that fit and says so in its status. A few frames later, when that
//! status arrives (`StatusReadback::latest`, which never waits), the app grows the buffers and
//! makes the ribbons again. The last frame is saved as `animated_groom.png`.
//!
//! Run with `cargo run --example animated_groom`.

use matspline::glam::{Mat4, Vec4};
use matspline::gpu::ribbons::{Eye, Facing, GpuRibbons, RibbonVertex, Ribbons};
use matspline::gpu::{AdaptiveStatus, StatusReadback, UploadOptions, adaptive_vertex_count};
use matspline::hair::{GroomOptions, HairScene, procedural};
use matspline::{Batch, Tessellator, wgpu};
use std::io::Write as _;

/// The frame's size.
pub const SIZE: (u32, u32) = (480, 360);
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

// The app's own ribbon shader: matspline's ribbon vertices in, a colour from root to tip out.
const SHADER: &str = r#"
@group(0) @binding(0) var<uniform> view_proj: mat4x4<f32>;

struct Out {
    @builtin(position) clip: vec4<f32>,
    @location(0) u: f32,
}

@vertex
fn vs(@location(0) position: vec4<f32>, @location(1) tangent: vec4<f32>,
      @location(2) side: vec3<f32>, @location(3) strand: u32) -> Out {
    return Out(view_proj * vec4<f32>(position.xyz, 1.0), position.w);
}

@fragment
fn fs(in: Out) -> @location(0) vec4<f32> {
    return vec4<f32>(mix(vec3<f32>(0.25, 0.13, 0.06), vec3<f32>(0.95, 0.75, 0.45), in.u), 1.0);
}
"#;

/// What a run of the loop saw.
#[derive(Debug)]
pub struct Run {
    /// Frames rendered.
    pub frames: usize,
    /// The statuses that arrived while the loop ran, in order.
    pub statuses: Vec<AdaptiveStatus>,
    /// The capacities the buffers were grown to, in order.
    pub grown: Vec<u64>,
    /// The last frame's status, read once the loop is over.
    pub last: AdaptiveStatus,
    /// The last frame, RGBA rows.
    pub pixels: Vec<u8>,
}

/// Runs `frames` frames of a swaying groom of `strands` strands whose buffers start at
/// `capacity_share` of what its rest pose needs (1.0: exactly that).
pub fn run(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    strands: usize,
    frames: usize,
    capacity_share: f64,
) -> Result<Run, Box<dyn std::error::Error>> {
    // The groom, a camera framing it, and each strand's tolerance for half a pixel on screen.
    let groom = procedural(&GroomOptions {
        strands,
        ..Default::default()
    });
    let mut scene = HairScene::framing(&groom, SIZE.0, SIZE.1, 4);
    scene.tolerance = Some(0.5);
    let tolerances = scene
        .world_tolerances(&groom.strands)?
        .ok_or("a tolerance")?;
    let rest: Vec<Vec4> = Batch::uniform(&groom.strands, 1)?.knots().to_vec();

    // matspline on the app's device: the batch with a fixed capacity, ribbons that follow it.
    let tessellator = Tessellator::new(device)?;
    let needed = adaptive_vertex_count(&groom.strands, &tolerances)?;
    let capacity = ((needed as f64 * capacity_share) as u64).max(1);
    let mut batch = tessellator.upload(
        device,
        &Batch::uniform(&groom.strands, 1)?,
        &UploadOptions::adaptive_per_curve(&tolerances).with_capacity(capacity),
    )?;
    let ribbons = Ribbons::new(device)?;
    let facing = Facing::Camera(Eye::Point(scene.camera.eye.as_vec3()));
    let mut built = ribbons.upload_following(device, &batch, facing)?;
    let mut statuses = StatusReadback::new(device)?;

    // The app's side: its pipeline, the camera it draws through, the frame it draws into.
    let pipeline = app_pipeline(device);
    let aspect = SIZE.0 as f64 / SIZE.1 as f64;
    let group = view_group(device, &pipeline, scene.camera.view_proj(aspect).as_mat4());
    let target = frame_target(device);
    let view = target.create_view(&Default::default());

    let (mut seen, mut grown) = (Vec::new(), Vec::new());
    for frame in 0..frames {
        batch.write_knots(queue, &swayed(&rest, frame))?;

        // One encoder, one submission: the adaptive run, the ribbons, the draw, the status copy.
        let mut encoder = device.create_command_encoder(&Default::default());
        tessellator.encode(&mut encoder, &batch);
        ribbons.encode(&mut encoder, &built);
        draw_ribbons(&mut encoder, &view, &pipeline, &group, &built);
        statuses.encode(&mut encoder, &batch);
        queue.submit([encoder.finish()]);
        statuses.map();

        // Whatever statuses have arrived, without waiting for any.
        device.poll(wgpu::PollType::Poll)?;
        if let Some(status) = statuses.latest() {
            seen.push(status);
            if status.overflowed() && status.needed > batch.capacity() {
                // Room for this groom and a quarter more, and ribbons for the new buffers.
                let room = status.needed + status.needed / 4;
                tessellator.grow(device, &mut batch, room)?;
                built = ribbons.upload_following(device, &batch, facing)?;
                grown.push(room);
            }
        }
    }

    // The loop is over: read the last frame and its status back (here the app may wait).
    let pixels = read_frame(device, queue, &target)?;
    let last = batch.read_status(device, queue)?;
    Ok(Run {
        frames,
        statuses: seen,
        grown,
        last,
        pixels,
    })
}

/// The knots of frame `frame`: the groom sways, every knot moving sideways with its height,
/// more further down.
fn swayed(rest: &[Vec4], frame: usize) -> Vec<Vec4> {
    let phase = (frame as f32 * 0.6).sin();
    rest.iter()
        .map(|k| *k + Vec4::new(0.25 * phase * (1.0 - k.y).max(0.0).powi(2), 0.0, 0.0, 0.0))
        .collect()
}

/// The app's own pipeline, drawing matspline's ribbon vertices (`RibbonVertex::LAYOUT`) as
/// restart-separated triangle strips into a `FORMAT` target.
fn app_pipeline(device: &wgpu::Device) -> wgpu::RenderPipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("app ribbons"),
        source: wgpu::ShaderSource::Wgsl(SHADER.into()),
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("app ribbons"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs"),
            compilation_options: Default::default(),
            buffers: &[Some(RibbonVertex::LAYOUT)],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleStrip,
            strip_index_format: Some(wgpu::IndexFormat::Uint32),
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

/// The bind group of the pipeline's one uniform, the camera's `view_proj`; the group keeps the
/// uniform buffer alive.
fn view_group(
    device: &wgpu::Device,
    pipeline: &wgpu::RenderPipeline,
    view_proj: Mat4,
) -> wgpu::BindGroup {
    let uniform = wgpu::util::DeviceExt::create_buffer_init(
        device,
        &wgpu::util::BufferInitDescriptor {
            label: Some("app view"),
            contents: bytemuck::bytes_of(&view_proj.to_cols_array()),
            usage: wgpu::BufferUsages::UNIFORM,
        },
    );
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("app view"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: uniform.as_entire_binding(),
        }],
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

/// The texture every frame is drawn into: a render target the last frame is copied out of.
fn frame_target(device: &wgpu::Device) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("app frame"),
        size: extent(),
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// Records the app's draw of the ribbons into `view`, cleared first. How many strands were made
/// is on the GPU, so the draw is too: indexed and indirect, from the draw the ribbons wrote.
fn draw_ribbons(
    encoder: &mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    pipeline: &wgpu::RenderPipeline,
    group: &wgpu::BindGroup,
    built: &GpuRibbons,
) {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("app frame"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color {
                    r: 0.1,
                    g: 0.1,
                    b: 0.12,
                    a: 1.0,
                }),
                store: wgpu::StoreOp::Store,
            },
        })],
        ..Default::default()
    });
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, group, &[]);
    pass.set_vertex_buffer(0, built.vertices().slice(..));
    pass.set_index_buffer(built.indices().slice(..), wgpu::IndexFormat::Uint32);
    pass.draw_indexed_indirect(built.draw(), 0);
}

/// Copies `target` out and waits for it: the frame's RGBA rows, without the row padding the copy
/// needs.
fn read_frame(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    target: &wgpu::Texture,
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
    let mut encoder = device.create_command_encoder(&Default::default());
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

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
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
    // Buffers a little short of the groom, so that the loop meets an overflow and grows.
    let run = run(&device, &queue, 3_000, 24, 0.9)?;
    let image = image::RgbaImage::from_raw(SIZE.0, SIZE.1, run.pixels).ok_or("a whole frame")?;
    image.save("animated_groom.png")?;
    let _ = writeln!(
        std::io::stdout().lock(),
        "wrote animated_groom.png: {} frames, buffers grown {} times, the last frame drew {} of {} strands",
        run.frames,
        run.grown.len(),
        run.last.drawn_curves,
        run.last.curves
    );
    Ok(())
}
