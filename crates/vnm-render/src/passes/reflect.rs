//! The reflect pass: the surface reflection of the light at every visible point of the camera
//! G-buffer (shaders/reflect.wgsl, compute), into [`crate::program::slots::Slot::Reflect`], shadowed by
//! the light map. Reads the frame and media uniforms (group 0), the camera G-buffer and the light
//! map's positions (group 1, [`crate::program::bindings::reflect_targets_group`]); the bake is not needed.
//! CPU twin: [`crate::cpu::reflect_twin`].

use crate::graph::PassContext;
use crate::passes::screen::{ScreenKernel, ScreenPass};
use crate::program::bindings::{Binding, BindingKind};
use crate::scene_gpu::SceneGpu;

/// The reflect pass.
pub(crate) struct ReflectPass {
    kernel: ScreenKernel,
}

impl ReflectPass {
    pub(crate) fn new(device: &wgpu::Device, frame_layout: &wgpu::BindGroupLayout) -> Self {
        Self {
            kernel: ScreenKernel::new(
                device,
                "reflect",
                ("reflect.wgsl", &["cs_reflect"]),
                frame_layout,
                None,
                crate::program::bindings::reflect_targets_group(),
            ),
        }
    }
}

impl ScreenPass for ReflectPass {
    fn kernel(&self) -> &ScreenKernel {
        &self.kernel
    }

    fn resource<'r>(
        &'r self,
        ctx: &'r PassContext<'_, SceneGpu>,
        binding: &Binding,
    ) -> Option<wgpu::BindingResource<'r>> {
        match binding.kind {
            BindingKind::FloatTexture => ctx.scene.light_sums().resource(binding.name),
            _ => ctx.scene.casters().resource(binding.name),
        }
    }
}
