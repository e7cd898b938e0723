//! The CPU twin of shaders/gather.wgsl: the same taps, weights and formulas in f32, reading the
//! light-pass and camera-pass targets read back from the GPU.

use glam::Vec3;

use super::lookup::LutLookup;
use super::raymarch::raymarch_tau;
use crate::model::choices::Method;
use crate::model::frame_data::FrameData;
use crate::model::gpu_data::GpuGrid;
use crate::model::limits::SENTINEL;
use crate::model::optics::fresnel_transmittance;
use crate::model::raymarch_field::RaymarchVolume;

/// One pixel of the CPU twin: what the gather pass writes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TwinPixel {
    /// Linear radiance, alpha = coverage (`FrameData::radiance`).
    pub radiance: [f32; 4],
    /// Centre tap's tau, alpha 1 where it hit (`FrameData::centre_tau`).
    pub centre_tau: [f32; 4],
    /// Kernel-weighted transmittance, alpha 1 where a tap hit (`FrameData::transmittance`).
    pub transmittance: [f32; 4],
}

/// The gather of `data.settings.method` on the CPU over the targets in `data`: radiance per
/// pixel (alpha = coverage), comparable with `data.radiance` (in a frame of one light).
pub fn gather_twin(bake: &vnm_bake::Bake, data: &FrameData) -> Vec<[f32; 4]> {
    gather_twin_pixels(bake, data)
        .into_iter()
        .map(|p| p.radiance)
        .collect()
}

/// The gather on the CPU with every output of the gather pass.
pub fn gather_twin_pixels(bake: &vnm_bake::Bake, data: &FrameData) -> Vec<TwinPixel> {
    gather_twin_with_table(bake, data, None).0
}

/// [`gather_twin_pixels`] for a light bake: pair lengths from `table` (the renderer's
/// light-space tau table for this frame's light), a missing pair taking the ray-march's
/// tau; also returns the number of such taps (the gather's `tau_fallbacks`).
pub fn gather_twin_with_table(
    bake: &vnm_bake::Bake,
    data: &FrameData,
    table: Option<&crate::tables::tau_table::TauTable>,
) -> (Vec<TwinPixel>, u64) {
    gather_twin_with_cells(bake, data, table, None)
}

/// [`gather_twin_with_table`] with the light cell table of a [`crate::model::choices::Lookup::Cells`] frame
/// (`Renderer::cell_table`), read as `cells_for_pixel` and `cells_mean_sigma` in shaders/gather.wgsl
/// read it; without one such a frame is the smooth lookup's.
pub fn gather_twin_with_cells(
    bake: &vnm_bake::Bake,
    data: &FrameData,
    table: Option<&crate::tables::tau_table::TauTable>,
    cells: Option<&crate::tables::cell_table::CellTable>,
) -> (Vec<TwinPixel>, u64) {
    let fallbacks = std::sync::atomic::AtomicU64::new(0);
    let cells = cells.filter(|_| data.settings.lookup == crate::model::choices::Lookup::Cells);
    let pixels = twin_pixels(bake, data, (table, cells), &fallbacks);
    (pixels, fallbacks.into_inner())
}

