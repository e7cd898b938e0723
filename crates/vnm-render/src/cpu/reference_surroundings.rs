//! What the reference shows around the object: the opaque surfaces lit exactly and the
//! background, what [`crate::FrameData::background`] gives of a GPU frame.

use glam::{DVec3, Mat4, Vec3};
use rayon::prelude::*;

use super::exact_shadow::{shadow_tracer, ExactShadow};
use crate::error::{RenderError, Result};
use crate::model::aov::facing;
use crate::model::env_prefilter::{opaque_environment, PrefilteredEnv};
use crate::model::params::{FrameParams, RenderSettings};

/// Per pixel of the frame of `settings`, what lies around the object (rgb, alpha its weight
/// over the flat background; 0 on the object's pixels):
/// - an opaque surface of `opaque` (placed as `settings` places them) the camera ray meets
///   nearer than the object: glTF's metallic-roughness BRDF under every light of `settings`,
///   times the light's falloff, the object's exact coloured shadow ([`super::exact_shadows`]) and
///   the opaque surfaces' own shadow (a ray towards the light through them), plus the
///   environment's diffuse light (`c_diff` times its radiance straight up, as the ground pass)
///   and, with `settings.environment`, the surface's lobe's reflection of `env`; alpha 1;
/// - elsewhere, with `settings.background`, the environment along the ray (alpha 1), else 0.
///
/// The environment takes `env` (none: no ambient, no reflection, no background).
pub fn reference_surroundings(
    bake: &vnm_bake::Bake,
    opaque: &[vnm_bake::OpaqueSurface],
    settings: &RenderSettings,
    env: Option<&PrefilteredEnv>,
) -> Result<Vec<[f32; 4]>> {
    reference_surroundings_of(&[(bake, settings)], opaque, env)
}

/// [`reference_surroundings`] of a scene of several translucent objects (each its bake and its
/// settings; they share the camera and the lights, the first's): an opaque surface is hidden
/// by any object nearer the camera and takes every object's exact coloured shadow.
pub fn reference_surroundings_of(
    objects: &[(&vnm_bake::Bake, &RenderSettings)],
    opaque: &[vnm_bake::OpaqueSurface],
    env: Option<&PrefilteredEnv>,
) -> Result<Vec<[f32; 4]>> {
    surroundings(objects, opaque, env, None)
}

/// What the see-through paths of the first object meet behind it: per pixel with a ray in
/// `rays` (where its path leaves the object, and which way, in the first object's bake frame),
/// the opaque surface the ray meets first, shaded as [`reference_surroundings_of`] shades one
/// without the environment's reflection (the see-through term adds it: what the GPU's ground
/// pass gives along the paths), alpha 1; 0 where the ray meets none and off the rays (nothing
/// else is shaded).
pub(crate) fn reference_behind_paths(
    objects: &[(&vnm_bake::Bake, &RenderSettings)],
    opaque: &[vnm_bake::OpaqueSurface],
    env: Option<&PrefilteredEnv>,
    rays: &[Option<(DVec3, DVec3)>],
) -> Result<Vec<[f32; 4]>> {
    surroundings(objects, opaque, env, Some(rays))
}

