//! The camera pass: the G-buffer of the nearest surface, the translucent object's exterior or an
//! opaque surface, depth-tested together (shaders/camera.wgsl): position (w = 1 + medium on the
//! object, -(1 + surface index) on an opaque surface, 0 on none), normal, surface id `s_out` and
//! the opaque surface's base-colour texture (white without one).

use crate::passes::surface::{ColourTarget, Draws, Extent, SurfacePass, CLEAR_ID};
use crate::program::slots::Slot;

/// The camera pass.
pub(crate) fn camera_pass(layouts: [wgpu::BindGroupLayout; 2]) -> SurfacePass {
    SurfacePass {
        name: "camera",
        shader: "camera.wgsl",
        entries: &["vs_camera", "fs_camera"],
        colours: vec![
            ColourTarget {
                slot: Slot::CameraPosition,
                clear: 0.0,
            },
            ColourTarget {
                slot: Slot::CameraNormal,
                clear: 0.0,
            },
            ColourTarget {
                slot: Slot::CameraId,
                clear: CLEAR_ID,
            },
            ColourTarget {
                slot: Slot::CameraTexture,
                clear: u32::MAX as f64,
            },
        ],
        depth: Slot::CameraDepth,
        extent: Extent::Output,
        draws: Draws {
            exterior: true,
            opaque: 1,
        },
        layouts,
        targets: None,
    }
}
