//! The reference: the gather integral converged on the CPU, independent of every GPU target and,
//! where that is cheap, of what it checks.
//!
//! - `x_out` by ray casting from the camera, `x_in` by ray casting from the light plane, both
//!   against the exterior triangles with the GPU's shading normals, through one
//!   [`vnm_bake::MeshTracer`] built once per image.
//! - Both ends of every path are moved just inside the medium (along the face normal, by
//!   [`PATH_END_INSET_VOXELS`] of a voxel, as the bake does with its endpoints), so a path
//!   between two points of one face runs under it: `tau = sigma_t |x_in - x_out|`, not a tie
//!   decided by rounding.
//! - Exact tau from the meshes ([`vnm_bake::ExactTracer`], painter's order) instead of the LUT.
//! - Its own kernel quadrature ([`super::quadrature::reference_kernel`], a polar Gauss–Legendre
//!   product rule) of the gather's kernel, not the gather's Vogel taps.
//! - [`reference_with_convergence`] also evaluates a rule with a quarter of the taps and reports
//!   the difference ([`Convergence`]).
//! - Opaque surfaces around the object ([`reference_with_opaque`]) hide it where they are
//!   nearer the camera, and a tap whose entry point sees an opaque surface towards the light
//!   gets no light (it still counts in the kernel's weights), by ray casts through their own
//!   [`vnm_bake::MeshTracer`].

use glam::{DVec3, Mat4, Vec3};
use rayon::prelude::*;

use super::quadrature::reference_kernel;
use crate::error::{RenderError, Result};
use crate::model::aov::{facing, AovPixel, Aovs};
use crate::model::optics::fresnel_transmittance;
use crate::model::params::{FrameParams, RenderSettings};

/// Taps of the dense kernel by default.
pub const DEFAULT_REFERENCE_TAPS: u32 = 1024;

pub use crate::model::limits::PATH_END_INSET_VOXELS;

/// How converged a reference image is: its difference from the same image with a quarter of the
/// taps, over the object's pixels. For a converging quadrature this bounds the error of the
/// coarse image and so, conservatively, of the full one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Convergence {
    /// Taps of the reference kernel.
    pub taps: u32,
    /// Taps of the coarse kernel it is compared with.
    pub coarse_taps: u32,
    /// `sqrt(sum |L - L_coarse|^2 / sum |L|^2)` over covered pixels and RGB.
    pub rel_rms_difference: f64,
}

/// Renders `settings` (method ignored) with a `taps`-tap kernel; radiance per pixel (alpha =
/// coverage), top row first. The reference is of the transmission term, the integral the
/// gather approximates (`settings.reflect` is ignored; [`crate::cpu::add_reflection`] adds the
/// surface reflection to its AOVs).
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
    Ok(render(bake, &[], settings, taps, false)?.0)
}

/// [`reference_aovs`] and its [`Convergence`] (`None` for one tap: a delta kernel is its own
/// converged limit). Costs about 1.25 times [`reference_aovs`].
pub fn reference_with_convergence(
    bake: &vnm_bake::Bake,
    settings: &RenderSettings,
    taps: u32,
) -> Result<(Aovs, Option<Convergence>)> {
    render(bake, &[], settings, taps, taps > 1)
}

/// [`reference()`] of the object among `opaque` surfaces (see [`reference_with_opaque`]).
pub fn reference_among(
    bake: &vnm_bake::Bake,
    opaque: &[vnm_bake::OpaqueSurface],
    settings: &RenderSettings,
    taps: u32,
) -> Result<Vec<[f32; 4]>> {
    Ok(render(bake, opaque, settings, taps, false)?
        .0
        .radiance_rgba())
}

/// [`reference_with_convergence`] of the object among `opaque` surfaces (placed by
/// `settings.opaque_offsets`, around the object moved by `settings.object_offset`): they hide it
/// where they are nearer the camera and take the light from the entry points they shadow.
pub fn reference_with_opaque(
    bake: &vnm_bake::Bake,
    opaque: &[vnm_bake::OpaqueSurface],
    settings: &RenderSettings,
    taps: u32,
) -> Result<(Aovs, Option<Convergence>)> {
    render(bake, opaque, settings, taps, taps > 1)
}

