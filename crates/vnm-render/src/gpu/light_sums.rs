//! The sums over a frame's lights: the radiance, the reflection and the ground of the lights
//! rendered so far, copied out of their targets before the next light's passes run; each of
//! those passes adds its own light's term to them (`frame.light_index` > 0).

use crate::gpu::resources::GpuResource;

/// Three `Rgba32Float` textures of the frame's size (one texel until a frame has several
/// lights), bound to the gather, reflect and ground passes as `previous_*`.
pub(crate) struct LightSums {
    textures: [wgpu::Texture; 3],
    views: [wgpu::TextureView; 3],
    size: (u32, u32),
}

impl LightSums {
    /// One-texel sums, for frames of one light (bound, never read).
    pub(crate) fn new(device: &wgpu::Device) -> Self {
        Self::sized(device, (1, 1))
    }

    fn sized(device: &wgpu::Device, size: (u32, u32)) -> Self {
        let make = |name: &str| {
            let label = format!("vnm light sum {name}");
            device.create_texture(&crate::gpu::util::texture_2d(
                &label,
                size,
                wgpu::TextureFormat::Rgba32Float,
                wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                &[],
            ))
        };
        let textures = [make("radiance"), make("reflect"), make("ground")];
        let views = textures
            .each_ref()
            .map(|t| t.create_view(&wgpu::TextureViewDescriptor::default()));
        Self {
            textures,
            views,
            size,
        }
    }

    /// Makes the sums `size`, reallocating only when it changes.
    pub(crate) fn fit(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        if self.size != size {
            *self = Self::sized(device, size);
        }
    }

    /// The sums' texture `i`: 0 the radiance, 1 the reflection, 2 the ground.
    pub(crate) fn texture(&self, i: usize) -> &wgpu::Texture {
        &self.textures[i]
    }

    /// What a pass binds as `previous_radiance`, `previous_reflect` or `previous_ground` (the
    /// binding's name); `None` for any other name.
    pub(crate) fn resource(&self, name: &str) -> Option<wgpu::BindingResource<'_>> {
        let i = match name {
            "previous_radiance" => 0,
            "previous_reflect" => 1,
            "previous_ground" => 2,
            _ => return None,
        };
        Some(wgpu::BindingResource::TextureView(&self.views[i]))
    }

    /// The sums as GPU resources (for `--stats`).
    pub(crate) fn resources(&self) -> Vec<GpuResource> {
        self.textures
            .iter()
            .map(|t| GpuResource::texture("light sums", t))
            .collect()
    }
}
