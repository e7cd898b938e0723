//! The environment pass: the environment reflected by every visible point of the camera
//! G-buffer and, on the pixels the object does not cover, the environment itself (the
//! background), into [`crate::program::slots::Slot::Environment`] (shaders/environment.wgsl, compute). Holds the
//! prefiltered environment on the GPU ([`crate::model::env_prefilter::PrefilteredEnv`]: the map and a 2D array of its
//! levels, Rgba16Float, a sampler wrapping in u and clamping in v). CPU twin:
//! [`crate::cpu::environment_twin`].

use crate::error::{RenderError, Result};
use crate::graph::PassContext;
use crate::model::env_prefilter::PrefilteredEnv;
use crate::model::gpu_data::EnvUniforms;
use crate::passes::screen::{ScreenKernel, ScreenPass};
use crate::program::bindings::{Binding, BindingKind};
use crate::scene_gpu::SceneGpu;

/// The environment on the GPU.
struct EnvTextures {
    sky: wgpu::TextureView,
    levels: wgpu::TextureView,
    textures: [wgpu::Texture; 2],
}

/// Uploads `maps` (equal sizes) as one Rgba16Float texture with a layer per map.
fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    maps: &[&crate::model::env_map::EnvMap],
) -> wgpu::Texture {
    let (w, h) = (maps[0].width, maps[0].height);
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: maps.len() as u32,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba16Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (layer, map) in maps.iter().enumerate() {
        let texels: Vec<half::f16> = map
            .texels
            .iter()
            .flat_map(|t| [t[0], t[1], t[2], 1.0])
            .map(half::f16::from_f32)
            .collect();
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: 0,
                    z: layer as u32,
                },
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&texels),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(w * 8),
                rows_per_image: Some(h),
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
    }
    texture
}

/// The environment as another pass binds it: handles to the environment pass's uniforms,
/// textures and sampler (the see-through pass's).
#[derive(Clone)]
pub(crate) struct SharedEnv {
    pub(crate) uniforms: wgpu::Buffer,
    pub(crate) sky: wgpu::TextureView,
    pub(crate) levels: wgpu::TextureView,
    pub(crate) sampler: wgpu::Sampler,
}

impl SharedEnv {
    /// The resource of an environment row (`env`, `env_sky`, `env_levels`, `env_sampler`) of a
    /// bind group, by its kind; `None` for any other row.
    pub(crate) fn resource(&self, kind: BindingKind) -> Option<wgpu::BindingResource<'_>> {
        env_resource(
            kind,
            &self.uniforms,
            (&self.sky, &self.levels),
            &self.sampler,
        )
    }
}

/// The environment's rows of a bind group: its uniforms, the map and its levels, the sampler.
fn env_resource<'r>(
    kind: BindingKind,
    uniforms: &'r wgpu::Buffer,
    (sky, levels): (&'r wgpu::TextureView, &'r wgpu::TextureView),
    sampler: &'r wgpu::Sampler,
) -> Option<wgpu::BindingResource<'r>> {
    match kind {
        BindingKind::Uniform(_) => Some(uniforms.as_entire_binding()),
        BindingKind::FilterableTexture => Some(wgpu::BindingResource::TextureView(sky)),
        BindingKind::FilterableTextureArray => Some(wgpu::BindingResource::TextureView(levels)),
        BindingKind::Sampler => Some(wgpu::BindingResource::Sampler(sampler)),
        _ => None,
    }
}

/// The environment pass with its uniforms and environment textures.
pub(crate) struct EnvPass {
    kernel: ScreenKernel,
    uniforms: wgpu::Buffer,
    sampler: wgpu::Sampler,
    env: Option<EnvTextures>,
}

impl EnvPass {
    pub(crate) fn new(device: &wgpu::Device, frame_layout: &wgpu::BindGroupLayout) -> Self {
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("vnm environment"),
            size: std::mem::size_of::<EnvUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("vnm environment"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Self {
            kernel: ScreenKernel::new(
                device,
                "environment",
                ("environment.wgsl", &["cs_environment"]),
                frame_layout,
                None,
                crate::program::bindings::environment_group(),
            ),
            uniforms,
            sampler,
            env: None,
        }
    }

    /// Whether an environment has been uploaded.
    pub(crate) fn has_environment(&self) -> bool {
        self.env.is_some()
    }

    /// Uploads `env`, replacing the previous one.
    pub(crate) fn set_environment(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        env: &PrefilteredEnv,
    ) {
        let sky = upload(device, queue, "vnm environment map", &[&env.sky]);
        let levels: Vec<_> = env.levels.iter().collect();
        let levels = upload(device, queue, "vnm environment levels", &levels);
        let view = |t: &wgpu::Texture, dim| {
            t.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(dim),
                ..Default::default()
            })
        };
        self.env = Some(EnvTextures {
            sky: view(&sky, wgpu::TextureViewDimension::D2),
            levels: view(&levels, wgpu::TextureViewDimension::D2Array),
            textures: [sky, levels],
        });
    }

    /// The uploaded environment and the uniforms, for another pass to bind; `None` before an
    /// environment is uploaded.
    pub(crate) fn shared(&self) -> Option<SharedEnv> {
        let env = self.env.as_ref()?;
        Some(SharedEnv {
            uniforms: self.uniforms.clone(),
            sky: env.sky.clone(),
            levels: env.levels.clone(),
            sampler: self.sampler.clone(),
        })
    }

    /// The environment textures as GPU resources (for `--stats`).
    pub(crate) fn resources(&self) -> Vec<crate::gpu::resources::GpuResource> {
        self.env
            .iter()
            .flat_map(|e| {
                e.textures
                    .iter()
                    .map(|t| crate::gpu::resources::GpuResource::texture("environment", t))
            })
            .collect()
    }

    /// Writes the uniforms of a frame.
    pub(crate) fn prepare(
        &self,
        queue: &wgpu::Queue,
        settings: &crate::model::params::RenderSettings,
        params: &crate::model::params::FrameParams,
    ) {
        let clip_from_world = params.frame.clip_from_world;
        let uniforms = EnvUniforms {
            world_from_clip: clip_from_world.inverse(),
            env_from_object: glam::Mat4::from_mat3(params.env_from_object),
            intensity: settings.env_intensity,
            reflect: u32::from(settings.environment),
            background: u32::from(settings.background),
            _pad0: 0,
        };
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
    }
}

impl ScreenPass for EnvPass {
    fn kernel(&self) -> &ScreenKernel {
        &self.kernel
    }

    fn resource<'r>(
        &'r self,
        ctx: &'r PassContext<'_, SceneGpu>,
        binding: &Binding,
    ) -> Option<wgpu::BindingResource<'r>> {
        let env = self.env.as_ref()?;
        match binding.kind {
            BindingKind::StorageArray(_) => Some(ctx.scene.opaque_materials().as_entire_binding()),
            kind => env_resource(kind, &self.uniforms, (&env.sky, &env.levels), &self.sampler),
        }
    }

    fn before_dispatch(
        &self,
        _ctx: &PassContext<'_, SceneGpu>,
        _encoder: &mut wgpu::CommandEncoder,
    ) -> Result<()> {
        if self.env.is_none() {
            return Err(RenderError::Gpu(
                "environment: no environment uploaded".into(),
            ));
        }
        Ok(())
    }
}
