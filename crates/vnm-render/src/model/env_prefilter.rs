//! The environment prefiltered for roughness (split-sum's first sum, docs/DECISIONS.md "Environment"),
//! and its reflection by a dielectric surface.
//!
//! For a reflected direction `R` and roughness `r` the prefiltered radiance is the GGX-weighted
//! mean of the environment around `R`, with the split-sum assumption `n = v = R`:
//!
//! `P(R, r) = ∫ L(l) D(h) (R.l)+ dl / ∫ D(h) (R.l)+ dl`, `h = (R + l) / |R + l|`, `alpha = r^2`,
//!
//! computed by brute force over the texels of a downsampled copy of the map ([`ggx_filtered`])
//! for the levels `r = 0.25, 0.5, 0.75, 1` ([`LEVEL_ROUGHNESS`]) at [`LEVEL_WIDTH`] x
//! [`LEVEL_HEIGHT`], with the full map itself as level `r = 0`; other roughnesses blend the two
//! nearest levels linearly. The weights are normalised, so a constant environment `L` gives
//! `P = L` at every roughness, exactly.
//!
//! The surface reflects `F(n.v) P(R, r)` with `F = 1 - Ft`, the dielectric Fresnel of the
//! transmission ([`crate::model::optics::fresnel_transmittance`]) at the viewing angle: the split sum's
//! second factor taken as the Fresnel reflectance itself instead of a DFG table, so that the
//! environment's reflected and the light's transmitted weights are the same `F` and `1 - F`
//! (docs/DECISIONS.md, "Environment reflection"). A constant environment `L` reflects `F L`.
//!
//! The diffuse level ([`PrefilteredEnv::diffuse`]) is the radiance a white Lambertian surface
//! of normal `n` reflects under the environment, `(1/pi) ∫ L(l) (n.l)+ dl`, normalised the same
//! way (the ground plane's ambient term). Mirrored by shaders/env_lookup.wgsl.

use glam::Vec3;
use rayon::prelude::*;

use crate::model::env_map::{direction_of_uv, EnvMap};
use crate::model::optics::fresnel_transmittance;
use crate::model::specular::{ggx_alpha, ggx_distribution};

/// Width of each prefiltered level, texels.
pub const LEVEL_WIDTH: u32 = 128;
/// Height of each prefiltered level, texels.
pub const LEVEL_HEIGHT: u32 = 64;
/// Roughness of the prefiltered specular levels (level 0, roughness 0, is the map itself).
pub const LEVEL_ROUGHNESS: [f32; 4] = [0.25, 0.5, 0.75, 1.0];
/// Largest width of the map kept as level 0 (the background and mirror reflections).
pub const MAX_SKY_WIDTH: u32 = 4096;

/// Source resolution each level integrates over (its lobe spans several texels of it).
const LEVEL_SOURCE: [(u32, u32); 4] = [(128, 64), (64, 32), (32, 16), (32, 16)];
/// Source resolution of the diffuse level.
const DIFFUSE_SOURCE: (u32, u32) = (32, 16);

/// Texel centres of a map as unit directions with their solid angles.
fn texel_directions(map: &EnvMap) -> Vec<(Vec3, f32)> {
    let (w, h) = (map.width as f32, map.height as f32);
    let band = 2.0 * std::f32::consts::PI / w * std::f32::consts::PI / h;
    (0..map.height)
        .flat_map(|j| {
            (0..map.width).map(move |i| {
                let v = (j as f32 + 0.5) / h;
                let d = direction_of_uv((i as f32 + 0.5) / w, v);
                (d, band * (std::f32::consts::PI * v).sin())
            })
        })
        .collect()
}

/// `P(R, r)` of `source` by brute force over its texels (see the module docs).
pub fn ggx_filtered(source: &EnvMap, r: Vec3, roughness: f32) -> Vec3 {
    filtered(&texel_directions(source), &source.texels, r, roughness)
}

