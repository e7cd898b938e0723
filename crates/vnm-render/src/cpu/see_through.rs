//! CPU twin of the see-through pass (shaders/see_through.wgsl) from a frame's camera paths
//! ([`see_through_twin`]), and the see-through term of the reference, whose paths are traced by
//! the same [`crate::view_paths::ViewPathTracer`] ([`add_see_through`]).

use glam::Vec3;

use crate::error::{RenderError, Result};
use crate::model::aov::Aovs;
use crate::model::env_prefilter::PrefilteredEnv;
use crate::model::frame_data::FrameData;
use crate::model::gpu_data::{GpuOpaqueMaterial, GpuViewPath, MediaUniforms};
use crate::model::limits::NO_SURFACE;
use crate::model::params::{FrameParams, RenderSettings};
use crate::view_paths::{ViewPathKey, ViewPathTracer};

/// What the environment looks like to a see-through path: the prefiltered map, its frame
/// ([`FrameParams::env_from_object`]) and intensity; `None` when the frame shows no
/// environment (the paths then see black).
#[derive(Clone, Copy)]
pub struct SeenEnvironment<'a> {
    /// The prefiltered environment.
    pub env: &'a PrefilteredEnv,
    /// Its directions from the frame's.
    pub env_from_object: glam::Mat3,
    /// Linear factor on it.
    pub intensity: f32,
    /// Whether surfaces reflect it (`RenderSettings::environment`).
    pub reflects: bool,
}

impl<'a> SeenEnvironment<'a> {
    /// The environment of a frame of `settings` (`None` when it shows none).
    pub fn of(
        env: &'a PrefilteredEnv,
        settings: &RenderSettings,
        params: &FrameParams,
    ) -> Option<Self> {
        (settings.environment || settings.background).then_some(Self {
            env,
            env_from_object: params.env_from_object,
            intensity: settings.env_intensity,
            reflects: settings.environment,
        })
    }
}

/// What a path sees after it leaves the object, at one pixel.
#[derive(Clone, Copy, Default)]
pub struct Behind<'a> {
    /// The environment (`None`: black).
    pub env: Option<SeenEnvironment<'a>>,
    /// The ground pass's output at the pixel, where the frame has one: what the path meets,
    /// over the environment by its alpha.
    pub ground: Option<[f32; 4]>,
    /// The opaque surfaces' materials, whose reflection of the environment a path that meets
    /// one sees (`None` in frames that draw the ground plane, which may lie in front).
    pub opaque: Option<&'a [GpuOpaqueMaterial]>,
}

/// The see-through pass at one object pixel whose surface medium is `surface` (painter's
/// index): rgb `L_see`, alpha its weight over the VNM term.
pub fn see_through_at(
    path: &GpuViewPath,
    surface: usize,
    media: &MediaUniforms,
    behind: Behind<'_>,
) -> [f32; 4] {
    let Behind {
        env: seen,
        ground,
        opaque,
    } = behind;
    let medium = media.medium[surface];
    let weight = 1.0 - medium.scatter;
    let sky = match seen {
        Some(s) => {
            let d = s.env_from_object * path.exit_dir;
            s.env.specular(d, medium.roughness) * s.intensity
        }
        None => Vec3::ZERO,
    };
    let behind = match ground {
        Some(g) => sky.lerp(Vec3::new(g[0], g[1], g[2]), g[3]),
        None => sky,
    };
    // An opaque surface the path meets reflects the environment (`seen_reflection`).
    let reflection = match (seen, opaque) {
        (Some(s), Some(materials)) if s.reflects && path.hit_surface != NO_SURFACE => {
            crate::model::env_prefilter::opaque_environment(
                s.env,
                path.hit_normal,
                -path.exit_dir,
                &materials[path.hit_surface as usize].textured(
                    crate::model::opaque_textures::srgb8_to_linear(path.hit_texture),
                ),
                s.env_from_object,
            ) * s.intensity
        }
        _ => Vec3::ZERO,
    };
    let l = path.throughput * (-path.tau(media)).exp() * (behind + reflection);
    let l = if l.is_finite() && l.min_element() >= 0.0 {
        l
    } else {
        Vec3::ZERO
    };
    l.extend(weight).to_array()
}

