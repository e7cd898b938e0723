//! The passes from the light: the light pass (irradiance map, rgb `E` and alpha `Ft`, Voxel
//! Number Map and light-space position, in one MRT pass from the orthographic light;
//! shaders/light.wgsl), the light-exit pass, and the opaque surfaces' shadow map.

use crate::passes::surface::{ColourTarget, Draws, Extent, SurfacePass, SurfaceTargets, CLEAR_ID};
use crate::program::slots::Slot;

/// The translucent object alone.
const EXTERIOR: Draws = Draws {
    exterior: true,
    opaque: 0,
};

/// The light pass. Its irradiance is zero where the shadow map holds an opaque surface between
/// the point and the light.
pub(crate) fn light_pass(
    device: &wgpu::Device,
    layouts: [wgpu::BindGroupLayout; 2],
) -> SurfacePass {
    SurfacePass {
        name: "light",
        shader: "light.wgsl",
        entries: &["vs_light", "fs_light"],
        colours: vec![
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
        extent: Extent::LightMap,
        draws: EXTERIOR,
        layouts,
        targets: Some(SurfaceTargets::new(
            device,
            crate::program::bindings::light_targets_group(),
        )),
    }
}

/// The light-exit pass: where each light ray leaves the object (the farthest surface from the
/// light: depth reversed in shaders/light_exit.wgsl): its Ft, surface id and position, for the
/// coloured shadow on the ground and the opaque surfaces.
pub(crate) fn light_exit_pass(layouts: [wgpu::BindGroupLayout; 2]) -> SurfacePass {
    SurfacePass {
        name: "light exit",
        shader: "light_exit.wgsl",
        entries: &["vs_light_exit", "fs_light_exit"],
        colours: vec![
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
        extent: Extent::LightMap,
        draws: EXTERIOR,
        layouts,
        targets: None,
    }
}

/// Clear value of the shadow map: below every surface (no occluder).
pub(crate) const CLEAR_SHADOW_HEIGHT: f64 = -3.0e38;

/// The shadow pass: the opaque surfaces from the light (`shadow_from_world`, or the six faces of
/// a point light's cube map, [`crate::model::cube_shadow`]), each texel the height towards the
/// light of the nearest (shaders/shadow.wgsl).
pub(crate) fn shadow_pass(layouts: [wgpu::BindGroupLayout; 2]) -> SurfacePass {
    SurfacePass {
        name: "shadow",
        shader: "shadow.wgsl",
        entries: &["vs_shadow", "fs_shadow"],
        colours: vec![ColourTarget {
            slot: Slot::ShadowHeight,
            clear: CLEAR_SHADOW_HEIGHT,
        }],
        depth: Slot::ShadowDepth,
        extent: Extent::ShadowMap,
        draws: Draws {
            exterior: false,
            // One instance per face of a point light's cube map (the others draw nothing).
            opaque: crate::model::cube_shadow::FACES,
        },
        layouts,
        targets: None,
    }
}