fn filtered(dirs: &[(Vec3, f32)], texels: &[[f32; 3]], r: Vec3, roughness: f32) -> Vec3 {
    let r = r.normalize_or(Vec3::Y);
    let alpha = ggx_alpha(roughness);
    let (mut sum, mut weight) = (Vec3::ZERO, 0.0f32);
    for ((l, omega), t) in dirs.iter().zip(texels) {
        let cos = r.dot(*l);
        if cos <= 0.0 {
            continue;
        }
        let h = (r + *l).normalize();
        let w = ggx_distribution(r.dot(h), r.cross(h).length_squared(), alpha) * cos * omega;
        sum += Vec3::from(*t) * w;
        weight += w;
    }
    if weight > 0.0 {
        sum / weight
    } else {
        Vec3::ZERO
    }
}

/// `(1/pi) ∫ L (n.l)+ dl / ((1/pi) ∫ (n.l)+ dl)` of `source` by brute force.
fn diffuse_filtered(dirs: &[(Vec3, f32)], texels: &[[f32; 3]], n: Vec3) -> Vec3 {
    let (mut sum, mut weight) = (Vec3::ZERO, 0.0f32);
    for ((l, omega), t) in dirs.iter().zip(texels) {
        let w = n.dot(*l).max(0.0) * omega;
        sum += Vec3::from(*t) * w;
        weight += w;
    }
    if weight > 0.0 {
        sum / weight
    } else {
        Vec3::ZERO
    }
}

/// A level of `LEVEL_WIDTH x LEVEL_HEIGHT` texels, each `value(direction)`, rows in parallel.
fn level(value: impl Fn(Vec3) -> Vec3 + Sync) -> EnvMap {
    let (w, h) = (LEVEL_WIDTH, LEVEL_HEIGHT);
    let texels = (0..h)
        .into_par_iter()
        .flat_map_iter(|j| {
            let value = &value;
            (0..w).map(move |i| {
                let d = direction_of_uv((i as f32 + 0.5) / w as f32, (j as f32 + 0.5) / h as f32);
                value(d).to_array()
            })
        })
        .collect();
    EnvMap {
        width: w,
        height: h,
        texels,
    }
}

/// An environment ready for shading: the map (level 0), the specular levels and the diffuse
/// level, every texel within what a 16-bit float holds (the GPU copy is Rgba16Float).
#[derive(Clone, Debug, PartialEq)]
pub struct PrefilteredEnv {
    /// The map at up to [`MAX_SKY_WIDTH`] texels wide: the background and roughness 0.
    pub sky: EnvMap,
    /// The specular levels of [`LEVEL_ROUGHNESS`], then the diffuse level: five maps of
    /// [`LEVEL_WIDTH`] x [`LEVEL_HEIGHT`].
    pub levels: Vec<EnvMap>,
}

impl PrefilteredEnv {
    /// Prefilters `map` (about 0.1 s on two cores).
    pub fn new(map: &EnvMap) -> Self {
        let map = map.clamped_to_half();
        let sky = if map.width > MAX_SKY_WIDTH {
            map.resampled(MAX_SKY_WIDTH, MAX_SKY_WIDTH / 2)
        } else {
            map.clone()
        };
        let mut levels: Vec<EnvMap> = LEVEL_ROUGHNESS
            .iter()
            .zip(LEVEL_SOURCE)
            .map(|(&roughness, (w, h))| {
                let source = map.resampled(w, h);
                let dirs = texel_directions(&source);
                level(|d| filtered(&dirs, &source.texels, d, roughness))
            })
            .collect();
        let source = map.resampled(DIFFUSE_SOURCE.0, DIFFUSE_SOURCE.1);
        let dirs = texel_directions(&source);
        levels.push(level(|n| diffuse_filtered(&dirs, &source.texels, n)));
        Self { sky, levels }
    }

