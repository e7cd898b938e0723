//! The camera pass: the G-buffer of the visible exterior surface (position + medium, normal,
//! surface id `s_out`), depth-tested (shaders/camera.wgsl).

use crate::graph::Slot;
use crate::surface_pass::{ColourTarget, SurfacePass, CLEAR_ID};

/// The camera pass.
pub(crate) fn camera_pass(
    shared_layout: &wgpu::BindGroupLayout,
    layout: &wgpu::BindGroupLayout,
) -> SurfacePass {
    SurfacePass {
        name: "camera",
        shader: "camera.wgsl",
        entries: &["vs_camera", "fs_camera"],
        colours: [
            ColourTarget {
                slot: Slot::CameraPosition,
                format: wgpu::TextureFormat::Rgba32Float,
                clear: 0.0,
            },
            ColourTarget {
                slot: Slot::CameraNormal,
                format: wgpu::TextureFormat::Rgba16Float,
                clear: 0.0,
            },
            ColourTarget {
                slot: Slot::CameraId,
                format: wgpu::TextureFormat::R32Uint,
                clear: CLEAR_ID,
            },
        ],
        depth: Slot::CameraDepth,
        light_sized: false,
        shared_layout: shared_layout.clone(),
        layout: layout.clone(),
    }
}
