//! The surface reflection of the light: a GGX (Trowbridge–Reitz) microfacet lobe with Smith's
//! height-correlated masking-shadowing, weighted by the dielectric Fresnel reflectance
//! `F = 1 - Ft` of the same [`fresnel_transmittance`] the transmission uses (DESIGN §4, "Surface
//! reflection"). Mirrors the functions of the same names in shaders/reflect.wgsl; the GPU pass
//! is tested against [`crate::cpu::reflect_twin`], which calls these.
//!
//! `roughness` is glTF's perceptual roughness; the GGX width is `alpha = roughness^2`, with the
//! roughness clamped to [`MIN_ROUGHNESS`]..=1 so that a mirror (roughness 0) stays finite in
//! f32: a directional light is a delta, and its mirror image would be one too.

use glam::Vec3;

use crate::model::optics::fresnel_transmittance;

/// Smallest roughness the lobe uses (Filament's `MIN_PERCEPTUAL_ROUGHNESS`): the peak of the
/// GGX distribution, `1 / (pi alpha^2)`, is then 7.8e4, far from f32 overflow.
pub const MIN_ROUGHNESS: f32 = 0.045;

/// The GGX width `alpha = r^2` of a perceptual roughness `r` (clamped to
/// [`MIN_ROUGHNESS`]..=1; NaN counts as 1).
pub fn ggx_alpha(roughness: f32) -> f32 {
    let r = if roughness.is_nan() {
        1.0
    } else {
        roughness.clamp(MIN_ROUGHNESS, 1.0)
    };
    r * r
}

/// The GGX normal distribution `D(h)` for the half vector `h` at cosine `n_dot_h` with the
/// normal, written with `|n x h|^2 = 1 - n_dot_h^2` computed from the cross product (no
/// cancellation near the peak, where `1 - n_dot_h^2` is smaller than f32's step at 1).
pub fn ggx_distribution(n_dot_h: f32, n_cross_h_sq: f32, alpha: f32) -> f32 {
    let a = n_dot_h * alpha;
    let k = alpha / (n_cross_h_sq + a * a);
    k * k * std::f32::consts::FRAC_1_PI
}

/// Smith's height-correlated visibility `V = G2 / (4 n_dot_v n_dot_l)` of GGX (Heitz 2014,
/// Eq. 99), for cosines in [0, 1]; finite wherever `n_dot_l > 0` or `n_dot_v > 0`.
pub fn smith_visibility(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let lambda_v = n_dot_l * (n_dot_v * n_dot_v * (1.0 - a2) + a2).sqrt();
    let lambda_l = n_dot_v * (n_dot_l * n_dot_l * (1.0 - a2) + a2).sqrt();
    let sum = lambda_v + lambda_l;
    if sum > 0.0 {
        0.5 / sum
    } else {
        0.0
    }
}

/// Radiance towards `v` reflected by a surface of normal `n` lit by a directional light from
/// `l` of unit perpendicular irradiance: `F(eta, v.h) D(h) V(v, l) (n.l)`. `n`, `v`, `l` need
/// not be unit; `n` is turned to `v`'s side. 0 when the light is behind the surface, when
/// `eta` is 1 (no reflectance) and for non-finite input; never NaN or inf.
pub fn specular_reflectance(n: Vec3, v: Vec3, l: Vec3, eta: f32, roughness: f32) -> f32 {
    let v = v.normalize_or_zero();
    let l = l.normalize_or_zero();
    let mut n = n.normalize_or_zero();
    if n.dot(v) < 0.0 {
        n = -n;
    }
    let n_dot_l = n.dot(l);
    // NaN (from non-finite input) is not > 0 either.
    if n_dot_l.is_nan() || n_dot_l <= 0.0 {
        return 0.0;
    }
    let n_dot_l = n_dot_l.min(1.0);
    let n_dot_v = n.dot(v).clamp(0.0, 1.0);
    let h = (v + l).normalize_or(n);
    let n_dot_h = n.dot(h).clamp(0.0, 1.0);
    let v_dot_h = v.dot(h).clamp(0.0, 1.0);
    let alpha = ggx_alpha(roughness);
    let f = 1.0 - fresnel_transmittance(eta, v_dot_h);
    let value = f
        * ggx_distribution(n_dot_h, n.cross(h).length_squared(), alpha)
        * smith_visibility(n_dot_v, n_dot_l, alpha)
        * n_dot_l;
    if value.is_finite() {
        value.max(0.0)
    } else {
        0.0
    }
}

