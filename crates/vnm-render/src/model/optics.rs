//! Optics shared by the CPU twins and the reference; mirrors shaders/common.wgsl.

/// `1 - F` for unpolarized light entering a dielectric of relative index `eta` at exterior
/// cosine `cos_i` (sign ignored). Exact Fresnel equations; 0 at grazing and under total internal
/// reflection; never NaN. Mirrors `fresnel_transmittance` in shaders/common.wgsl.
pub fn fresnel_transmittance(eta: f32, cos_i: f32) -> f32 {
    let eta = eta.max(1e-3);
    let cos_i = cos_i.abs().clamp(0.0, 1.0);
    if cos_i.is_nan() {
        return 0.0;
    }
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 0.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs_den = cos_i + eta * cos_t;
    let rp_den = eta * cos_i + cos_t;
    if rs_den <= 0.0 || rp_den <= 0.0 {
        return 0.0;
    }
    let rs = (cos_i - eta * cos_t) / rs_den;
    let rp = (eta * cos_i - cos_t) / rp_den;
    (1.0 - 0.5 * (rs * rs + rp * rp)).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fresnel_known_values() {
        // Normal incidence: F = ((eta - 1) / (eta + 1))^2 = 0.04 for eta 1.5.
        assert!((fresnel_transmittance(1.5, 1.0) - 0.96).abs() < 1e-6);
        assert_eq!(fresnel_transmittance(1.0, 0.3), 1.0);
        for eta in [1.0, 1.5, 3.0, 0.5] {
            for cos in [0.0, 1e-8, 0.5, 1.0, -1.0, f32::NAN] {
                let t = fresnel_transmittance(eta, cos);
                assert!(
                    t.is_finite() && (0.0..=1.0).contains(&t),
                    "eta {eta} cos {cos}: {t}"
                );
            }
            assert_eq!(fresnel_transmittance(eta, 0.0), 0.0);
        }
    }
}
