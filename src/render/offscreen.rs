//! The PNG path of both renderers: a texture of our own, rendered into and read back.

use super::RendererOptions;
use super::error::RenderError;
use crate::gpu::GpuError;
use crate::gpu::readback::read_mapped;
use crate::gpu::scope::{Deferred, scoped};

/// What an offscreen picture needs on the device, checked against its limits before anything is
/// made: the size, the pass it is drawn with, and the bytes its textures take.
pub(crate) struct Target {
    options: RendererOptions,
    size: (u32, u32),
}

impl Target {
    /// A `width × height` target for passes of `options`; an error where the device cannot make
    /// its textures (larger than its largest texture, or than its largest buffer for the read-back)
    /// or where the pass does not draw RGBA8, the format of the image it is read into.
    pub(crate) fn new(
        device: &wgpu::Device,
        options: RendererOptions,
        (w, h): (u32, u32),
    ) -> Result<Target, RenderError> {
        use wgpu::TextureFormat::{Rgba8Unorm, Rgba8UnormSrgb};
        if !matches!(options.format, Rgba8Unorm | Rgba8UnormSrgb) {
            return Err(RenderError::ImageFormat(options.format));
        }
        let limits = device.limits();
        let max = limits.max_texture_dimension_2d;
        if w == 0 || h == 0 || w > max || h > max {
            return Err(RenderError::Gpu(GpuError::TooLarge {
                bytes: w as u64 * h as u64 * 4,
                max: max as u64 * max as u64 * 4,
            }));
        }
        let readback = padded_row(w) as u64 * h as u64;
        if readback > limits.max_buffer_size {
            return Err(RenderError::Gpu(GpuError::TooLarge {
                bytes: readback,
                max: limits.max_buffer_size,
            }));
        }
        Ok(Target {
            options,
            size: (w, h),
        })
    }
}

/// Bytes a row of `w` RGBA8 pixels takes in a texture-to-buffer copy.
fn padded_row(w: u32) -> u32 {
    (w * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

fn texture(
    device: &wgpu::Device,
    label: &str,
    (w, h): (u32, u32),
    format: wgpu::TextureFormat,
    samples: u32,
    usage: wgpu::TextureUsages,
) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
        .create_view(&Default::default())
}

/// Renders into a texture of its own and reads the pixels back, rows unpadded from wgpu's 256-byte
/// copy alignment: `compute` records into the encoder before the passes, `draw(k, pass)` records
/// pass `k` of `passes`, submitted one after the other; the first is cleared to `clear` (and its
/// depth to 1), the others load what the one before stored (colour and depth). A software
/// rasteriser holds a pass's binned triangles until the pass ends, so a
/// picture of millions of triangles drawn in several passes needs a fraction of the memory.
#[allow(clippy::too_many_arguments)]
pub(crate) fn render_offscreen_passes(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    errors: &Deferred,
    target: &Target,
    clear: wgpu::Color,
    compute: impl FnOnce(&mut wgpu::CommandEncoder),
    passes: usize,
    mut draw: impl FnMut(usize, &mut wgpu::RenderPass<'_>),
) -> Result<image::RgbaImage, GpuError> {
    let passes = passes.max(1);
    let (w, h) = target.size;
    let row = w * 4;
    let padded = padded_row(w);
    let readback = scoped(device, errors, || {
        let attachments = Attachments::new(device, target);
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("matspline picture read-back"),
            size: padded as u64 * h as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        compute(&mut encoder);
        for k in 0..passes {
            let last = k + 1 == passes;
            let mut pass = attachments.begin_pass(&mut encoder, k, passes, clear);
            draw(k, &mut pass);
            drop(pass);
            if !last {
                // Each pass its own submission, so that the rasteriser lets go of its triangles.
                queue.submit([std::mem::replace(
                    &mut encoder,
                    device.create_command_encoder(&Default::default()),
                )
                .finish()]);
            }
        }
        encoder.copy_texture_to_buffer(
            attachments.resolved.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: None,
                },
            },
            attachments.resolved.size(),
        );
        queue.submit([encoder.finish()]);
        readback
    })?;
    let pixels = read_mapped(device, &readback, 0..padded as u64 * h as u64, |data| {
        let mut pixels = Vec::with_capacity((row * h) as usize);
        for line in data.chunks(padded as usize) {
            pixels.extend_from_slice(&line[..row as usize]);
        }
        pixels
    })?;
    image::RgbaImage::from_raw(w, h, pixels)
        .ok_or_else(|| GpuError::Map("the picture's pixels are not w·h·4 bytes".into()))
}

/// The textures the passes draw into: the resolved picture that is read back, and where the
/// pass wants them its multisampled colour and its depth, kept from pass to pass.
struct Attachments {
    resolved: wgpu::Texture,
    resolved_view: wgpu::TextureView,
    msaa: Option<wgpu::TextureView>,
    depth: Option<wgpu::TextureView>,
}

impl Attachments {
    /// Creates them for `target`'s size and pass options.
    fn new(device: &wgpu::Device, target: &Target) -> Attachments {
        let (w, h) = target.size;
        let o = target.options;
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let resolved = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("matspline picture"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: o.format,
            usage: attachment | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let resolved_view = resolved.create_view(&Default::default());
        let msaa = (o.sample_count > 1).then(|| {
            texture(
                device,
                "matspline msaa",
                (w, h),
                o.format,
                o.sample_count,
                attachment,
            )
        });
        let depth = o.depth_stencil.map(|format| {
            texture(
                device,
                "matspline depth",
                (w, h),
                format,
                o.sample_count,
                attachment,
            )
        });
        Attachments {
            resolved,
            resolved_view,
            msaa,
            depth,
        }
    }

    /// Begins pass `k` of `passes`: the first clears (colour to `clear`, depth to 1), the others
    /// load what the one before stored; only the last resolves.
    fn begin_pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        k: usize,
        passes: usize,
        clear: wgpu::Color,
    ) -> wgpu::RenderPass<'e> {
        let (first, last) = (k == 0, k + 1 == passes);
        // Multisampled samples and depth are kept for the next pass; the last one resolves.
        let keep = if last {
            wgpu::StoreOp::Discard
        } else {
            wgpu::StoreOp::Store
        };
        let (view, resolve_target, store) = match &self.msaa {
            Some(m) => (m, last.then_some(&self.resolved_view), keep),
            None => (&self.resolved_view, None, wgpu::StoreOp::Store),
        };
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("matspline picture"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: if first {
                        wgpu::LoadOp::Clear(clear)
                    } else {
                        wgpu::LoadOp::Load
                    },
                    store,
                },
            })],
            depth_stencil_attachment: self.depth.as_ref().map(|view| {
                wgpu::RenderPassDepthStencilAttachment {
                    view,
                    depth_ops: Some(wgpu::Operations {
                        load: if first {
                            wgpu::LoadOp::Clear(1.0)
                        } else {
                            wgpu::LoadOp::Load
                        },
                        store: keep,
                    }),
                    stencil_ops: None,
                }
            }),
            ..Default::default()
        })
    }
}
