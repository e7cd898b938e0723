//! The gather pass: one compute kernel for every method (shaders/gather.wgsl). Reads the camera
//! G-buffer and the light maps (group 2, [`crate::program::bindings::gather_targets_group`]) and the bake
//! (group 1, built once by the scene); writes linear HDR radiance (rgb, alpha = coverage), the
//! kernel's mean tau (for the debug views), and two AOVs: the centre tap's tau and the
//! kernel-weighted transmittance. With a light bake it counts the taps whose pair the
//! light-space tau table lacks (`tau_fallbacks`, cleared before each dispatch).

use crate::error::Result;
use crate::graph::PassContext;
use crate::passes::screen::{ScreenKernel, ScreenPass};
use crate::program::bindings::{Binding, BindingKind};
use crate::scene_gpu::SceneGpu;

/// The gather pass.
pub(crate) struct GatherPass {
    kernel: ScreenKernel,
}

impl GatherPass {
    /// The gather; with `cells`, the kernel of `vnm` with the light cell table
    /// (`cs_gather_cells`), else the one of every other method and lookup (`cs_gather`).
    pub(crate) fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        scene_layout: &wgpu::BindGroupLayout,
        cells: bool,
    ) -> Self {
        let entry: &'static [&'static str] = if cells {
            &["cs_gather_cells"]
        } else {
            &["cs_gather"]
        };
        Self {
            kernel: ScreenKernel::new(
                device,
                "gather",
                ("gather.wgsl", entry),
                frame_layout,
                Some(scene_layout),
                crate::program::bindings::gather_targets_group(),
            ),
        }
    }
}

impl ScreenPass for GatherPass {
    fn kernel(&self) -> &ScreenKernel {
        &self.kernel
    }

    fn resource<'r>(
        &'r self,
        ctx: &'r PassContext<'_, SceneGpu>,
        binding: &Binding,
    ) -> Option<wgpu::BindingResource<'r>> {
        match binding.kind {
            BindingKind::Counters => Some(ctx.scene.fallbacks().as_entire_binding()),
            BindingKind::FloatTexture => ctx.scene.light_sums().resource(binding.name),
            _ => None,
        }
    }

    fn before_dispatch(
        &self,
        ctx: &PassContext<'_, SceneGpu>,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<()> {
        encoder.clear_buffer(ctx.scene.fallbacks(), 0, None);
        Ok(())
    }
}
