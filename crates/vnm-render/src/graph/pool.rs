//! Transient textures by slot, kept between frames and reallocated only when a slot's
//! descriptor changes.

use std::collections::HashMap;

use crate::error::{RenderError, Result};
use crate::program::slots::{Slot, TargetDesc};

/// A pooled texture.
pub(crate) struct Target {
    pub(crate) texture: wgpu::Texture,
    pub(crate) view: wgpu::TextureView,
}

/// Transient textures by slot, reallocated only when a slot's descriptor changes.
#[derive(Default)]
pub(crate) struct TargetPool {
    targets: HashMap<Slot, (TargetDesc, Target)>,
}

impl TargetPool {
    pub(crate) fn acquire(&mut self, device: &wgpu::Device, slot: Slot, desc: TargetDesc) {
        if self.targets.get(&slot).is_some_and(|(d, _)| *d == desc) {
            return;
        }
        let label = format!("vnm {slot:?}");
        let texture = device.create_texture(&crate::gpu::util::texture_2d(
            &label,
            (desc.width, desc.height),
            desc.format,
            desc.usage,
            &[],
        ));
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        self.targets.insert(slot, (desc, Target { texture, view }));
    }

    /// Whether a target of `slot` is held (from this run or an earlier one).
    pub(crate) fn holds(&self, slot: Slot) -> bool {
        self.targets.contains_key(&slot)
    }

    /// Every target it holds, named by its slot.
    pub(crate) fn resources(&self) -> Vec<crate::gpu::resources::GpuResource> {
        let mut all: Vec<_> = self
            .targets
            .iter()
            .map(|(slot, (_, t))| {
                crate::gpu::resources::GpuResource::texture(&format!("target {slot:?}"), &t.texture)
            })
            .collect();
        all.sort_by(|a, b| a.name.cmp(&b.name));
        all
    }

    /// The target of `slot` from the latest frame.
    pub(crate) fn get(&self, slot: Slot) -> Result<&Target> {
        self.targets
            .get(&slot)
            .map(|(_, t)| t)
            .ok_or_else(|| RenderError::Gpu(format!("{slot:?} has not been rendered")))
    }
}
