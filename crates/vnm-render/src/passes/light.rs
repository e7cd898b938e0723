//! The light pass: irradiance map (rgb `E`, alpha `Ft`), Voxel Number Map and light-space
//! position, in one MRT pass from the orthographic light (shaders/light.wgsl).

use crate::passes::surface::{ColourTarget, SurfacePass, CLEAR_ID};
use crate::program::slots::Slot;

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

/// The light-exit pass: where each light ray leaves the object (the farthest surface from the
/// light: depth reversed in shaders/light_exit.wgsl): its Ft, surface id and position, for the
/// ground's coloured shadow.
pub(crate) fn light_exit_pass(layouts: [wgpu::BindGroupLayout; 2]) -> SurfacePass {
    SurfacePass {
        name: "light exit",
        shader: "light_exit.wgsl",
        entries: &["vs_light_exit", "fs_light_exit"],
        colours: [
            ColourTarget {
                slot: Slot::LightExitFt,
                clear: 0.0,
            },
            ColourTarget {
                slot: Slot::LightExitId,
                clear: CLEAR_ID,
            },
            ColourTarget {
                slot: Slot::LightExitPosition,
                clear: 0.0,
            },
        ],
        depth: Slot::LightExitDepth,
        light_sized: true,
        layouts,
    }
}
