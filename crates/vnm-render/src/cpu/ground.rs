//! CPU twins of the ground pass (shaders/ground.wgsl): the plane's point under each pixel, the
//! opaque surfaces the camera sees, their shadow transmittance from the read-back light and
//! light-exit maps and the LUT, and the opaque surfaces' shadow map ([`ground_twin`]); the same
//! transmittance traced exactly through the meshes ([`super::exact_shadows`]) is the reference
//! the VNM shadow is tested against.

use crate::model::opaque_textures::srgb8_to_linear;
use glam::Vec3;

use crate::model::frame_data::FrameData;
use crate::model::gpu_data::GpuOpaqueMaterial;
use crate::model::ground::GROUND_ALBEDO;
use crate::model::limits::{NO_SURFACE, SENTINEL};
use crate::model::params::FrameParams;

/// The floor point seen through pixel `(x, y)` of the frame and its weight (the plane fades out
/// over its last fifth), or `None` where the ray misses the plane (mirrors `cs_ground`).
pub fn floor_point(
    bake: &vnm_bake::Bake,
    params: &FrameParams,
    size: (u32, u32),
    (x, y): (u32, u32),
) -> Option<(Vec3, f32)> {
    let origin = params.frame.camera_position;
    let dir = crate::model::view::camera_ray(params.frame.clip_from_world, size.0, size.1, x, y);
    floor_point_along(bake, params, origin, dir)
}

/// [`floor_point`] of the ray from `origin` along `dir` (a see-through path that leaves the
/// object).
pub(super) fn floor_point_along(
    bake: &vnm_bake::Bake,
    params: &FrameParams,
    origin: Vec3,
    dir: Vec3,
) -> Option<(Vec3, f32)> {
    crate::model::ground::GroundPlane::under(
        &bake.mesh.positions,
        params.placement.direction(Vec3::Y),
    )
    .hit(origin, dir)
}

/// Mirrors `shadow_transmittance`: the light-map and light-exit-map texels under floor point
/// `p`, the LUT's tau between their surface ids scaled to the chord, both Ft. A light bake reads
/// its light-space `table` instead (row s_exit at s_enter; the entry medium's sigma_t where the
/// table lacks the pair): pass the renderer's ([`crate::renderer::Renderer::tau_table`]).
pub fn shadow_from_maps(
    bake: &vnm_bake::Bake,
    data: &FrameData,
    table: Option<&crate::tables::tau_table::TauTable>,
    p: Vec3,
) -> Vec3 {
    let (q, w) = data.params.light.ndc(p);
    let Some((tx, ty)) = crate::model::view::light_map_texel(q, data.light_map).filter(|_| w > 0.0)
    else {
        return Vec3::ONE;
    };
    let i = ty * data.light_map as usize + tx;
    let (entry, exit) = (data.light_position[i], data.light_exit_position[i]);
    if entry[3] <= 0.5 || exit[3] <= 0.5 {
        return Vec3::ONE;
    }
    let (x_in, x_out) = (Vec3::from_slice(&entry[..3]), Vec3::from_slice(&exit[..3]));
    if (x_out - p).dot(data.params.lamp.towards(p)) <= 0.0 {
        return Vec3::ONE;
    }
    let ft = data.light_irradiance[i][3] * data.light_exit_ft[i][0];
    let (s_in, s_out) = (data.light_vnm[i], data.light_exit_id[i]);
    let media = &data.params.media;
    let mut sigma = media.medium[(entry[3] - 1.0).round() as usize].sigma_t;
    if s_in != SENTINEL && s_out != SENTINEL && s_in != s_out {
        let (a, b) = (s_in as usize, s_out as usize);
        let stored =
            Vec3::from(bake.surface_points[a]).distance(Vec3::from(bake.surface_points[b]));
        let length = |c: usize| match table {
            Some(t) => t.length(s_out, s_in, c),
            None => Some(bake.lut.length(a, b, c)),
        };
        if stored > 0.0 && (0..bake.lut.channels).all(|c| length(c).is_some()) {
            let mut tau = Vec3::ZERO;
            for c in 0..bake.lut.channels {
                tau += media.channel_sigma_t[c].truncate() * length(c).unwrap_or(0.0);
            }
            sigma = tau / stored;
        }
    }
    ft * (-sigma * x_in.distance(x_out)).exp()
}

/// Mirrors `shadow_visibility` (shaders/opaque_light.wgsl): 0 where the read-back shadow map
/// holds an opaque surface more than the bias above `p` towards the light, else 1 (1 without
/// opaque surfaces and outside the map).
pub fn shadow_visibility(data: &FrameData, p: Vec3) -> f32 {
    let frame = &data.params.frame;
    if frame.opaque_count == 0 || data.shadow_height.is_empty() {
        return 1.0;
    }
    let q = if frame.shadow_cube_far > 0.0 {
        use crate::model::cube_shadow as cube;
        let d = p - frame.light_position;
        cube::clip(
            cube::face(d),
            d,
            frame.shadow_cube_near,
            frame.shadow_cube_far,
        )
    } else {
        frame.shadow_from_world * p.extend(1.0)
    };
    let size = frame.shadow_map_size;
    let ndc = glam::Vec2::new(q.x, q.y) / q.w;
    let Some((tx, ty)) = crate::model::view::light_map_texel(ndc, size).filter(|_| q.w > 0.0)
    else {
        return 1.0;
    };
    let occluder = data.shadow_height[ty * size as usize + tx];
    let lamp = &data.params.lamp;
    if occluder > lamp.height(p) + lamp.shadow_bias_at(frame.shadow_bias, p) {
        0.0
    } else {
        1.0
    }
}

