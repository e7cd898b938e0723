//! CPU twin of the reflect pass (shaders/reflect.wgsl): the surface reflection of the light per
//! pixel of the camera G-buffer, [`crate::model::specular::specular_reflectance`] times the light's
//! irradiance, with the surface medium's ior and roughness from the frame's media uniforms,
//! dropped where the light map says the light does not reach the point; and the same term for
//! the reference, shadowed by ray casts instead ([`add_reflection`]).

use glam::{DVec3, Vec2, Vec3};

use crate::error::{RenderError, Result};
use crate::model::aov::Aovs;
use crate::model::frame_data::FrameData;
use crate::model::params::FrameParams;
use crate::model::specular::specular_reflectance;

/// The normal `n` (any length) as the reflect pass shades it: unit, turned to the viewer at
/// `v` (from the point towards the camera).
fn shading_normal(n: Vec3, v: Vec3) -> Vec3 {
    let n = n.normalize_or_zero();
    if n.dot(v) < 0.0 {
        -n
    } else {
        n
    }
}

/// Reflected radiance (rgb; alpha 1 on the object) at world point `x` of normal `n` in medium
/// `medium` (painter's index), for the frame `params` (camera, light, media), unshadowed.
pub fn reflect_at(params: &FrameParams, x: Vec3, n: Vec3, medium: usize) -> [f32; 4] {
    let Some(m) = params.media.medium.get(medium) else {
        return [0.0; 4];
    };
    let frame = &params.frame;
    let v = frame.camera_position - x;
    let l = params.lamp.towards(x);
    let k = specular_reflectance(shading_normal(n, v), v, l, m.ior, m.roughness)
        * params.lamp.falloff(x);
    let l = frame.irradiance * k;
    [l.x, l.y, l.z, 1.0]
}

/// Mirrors `lit_by_light_map` in shaders/reflect.wgsl: whether the light map's first surface
/// on the light ray through `x + 1.5 texels * n` is not nearer the light than that point by
/// more than half a texel (`n` unit, facing the light).
pub fn lit_by_light_map(data: &FrameData, x: Vec3, n: Vec3) -> bool {
    let frame = &data.params.frame;
    let m = frame.light_from_world;
    let ndc_per_world = Vec3::new(m.x_axis.x, m.y_axis.x, m.z_axis.x).length();
    let w = (m * x.extend(1.0)).w;
    let texel = 2.0 * w / (ndc_per_world * frame.light_map_size.x as f32);
    let q = x + n * (1.5 * texel);
    let (p, _) = data.params.light.ndc(q);
    let size = frame.light_map_size.x as f32;
    let t = (Vec2::new(p.x * 0.5 + 0.5, 0.5 - p.y * 0.5) * size).floor();
    if t.x < 0.0 || t.y < 0.0 || t.x >= size || t.y >= size {
        return true;
    }
    let first = data.light_position[t.y as usize * data.light_map as usize + t.x as usize];
    if first[3] <= 0.5 {
        return true;
    }
    (Vec3::from_slice(&first[..3]) - q).dot(data.params.lamp.towards(q)) <= 0.5 * texel
}

/// The reflect pass of `data`'s frame recomputed from its camera G-buffer and light map: per
/// pixel [`reflect_at`] where the G-buffer has a surface (position w = 1 + medium) and
/// [`lit_by_light_map`] and the opaque surfaces' shadow map
/// ([`super::ground::shadow_visibility`]) say the light reaches it, 0 elsewhere.
pub fn reflect_twin(data: &FrameData) -> Vec<[f32; 4]> {
    let camera = data.params.frame.camera_position;
    data.camera_position
        .iter()
        .zip(&data.camera_normal)
        .map(|(p, n)| {
            if p[3] <= 0.5 {
                return [0.0; 4];
            }
            let x = Vec3::from_slice(&p[..3]);
            let n = shading_normal(Vec3::from_slice(&n[..3]), camera - x);
            let medium = (p[3] - 1.0).round() as usize;
            let r = reflect_at(&data.params, x, n, medium);
            let shadowed =
                !lit_by_light_map(data, x, n) || super::ground::shadow_visibility(data, x) < 0.5;
            if r[..3].iter().any(|c| *c > 0.0) && shadowed {
                [0.0, 0.0, 0.0, 1.0]
            } else {
                r
            }
        })
        .collect()
}

/// Adds the surface reflection of the light of `params` to `aovs` (e.g. the reference's, which
/// hold the transmission term alone): per object pixel `reflect` gains [`reflect_at`] its
/// position, normal and medium, nothing where a ray from the point towards the light hits the
/// bake's exterior surface (the exact shadow), and `radiance = transmit + reflect`. Called once
/// per light of a frame, it sums their reflections.
pub fn add_reflection(aovs: &mut Aovs, bake: &vnm_bake::Bake, params: &FrameParams) -> Result<()> {
    let tracer = vnm_bake::MeshTracer::from_bake(bake)
        .map_err(|e| RenderError::InvalidBake(e.to_string()))?;
    // Ray origins leave the surface by a thousandth of a voxel.
    let offset = 1e-3 * bake.grid.voxel_size;
    for p in aovs.pixels.iter_mut() {
        let Some(medium) = p.medium.filter(|_| p.mask > 0.5) else {
            continue;
        };
        let (x, n) = (Vec3::from(p.position), Vec3::from(p.normal));
        let r = reflect_at(params, x, n, medium as usize);
        let shadowed = r[..3].iter().any(|c| *c > 0.0) && {
            let origin = x.as_dvec3() + n.as_dvec3().normalize_or(DVec3::Y) * offset;
            // Up to a point or spot light, past it for a directional one.
            let reach = params
                .lamp
                .position()
                .map(|l| origin.distance(l.as_dvec3()));
            tracer
                .first_hit(origin, params.lamp.towards(x).as_dvec3())
                .is_some_and(|hit| reach.is_none_or(|r| hit.t < r))
        };
        if !shadowed {
            p.reflect
                .iter_mut()
                .zip(&r[..3])
                .for_each(|(sum, r)| *sum += r);
        }
        p.radiance = [0, 1, 2].map(|c| p.transmit[c] + p.reflect[c]);
    }
    Ok(())
}
