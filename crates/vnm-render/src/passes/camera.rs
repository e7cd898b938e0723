//! The camera pass: the G-buffer of the visible exterior surface (position + medium, normal,
//! surface id `s_out`), depth-tested (shaders/camera.wgsl).

use crate::passes::surface::{ColourTarget, SurfacePass, CLEAR_ID};
use crate::program::slots::Slot;

/// The camera pass.
pub(crate) fn camera_pass(layouts: [wgpu::BindGroupLayout; 2]) -> SurfacePass {
    SurfacePass {
        name: "camera",
        shader: "camera.wgsl",
        entries: &["vs_camera", "fs_camera"],
        colours: [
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
        ],
        depth: Slot::CameraDepth,
        light_sized: false,
        layouts,
    }
}
