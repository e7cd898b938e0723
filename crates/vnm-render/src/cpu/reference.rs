//! The reference: the gather integral converged on the CPU, independent of every GPU target.
//! `x_out` by ray casting from the camera, `x_in` by ray casting from the light plane (both
//! against the exterior triangles, with the GPU's shading normals), a dense kernel of the same
//! shape and radius ([`crate::taps::tap_pattern`] with many taps) and exact tau from the meshes
//! ([`vnm_bake::ExactTracer`], painter's order) instead of the LUT; every ray query goes to one
//! [`vnm_bake::MeshTracer`], built once per image.

use glam::{DVec3, Mat4, Vec3};
use rayon::prelude::*;

use crate::aov::{facing, AovPixel, Aovs};
use crate::error::{RenderError, Result};
use crate::optics::fresnel_transmittance;
use crate::params::{FrameParams, RenderSettings};

/// Taps of the dense kernel by default.
pub const DEFAULT_REFERENCE_TAPS: u32 = 1024;

/// Renders `settings` (method ignored) with a `taps`-tap kernel; radiance per pixel (alpha =
/// coverage), top row first.
pub fn reference(
    bake: &vnm_bake::Bake,
    settings: &RenderSettings,
    taps: u32,
) -> Result<Vec<[f32; 4]>> {
    Ok(reference_aovs(bake, settings, taps)?.radiance_rgba())
}

/// [`reference()`] with every AOV: `x_out` and its normal from the camera ray, the id of the
/// surface voxel containing `x_out`, the exact tau of the centre tap (from the first surface hit
/// along the light ray through `x_out` to `x_out`) and the kernel-weighted transmittance.
pub fn reference_aovs(bake: &vnm_bake::Bake, settings: &RenderSettings, taps: u32) -> Result<Aovs> {
    let params = FrameParams::new(bake, settings)?;
    let tracer = vnm_bake::MeshTracer::from_bake(bake)
        .map_err(|e| RenderError::InvalidBake(e.to_string()))?;
    let channel_of_medium = bake.channel_of_medium();
    let exact = vnm_bake::ExactTracer::new(&tracer, &channel_of_medium);
    let pattern = crate::taps::tap_pattern(taps.max(1));
    let world_from_clip = params.camera.clip_from_world.inverse();
    let world_from_light = params.light.light_from_world.inverse();
    let w_l = params.light.dir.as_dvec3();
    let camera = params.camera.position.as_dvec3();
    let irradiance = Vec3::from(settings.irradiance).as_dvec3();
    let radius_ndc = params.frame.tap_radius_ndc;
    let media = &params.media;
    let channels = bake.lut.channels;
    let (w, h) = (settings.width, settings.height);
    let surface_ids = bake.voxel_surface_ids();
    let surface_id = |p: DVec3| -> f32 {
        bake.grid
            .voxel_of(p)
            .map(|v| surface_ids[bake.grid.linear(v)])
            .filter(|id| *id != crate::SENTINEL)
            .map_or(-1.0, |id| id as f32)
    };
    let unproject =
        |m: &Mat4, x: f32, y: f32, z: f32| m.project_point3(Vec3::new(x, y, z)).as_dvec3();

    let rows: Vec<Vec<AovPixel>> = (0..h)
        .into_par_iter()
        .map_init(
            || (vec![0.0f64; channels], vnm_bake::TraceScratch::default()),
            |(lengths, scratch), y| {
                (0..w)
                    .map(|x| {
                        let ndc_x = (x as f32 + 0.5) / w as f32 * 2.0 - 1.0;
                        let ndc_y = 1.0 - (y as f32 + 0.5) / h as f32 * 2.0;
                        let far = unproject(&world_from_clip, ndc_x, ndc_y, 1.0);
                        let dir = (far - camera).normalize_or(DVec3::Z);
                        let Some(out) = tracer.first_hit(camera, dir) else {
                            return AovPixel::default();
                        };
                        let normal =
                            facing(out.normal.as_vec3(), out.point.as_vec3(), camera.as_vec3());
                        let mut pixel = AovPixel {
                            position: out.point.as_vec3().to_array(),
                            normal: normal.to_array(),
                            mask: 1.0,
                            surface_id: surface_id(out.point),
                            ..AovPixel::default()
                        };
                        let m_out = media.medium[out.medium as usize];
                        let ft_out =
                            fresnel_transmittance(m_out.ior, out.normal.dot(-dir) as f32) as f64;
                        let p = params
                            .light
                            .light_from_world
                            .project_point3(out.point.as_vec3());
                        let mut sum = DVec3::ZERO;
                        let mut t_sum = DVec3::ZERO;
                        let mut wsum = 0.0f64;
                        for (k, tap) in pattern.iter().enumerate() {
                            let q = (p.x + radius_ndc * tap[0], p.y + radius_ndc * tap[1]);
                            let start = unproject(&world_from_light, q.0, q.1, 0.0);
                            let Some(hit) = tracer.first_hit(start, -w_l) else {
                                continue;
                            };
                            let m_in = media.medium[hit.medium as usize];
                            let ft_in =
                                fresnel_transmittance(m_in.ior, hit.normal.dot(w_l) as f32) as f64;
                            lengths.iter_mut().for_each(|l| *l = 0.0);
                            exact.lengths(hit.point, out.point, lengths, scratch);
                            let mut tau = DVec3::ZERO;
                            for (c, l) in lengths.iter().enumerate() {
                                tau += media.channel_sigma_t[c].truncate().as_dvec3() * *l;
                            }
                            let t = (-tau).exp();
                            sum += tap[2] as f64 * ft_in * t;
                            t_sum += tap[2] as f64 * t;
                            wsum += tap[2] as f64;
                            if k == 0 {
                                pixel.centre_tau = tau.as_vec3().to_array();
                            }
                        }
                        if wsum.is_nan() || wsum <= 0.0 {
                            return pixel;
                        }
                        let l = irradiance * (ft_out / std::f64::consts::PI) * sum / wsum;
                        pixel.radiance = l.as_vec3().to_array();
                        pixel.transmittance = (t_sum / wsum).as_vec3().to_array();
                        pixel
                    })
                    .collect()
            },
        )
        .collect();
    Ok(Aovs {
        width: w,
        height: h,
        pixels: rows.into_iter().flatten().collect(),
    })
}
