//! The light pass: irradiance map (rgb `E`, alpha `Ft`), Voxel Number Map and light-space
//! position, in one MRT pass from the orthographic light (shaders/light.wgsl).

use crate::graph::Slot;
use crate::surface_pass::{ColourTarget, SurfacePass, CLEAR_ID};

/// Format of the irradiance map (16-bit float: the three targets must fit 32 bytes per sample).
pub(crate) const IRRADIANCE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// The light pass.
pub(crate) fn light_pass(
    shared_layout: &wgpu::BindGroupLayout,
    layout: &wgpu::BindGroupLayout,
) -> SurfacePass {
    SurfacePass {
        name: "light",
        shader: "light.wgsl",
        entries: &["vs_light", "fs_light"],
        colours: [
            ColourTarget {
                slot: Slot::LightIrradiance,
                format: IRRADIANCE_FORMAT,
                clear: 0.0,
            },
            ColourTarget {
                slot: Slot::LightVnm,
                format: wgpu::TextureFormat::R32Uint,
                clear: CLEAR_ID,
            },
            ColourTarget {
                slot: Slot::LightPosition,
                format: wgpu::TextureFormat::Rgba32Float,
                clear: 0.0,
            },
        ],
        depth: Slot::LightDepth,
        light_sized: true,
        shared_layout: shared_layout.clone(),
        layout: layout.clone(),
    }
}
