//! The reference of a scene of several translucent objects ([`crate::objects`]): each object's
//! converged transmission term ([`super::reference_with_opaque`]'s integral) with the light
//! entering it taken through the other objects exactly ([`super::exact_shadow`]), summed over
//! the lights, and per pixel the nearest object's.

use glam::Vec3;

use super::exact_shadow::{shadow_tracer, ExactShadow};
use crate::error::{RenderError, Result};
use crate::model::aov::Aovs;
use crate::model::params::{FrameParams, RenderSettings};

/// The reference image of `objects` (each its bake and its settings, which share the camera:
/// set `camera_pose`, as [`crate::ObjectsRenderer`] does) among `opaque` surfaces, with a
/// `taps`-tap kernel: positions and normals in the scene's frame, `object_id` the object's
/// index (the opaque surfaces' after the objects), the transmission term only.
pub fn reference_objects(
    objects: &[(&vnm_bake::Bake, &RenderSettings)],
    opaque: &[vnm_bake::OpaqueSurface],
    taps: u32,
) -> Result<Aovs> {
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
                let mut s = (*s).clone();
                (s.light, s.irradiance) = (first.light, first.irradiance);
                s.extra_lights.clone_from(&first.extra_lights);
                s.lit_by(light).ok_or_else(|| {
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
    let images: Vec<Aovs> = images.into_iter().flatten().collect();
    let camera = first.camera_pose.map(|p| p.position).unwrap_or_else(|| {
        FrameParams::new(objects[0].0, first).map_or(Vec3::ZERO, |p| p.camera.position)
    });
    let mut out = images[0].clone();
    let count = objects.len() as f32;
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