    /// `P(d, roughness)`: the two levels around `roughness` blended linearly, each sampled
    /// bilinearly; the roughness is clamped to [0, 1] and NaN counts as 1. Mirrors
    /// `env_specular` in shaders/env_lookup.wgsl.
    pub fn specular(&self, d: Vec3, roughness: f32) -> Vec3 {
        let r = if roughness.is_nan() {
            1.0
        } else {
            roughness.clamp(0.0, 1.0)
        };
        let t = r * LEVEL_ROUGHNESS.len() as f32;
        let k = (t.floor() as usize).min(LEVEL_ROUGHNESS.len() - 1);
        let f = t - k as f32;
        let at = |level: usize| {
            if level == 0 {
                self.sky.sample(d)
            } else {
                self.levels[level - 1].sample(d)
            }
        };
        let a = at(k);
        if f > 0.0 {
            a.lerp(at(k + 1), f)
        } else {
            a
        }
    }

    /// Radiance a white Lambertian surface of normal `n` reflects (the diffuse level).
    pub fn diffuse(&self, n: Vec3) -> Vec3 {
        self.levels[LEVEL_ROUGHNESS.len()].sample(n)
    }
}

/// The environment reflected towards `v` (from the point to the viewer) by a dielectric surface
/// of normal `n` (turned to `v`), relative index `eta` and `roughness`, the environment's
/// directions `env_from_object` of the frame's: `F(n.v) P(R, r)` with `R` the mirror direction of
/// `v`. Finite and >= 0 for any input (0 for ior 1; the normal is used when `v` is degenerate).
pub fn reflect_environment(
    env: &PrefilteredEnv,
    n: Vec3,
    v: Vec3,
    eta: f32,
    roughness: f32,
    env_from_object: glam::Mat3,
) -> Vec3 {
    let v = v.normalize_or_zero();
    let mut n = n.normalize_or(Vec3::Y);
    if n.dot(v) < 0.0 {
        n = -n;
    }
    let n_dot_v = n.dot(v).clamp(0.0, 1.0);
    let f = 1.0 - fresnel_transmittance(eta, n_dot_v);
    if f.is_nan() || f <= 0.0 {
        return Vec3::ZERO;
    }
    let r = (2.0 * n_dot_v * n - v).normalize_or(n);
    let l = env.specular(env_from_object * r, roughness) * f;
    if l.is_finite() {
        l.max(Vec3::ZERO)
    } else {
        Vec3::ZERO
    }
}

