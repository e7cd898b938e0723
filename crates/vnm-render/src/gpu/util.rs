//! Small wgpu helpers the passes share: pipeline builders from a [`PipelineKey`], a plain 2D
//! texture descriptor, a 3D texture with its data, and reading a buffer back to the CPU.

use crate::error::{RenderError, Result};

/// A single-level, single-sample 2D texture descriptor.
pub fn texture_2d<'a>(
    label: &'a str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
    view_formats: &'a [wgpu::TextureFormat],
) -> wgpu::TextureDescriptor<'a> {
    wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats,
    }
}

/// A sampled (`TEXTURE_BINDING`), single-level 3D texture of `size` texels, filled with `data`
/// (x fastest, then y, then z).
pub(crate) fn volume_with_data(
    (device, queue): (&wgpu::Device, &wgpu::Queue),
    label: &str,
    format: wgpu::TextureFormat,
    size: [u32; 3],
    data: &[u8],
) -> wgpu::Texture {
    use wgpu::util::DeviceExt;
    device.create_texture_with_data(
        queue,
        &wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: size[0],
                height: size[1],
                depth_or_array_layers: size[2],
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D3,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        data,
    )
}

/// Records copies into a new `MAP_READ` buffer of `size` bytes with `record`, submits them,
/// waits, and returns the buffer's bytes.
pub(crate) fn read_back(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    what: &str,
    size: u64,
    record: impl FnOnce(&mut wgpu::CommandEncoder, &wgpu::Buffer),
) -> Result<Vec<u8>> {
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(what),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder =
        device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(what) });
    record(&mut encoder, &buffer);
    queue.submit([encoder.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    buffer.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    wait(device)?;
    let failed = |e: &dyn std::fmt::Display| RenderError::Gpu(format!("{what}: {e}"));
    rx.recv().map_err(|e| failed(&e))?.map_err(|e| failed(&e))?;
    let bytes = buffer
        .get_mapped_range(..)
        .map_err(|e| failed(&e))?
        .to_vec();
    buffer.unmap();
    Ok(bytes)
}

/// A copy of `texture` (one level, the same size and format, sampled and copyable), made on the
/// GPU: the copy is submitted before any later work of `queue`.
pub(crate) fn copy_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    label: &str,
) -> wgpu::Texture {
    let copy = device.create_texture(&texture_2d(
        label,
        (texture.width(), texture.height()),
        texture.format(),
        wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST,
        &[],
    ));
    let mut encoder =
        device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(label) });
    encoder.copy_texture_to_texture(
        texture.as_image_copy(),
        copy.as_image_copy(),
        texture.size(),
    );
    queue.submit([encoder.finish()]);
    copy
}

/// Blocks until the queue is idle.
pub(crate) fn wait(device: &wgpu::Device) -> Result<()> {
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map(|_| ())
        .map_err(|e| RenderError::Gpu(format!("poll failed: {e}")))
}
