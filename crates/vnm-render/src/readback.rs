//! Copies the targets of a frame back to the CPU (for the CPU twins, tests and file output).

use crate::error::{RenderError, Result};
use crate::graph::{Slot, TargetPool};
use crate::params::{FrameParams, RenderSettings};

/// Every target of one frame, row-major, top row first.
#[derive(Clone, Debug)]
pub struct FrameData {
    /// Output width.
    pub width: u32,
    /// Output height.
    pub height: u32,
    /// Light-map side.
    pub light_map: u32,
    /// Linear radiance of the transmission term (the gather), alpha = coverage. The radiance
    /// shown and written is [`FrameData::shaded`].
    pub radiance: Vec<[f32; 4]>,
    /// Surface reflection of the light (the reflect pass), alpha 1 on the object; all zero when
    /// the frame was rendered without reflection (`RenderSettings::reflect` off).
    pub reflect: Vec<[f32; 4]>,
    /// The environment pass: its reflection on object pixels (alpha 1), the background on the
    /// others (alpha 0); all zero when the frame had neither (`RenderSettings::environment`,
    /// `RenderSettings::background` off).
    pub environment: Vec<[f32; 4]>,
    /// The ground (rgb radiance, alpha its weight over the background) and its shadow
    /// transmittance (rgb, alpha 1 on the plane); empty when the frame had no ground.
    pub ground: Vec<[f32; 4]>,
    /// See [`FrameData::ground`].
    pub ground_shadow: Vec<[f32; 4]>,
    /// Light-exit map (Ft, surface id, position; empty when the frame had no ground).
    pub light_exit_ft: Vec<[f32; 4]>,
    /// See [`FrameData::light_exit_ft`].
    pub light_exit_id: Vec<u32>,
    /// See [`FrameData::light_exit_ft`].
    pub light_exit_position: Vec<[f32; 4]>,
    /// Camera G-buffer: world position, w = 1 + medium (0 = background).
    pub camera_position: Vec<[f32; 4]>,
    /// Camera G-buffer: unit normal.
    pub camera_normal: Vec<[f32; 4]>,
    /// Camera G-buffer: surface id `s_out` ([`crate::SENTINEL`] where none).
    pub camera_id: Vec<u32>,
    /// Light map: rgb `E`, alpha `Ft`.
    pub light_irradiance: Vec<[f32; 4]>,
    /// Voxel Number Map.
    pub light_vnm: Vec<u32>,
    /// Light map: world position, w = 1 + medium (0 = no surface).
    pub light_position: Vec<[f32; 4]>,
    /// The coverage map the gather's taps read (side
    /// `tap_coverage::coverage_side(light_map, params.frame.coverage_level)`; see
    /// [`crate::tap_coverage::coverage_map`]).
    pub light_coverage: Vec<[f32; 4]>,
    /// tau of the centre tap (the light ray through `x_out`), alpha 1 where it hit.
    pub centre_tau: Vec<[f32; 4]>,
    /// Kernel-weighted transmittance `sum_k w_k exp(-tau_k) / sum_k w_k`, alpha 1 where a tap hit.
    pub transmittance: Vec<[f32; 4]>,
    /// The settings of the frame.
    pub settings: RenderSettings,
    /// The parameters of the frame.
    pub params: FrameParams,
}

impl FrameData {
    /// The radiance of the frame: reflection of the light + reflection of the environment +
    /// transmission on object pixels (rgb), alpha = the transmission's coverage. Without
    /// reflection and environment it is [`FrameData::radiance`] exactly.
    pub fn shaded(&self) -> Vec<[f32; 4]> {
        self.radiance
            .iter()
            .zip(self.reflect.iter().zip(&self.environment))
            .map(|(t, (r, e))| {
                if t[3] > 0.5 {
                    [
                        t[0] + r[0] + e[0],
                        t[1] + r[1] + e[1],
                        t[2] + r[2] + e[2],
                        t[3],
                    ]
                } else {
                    *t
                }
            })
            .collect()
    }