/// Mirrors `opaque_visibility`: [`shadow_visibility`] a texel and a half along the normal
/// `n`, turned to the light.
pub fn opaque_visibility(data: &FrameData, p: Vec3, n: Vec3) -> f32 {
    let lamp = &data.params.lamp;
    let texel = lamp.shadow_bias_at(data.params.frame.shadow_bias, p) / 1.5;
    let mut towards = n.try_normalize().unwrap_or(Vec3::Y);
    if towards.dot(lamp.towards(p)) < 0.0 {
        towards = -towards;
    }
    shadow_visibility(data, p + towards * (1.5 * texel))
}

/// The ground pass of `data`'s frame recomputed: per pixel, the opaque surface the camera sees
/// (rgb radiance, alpha 1) and, with the ground on, the floor point's radiance and weight where
/// it lies nearer (over the opaque surface behind its faded edge); on the object's pixels, the
/// same for what its see-through path meets (zero without one). The shadow is
/// [`shadow_from_maps`] and [`shadow_visibility`]'s; `ambient` is the radiance a white plane
/// reflects under the environment.
pub fn ground_twin(
    bake: &vnm_bake::Bake,
    data: &FrameData,
    table: Option<&crate::tables::tau_table::TauTable>,
    ambient: Vec3,
) -> Vec<[f32; 4]> {
    let (w, h) = (data.width, data.height);
    let frame = &data.params.frame;
    let lamp = &data.params.lamp;
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let i = (y * w + x) as usize;
            let pos = data.camera_position[i];
            // On the object's pixels, what lies behind it along the see-through path where the
            // frame has one (the see-through pass reads it); nothing without.
            let path = data.view_paths.get(i).filter(|_| pos[3] > 0.5);
            if pos[3] > 0.5 && path.is_none() {
                return [0.0; 4];
            }
            let shade_opaque = |p: Vec3, n: Vec3, v: Vec3, m: &GpuOpaqueMaterial| {
                let t = shadow_from_maps(bake, data, table, p) * opaque_visibility(data, p, n);
                let direct = crate::model::specular::opaque_reflectance(n, v, lamp.towards(p), m)
                    * frame.irradiance
                    * (lamp.falloff(p) * t);
                direct + (1.0 - m.metallic) * m.base_color * ambient
            };
            // The opaque surface seen, how far along the ray, and its radiance.
            let opaque = if pos[3] < -0.5 {
                let p = Vec3::from_slice(&pos[..3]);
                let n = Vec3::from_slice(&data.camera_normal[i][..3]);
                let m = data.opaque_materials[(-pos[3] - 1.0).round() as usize]
                    .textured(data.camera_texture_at(i));
                let v = frame.camera_position - p;
                Some((frame.camera_position.distance(p), shade_opaque(p, n, v, &m)))
            } else {
                path.filter(|p| p.hit_surface != NO_SURFACE).map(|path| {
                    let m = data.opaque_materials[path.hit_surface as usize]
                        .textured(srgb8_to_linear(path.hit_texture));
                    let l = shade_opaque(path.hit_point, path.hit_normal, -path.exit_dir, &m);
                    (path.exit_point.distance(path.hit_point), l)
                })
            };
            let behind = opaque.map_or([0.0; 4], |(_, l)| l.extend(1.0).to_array());
            if !data.settings.ground {
                return behind;
            }
            let (origin, floor) = match path {
                Some(path) => (
                    path.exit_point,
                    floor_point_along(bake, &data.params, path.exit_point, path.exit_dir),
                ),
                None => (
                    frame.camera_position,
                    floor_point(bake, &data.params, (w, h), (x, y)),
                ),
            };
            let Some((p, weight)) = floor else {
                return behind;
            };
            if opaque.is_some_and(|(d, _)| d <= origin.distance(p)) {
                return behind;
            }
            let t = shadow_from_maps(bake, data, table, p) * shadow_visibility(data, p);
            let up = data.params.placement.direction(Vec3::Y);
            let direct = frame.irradiance * lamp.towards(p).dot(up).max(0.0) * lamp.falloff(p) * t
                / std::f32::consts::PI;
            let plane = Vec3::from(GROUND_ALBEDO) * (direct + ambient);
            match opaque {
                Some((_, l)) => l.lerp(plane, weight).extend(1.0).to_array(),
                None => plane.extend(weight).to_array(),
            }
        })
        .collect()
}
