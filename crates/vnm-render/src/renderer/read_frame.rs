//! Reads a frame's targets back from the pool into a [`FrameData`].

use crate::error::Result;
use crate::gpu::readback::{read_u32_texture, read_vec4_texture};
use crate::graph::TargetPool;
use crate::model::frame_data::FrameData;
use crate::model::params::{FrameParams, RenderSettings};
use crate::program::slots::Slot;

/// The f32 texels of `slot`'s target.
pub(crate) fn read_vec4(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    pool: &TargetPool,
    slot: Slot,
) -> Result<Vec<[f32; 4]>> {
    read_vec4_texture(
        device,
        queue,
        &pool.get(slot)?.texture,
        &format!("{slot:?}"),
    )
}

/// The u32 texels of `slot`'s target.
pub(crate) fn read_u32(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    pool: &TargetPool,
    slot: Slot,
) -> Result<Vec<u32>> {
    read_u32_texture(device, queue, &pool.get(slot)?.texture)
}

/// Every target of the latest frame of `settings` and `params`; without `light_side`, the maps
/// from the light (light, light-exit, coverage and shadow maps) are left empty.
pub(crate) fn read_frame(
    (device, queue): (&wgpu::Device, &wgpu::Queue),
    pool: &TargetPool,
    settings: &RenderSettings,
    params: &FrameParams,
    opaque: &crate::model::opaque::OpaqueGeometry,
    (paths, traced): (&[crate::model::gpu_data::GpuViewPath], &[[f32; 4]]),
    light_side: bool,
) -> Result<FrameData> {
    // The ground pass runs for the ground plane and for the opaque surfaces.
    let ground = settings.ground || !opaque.is_empty();
    let read_if = |on: bool, slot: Slot| -> Result<Vec<[f32; 4]>> {
        if on {
            read_vec4(device, queue, pool, slot)
        } else {
            Ok(Vec::new())
        }
    };
    let read_u32_if = |on: bool, slot: Slot| -> Result<Vec<u32>> {
        if on {
            read_u32(device, queue, pool, slot)
        } else {
            Ok(Vec::new())
        }
    };
    Ok(FrameData {
        width: settings.width,
        height: settings.height,
        light_map: settings.light_map,
        radiance: read_vec4(device, queue, pool, Slot::Radiance)?,
        reflect: if settings.reflect {
            read_vec4(device, queue, pool, Slot::Reflect)?
        } else {
            vec![[0.0; 4]; settings.width as usize * settings.height as usize]
        },
        environment: if settings.environment || settings.background {
            read_vec4(device, queue, pool, Slot::Environment)?
        } else {
            vec![[0.0; 4]; settings.width as usize * settings.height as usize]
        },
        traced_tau: if settings.method == crate::model::choices::Method::Trace {
            traced.to_vec()
        } else {
            Vec::new()
        },
        see_through: read_if(settings.sees_through(), Slot::SeeThrough)?,
        view_paths: if settings.sees_through() {
            paths.to_vec()
        } else {
            Vec::new()
        },
        ground: read_if(ground, Slot::Ground)?,
        ground_shadow: read_if(ground, Slot::GroundShadow)?,
        shadow_height: read_u32_if(light_side && !opaque.is_empty(), Slot::ShadowHeight)?
            .into_iter()
            .map(f32::from_bits)
            .collect(),
        opaque_materials: opaque.materials.clone(),
        light_exit_ft: read_if(light_side && ground, Slot::LightExitFt)?,
        light_exit_id: read_u32_if(light_side && ground, Slot::LightExitId)?,
        light_exit_position: read_if(light_side && ground, Slot::LightExitPosition)?,
        camera_position: read_vec4(device, queue, pool, Slot::CameraPosition)?,
        camera_normal: read_vec4(device, queue, pool, Slot::CameraNormal)?,
        camera_id: read_u32(device, queue, pool, Slot::CameraId)?,
        camera_texture: read_u32_if(!opaque.is_empty(), Slot::CameraTexture)?,
        light_irradiance: read_if(light_side, Slot::LightIrradiance)?,
        light_vnm: read_u32_if(light_side, Slot::LightVnm)?,
        light_position: read_if(light_side, Slot::LightPosition)?,
        light_coverage: read_if(light_side, Slot::LightCoverage)?,
        centre_tau: read_vec4(device, queue, pool, Slot::CentreTau)?,
        transmittance: read_vec4(device, queue, pool, Slot::Transmittance)?,
        settings: settings.clone(),
        params: params.clone(),
    })
}