/// The glTF metallic-roughness BRDF times `(n.l)` of an opaque surface of normal `n` (turned to
/// `v`'s side) seen from `v` and lit from `l`: radiance per unit perpendicular irradiance, rgb.
/// glTF 2.0's reference model (its Appendix B): Schlick's Fresnel `F` from
/// `F0 = mix(0.04, base, metallic)`, the specular `F D V` of [`ggx_distribution`] and
/// [`smith_visibility`], the diffuse `(1 - F) (1 - metallic) base / pi`. 0 when the light is
/// behind the surface and for non-finite input; never NaN. Mirrors `opaque_reflectance` in
/// shaders/ground.wgsl.
pub fn opaque_reflectance(
    n: Vec3,
    v: Vec3,
    l: Vec3,
    material: &crate::model::gpu_data::GpuOpaqueMaterial,
) -> Vec3 {
    let v = v.normalize_or_zero();
    let l = l.normalize_or_zero();
    let mut n = n.normalize_or_zero();
    if n.dot(v) < 0.0 {
        n = -n;
    }
    let n_dot_l = n.dot(l);
    if n_dot_l.is_nan() || n_dot_l <= 0.0 {
        return Vec3::ZERO;
    }
    let n_dot_l = n_dot_l.min(1.0);
    let n_dot_v = n.dot(v).clamp(0.0, 1.0);
    let h = (v + l).normalize_or(n);
    let n_dot_h = n.dot(h).clamp(0.0, 1.0);
    let v_dot_h = v.dot(h).clamp(0.0, 1.0);
    let alpha = ggx_alpha(material.roughness);
    let f0 = Vec3::splat(0.04).lerp(material.base_color, material.metallic);
    let f = f0 + (Vec3::ONE - f0) * (1.0 - v_dot_h).powi(5);
    let specular = f
        * ggx_distribution(n_dot_h, n.cross(h).length_squared(), alpha)
        * smith_visibility(n_dot_v, n_dot_l, alpha);
    let diffuse = (Vec3::ONE - f)
        * (1.0 - material.metallic)
        * material.base_color
        * std::f32::consts::FRAC_1_PI;
    let value = (diffuse + specular) * n_dot_l;
    if value.is_finite() {
        value.max(Vec3::ZERO)
    } else {
        Vec3::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Directional albedo of the lobe for light from `l` (the integral over outgoing directions
    /// `o` of `f(o, l) (n.o)`, the share of the incident flux that is reflected), by importance
    /// sampling the GGX half vectors on a stratified `m x m` grid: per sample the estimator is
    /// `F V 4 (n.o) (o.h) / (n.h)`, exact for every roughness (no peak to resolve), in f64.
    /// `fresnel` false sets F = 1 (the white furnace). Half vectors whose mirror direction falls
    /// below the horizon count as lost energy, as they are.
    fn albedo(cos_l: f64, eta: f32, roughness: f32, fresnel: bool, m: usize) -> f64 {
        let alpha = ggx_alpha(roughness) as f64;
        let n = glam::DVec3::Z;
        let l = glam::DVec3::new((1.0 - cos_l * cos_l).max(0.0).sqrt(), 0.0, cos_l);
        let mut sum = 0.0;
        for i in 0..m {
            for j in 0..m {
                let (u1, u2) = ((i as f64 + 0.5) / m as f64, (j as f64 + 0.5) / m as f64);
                // GGX half-vector sampling: tan^2 theta = alpha^2 u1 / (1 - u1).
                let t2 = alpha * alpha * u1 / (1.0 - u1);
                let cos_h = 1.0 / (1.0 + t2).sqrt();
                let sin_h = (1.0 - cos_h * cos_h).max(0.0).sqrt();
                let phi = 2.0 * std::f64::consts::PI * u2;
                let h = glam::DVec3::new(sin_h * phi.cos(), sin_h * phi.sin(), cos_h);
                let l_dot_h = l.dot(h);
                let o = 2.0 * l_dot_h * h - l;
                let n_dot_o = o.dot(n);
                if l_dot_h <= 0.0 || n_dot_o <= 0.0 {
                    continue;
                }
                let v = smith_visibility(n_dot_o as f32, cos_l as f32, alpha as f32) as f64;
                let f = if fresnel {
                    1.0 - fresnel_transmittance(eta, l_dot_h as f32) as f64
                } else {
                    1.0
                };
                sum += f * v * 4.0 * n_dot_o * l_dot_h / cos_h;
            }
        }
        sum / (m * m) as f64
    }

    #[test]
    fn white_furnace_albedo_is_at_most_one_and_one_for_a_mirror() {
        // Height-correlated Smith loses only the energy of multiple scattering: the albedo with
        // F = 1 is <= 1 for every roughness and angle, ~1 for a near-mirror, and falls with
        // roughness (to about 0.5 at grazing light for roughness 1).
        for roughness in [0.0, 0.1, 0.3, 0.5, 0.8, 1.0] {
            for cos_l in [1.0, 0.7, 0.3, 0.05] {
                let a = albedo(cos_l, 1.5, roughness, false, 256);
                assert!(a <= 1.0 + 1e-3, "roughness {roughness} cos {cos_l}: {a}");
                assert!(a > 0.2, "roughness {roughness} cos {cos_l}: {a}");
                if roughness <= MIN_ROUGHNESS && cos_l >= 0.3 {
                    assert!((a - 1.0).abs() < 2e-3, "mirror, cos {cos_l}: {a}");
                }
            }
        }
    }

    #[test]
    fn reflection_and_transmission_share_the_incident_flux() {
        // Reflected (the albedo with F) + transmitted (Ft at the light's angle, as the light
        // pass uses it) <= 1, and = 1 within 2e-3 for a near-mirror, for ior 1, 1.5 and 3.
        for eta in [1.0, 1.5, 3.0] {
            for roughness in [0.0, 0.2, 0.6, 1.0] {
                for cos_l in [1.0, 0.6, 0.2] {
                    let r = albedo(cos_l, eta, roughness, true, 256);
                    let t = fresnel_transmittance(eta, cos_l as f32) as f64;
                    assert!(r + t <= 1.0 + 1e-3, "eta {eta} r {roughness}: {r} + {t}");
                    if roughness == 0.0 {
                        assert!(
                            (r + t - 1.0).abs() < 2e-3,
                            "eta {eta} cos {cos_l}: {r} + {t}"
                        );
                    }
                    if eta == 1.0 {
                        assert!(r < 1e-6, "ior 1 reflects nothing: {r}");
                    }
                }
            }
        }
    }

    #[test]
    fn mirror_peak_and_edge_cases_are_finite() {
        let n = Vec3::Y;
        // Mirror configuration: the lobe peaks at D = 1/(pi alpha^2) there.
        let l = Vec3::new(0.6, 0.8, 0.0);
        let v = Vec3::new(-0.6, 0.8, 0.0);
        let peak = specular_reflectance(n, v, l, 1.5, 0.0);
        let alpha = ggx_alpha(0.0);
        let f = 1.0 - fresnel_transmittance(1.5, 0.8);
        let expected =
            f / (std::f32::consts::PI * alpha * alpha) * smith_visibility(0.8, 0.8, alpha) * 0.8;
        assert!(
            (peak - expected).abs() <= 1e-3 * expected,
            "{peak} vs {expected}"
        );
        assert!(specular_reflectance(n, v, l, 1.0, 0.0) < 1e-6, "ior 1");
        assert_eq!(
            specular_reflectance(n, v, -l, 1.5, 0.5),
            0.0,
            "light behind"
        );
        let grazing = [
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1e-7, 0.0),
            Vec3::new(-1.0, 1e-7, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::ZERO,
            Vec3::NAN,
        ];
        for a in grazing {
            for b in grazing {
                for roughness in [0.0, 1e-9, 0.5, 1.0, f32::NAN] {
                    for eta in [1.0, 1.5, 3.0] {
                        let value = specular_reflectance(n, a, b, eta, roughness);
                        assert!(
                            value.is_finite() && value >= 0.0,
                            "v {a} l {b} r {roughness} eta {eta}: {value}"
                        );
                    }
                }
            }
        }
    }
}
