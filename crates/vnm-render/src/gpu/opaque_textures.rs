//! The opaque surfaces' base-colour textures on the GPU: one texture array
//! ([`crate::model::opaque_textures`]), its sampler (trilinear, repeating: the camera pass folds
//! clamped and mirrored coordinates itself; no anisotropic filtering, which on lavapipe blurs
//! magnified texels: a textured floor 5.9 % from the reference, against 0.34 % without) and the
//! per-surface words that
//! name each surface's layer and wrap. The camera pass reads them from group 1 as
//! `opaque_textures`, `opaque_sampler` and `opaque_texture_words`.

use std::sync::Arc;

use wgpu::util::DeviceExt;

use crate::gpu::resources::GpuResource;
use crate::model::opaque::OpaqueGeometry;
use crate::model::opaque_textures::{mip_levels, texture_layers, texture_words};

/// The texture array's format: the images' sRGB codes, read back as linear colour.
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// The textures of the opaque surfaces as bound.
pub(crate) struct OpaqueTextures {
    /// The images uploaded, to tell whether new surfaces need a new upload.
    images: Vec<Arc<vnm_bake::TextureImage>>,
    texture: wgpu::Texture,
    pub(crate) view: wgpu::TextureView,
    pub(crate) sampler: wgpu::Sampler,
    pub(crate) words: wgpu::Buffer,
    /// What `words` holds, to tell whether new surfaces need new words.
    word_values: Vec<u32>,
}

impl OpaqueTextures {
    /// The textures of `geometry` (a white texel without any).
    pub(crate) fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        geometry: &OpaqueGeometry,
    ) -> Self {
        let layers = texture_layers(&geometry.textures);
        let word_values = texture_words(&geometry.surface_textures, &geometry.textures);
        let texture = device.create_texture_with_data(
            queue,
            &wgpu::TextureDescriptor {
                label: Some("vnm opaque textures"),
                size: wgpu::Extent3d {
                    width: layers.side,
                    height: layers.side,
                    depth_or_array_layers: layers.layers,
                },
                mip_level_count: mip_levels(layers.side),
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: FORMAT,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::MipMajor,
            &layers.levels.concat(),
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("vnm opaque textures"),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("vnm opaque textures"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        Self {
            images: geometry.textures.clone(),
            texture,
            view,
            sampler,
            words: words_buffer(device, &word_values),
            word_values,
        }
    }

    /// Takes `geometry`'s surfaces (placed anew): the images and words only where they changed;
    /// whether anything did (group 1 then binds them anew).
    pub(crate) fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        geometry: &OpaqueGeometry,
    ) -> bool {
        let same = self.images.len() == geometry.textures.len()
            && self
                .images
                .iter()
                .zip(&geometry.textures)
                .all(|(a, b)| Arc::ptr_eq(a, b));
        if !same {
            *self = Self::new(device, queue, geometry);
            return true;
        }
        let words = texture_words(&geometry.surface_textures, &geometry.textures);
        if words == self.word_values {
            return false;
        }
        self.words = words_buffer(device, &words);
        self.word_values = words;
        true
    }

    /// The texture array as a GPU resource (for `--stats`).
    pub(crate) fn resources(&self) -> Vec<GpuResource> {
        vec![
            GpuResource::texture("vnm opaque textures", &self.texture),
            GpuResource::buffer("vnm opaque texture words", &self.words),
        ]
    }
}

fn words_buffer(device: &wgpu::Device, words: &[u32]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("vnm opaque texture words"),
        contents: bytemuck::cast_slice(words),
        usage: wgpu::BufferUsages::STORAGE,
    })
}
