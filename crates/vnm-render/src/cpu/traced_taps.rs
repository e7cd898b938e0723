//! `trace`'s tau: every gather tap's tau traced exactly through the meshes on the CPU, every
//! frame, from the light and camera maps the GPU rendered (what a ray-tracing renderer would do
//! per tap; the honest upper baseline of `vnm`, whose tau comes from the baked table). The taps
//! are the gather's own ([`super::gather_taps`]); each path runs from `x_in`, moved
//! [`PATH_END_INSET_VOXELS`] along the light into the object, to `x_out`, moved as far along the
//! camera ray, through the bake's exact tracer (painter's order; the bake's inside rule for open
//! meshes), as the reference's paths do.

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use super::gather_taps::TapInputs;
use crate::model::params::FrameParams;

use crate::model::limits::PATH_END_INSET_VOXELS;

/// The light and camera maps a `trace` frame reads back.
pub struct TapMaps<'a> {
    /// Camera G-buffer positions (w = 1 + medium on the object).
    pub camera_position: &'a [[f32; 4]],
    /// The light map's side.
    pub light_map: u32,
    /// The VNM.
    pub light_vnm: &'a [u32],
    /// The irradiance map (alpha Ft).
    pub light_irradiance: &'a [[f32; 4]],
    /// The light map's positions.
    pub light_position: &'a [[f32; 4]],
}

/// Per pixel (row-major) and tap (`params.frame.tap_count` per pixel), the tau traced from the
/// tap's `x_in` to the pixel's `x_out` (rgb; 0 where the tap or the pixel misses), through
/// `tracer`, the bake's own (`vnm_bake::MeshTracer::from_bake`).
pub fn traced_taps(
    bake: &vnm_bake::Bake,
    tracer: &vnm_bake::MeshTracer,
    params: &FrameParams,
    maps: &TapMaps<'_>,
) -> Vec<[f32; 4]> {
    let frame = &params.frame;
    let taps = TapInputs::new(
        frame,
        maps.light_map,
        (maps.light_vnm, maps.light_irradiance, maps.light_position),
    );
    let count = taps.count();
    let channel_of_medium = bake.channel_of_medium();
    let exact = vnm_bake::ExactTracer::bake_rule(tracer, &channel_of_medium, &bake.grid);
    let inset = PATH_END_INSET_VOXELS * bake.grid.voxel_size;
    let camera = frame.camera_position.as_dvec3();
    let channel_sigma = &params.media.channel_sigma_t;
    let channels = bake.lut.channels;
    maps.camera_position
        .par_iter()
        .map_init(
            || (vec![0.0f64; channels], vnm_bake::TraceScratch::default()),
            |(lengths, scratch), pos| {
                let mut out = vec![[0.0f32; 4]; count];
                if pos[3] <= 0.5 {
                    return out;
                }
                let x_out = Vec3::from_slice(&pos[..3]);
                let (p, w) = params.light.ndc(x_out);
                let radius = frame.tap_radius_ndc / w;
                let into_out = (x_out.as_dvec3() - camera).normalize_or(DVec3::Z);
                let b = x_out.as_dvec3() + into_out * inset;
                for (k, entry) in out.iter_mut().enumerate() {
                    let Some(tap) = taps.tap(p, radius, k) else {
                        continue;
                    };
                    let into_in = -params.lamp.towards(tap.x_in).as_dvec3();
                    let a = tap.x_in.as_dvec3() + into_in * inset;
                    lengths.iter_mut().for_each(|l| *l = 0.0);
                    exact.lengths(a, b, lengths, scratch);
                    let mut tau = Vec3::ZERO;
                    for (c, l) in lengths.iter().enumerate() {
                        tau += channel_sigma[c].truncate() * *l as f32;
                    }
                    *entry = tau.extend(1.0).to_array();
                }
                out
            },
        )
        .flatten()
        .collect()
}
