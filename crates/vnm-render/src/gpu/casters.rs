//! The other translucent objects' coloured shadows as one object's frame receives them: their
//! caster maps (a layer each, in a texture array the scene's objects share) and where each lies
//! ([`CasterUniforms`]), bound to the tint, reflect and ground passes as `casters` and
//! `caster_maps`. A scene of one object binds none: a one-texel array and a count of 0.

use crate::gpu::resources::GpuResource;
use crate::model::gpu_data::CasterUniforms;

/// Format of a caster map ([`crate::program::slots::Slot::CasterMap`]).
pub(crate) const CASTER_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// An array of caster maps, `layers` of `side`² texels (what [`crate::objects`] fills).
pub(crate) fn caster_array(device: &wgpu::Device, side: u32, layers: u32) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("vnm caster maps"),
        size: wgpu::Extent3d {
            width: side.max(1),
            height: side.max(1),
            depth_or_array_layers: layers.max(1),
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: CASTER_FORMAT,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

/// What one frame binds of the other objects' casters.
pub(crate) struct CasterBindings {
    uniforms: wgpu::Buffer,
    maps: wgpu::Texture,
    view: wgpu::TextureView,
    /// Casters per light (0 without).
    count: u32,
}

impl CasterBindings {
    /// No casters: a count of 0 and a one-texel array (bound, never read).
    pub(crate) fn new(device: &wgpu::Device) -> Self {
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("vnm casters"),
            size: std::mem::size_of::<CasterUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let maps = caster_array(device, 1, 1);
        Self {
            view: array_view(&maps),
            uniforms,
            maps,
            count: 0,
        }
    }

    /// Binds `uniforms` and the maps they point into from the next frame on.
    pub(crate) fn set(
        &mut self,
        queue: &wgpu::Queue,
        uniforms: &CasterUniforms,
        maps: &wgpu::Texture,
    ) {
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(uniforms));
        if &self.maps != maps {
            self.maps = maps.clone();
            self.view = array_view(maps);
        }
        self.count = uniforms.count;
    }

    /// Casters per light (0: none bound).
    pub(crate) fn count(&self) -> u32 {
        self.count
    }

    /// What a pass binds as `casters` or `caster_maps` (the binding's name); `None` for any
    /// other name.
    pub(crate) fn resource(&self, name: &str) -> Option<wgpu::BindingResource<'_>> {
        match name {
            "casters" => Some(self.uniforms.as_entire_binding()),
            "caster_maps" => Some(wgpu::BindingResource::TextureView(&self.view)),
            _ => None,
        }
    }

    /// The casters' uniforms as a GPU resource (for `--stats`; the maps are the scene's).
    pub(crate) fn resources(&self) -> Vec<GpuResource> {
        vec![GpuResource::buffer("casters", &self.uniforms)]
    }
}

fn array_view(maps: &wgpu::Texture) -> wgpu::TextureView {
    maps.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        ..Default::default()
    })
}
