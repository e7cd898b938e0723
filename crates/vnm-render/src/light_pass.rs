//! The light pass: irradiance map (rgb `E`, alpha `Ft`), Voxel Number Map and light-space
//! position, in one MRT pass from the orthographic light (shaders/light.wgsl).

use crate::graph::Slot;
use crate::surface_pass::{ColourTarget, SurfacePass, CLEAR_ID};

/// The light pass.
pub(crate) fn light_pass(layouts: [wgpu::BindGroupLayout; 2]) -> SurfacePass {
    SurfacePass {
        name: "light",
        shader: "light.wgsl",
        entries: &["vs_light", "fs_light"],
        colours: [
            ColourTarget {
                slot: Slot::LightIrradiance,
                clear: 0.0,
            },
            ColourTarget {
                slot: Slot::LightVnm,
                clear: CLEAR_ID,
            },
            ColourTarget {
                slot: Slot::LightPosition,
                clear: 0.0,
            },
        ],
        depth: Slot::LightDepth,
        light_sized: true,
        layouts,
    }
}
