//! The reference of a scene of several translucent objects ([`crate::objects`]): each object's
//! converged transmission term ([`super::reference_with_opaque`]'s integral) with the light
//! entering it taken through the other objects exactly ([`super::exact_shadow`]), summed over
//! the lights, and per pixel the nearest object's.

use glam::Vec3;

use super::exact_shadow::{shadow_tracer, ExactShadow};
use crate::error::{RenderError, Result};
use crate::model::aov::{Aovs, SceneImage};
use crate::model::params::{FrameParams, RenderSettings};

/// The reference image of `objects` (each its bake and its settings, which share the camera:
/// set `camera_pose`, as [`crate::ObjectsRenderer`] does) among `opaque` surfaces, with a
/// `taps`-tap kernel: positions and normals in the scene's frame, `object_id` the object's
/// index (the opaque surfaces' after the objects; from 0 where the one bake is
/// [`vnm_bake::Bake::empty`]), the transmission term only.
pub fn reference_objects(
    objects: &[(&vnm_bake::Bake, &RenderSettings)],
    opaque: &[vnm_bake::OpaqueSurface],
    taps: u32,
) -> Result<Aovs> {
    compose(&transmission_images(objects, opaque, taps)?, objects)
}

/// The reference of a scene of several objects as `vnm render --method reference` shows it:
/// [`reference_objects`]' transmission, each object's reflection of every light
/// ([`super::add_reflection`], with `settings.reflect`) and of the environment
/// ([`super::add_environment`], with `settings.environment` and `env`) and its see-through
/// term ([`super::add_see_through`]), per pixel the nearest object's; behind them
/// [`super::reference_surroundings_of`]. A highlight does not take the other objects' shadows.
pub fn reference_scene(
    objects: &[(&vnm_bake::Bake, &RenderSettings)],
    opaque: &[vnm_bake::OpaqueSurface],
    taps: u32,
    env: Option<&crate::model::env_prefilter::PrefilteredEnv>,
) -> Result<SceneImage> {
    let mut images = transmission_images(objects, opaque, taps)?;
    for (image, (bake, settings)) in images.iter_mut().zip(objects) {
        let s = settings.lit_as(objects[0].1);
        if s.reflect {
            for k in 0..s.lights().count() {
                let Some(lit) = s.lit_by(k) else {
                    break;
                };
                super::reflect::add_reflection(image, bake, &FrameParams::new(bake, &lit)?)?;
            }
        }
        if let (Some(env), true) = (env, s.environment) {
            super::environment::add_environment(image, env, &s, &FrameParams::new(bake, &s)?);
        }
        super::see_through::add_see_through(image, bake, &s, opaque, env)?;
    }
    Ok(SceneImage {
        aovs: compose(&images, objects)?,
        background: Some(super::reference_surroundings::reference_surroundings_of(
            objects, opaque, env,
        )?),
    })
}

/// Each object's converged transmission term in its own frame, summed over the lights, the
/// light entering it traced through the others.
fn transmission_images(
    objects: &[(&vnm_bake::Bake, &RenderSettings)],
    opaque: &[vnm_bake::OpaqueSurface],
    taps: u32,
) -> Result<Vec<Aovs>> {
    let Some((_, first)) = objects.first() else {
        return Err(RenderError::InvalidSettings(
            "a reference of no translucent object".into(),
        ));
    };
    let tracers = objects
        .iter()
        .map(|(bake, _)| shadow_tracer(bake))
        .collect::<Result<Vec<_>>>()?;
    let mut images: Vec<Option<Aovs>> = vec![None; objects.len()];
    for light in 0..first.lights().count() {
        let lit: Vec<RenderSettings> = objects
            .iter()
            .map(|(_, s)| {
                s.lit_as_by(first, light).ok_or_else(|| {
                    RenderError::InvalidSettings(format!("no light {light} in the settings"))
                })
            })
            .collect::<Result<_>>()?;
        let params = objects
            .iter()
            .zip(&lit)
            .map(|((bake, _), s)| FrameParams::new(bake, s))
            .collect::<Result<Vec<_>>>()?;
        let shadows: Vec<ExactShadow<'_>> = objects
            .iter()
            .zip(&tracers)
            .zip(&params)
            .map(|(((bake, _), (tracer, channels)), p)| {
                ExactShadow::new(bake, (tracer, channels), p)
            })
            .collect();
        for (k, (bake, _)) in objects.iter().enumerate() {
            let others: Vec<&ExactShadow<'_>> = shadows
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != k)
                .map(|(_, s)| s)
                .collect();
            let (aovs, _) =
                super::reference::render_lit(bake, opaque, &others, &lit[k], taps, false)?;
            match &mut images[k] {
                None => images[k] = Some(aovs),
                Some(sum) => {
                    for (p, q) in sum.pixels.iter_mut().zip(&aovs.pixels) {
                        for c in 0..3 {
                            p.radiance[c] += q.radiance[c];
                            p.transmit[c] += q.transmit[c];
                        }
                    }
                }
            }
        }
    }
    Ok(images.into_iter().flatten().collect())
}

/// Per pixel the nearest object's of `images` (each in its object's frame), in the scene's
/// frame.
fn compose(images: &[Aovs], objects: &[(&vnm_bake::Bake, &RenderSettings)]) -> Result<Aovs> {
    let (Some(first_image), Some((_, first))) = (images.first(), objects.first()) else {
        return Err(RenderError::InvalidSettings(
            "a reference of no translucent object".into(),
        ));
    };
    let camera = first.camera_pose.map(|p| p.position).unwrap_or_else(|| {
        FrameParams::new(objects[0].0, first).map_or(Vec3::ZERO, |p| p.camera.position)
    });
    let mut out = first_image.clone();
    // The bake of no translucent object (`vnm_bake::Bake::empty`, a scene of opaque surfaces
    // only) is no object: its surfaces are indexed from 0.
    let count = objects.iter().filter(|(b, _)| !b.is_empty()).count() as f32;
    let mut depth = vec![f32::INFINITY; out.pixels.len()];
    for (k, (image, (bake, settings))) in images.iter().zip(objects).enumerate() {
        let placement = FrameParams::new(bake, settings)?.placement;
        for (i, p) in image.pixels.iter().enumerate() {
            if p.mask <= 0.5 {
                if k == 0 && p.object_id > 0.0 {
                    out.pixels[i].object_id = p.object_id + count - 1.0;
                }
                continue;
            }
            let at = placement.scene_point(Vec3::from(p.position));
            let d = at.distance(camera);
            if d < depth[i] {
                depth[i] = d;
                out.pixels[i] = crate::model::aov::AovPixel {
                    position: at.to_array(),
                    normal: placement.scene_direction(Vec3::from(p.normal)).to_array(),
                    object_id: k as f32,
                    ..*p
                };
            }
        }
    }
    Ok(out)
}
