//! The passes of the coloured shadows between translucent objects ([`crate::objects`]): the
//! caster pass writes this object's caster map from its light and light-exit maps (the
//! transmittance of each light ray through it, shaders/caster.wgsl), which the other objects'
//! frames read; the tint pass writes what their caster maps leave of the light at this
//! object's light-map surface points (shaders/tint.wgsl), which the gather weighs its taps by.

use crate::graph::PassContext;
use crate::passes::screen::{ScreenKernel, ScreenPass};
use crate::program::bindings::Binding;
use crate::scene_gpu::SceneGpu;

/// The caster pass (reads the bake's LUT).
pub(crate) struct CasterPass {
    kernel: ScreenKernel,
}

impl CasterPass {
    pub(crate) fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        scene_layout: &wgpu::BindGroupLayout,
    ) -> Self {
        Self {
            kernel: ScreenKernel::new(
                device,
                "caster",
                ("caster.wgsl", &["cs_caster"]),
                frame_layout,
                Some(scene_layout),
                crate::program::bindings::caster_group(),
            ),
        }
    }
}

impl ScreenPass for CasterPass {
    fn kernel(&self) -> &ScreenKernel {
        &self.kernel
    }
}

/// The tint pass.
pub(crate) struct TintPass {
    kernel: ScreenKernel,
}

impl TintPass {
    pub(crate) fn new(device: &wgpu::Device, frame_layout: &wgpu::BindGroupLayout) -> Self {
        Self {
            kernel: ScreenKernel::new(
                device,
                "tint",
                ("tint.wgsl", &["cs_tint"]),
                frame_layout,
                None,
                crate::program::bindings::tint_group(),
            ),
        }
    }
}

impl ScreenPass for TintPass {
    fn kernel(&self) -> &ScreenKernel {
        &self.kernel
    }

    fn resource<'r>(
        &'r self,
        ctx: &'r PassContext<'_, SceneGpu>,
        binding: &Binding,
    ) -> Option<wgpu::BindingResource<'r>> {
        ctx.scene.casters().resource(binding.name)
    }
}