/// The see-through pass of `data`'s frame recomputed from its camera G-buffer and the paths it
/// uploaded (all zero off the object), with the ground pass's output where the frame has one;
/// `None` when the frame had no see-through term.
pub fn see_through_twin(data: &FrameData, env: &PrefilteredEnv) -> Option<Vec<[f32; 4]>> {
    if data.view_paths.is_empty() {
        return None;
    }
    let seen = SeenEnvironment::of(env, &data.settings, &data.params);
    Some(
        data.camera_position
            .iter()
            .zip(&data.view_paths)
            .enumerate()
            .map(|(i, (p, path))| {
                if p[3] <= 0.5 {
                    return [0.0; 4];
                }
                let surface = (p[3] - 1.0).round() as usize;
                let behind = Behind {
                    env: seen,
                    ground: data.ground.get(i).copied(),
                    opaque: (!data.settings.ground).then_some(&data.opaque_materials[..]),
                };
                see_through_at(path, surface, &data.params.media, behind)
            })
            .collect(),
    )
}

/// Adds the see-through term to `aovs` (the reference's, of `bake` with `settings` among the
/// `opaque` surfaces; the reference has no ground plane): traces the camera's paths with the
/// renderer's tracer, each on to the opaque surfaces as placed, which it sees shaded as the
/// reference shades them ([`super::reference_surroundings`]; with the object's own coloured
/// shadow, not other objects'), else the environment; per object pixel sets `see_through`,
/// `view_tau`, `transmit = (1 - w) transmit + w L_see` and `radiance = transmit + reflect`.
/// Does nothing when the frame has no see-through term ([`RenderSettings::sees_through`]).
pub fn add_see_through(
    aovs: &mut Aovs,
    bake: &vnm_bake::Bake,
    settings: &RenderSettings,
    opaque: &[vnm_bake::OpaqueSurface],
    env: Option<&PrefilteredEnv>,
) -> Result<()> {
    if !settings.sees_through() {
        return Ok(());
    }
    let params = FrameParams::new(bake, settings)?;
    let tracer = vnm_bake::MeshTracer::from_bake(bake)
        .map_err(|e| RenderError::InvalidBake(e.to_string()))?;
    let key = ViewPathKey::of(settings, &params, 0);
    let geometry = settings.placed_opaque(opaque, bake, &params.placement)?;
    let surfaces = crate::view_paths::opaque_tracer(&geometry);
    let paths = ViewPathTracer::new(&tracer, bake)?
        .with_opaque(surfaces.as_ref(), &geometry)
        .trace_image(&key);
    // What each path that leaves meets behind the object, as the ground pass shades it.
    let ground = match opaque.is_empty() {
        true => None,
        false => {
            let rays: Vec<Option<(glam::DVec3, glam::DVec3)>> = aovs
                .pixels
                .iter()
                .zip(&paths.paths)
                .map(|(p, path)| {
                    (p.mask > 0.5 && path.end == crate::view_paths::PathEnd::Left)
                        .then_some((path.exit_point, path.exit_dir))
                })
                .collect();
            Some(super::reference_surroundings::reference_behind_paths(
                &[(bake, settings)],
                opaque,
                env,
                &rays,
            )?)
        }
    };
    let seen = env.and_then(|e| SeenEnvironment::of(e, settings, &params));
    for (i, (p, path)) in aovs.pixels.iter_mut().zip(&paths.paths).enumerate() {
        let Some(medium) = p.medium.filter(|_| p.mask > 0.5) else {
            continue;
        };
        let path = path.to_gpu();
        let behind = Behind {
            env: seen,
            ground: ground.as_ref().map(|g| g[i]),
            opaque: Some(&geometry.materials[..]),
        };
        let see = see_through_at(&path, medium as usize, &params.media, behind);
        let w = see[3];
        p.see_through = [see[0], see[1], see[2]];
        p.view_tau = path.tau(&params.media).to_array();
        p.transmit = [0, 1, 2].map(|c| p.transmit[c] * (1.0 - w) + see[c] * w);
        p.radiance = [0, 1, 2].map(|c| p.transmit[c] + p.reflect[c]);
    }
    Ok(())
}
