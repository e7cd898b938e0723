//! Copies textures back to the CPU (for the CPU twins, tests and file output).

use crate::error::{RenderError, Result};

/// The texels of `texture`, `texel_bytes` each, row-major from the top, without row padding.
pub(crate) fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    texel_bytes: u32,
) -> Result<Vec<u8>> {
    let (w, h) = (texture.width(), texture.height());
    let row = w * texel_bytes;
    let padded =
        row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let bytes = crate::gpu::util::read_back(
        device,
        queue,
        "readback",
        padded as u64 * h as u64,
        |encoder, buffer| {
            encoder.copy_texture_to_buffer(
                texture.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(padded),
                        rows_per_image: Some(h),
                    },
                },
                texture.size(),
            );
        },
    )?;
    let mut out = Vec::with_capacity((row * h) as usize);
    for y in 0..h as usize {
        out.extend_from_slice(&bytes[y * padded as usize..y * padded as usize + row as usize]);
    }
    Ok(out)
}

/// The texels of an Rgba32Float or Rgba16Float texture as f32, row-major from the top; `what`
/// names it in the error for another format.
pub(crate) fn read_vec4_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    what: &str,
) -> Result<Vec<[f32; 4]>> {
    match texture.format() {
        wgpu::TextureFormat::Rgba32Float => {
            let bytes = read_texture(device, queue, texture, 16)?;
            Ok(bytemuck::pod_collect_to_vec(&bytes))
        }
        wgpu::TextureFormat::Rgba16Float => {
            let bytes = read_texture(device, queue, texture, 8)?;
            let halves: Vec<half::f16> = bytemuck::pod_collect_to_vec(&bytes);
            Ok(halves
                .chunks_exact(4)
                .map(|c| [0, 1, 2, 3].map(|k| c[k].to_f32()))
                .collect())
        }
        f => Err(RenderError::Gpu(format!("{what}: cannot read back {f:?}"))),
    }
}

/// The texels of a 32-bit single-channel texture (e.g. a copy of the VNM light map), row-major
/// from the top.
pub(crate) fn read_u32_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Result<Vec<u32>> {
    let bytes = read_texture(device, queue, texture, 4)?;
    Ok(bytemuck::pod_collect_to_vec(&bytes))
}