/// What the kernel gathered at one pixel.
#[derive(Clone, Copy, Default)]
struct Gathered {
    /// `sum_k w_k Ft_in,k exp(-tau_k)`.
    sum: DVec3,
    /// `sum_k w_k exp(-tau_k)`.
    t_sum: DVec3,
    /// `sum_k w_k` over taps that hit.
    wsum: f64,
}

/// The reference of every light of `settings`: the first light's AOVs, with the radiance and
/// the transmission term summed over the lights (the convergence is the first light's).
fn render(
    bake: &vnm_bake::Bake,
    opaque: &[vnm_bake::OpaqueSurface],
    settings: &RenderSettings,
    taps: u32,
    with_convergence: bool,
) -> Result<(Aovs, Option<Convergence>)> {
    settings.validate(bake)?;
    let first = settings.lit_by(0).unwrap_or_else(|| settings.clone());
    let (mut aovs, convergence) = render_lit(bake, opaque, &[], &first, taps, with_convergence)?;
    for k in 1..settings.lights().count() {
        let Some(lit) = settings.lit_by(k) else {
            break;
        };
        let (more, _) = render_lit(bake, opaque, &[], &lit, taps, false)?;
        for (p, q) in aovs.pixels.iter_mut().zip(&more.pixels) {
            for c in 0..3 {
                p.radiance[c] += q.radiance[c];
                p.transmit[c] += q.transmit[c];
            }
        }
    }
    Ok((aovs, convergence))
}

