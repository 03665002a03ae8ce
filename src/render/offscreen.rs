//! The PNG path of both renderers: a texture of our own, rendered into and read back.

use crate::gpu::tessellator::{GpuError, read_mapped, scoped};

/// Renders with `encode` into a texture of its own (`format`, `size`) and reads the pixels back,
/// rows unpadded from wgpu's 256-byte copy alignment: the PNG path of both renderers.
pub(crate) fn render_offscreen(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    format: wgpu::TextureFormat,
    (w, h): (u32, u32),
    encode: impl FnOnce(&mut wgpu::CommandEncoder, &wgpu::TextureView),
) -> Result<image::RgbaImage, GpuError> {
    let row = w * 4;
    let padded =
        row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let readback = scoped(device, || {
        let target = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("matspline picture"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("matspline picture read-back"),
            size: padded as u64 * h as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        encode(&mut encoder, &target.create_view(&Default::default()));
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
    })?;
    let pixels = read_mapped(device, &readback, |data| {
        let mut pixels = Vec::with_capacity((row * h) as usize);
        for line in data.chunks(padded as usize) {
            pixels.extend_from_slice(&line[..row as usize]);
        }
        pixels
    })?;
    Ok(image::RgbaImage::from_raw(w, h, pixels).expect("w·h·4 bytes"))
}
