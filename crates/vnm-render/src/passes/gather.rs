//! The gather pass: one compute kernel for every method (shaders/gather.wgsl). Reads the camera
//! G-buffer and the light maps (group 2, [`crate::program::bindings::gather_targets_group`]) and the bake
//! (group 1, built once by the scene); writes linear HDR radiance (rgb, alpha = coverage), the
//! kernel's mean tau (for the debug views), and two AOVs: the centre tap's tau and the
//! kernel-weighted transmittance. With a light bake it counts the taps whose pair the
//! light-space tau table lacks (`tau_fallbacks`, cleared before each dispatch). For `trace` it
//! reads each tap's tau from a buffer the renderer fills on the CPU every frame
//! ([`GatherPass::upload_traced`]).

use wgpu::util::DeviceExt;

use crate::error::Result;
use crate::graph::PassContext;
use crate::passes::screen::{ScreenKernel, ScreenPass};
use crate::program::bindings::{Binding, BindingKind};
use crate::scene_gpu::SceneGpu;

/// The gather pass.
pub(crate) struct GatherPass {
    kernel: ScreenKernel,
    /// `trace`: per pixel and tap, the traced tau (rgb); one zero entry before a trace frame.
    traced: wgpu::Buffer,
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
            traced: Self::traced_buffer(device, &[[0.0; 4]]),
        }
    }

    fn traced_buffer(device: &wgpu::Device, taus: &[[f32; 4]]) -> wgpu::Buffer {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("vnm traced taps"),
            contents: bytemuck::cast_slice(taus),
            usage: wgpu::BufferUsages::STORAGE,
        })
    }

    /// Uploads a `trace` frame's taus, `tap_count` per pixel, row-major (into a new buffer:
    /// llvmpipe pays for `Queue::write_buffer` of megabytes in the next pass). Refused past the
    /// device's storage-binding limit.
    pub(crate) fn upload_traced(&mut self, device: &wgpu::Device, taus: &[[f32; 4]]) -> Result<()> {
        let bytes = std::mem::size_of_val(taus) as u64;
        let limit = device.limits().max_storage_buffer_binding_size;
        if bytes > limit {
            return Err(crate::error::RenderError::InvalidSettings(format!(
                "--method trace: the taps' tau take {:.0} MiB at this size and tap count, over \
                 this device's {:.0} MiB storage binding: render smaller or with fewer taps",
                bytes as f64 / (1 << 20) as f64,
                limit as f64 / (1 << 20) as f64
            )));
        }
        self.traced = Self::traced_buffer(device, if taus.is_empty() { &[[0.0; 4]] } else { taus });
        Ok(())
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
            BindingKind::StorageArray(_) => Some(self.traced.as_entire_binding()),
            BindingKind::FloatTexture => ctx.scene.light_sums().resource(binding.name),
            BindingKind::SceneUintVolume => ctx
                .scene
                .raymarch_view(binding.name)
                .map(wgpu::BindingResource::TextureView),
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