fn twin_pixels(
    bake: &vnm_bake::Bake,
    data: &FrameData,
    (table, cells): (
        Option<&crate::tables::tau_table::TauTable>,
        Option<&crate::tables::cell_table::CellTable>,
    ),
    fallbacks: &std::sync::atomic::AtomicU64,
) -> Vec<TwinPixel> {
    let frame = &data.params.frame;
    let media = &data.params.media;
    let camera_pos = frame.camera_position;
    let irradiance = frame.irradiance;
    let method = data.settings.method;
    let taps = super::gather_taps::TapInputs::new(
        frame,
        data.light_map,
        (
            &data.light_vnm,
            &data.light_irradiance,
            &data.light_position,
        ),
    );
    let voxel = bake.grid.voxel_size as f32;
    let grid = GpuGrid::of(bake);
    // The ray-march's volumes, built on the first tap that needs them (`raymarch`, or a pair
    // a light table lacks); a bake whose meshes cannot be sampled marches its labels.
    let volume = std::sync::OnceLock::new();
    let march = |x_in: Vec3, x_out: Vec3| {
        let volume = volume.get_or_init(|| {
            RaymarchVolume::from_bake(bake).unwrap_or_else(|_| RaymarchVolume::from_labels(bake))
        });
        raymarch_tau(&grid, volume, frame.raymarch_steps, media, x_in, x_out)
    };
    let lookup = match table {
        Some(table) => LutLookup::new(bake).with_table(table),
        None => LutLookup::new(bake),
    };
    data.camera_position
        .iter()
        .zip(&data.camera_normal)
        .zip(&data.camera_id)
        .enumerate()
        .map(|(pixel, ((pos, normal), s_out))| {
            if pos[3] <= 0.5 {
                return TwinPixel::default();
            }
            let x_out = Vec3::from_slice(&pos[..3]);
            let medium = (pos[3] + 0.5) as usize - 1;
            let n = Vec3::from_slice(&normal[..3]).normalize_or(Vec3::Y);
            let w_out = (camera_pos - x_out).normalize_or(Vec3::Y);
            let m = media.medium[medium];
            let ft_out = fresnel_transmittance(m.ior, n.dot(w_out));
            let (p, w) = data.params.light.ndc(x_out);
            // The kernel's radius in light NDC at x_out (w = 1 under the orthographic camera).
            let radius = frame.tap_radius_ndc / w;
            let stencil = (method == Method::Vnm && *s_out != SENTINEL)
                .then(|| lookup.stencil(data.settings.lookup, x_out, n, *s_out));
            let cell_pixel = cells
                .filter(|_| stencil.is_some())
                .and_then(|c| Some((c, c.pixel(p, x_out, voxel)?)));
            let mut sum = Vec3::ZERO;
            let mut t_sum = Vec3::ZERO;
            let mut wsum = 0.0f32;
            let mut centre_tau = [0.0f32; 4];
            for k in 0..taps.count() {
                let Some(super::gather_taps::Tap {
                    weight,
                    ft_in,
                    x_in,
                    q_in,
                    s_in,
                }) = taps.tap(p, radius, k)
                else {
                    continue;
                };
                let from_cells = cell_pixel.and_then(|(c, px)| {
                    let sigma = c.mean_sigma(&px, q_in, x_in, voxel, &media.channel_sigma_t)?;
                    Some(sigma * x_in.distance(x_out))
                });
                let tau = match (method, &stencil, from_cells) {
                    (Method::Vnm, Some(_), Some(tau)) => tau,
                    (Method::Vnm, Some(stencil), None) => lookup
                        .try_tau(media, stencil, s_in, (x_in, x_out), m.sigma_t)
                        .unwrap_or_else(|| {
                            fallbacks.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                            march(x_in, x_out)
                        }),
                    (Method::Raymarch, ..) => march(x_in, x_out),
                    // The frame's own traced taus (`FrameData::traced_tau`).
                    (Method::Trace, ..) => data
                        .traced_tau
                        .get(pixel * taps.count() + k)
                        .map_or(Vec3::ZERO, |t| Vec3::from_slice(&t[..3])),
                    (Method::Vnm | Method::Tsm, ..) => m.sigma_t * x_out.distance(x_in),
                };
                let t = (-tau).exp();
                sum += weight * ft_in * data.params.lamp.falloff(x_in) * t;
                t_sum += weight * t;
                wsum += weight;
                if k == 0 {
                    centre_tau = [tau.x, tau.y, tau.z, 1.0];
                }
            }
            if wsum.is_nan() || wsum <= 0.0 {
                return TwinPixel {
                    radiance: [0.0, 0.0, 0.0, 1.0],
                    ..TwinPixel::default()
                };
            }
            let l = irradiance * (ft_out / std::f32::consts::PI) * sum / wsum;
            let t = t_sum / wsum;
            TwinPixel {
                radiance: [l.x, l.y, l.z, 1.0],
                centre_tau,
                transmittance: [t.x, t.y, t.z, 1.0],
            }
        })
        .collect()
}
