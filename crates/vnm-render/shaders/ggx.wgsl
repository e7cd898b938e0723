// The GGX (Trowbridge-Reitz) lobe's parts, shared by the reflect pass and the opaque surfaces'
// shading (ground.wgsl). CPU mirror: crates/vnm-render/src/model/specular.rs.

// Smallest perceptual roughness used: keeps the GGX peak 1 / (pi alpha^2) finite (MIN_ROUGHNESS).
const MIN_ROUGHNESS: f32 = 0.045;

fn ggx_alpha(roughness: f32) -> f32 {
    // NaN counts as 1 (select on a comparison that is false for NaN).
    let r = select(1.0, clamp(roughness, MIN_ROUGHNESS, 1.0), roughness == roughness);
    return r * r;
}

// GGX D(h), with |n x h|^2 from the cross product (no cancellation near the peak).
fn ggx_distribution(n_dot_h: f32, n_cross_h_sq: f32, alpha: f32) -> f32 {
    let a = n_dot_h * alpha;
    let k = alpha / (n_cross_h_sq + a * a);
    return k * k * (1.0 / PI);
}

// Smith's height-correlated visibility G2 / (4 n.v n.l) of GGX.
fn smith_visibility(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let lambda_v = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
    let lambda_l = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
    let sum = lambda_v + lambda_l;
    if (sum > 0.0) {
        return 0.5 / sum;
    }
    return 0.0;
}

fn normalize_or_zero(v: vec3<f32>) -> vec3<f32> {
    let l2 = dot(v, v);
    if (l2 > 1e-30) {
        return v * inverseSqrt(l2);
    }
    return vec3<f32>(0.0);
}
