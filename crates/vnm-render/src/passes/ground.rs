//! The ground pass: what lies around the object, the opaque surfaces the camera sees and a
//! diffuse plane under the object's bounds, lit, shadowed by the opaque surfaces' shadow map and
//! receiving the object's coloured shadow (shaders/ground.wgsl, compute), into
//! [`crate::program::slots::Slot::Ground`] and [`crate::program::slots::Slot::GroundShadow`]. The
//! shadow's transmittance is the VNM idea applied to the floor: the light ray to a floor point
//! enters the object at the light map's surface (its id, the VNM) and leaves it at the
//! light-exit map's, and `exp(-tau)` comes from the same LUT the gather reads, times both
//! Fresnel transmittances. Reads the frame and media uniforms (group 0), the bake (group 1, for
//! the LUT and the surface points) and its targets (group 2,
//! [`crate::program::bindings::ground_targets_group`]). CPU twin: [`crate::cpu::ground_twin`].

use crate::graph::PassContext;
use crate::model::gpu_data::GroundUniforms;
use crate::passes::screen::{ScreenKernel, ScreenPass};
use crate::program::bindings::{Binding, BindingKind};
use crate::scene_gpu::SceneGpu;

/// The ground pass with its uniforms.
pub(crate) struct GroundPass {
    kernel: ScreenKernel,
    uniforms: wgpu::Buffer,
    /// The see-through paths of the frame (read where `GroundUniforms::paths` is 1), or one
    /// zero path.
    paths: wgpu::Buffer,
}

impl GroundPass {
    pub(crate) fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        scene_layout: &wgpu::BindGroupLayout,
    ) -> Self {
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("vnm ground"),
            size: std::mem::size_of::<GroundUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            kernel: ScreenKernel::new(
                device,
                "ground",
                ("ground.wgsl", &["cs_ground"]),
                frame_layout,
                Some(scene_layout),
                crate::program::bindings::ground_targets_group(),
            ),
            uniforms,
            paths: wgpu::util::DeviceExt::create_buffer_init(
                device,
                &wgpu::util::BufferInitDescriptor {
                    label: Some("vnm ground no paths"),
                    contents: bytemuck::bytes_of(
                        &<crate::model::gpu_data::GpuViewPath as bytemuck::Zeroable>::zeroed(),
                    ),
                    usage: wgpu::BufferUsages::STORAGE,
                },
            ),
        }
    }

    /// Reads `paths` (the see-through pass's) on the object's pixels from now on.
    pub(crate) fn set_paths(&mut self, paths: wgpu::Buffer) {
        self.paths = paths;
    }

    /// Writes the uniforms of a frame.
    pub(crate) fn prepare(&self, queue: &wgpu::Queue, uniforms: &GroundUniforms) {
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(uniforms));
    }
}

impl ScreenPass for GroundPass {
    fn kernel(&self) -> &ScreenKernel {
        &self.kernel
    }

    fn resource<'r>(
        &'r self,
        ctx: &'r PassContext<'_, SceneGpu>,
        binding: &Binding,
    ) -> Option<wgpu::BindingResource<'r>> {
        match (binding.kind, binding.name) {
            (_, "casters" | "caster_maps") => ctx.scene.casters().resource(binding.name),
            (BindingKind::Uniform(_), _) => Some(self.uniforms.as_entire_binding()),
            (BindingKind::StorageArray(_), "view_paths") => Some(self.paths.as_entire_binding()),
            (BindingKind::StorageArray(_), _) => {
                Some(ctx.scene.opaque_materials().as_entire_binding())
            }
            (BindingKind::FloatTexture, _) => ctx.scene.light_sums().resource(binding.name),
            _ => None,
        }
    }
}