fn surroundings(
    objects: &[(&vnm_bake::Bake, &RenderSettings)],
    opaque: &[vnm_bake::OpaqueSurface],
    env: Option<&PrefilteredEnv>,
    rays: Option<&[Option<(DVec3, DVec3)>]>,
) -> Result<Vec<[f32; 4]>> {
    let Some(&(bake, settings)) = objects.first() else {
        return Err(RenderError::InvalidSettings(
            "the surroundings of no translucent object".into(),
        ));
    };
    settings.validate(bake)?;
    let params = FrameParams::new(bake, settings)?;
    let placements = settings.surface_placements(opaque.len());
    let geometry = settings.placed_opaque(opaque, bake, &params.placement)?;
    let placed: Vec<vnm_bake::Mesh> = opaque
        .iter()
        .zip(&placements)
        .map(|(s, at)| {
            let mut mesh = at.apply(&s.mesh);
            mesh.positions
                .iter_mut()
                .for_each(|p| *p = params.placement.point(*p));
            mesh.normals
                .iter_mut()
                .for_each(|n| *n = params.placement.direction(*n));
            mesh
        })
        .collect();
    let occluders = (!placed.is_empty())
        .then(|| vnm_bake::MeshTracer::from_surfaces(placed.iter().enumerate()));
    let tracers = objects
        .iter()
        .map(|(b, _)| shadow_tracer(b))
        .collect::<Result<Vec<_>>>()?;
    // Each object's frame from the first's.
    let from_first: Vec<glam::DMat4> = objects
        .iter()
        .map(|(b, s)| {
            let placement = FrameParams::new(b, s)?.placement;
            Ok((placement.object_from_scene() * params.placement.scene_from_object()).as_dmat4())
        })
        .collect::<Result<_>>()?;
    // Per light, each object's parameters lit by it (the first's lights for all).
    let lights = settings.lights().count();
    let lit: Vec<Vec<FrameParams>> = (0..lights)
        .map(|k| {
            objects
                .iter()
                .map(|(b, s)| {
                    let s = s.lit_as_by(settings, k).ok_or_else(|| {
                        RenderError::InvalidSettings(format!("no light {k} in the settings"))
                    })?;
                    FrameParams::new(b, &s)
                })
                .collect::<Result<Vec<_>>>()
        })
        .collect::<Result<_>>()?;
    // shadows[k][j]: object j's exact shadow under light k.
    let shadows: Vec<Vec<ExactShadow<'_>>> = lit
        .iter()
        .map(|per_object| {
            per_object
                .iter()
                .zip(objects.iter().zip(&tracers))
                .map(|(p, ((b, _), (tracer, channels)))| ExactShadow::new(b, (tracer, channels), p))
                .collect()
        })
        .collect();
    let strengths: Vec<Vec3> = settings.lights().map(|(_, s)| Vec3::from(s)).collect();
    // The ground pass's ambient: with the environment or the background shown.
    let ambient = match env {
        Some(e) if settings.environment || settings.background => {
            e.diffuse(Vec3::Y) * settings.env_intensity
        }
        _ => Vec3::ZERO,
    };
    let camera = params.camera.position.as_dvec3();
    let world_from_clip: Mat4 = params.camera.clip_from_world.inverse();
    let (w, h) = (settings.width, settings.height);
    let voxel = bake.grid.voxel_size;
    // An opaque surface hit seen from `eye`: the BRDF under every light with the shadows, the
    // ambient, and with `reflects` the lobe's reflection of the environment.
    let shade = |hit: &vnm_bake::Hit,
                 eye: DVec3,
                 reflects: bool,
                 lengths: &mut [Vec<f64>],
                 scratch: &mut vnm_bake::TraceScratch|
     -> Vec3 {
        let m = &geometry.materials[hit.medium as usize].textured(geometry.texture_at(hit));
        let p = hit.point.as_vec3();
        let n = facing(hit.normal.as_vec3(), p, eye.as_vec3());
        let v = eye.as_vec3() - p;
        let mut l = (1.0 - m.metallic) * m.base_color * ambient;
        for ((light, shadows), strength) in lit.iter().zip(&shadows).zip(&strengths) {
            let lamp = light[0].lamp;
            let towards = lamp.towards(p).as_dvec3();
            // The opaque surfaces' own shadow: a ray towards the light.
            let start = hit.point + hit.normal * (1e-3 * voxel);
            let reach = lamp.position().map(|q| q.as_dvec3().distance(start));
            let blocked = occluders.as_ref().is_some_and(|o| {
                o.first_hit(start, towards)
                    .is_some_and(|b| reach.is_none_or(|r| b.t < r))
            });
            if blocked {
                continue;
            }
            let mut t = Vec3::ONE;
            for ((shadow, m), l) in shadows.iter().zip(&from_first).zip(lengths.iter_mut()) {
                let q = m.transform_point3(hit.point);
                t *= shadow.transmittance(q, l, scratch).as_vec3();
            }
            l += crate::model::specular::opaque_reflectance(n, v, towards.as_vec3(), m)
                * *strength
                * lamp.falloff(p)
                * t;
        }
        if let (Some(e), true) = (env, settings.environment && reflects) {
            l += opaque_environment(e, n, v, m, params.env_from_object) * settings.env_intensity;
        }
        l
    };
    let rows: Vec<Vec<[f32; 4]>> = (0..h)
        .into_par_iter()
        .map_init(
            || {
                let lengths: Vec<Vec<f64>> = shadows[0].iter().map(|s| s.lengths()).collect();
                (lengths, vnm_bake::TraceScratch::default())
            },
            |(lengths, scratch), y| {
                (0..w)
                    .map(|x| {
                        // Along a see-through path: what it meets behind the object.
                        if let Some(rays) = rays {
                            let Some(&Some((from, dir))) = rays.get((y * w + x) as usize) else {
                                return [0.0; 4];
                            };
                            let hit = occluders
                                .as_ref()
                                .and_then(|o| o.first_hit(from + dir * (1e-3 * voxel), dir));
                            return match hit {
                                Some(hit) => shade(&hit, from, false, lengths, scratch)
                                    .extend(1.0)
                                    .to_array(),
                                None => [0.0; 4],
                            };
                        }
                        let ndc_x = (x as f32 + 0.5) / w as f32 * 2.0 - 1.0;
                        let ndc_y = 1.0 - (y as f32 + 0.5) / h as f32 * 2.0;
                        let far = world_from_clip
                            .project_point3(Vec3::new(ndc_x, ndc_y, 1.0))
                            .as_dvec3();
                        let dir = (far - camera).normalize_or(DVec3::Z);
                        // The nearest object along the ray (the frames are rigid: one t).
                        let on_object = tracers
                            .iter()
                            .zip(&from_first)
                            .filter_map(|((tracer, _), m)| {
                                let at = m.transform_point3(camera);
                                tracer.first_hit(at, m.transform_vector3(dir)).map(|h| h.t)
                            })
                            .reduce(f64::min);
                        let hit = occluders.as_ref().and_then(|o| {
                            o.first_hit(camera, dir)
                                .filter(|hit| on_object.is_none_or(|t| hit.t < t))
                        });
                        let Some(hit) = hit else {
                            if on_object.is_some() {
                                return [0.0; 4];
                            }
                            return match env {
                                Some(e) if settings.background => {
                                    let d = params.env_from_object * dir.as_vec3();
                                    (e.sky.sample(d) * settings.env_intensity)
                                        .extend(1.0)
                                        .to_array()
                                }
                                _ => [0.0; 4],
                            };
                        };
                        shade(&hit, camera, true, lengths, scratch)
                            .extend(1.0)
                            .to_array()
                    })
                    .collect()
            },
        )
        .collect();
    Ok(rows.into_iter().flatten().collect())
}
