//! What a renderer holds on the GPU, resource by resource, for `vnm render --stats` and the
//! viewer's stats panel.

/// One GPU buffer or texture and its size.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GpuResource {
    /// Its wgpu label, e.g. `vnm lut chunk`.
    pub name: String,
    /// Bytes of its contents (texels times the format's block size for a texture).
    pub bytes: u64,
    /// Part of the tau table (the LUT chunks).
    pub tau_table: bool,
}

impl GpuResource {
    /// The resource of `buffer`, called `name`.
    pub(crate) fn buffer(name: &str, buffer: &wgpu::Buffer) -> Self {
        Self {
            name: name.to_string(),
            bytes: buffer.size(),
            tau_table: false,
        }
    }

    /// The resource of `texture`, called `name`.
    pub(crate) fn texture(name: &str, texture: &wgpu::Texture) -> Self {
        let size = texture.size();
        let texels = size.width as u64 * size.height as u64 * size.depth_or_array_layers as u64;
        let block = texture.format().block_copy_size(None).unwrap_or(0) as u64;
        Self {
            name: name.to_string(),
            bytes: texels * block * texture.sample_count() as u64,
            tau_table: false,
        }
    }

    /// Marks it as part of the tau table.
    pub(crate) fn in_tau_table(self) -> Self {
        Self {
            tau_table: true,
            ..self
        }
    }
}