    /// What lies behind the object on every pixel it does not cover, as
    /// [`crate::tonemap::to_srgb8_over`] takes it: rgb radiance (the ground over the
    /// environment) and alpha its weight over the flat background (1 with the environment, the
    /// ground's weight without); 0 on covered pixels. `None` when the frame shows neither
    /// (`RenderSettings::background`, `RenderSettings::ground` off).
    pub fn background(&self) -> Option<Vec<[f32; 4]>> {
        let s = &self.settings;
        if !(s.background || s.ground) {
            return None;
        }
        let none = [0.0f32; 4];
        Some(
            (0..self.radiance.len())
                .map(|i| {
                    if self.radiance[i][3] > 0.5 {
                        return none;
                    }
                    let g = self.ground.get(i).copied().unwrap_or(none);
                    if s.background {
                        let e = self.environment[i];
                        let mix = |c: usize| e[c] + (g[c] - e[c]) * g[3];
                        [mix(0), mix(1), mix(2), 1.0]
                    } else {
                        g
                    }
                })
                .collect(),
        )
    }
}

fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    texel_bytes: u32,
) -> Result<Vec<u8>> {
    let (w, h) = (texture.width(), texture.height());
    let row = w * texel_bytes;
    let padded =
        row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let bytes = crate::gpu_util::read_back(
        device,
        queue,
        "readback",
        padded as u64 * h as u64,
        |encoder, buffer| {
            encoder.copy_texture_to_buffer(
                texture.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(padded),
                        rows_per_image: Some(h),
                    },
                },
                texture.size(),
            );
        },
    )?;
    let mut out = Vec::with_capacity((row * h) as usize);
    for y in 0..h as usize {
        out.extend_from_slice(&bytes[y * padded as usize..y * padded as usize + row as usize]);
    }
    Ok(out)
}

/// Reads an Rgba32Float or Rgba16Float target as f32.
fn read_vec4(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    pool: &TargetPool,
    slot: Slot,
) -> Result<Vec<[f32; 4]>> {
    let texture = &pool.get(slot)?.texture;
    match texture.format() {
        wgpu::TextureFormat::Rgba32Float => {
            let bytes = read_texture(device, queue, texture, 16)?;
            Ok(bytemuck::pod_collect_to_vec(&bytes))
        }
        wgpu::TextureFormat::Rgba16Float => {
            let bytes = read_texture(device, queue, texture, 8)?;
            let halves: Vec<half::f16> = bytemuck::pod_collect_to_vec(&bytes);
            Ok(halves
                .chunks_exact(4)
                .map(|c| [0, 1, 2, 3].map(|k| c[k].to_f32()))
                .collect())
        }
        f => Err(RenderError::Gpu(format!(
            "{slot:?}: cannot read back {f:?}"
        ))),
    }
}

pub(crate) fn read_u32(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    pool: &TargetPool,
    slot: Slot,
) -> Result<Vec<u32>> {
    read_u32_texture(device, queue, &pool.get(slot)?.texture)
}

/// The texels of a 32-bit single-channel texture (e.g. a copy of the VNM light map), row-major
/// from the top.
pub(crate) fn read_u32_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Result<Vec<u32>> {
    let bytes = read_texture(device, queue, texture, 4)?;
    Ok(bytemuck::pod_collect_to_vec(&bytes))
}

pub(crate) fn read_frame(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    pool: &TargetPool,
    settings: &RenderSettings,
    params: &FrameParams,
) -> Result<FrameData> {
    let read_if = |on: bool, slot: Slot| -> Result<Vec<[f32; 4]>> {
        if on {
            read_vec4(device, queue, pool, slot)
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
        ground: read_if(settings.ground, Slot::Ground)?,
        ground_shadow: read_if(settings.ground, Slot::GroundShadow)?,
        light_exit_ft: read_if(settings.ground, Slot::LightExitFt)?,
        light_exit_id: if settings.ground {
            read_u32(device, queue, pool, Slot::LightExitId)?
        } else {
            Vec::new()
        },
        light_exit_position: read_if(settings.ground, Slot::LightExitPosition)?,
        camera_position: read_vec4(device, queue, pool, Slot::CameraPosition)?,
        camera_normal: read_vec4(device, queue, pool, Slot::CameraNormal)?,
        camera_id: read_u32(device, queue, pool, Slot::CameraId)?,
        light_irradiance: read_vec4(device, queue, pool, Slot::LightIrradiance)?,
        light_vnm: read_u32(device, queue, pool, Slot::LightVnm)?,
        light_position: read_vec4(device, queue, pool, Slot::LightPosition)?,
        light_coverage: read_vec4(device, queue, pool, Slot::LightCoverage)?,
        centre_tau: read_vec4(device, queue, pool, Slot::CentreTau)?,
        transmittance: read_vec4(device, queue, pool, Slot::Transmittance)?,
        settings: settings.clone(),
        params: params.clone(),
    })
}
