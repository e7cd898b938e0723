//! CPU twin of the environment pass (shaders/environment.wgsl): the environment reflected by
//! every visible point of the camera G-buffer ([`crate::model::env_prefilter::reflect_environment`]
//! with the surface medium's ior and roughness) and, elsewhere, the environment in the camera
//! ray's direction; and the same terms for the reference ([`add_environment`],
//! [`background`]).

use glam::Vec3;

use crate::model::aov::Aovs;
use crate::model::env_prefilter::{reflect_environment, PrefilteredEnv};
use crate::model::frame_data::FrameData;
use crate::model::params::{FrameParams, RenderSettings};
use crate::model::view::camera_ray;

/// The environment reflected at world point `x` of normal `n` in medium `medium` (painter's
/// index) for the frame `params`, as `settings` rotates and scales the environment.
pub fn environment_at(
    env: &PrefilteredEnv,
    settings: &RenderSettings,
    params: &FrameParams,
    x: Vec3,
    n: Vec3,
    medium: usize,
) -> Vec3 {
    let Some(m) = params.media.medium.get(medium) else {
        return Vec3::ZERO;
    };
    let v = params.frame.camera_position - x;
    reflect_environment(env, n, v, m.ior, m.roughness, params.env_from_object)
        * settings.env_intensity
}

/// The background of every pixel of the frame (the environment along its camera ray, scaled
/// by the intensity), row-major; all zero when `settings.background` is off.
pub fn background(
    env: &PrefilteredEnv,
    settings: &RenderSettings,
    params: &FrameParams,
) -> Vec<Vec3> {
    let (w, h) = (settings.width, settings.height);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            if !settings.background {
                return Vec3::ZERO;
            }
            let d = camera_ray(params.frame.clip_from_world, w, h, x, y);
            env.sky.sample(params.env_from_object * d) * settings.env_intensity
        })
        .collect()
}

/// The environment pass of `data`'s frame recomputed from its camera G-buffer: on object
/// pixels [`environment_at`] (0 when `settings.environment` is off) with alpha 1, on opaque
/// surfaces their lobe's reflection
/// ([`crate::model::env_prefilter::opaque_environment`]) with alpha 1, elsewhere [`background`]
/// with alpha 0.
pub fn environment_twin(data: &FrameData, env: &PrefilteredEnv) -> Vec<[f32; 4]> {
    let settings = &data.settings;
    let behind = background(env, settings, &data.params);
    data.camera_position
        .iter()
        .zip(&data.camera_normal)
        .zip(behind)
        .enumerate()
        .map(|(i, ((p, n), bg))| {
            if p[3] < -0.5 {
                if !settings.environment {
                    return [0.0, 0.0, 0.0, 1.0];
                }
                let m = &data.opaque_materials[(-p[3] - 1.0).round() as usize]
                    .textured(data.camera_texture_at(i));
                let x = Vec3::from_slice(&p[..3]);
                let v = data.params.frame.camera_position - x;
                let l = crate::model::env_prefilter::opaque_environment(
                    env,
                    Vec3::from_slice(&n[..3]),
                    v,
                    m,
                    data.params.env_from_object,
                ) * settings.env_intensity;
                return l.extend(1.0).to_array();
            }
            if p[3] <= 0.5 {
                return bg.extend(0.0).to_array();
            }
            if !settings.environment {
                return [0.0, 0.0, 0.0, 1.0];
            }
            let x = Vec3::from_slice(&p[..3]);
            let medium = (p[3] - 1.0).round() as usize;
            let l = environment_at(
                env,
                settings,
                &data.params,
                x,
                Vec3::from_slice(&n[..3]),
                medium,
            );
            l.extend(1.0).to_array()
        })
        .collect()
}

/// Adds the environment's reflection to `aovs` (e.g. the reference's): per object pixel
/// `reflect += environment_at(...)` and `radiance = transmit + reflect`.
pub fn add_environment(
    aovs: &mut Aovs,
    env: &PrefilteredEnv,
    settings: &RenderSettings,
    params: &FrameParams,
) {
    for p in aovs.pixels.iter_mut() {
        let Some(medium) = p.medium.filter(|_| p.mask > 0.5) else {
            continue;
        };
        let l = environment_at(
            env,
            settings,
            params,
            Vec3::from(p.position),
            Vec3::from(p.normal),
            medium as usize,
        );
        p.reflect = [0, 1, 2].map(|c| p.reflect[c] + l[c]);
        p.radiance = [0, 1, 2].map(|c| p.transmit[c] + p.reflect[c]);
    }
}