/// The reference of `settings`' first light alone; the light entering the object has passed
/// through the translucent objects `others` (their exact shadows under the same light).
pub(super) fn render_lit(
    bake: &vnm_bake::Bake,
    opaque: &[vnm_bake::OpaqueSurface],
    others: &[&super::exact_shadow::ExactShadow<'_>],
    settings: &RenderSettings,
    taps: u32,
    with_convergence: bool,
) -> Result<(Aovs, Option<Convergence>)> {
    let params = FrameParams::new(bake, settings)?;
    let tracer = vnm_bake::MeshTracer::from_bake(bake)
        .map_err(|e| RenderError::InvalidBake(e.to_string()))?;
    // The opaque surfaces in the object's bake frame, each placed (turned, moved).
    let object = params.placement;
    let placed: Vec<vnm_bake::Mesh> = opaque
        .iter()
        .zip(settings.surface_placements(opaque.len()))
        .map(|(s, at)| {
            let mut mesh = at.apply(&s.mesh);
            mesh.positions
                .iter_mut()
                .for_each(|p| *p = object.point(*p));
            mesh
        })
        .collect();
    let occluders = (!placed.is_empty())
        .then(|| vnm_bake::MeshTracer::from_surfaces(placed.iter().enumerate()));
    // The opaque surface a ray from `p` (pushed a thousandth of a voxel along `dir`) meets
    // first, nearer than `limit` when given.
    let opaque_hit = |p: DVec3, dir: DVec3, limit: Option<f64>| -> Option<vnm_bake::Hit> {
        occluders
            .as_ref()?
            .first_hit(p + dir * (1e-3 * bake.grid.voxel_size), dir)
            .filter(|hit| limit.is_none_or(|l| hit.t < l))
    };
    // Each other object's frame from this one's.
    let other_from_here: Vec<glam::DMat4> = others
        .iter()
        .map(|o| {
            (o.placement().object_from_scene() * params.placement.scene_from_object()).as_dmat4()
        })
        .collect();
    let channel_of_medium = bake.channel_of_medium();
    // Open meshes: the bake's rule (winding-number lattice at the voxel corners, exact tree
    // where it cannot tell); nothing is built for closed ones.
    let exact = vnm_bake::ExactTracer::bake_rule(&tracer, &channel_of_medium, &bake.grid);
    let kernel = reference_kernel(taps);
    let coarse_taps = (taps / 4).max(2);
    let coarse = with_convergence.then(|| reference_kernel(coarse_taps));
    let world_from_clip = params.camera.clip_from_world.inverse();
    let world_from_light = params.light.light_from_world.inverse();
    let lamp = params.lamp;
    let lamp_at = lamp.position().map(|p| p.as_dvec3());
    let camera = params.camera.position.as_dvec3();
    let irradiance = Vec3::from(settings.irradiance).as_dvec3();
    let radius_ndc = params.frame.tap_radius_ndc as f64;
    let media = &params.media;
    let channels = bake.lut.channels;
    let inset = bake.grid.voxel_size * PATH_END_INSET_VOXELS;
    let (w, h) = (settings.width, settings.height);
    let surface_ids = bake.voxel_surface_ids();
    let surface_id = |p: DVec3| -> f32 {
        bake.grid
            .voxel_of(p)
            .map(|v| surface_ids[bake.grid.linear(v)])
            .filter(|id| *id != crate::model::limits::SENTINEL)
            .map_or(-1.0, |id| id as f32)
    };
    let unproject = |m: &Mat4, x: f64, y: f64, z: f64| {
        m.project_point3(Vec3::new(x as f32, y as f32, z as f32))
            .as_dvec3()
    };
    // `hit` moved just inside its triangle, away from the side the ray came from.
    let inside = |hit: &vnm_bake::Hit, ray_dir: DVec3| -> DVec3 {
        let ([a, b, c], _) = tracer.triangle(hit.triangle);
        let n = (b - a).cross(c - a).normalize_or_zero();
        let towards_ray = if n.dot(ray_dir) > 0.0 { -n } else { n };
        hit.point - towards_ray * inset
    };

    let rows: Vec<Vec<(AovPixel, Option<[f32; 3]>)>> = (0..h)
        .into_par_iter()
        .map_init(
            || {
                let other_lengths: Vec<Vec<f64>> = others.iter().map(|o| o.lengths()).collect();
                (
                    vec![0.0f64; channels],
                    vnm_bake::TraceScratch::default(),
                    other_lengths,
                )
            },
            |(lengths, scratch, other_lengths), y| {
                // Optical thickness along the light ray through light NDC `q` (from its entry
                // to `x_out`), and Ft at the entry times the light's falloff there and the
                // other objects' shadows, or `None` where the light ray misses.
                let mut tau_from = |q: (f64, f64), x_out: DVec3| -> Option<(DVec3, DVec3)> {
                    let near = unproject(&world_from_light, q.0, q.1, 0.0);
                    // From the light plane, or from a point or spot light through it.
                    let (start, w_l) = match lamp_at {
                        None => (near, lamp.towards(Vec3::ZERO).as_dvec3()),
                        Some(at) => (at, (at - near).normalize_or(DVec3::Y)),
                    };
                    let hit = tracer.first_hit(start, -w_l)?;
                    let m_in = media.medium[hit.medium as usize];
                    let reach = lamp_at.map(|_| hit.t);
                    let mut ft_in = if opaque_hit(hit.point, w_l, reach).is_some() {
                        DVec3::ZERO
                    } else {
                        DVec3::splat(
                            fresnel_transmittance(m_in.ior, hit.normal.dot(w_l) as f32) as f64
                                * lamp.falloff(hit.point.as_vec3()) as f64,
                        )
                    };
                    for ((other, from_here), l) in others
                        .iter()
                        .zip(&other_from_here)
                        .zip(other_lengths.iter_mut())
                    {
                        if ft_in != DVec3::ZERO {
                            let p = from_here.transform_point3(hit.point);
                            ft_in *= other.transmittance(p, l, scratch);
                        }
                    }
                    lengths.iter_mut().for_each(|l| *l = 0.0);
                    exact.lengths(inside(&hit, -w_l), x_out, lengths, scratch);
                    let mut tau = DVec3::ZERO;
                    for (c, l) in lengths.iter().enumerate() {
                        tau += media.channel_sigma_t[c].truncate().as_dvec3() * *l;
                    }
                    Some((tau, ft_in))
                };
                (0..w)
                    .map(|x| {
                        let ndc_x = (x as f64 + 0.5) / w as f64 * 2.0 - 1.0;
                        let ndc_y = 1.0 - (y as f64 + 0.5) / h as f64 * 2.0;
                        let far = unproject(&world_from_clip, ndc_x, ndc_y, 1.0);
                        let dir = (far - camera).normalize_or(DVec3::Z);
                        let out = tracer.first_hit(camera, dir);
                        if let Some(hit) = opaque_hit(camera, dir, out.as_ref().map(|o| o.t)) {
                            let pixel = AovPixel {
                                object_id: 1.0 + hit.medium as f32,
                                ..AovPixel::default()
                            };
                            return (pixel, None);
                        }
                        let Some(out) = out else {
                            return (AovPixel::default(), None);
                        };
                        let x_out = inside(&out, dir);
                        let normal =
                            facing(out.normal.as_vec3(), out.point.as_vec3(), camera.as_vec3());
                        let mut pixel = AovPixel {
                            position: out.point.as_vec3().to_array(),
                            normal: normal.to_array(),
                            mask: 1.0,
                            surface_id: surface_id(out.point),
                            medium: Some(out.medium),
                            object_id: 0.0,
                            view_dir: (-dir).as_vec3().to_array(),
                            ..AovPixel::default()
                        };
                        let m_out = media.medium[out.medium as usize];
                        let ft_out =
                            fresnel_transmittance(m_out.ior, out.normal.dot(-dir) as f32) as f64;
                        let (p, w) = params.light.ndc(out.point.as_vec3());
                        let p = p.as_dvec2();
                        // The kernel's radius at x_out (w = 1 under the orthographic camera).
                        let radius_ndc = radius_ndc / w as f64;
                        if let Some((tau, _)) = tau_from((p.x, p.y), x_out) {
                            pixel.centre_tau = tau.as_vec3().to_array();
                        }
                        let mut gather = |kernel: &[[f64; 3]]| -> Gathered {
                            let mut g = Gathered::default();
                            for tap in kernel {
                                let q = (p.x + radius_ndc * tap[0], p.y + radius_ndc * tap[1]);
                                let Some((tau, ft_in)) = tau_from(q, x_out) else {
                                    continue;
                                };
                                let t = (-tau).exp();
                                g.sum += tap[2] * ft_in * t;
                                g.t_sum += tap[2] * t;
                                g.wsum += tap[2];
                            }
                            g
                        };
                        let radiance = |g: &Gathered| -> Option<DVec3> {
                            (g.wsum > 0.0).then(|| {
                                irradiance * (ft_out / std::f64::consts::PI) * g.sum / g.wsum
                            })
                        };
                        let g = gather(&kernel);
                        let coarse_radiance = coarse.as_ref().map(|k| {
                            radiance(&gather(k))
                                .unwrap_or(DVec3::ZERO)
                                .as_vec3()
                                .to_array()
                        });
                        if let Some(l) = radiance(&g) {
                            pixel.radiance = l.as_vec3().to_array();
                            pixel.transmit = pixel.radiance;
                            pixel.transmittance = (g.t_sum / g.wsum).as_vec3().to_array();
                        }
                        (pixel, coarse_radiance)
                    })
                    .collect()
            },
        )
        .collect();
    let (pixels, coarse_pixels): (Vec<AovPixel>, Vec<Option<[f32; 3]>>) =
        rows.into_iter().flatten().unzip();
    let convergence = with_convergence.then(|| {
        let (mut diff, mut norm) = (0.0f64, 0.0f64);
        for (p, c) in pixels.iter().zip(&coarse_pixels) {
            if let (true, Some(c)) = (p.mask > 0.5, c) {
                for (l, lc) in p.radiance.iter().zip(c) {
                    diff += (*l as f64 - *lc as f64).powi(2);
                    norm += (*l as f64).powi(2);
                }
            }
        }
        Convergence {
            taps: kernel.len() as u32,
            coarse_taps: coarse.as_ref().map_or(0, |k| k.len() as u32),
            rel_rms_difference: if norm > 0.0 {
                (diff / norm).sqrt()
            } else {
                0.0
            },
        }
    });
    Ok((
        Aovs {
            width: w,
            height: h,
            pixels,
        },
        convergence,
    ))
}