/// The environment reflected towards `v` by an opaque surface of normal `n` (turned to `v`)
/// of `material`, the environment's directions `env_from_object` of the frame's: `F P(R, roughness)` with
/// Schlick's `F = F0 + (1 - F0) (1 - n.v)^5`, `F0 = mix(0.04, base, metallic)` (the diffuse part
/// is the ground pass's). Finite and >= 0 for any input. Mirrors `opaque_environment` in
/// shaders/env_lookup.wgsl.
pub fn opaque_environment(
    env: &PrefilteredEnv,
    n: Vec3,
    v: Vec3,
    material: &crate::model::gpu_data::GpuOpaqueMaterial,
    env_from_object: glam::Mat3,
) -> Vec3 {
    let v = v.normalize_or_zero();
    let mut n = n.normalize_or(Vec3::Y);
    if n.dot(v) < 0.0 {
        n = -n;
    }
    let n_dot_v = n.dot(v).clamp(0.0, 1.0);
    let f0 = Vec3::splat(0.04).lerp(material.base_color, material.metallic);
    let f = f0 + (Vec3::ONE - f0) * (1.0 - n_dot_v).powi(5);
    let r = (2.0 * n_dot_v * n - v).normalize_or(n);
    let l = env.specular(env_from_object * r, material.roughness) * f;
    if l.is_finite() {
        l.max(Vec3::ZERO)
    } else {
        Vec3::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_environment_reflects_f_times_l_at_any_roughness() {
        // Exact up to the f32 rounding of the normalised sums and the level blend (1e-5).
        let l = Vec3::new(0.75, 2.0, 0.125);
        let env = PrefilteredEnv::new(&EnvMap::constant(64, 32, l.to_array()));
        let n = Vec3::Y;
        for roughness in [0.0, 0.1, 0.25, 0.4, 0.5, 0.9, 1.0, f32::NAN] {
            for cos in [1.0f32, 0.7, 0.2, 1e-3] {
                let v = Vec3::new((1.0 - cos * cos).sqrt(), cos, 0.0);
                for eta in [1.0, 1.33, 1.5, 3.0] {
                    let got = reflect_environment(
                        &env,
                        n,
                        v,
                        eta,
                        roughness,
                        glam::Mat3::from_rotation_y(0.5),
                    );
                    let f = 1.0 - fresnel_transmittance(eta, cos);
                    let want = l * f;
                    assert!(
                        (got - want).abs().max_element() <= 1e-5 * l.max_element(),
                        "r {roughness} cos {cos} eta {eta}: {got} vs {want}"
                    );
                }
            }
        }
        // ior 1 reflects nothing.
        assert_eq!(
            reflect_environment(&env, n, Vec3::ONE, 1.0, 0.3, glam::Mat3::IDENTITY),
            Vec3::ZERO
        );
        assert!((env.diffuse(Vec3::X) - l).abs().max_element() < 1e-6 * 2.0);
    }

    #[test]
    fn levels_match_a_brute_force_integral_of_the_full_map() {
        // The studio (strips of radiance 7 over a sky of 0.5) at full resolution, integrated
        // directly at the level roughnesses and between them, against the prefiltered lookup.
        // Tolerance: 4 % of the reference plus 0.02 absolute (the levels integrate a
        // downsampled map and are sampled bilinearly; between levels the blend is linear in
        // roughness, which overestimates a bright strip's peak between levels: 20 % there; measured
        // 17 % at roughness 0.4 on the overhead bar).
        let studio = EnvMap::studio();
        let env = PrefilteredEnv::new(&studio);
        let full = texel_directions(&studio);
        let dirs = [
            crate::model::view::direction_from_az_el(-60.0, 35.0),
            crate::model::view::direction_from_az_el(-45.0, 20.0),
            crate::model::view::direction_from_az_el(10.0, 5.0),
            crate::model::view::direction_from_az_el(180.0, 68.0),
            crate::model::view::direction_from_az_el(120.0, -40.0),
        ];
        let mut worst = 0.0f32;
        for (roughness, rel) in [
            (0.25, 0.04),
            (0.5, 0.04),
            (0.75, 0.04),
            (1.0, 0.04),
            (0.4, 0.2),
            (0.6, 0.2),
        ] {
            for d in dirs {
                let want = filtered(&full, &studio.texels, d, roughness);
                let got = env.specular(d, roughness);
                let err = (got - want).abs().max_element();
                worst = worst.max(err / want.max_element());
                assert!(
                    err <= rel * want.max_element() + 0.02,
                    "r {roughness} d {d}: {got} vs {want}"
                );
            }
        }
        assert!(worst > 0.0, "the comparison compares something");
        // Level 0 is the map itself.
        let d = crate::model::view::direction_from_az_el(-60.0, 35.0);
        assert_eq!(env.specular(d, 0.0), studio.sample(d));
        // Diffuse: the key strip lights a normal towards it more than one away from it.
        let towards = env.diffuse(crate::model::view::direction_from_az_el(-60.0, 30.0));
        let away = env.diffuse(crate::model::view::direction_from_az_el(120.0, -30.0));
        assert!(towards.x > 2.0 * away.x, "{towards} {away}");
    }

    #[test]
    fn grazing_and_degenerate_input_stays_finite() {
        let env = PrefilteredEnv::new(&EnvMap::studio());
        let dirs = [
            Vec3::X,
            Vec3::new(1.0, 1e-7, 0.0),
            Vec3::new(-1.0, 1e-7, 0.0),
            Vec3::Y,
            -Vec3::Y,
            Vec3::ZERO,
            Vec3::NAN,
        ];
        for n in dirs {
            for v in dirs {
                for roughness in [0.0, 1e-9, 0.5, 1.0, f32::NAN] {
                    for eta in [1.0, 1.5, 3.0] {
                        let l = reflect_environment(
                            &env,
                            n,
                            v,
                            eta,
                            roughness,
                            glam::Mat3::from_rotation_y(0.8),
                        );
                        assert!(
                            l.is_finite() && l.min_element() >= 0.0,
                            "n {n} v {v} r {roughness} eta {eta}: {l}"
                        );
                    }
                }
            }
        }
    }
}
