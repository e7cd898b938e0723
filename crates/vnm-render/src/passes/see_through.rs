//! The see-through pass: per object pixel, what the camera sees along its refracted path
//! through the media ([`crate::view_paths`]), the environment in the direction the path leaves
//! in, attenuated by the path's Fresnel transmittances and `exp(-tau)`, and its weight over the
//! VNM term from the media's scatter, into [`crate::program::slots::Slot::SeeThrough`]
//! (shaders/see_through.wgsl, compute); where the frame has a ground pass, the path sees its
//! output at the same pixel, the opaque surface or the plane it meets behind the object. The paths are traced on the CPU and uploaded when they change; the
//! environment is the environment pass's. It runs after every light's passes, so the ground it
//! sees is lit by all of them. CPU twin: [`crate::cpu::see_through_twin`].

use crate::error::{RenderError, Result};
use crate::graph::PassContext;
use crate::model::gpu_data::{GpuViewPath, SeeThroughUniforms};
use crate::passes::environment::SharedEnv;
use crate::passes::screen::{ScreenKernel, ScreenPass};
use crate::program::bindings::{Binding, BindingKind};
use crate::program::slots::Slot;
use crate::scene_gpu::SceneGpu;

/// The see-through pass with its paths buffer and the environment it reads.
pub(crate) struct SeeThroughPass {
    kernel: ScreenKernel,
    env: Option<SharedEnv>,
    paths: Option<wgpu::Buffer>,
    uniforms: wgpu::Buffer,
    /// Whether the frame has a ground plane (the pool's ground target is bound).
    ground: bool,
    /// Bound in place of the ground without one.
    placeholder: wgpu::TextureView,
}

impl SeeThroughPass {
    pub(crate) fn new(device: &wgpu::Device, frame_layout: &wgpu::BindGroupLayout) -> Self {
        Self {
            kernel: ScreenKernel::new(
                device,
                "see through",
                ("see_through.wgsl", &["cs_see_through"]),
                frame_layout,
                None,
                crate::program::bindings::see_through_group(),
            ),
            env: None,
            paths: None,
            uniforms: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("vnm see through"),
                size: std::mem::size_of::<SeeThroughUniforms>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            ground: false,
            placeholder: device
                .create_texture(&crate::gpu::util::texture_2d(
                    "vnm see through ground placeholder",
                    (1, 1),
                    wgpu::TextureFormat::Rgba32Float,
                    wgpu::TextureUsages::TEXTURE_BINDING,
                    &[],
                ))
                .create_view(&wgpu::TextureViewDescriptor::default()),
        }
    }

    /// Writes the uniforms of a frame: whether its ground pass ran, and whether it drew the
    /// ground plane.
    pub(crate) fn prepare(&mut self, queue: &wgpu::Queue, (ground, plane): (bool, bool)) {
        self.ground = ground;
        let uniforms = SeeThroughUniforms {
            has_ground: u32::from(ground),
            has_plane: u32::from(plane),
            _pad1: 0,
            _pad2: 0,
        };
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
    }

    /// Reads the environment pass's environment and uniforms from now on.
    pub(crate) fn set_environment(&mut self, env: SharedEnv) {
        self.env = Some(env);
    }

    /// Uploads one path per pixel, row-major, into a new buffer. Refused when they exceed the
    /// device's storage-binding limit.
    pub(crate) fn upload_paths(
        &mut self,
        device: &wgpu::Device,
        paths: &[GpuViewPath],
    ) -> Result<()> {
        let bytes = std::mem::size_of_val(paths).max(std::mem::size_of::<GpuViewPath>()) as u64;
        let limit = device.limits().max_storage_buffer_binding_size;
        if bytes > limit {
            return Err(RenderError::InvalidSettings(format!(
                "the see-through term's paths take {:.0} MiB at this image size, over this \
                 device's {:.0} MiB storage binding: render smaller or without it \
                 (--no-see-through)",
                bytes as f64 / (1 << 20) as f64,
                limit as f64 / (1 << 20) as f64
            )));
        }
        // A new buffer, filled at creation: writing 3 MB into the old one with
        // `Queue::write_buffer` cost llvmpipe about 70 ms in the next frame's passes.
        use wgpu::util::DeviceExt;
        self.paths = Some(
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("vnm view paths"),
                contents: if paths.is_empty() {
                    &[0; std::mem::size_of::<GpuViewPath>()]
                } else {
                    bytemuck::cast_slice(paths)
                },
                usage: wgpu::BufferUsages::STORAGE,
            }),
        );
        Ok(())
    }

    /// The paths of the latest upload (the ground pass reads them too).
    pub(crate) fn paths_buffer(&self) -> Option<&wgpu::Buffer> {
        self.paths.as_ref()
    }

    /// The paths buffer as a GPU resource (for `--stats`).
    pub(crate) fn resources(&self) -> Vec<crate::gpu::resources::GpuResource> {
        self.paths
            .iter()
            .map(|b| crate::gpu::resources::GpuResource::buffer("vnm view paths", b))
            .collect()
    }
}

impl ScreenPass for SeeThroughPass {
    fn kernel(&self) -> &ScreenKernel {
        &self.kernel
    }

    fn resource<'r>(
        &'r self,
        ctx: &'r PassContext<'_, SceneGpu>,
        binding: &Binding,
    ) -> Option<wgpu::BindingResource<'r>> {
        let env = self.env.as_ref()?;
        match (binding.kind, binding.name) {
            (BindingKind::Uniform(_), "seen") => Some(self.uniforms.as_entire_binding()),
            (BindingKind::FloatTexture, "ground") => {
                Some(wgpu::BindingResource::TextureView(if self.ground {
                    &ctx.targets.get(Slot::Ground).ok()?.view
                } else {
                    &self.placeholder
                }))
            }
            (BindingKind::StorageArray(_), "opaque_materials") => {
                Some(ctx.scene.opaque_materials().as_entire_binding())
            }
            (BindingKind::StorageArray(_), _) => Some(self.paths.as_ref()?.as_entire_binding()),
            (kind, _) => env.resource(kind),
        }
    }

    fn before_dispatch(
        &self,
        _ctx: &PassContext<'_, SceneGpu>,
        _encoder: &mut wgpu::CommandEncoder,
    ) -> Result<()> {
        if self.env.is_none() || self.paths.is_none() {
            return Err(RenderError::Gpu(
                "see through: no environment or no paths uploaded".into(),
            ));
        }
        Ok(())
    }
}
