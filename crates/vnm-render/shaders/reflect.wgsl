// Reflect pass (compute, one invocation per output pixel): the surface reflection of the
// directional light at the visible point x_out of the camera G-buffer, a GGX lobe with Smith's
// height-correlated visibility weighted by the dielectric Fresnel reflectance 1 - Ft, the same
// `fresnel_transmittance` the light and gather passes use (DESIGN §4, "Surface reflection").
// The highlight is shadowed by the light map: it is dropped where the light's first surface
// lies nearer the light than x_out (`lit_by_light_map`, normal offset of 1.5 light texels), and
// where the opaque surfaces' shadow map holds one between x_out and the light; the other
// translucent objects' coloured shadows tint it (casters.wgsl).
// Reads: camera position (w = 1 + medium), camera normal, light-map positions, the shadow map;
// frame and media uniforms.
// Writes: out_reflect (rgb radiance, alpha 1 on the object).
// CPU twin: crates/vnm-render/src/model/specular.rs (the lobe) and cpu/reflect.rs (per pixel).

#include "common.wgsl"
#include "reflect_targets.wgsl"
#include "ggx.wgsl"
#include "opaque_light.wgsl"
#include "casters.wgsl"

// F(eta, v.h) D(h) V(v, l) (n.l): reflected radiance per unit perpendicular irradiance.
fn specular_reflectance(n_in: vec3<f32>, v_in: vec3<f32>, l_in: vec3<f32>, eta: f32, roughness: f32) -> f32 {
    let v = normalize_or_zero(v_in);
    let l = normalize_or_zero(l_in);
    var n = normalize_or_zero(n_in);
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    let n_dot_l_raw = dot(n, l);
    if (!(n_dot_l_raw > 0.0)) {
        return 0.0;
    }
    let n_dot_l = min(n_dot_l_raw, 1.0);
    let n_dot_v = clamp(dot(n, v), 0.0, 1.0);
    let vl = v + l;
    var h = n;
    if (dot(vl, vl) > 1e-30) {
        h = vl * inverseSqrt(dot(vl, vl));
    }
    let n_dot_h = clamp(dot(n, h), 0.0, 1.0);
    let v_dot_h = clamp(dot(v, h), 0.0, 1.0);
    let alpha = ggx_alpha(roughness);
    let f = 1.0 - fresnel_transmittance(eta, v_dot_h);
    let c = cross(n, h);
    let value = f * ggx_distribution(n_dot_h, dot(c, c), alpha)
        * smith_visibility(n_dot_v, n_dot_l, alpha) * n_dot_l;
    // Finite and >= 0 (a NaN fails both comparisons).
    if (value >= 0.0 && value < 3.0e38) {
        return value;
    }
    return 0.0;
}

// Whether the light reaches `x` on a surface of normal `n` (facing the light): the light map's
// first surface on the light ray through q = x + 1.5 texels * n is not nearer the light than q
// by more than half a texel. The normal offset keeps a lit surface from shadowing itself at any
// light angle (its own plane lies at least 0.8 texel behind q along the ray).
fn lit_by_light_map(x: vec3<f32>, n: vec3<f32>) -> bool {
    let m = frame.light_from_world;
    let ndc_per_world = length(vec3<f32>(m[0].x, m[1].x, m[2].x));
    // A texel's world size at x (clip w is 1 for the orthographic camera).
    let w = (m * vec4<f32>(x, 1.0)).w;
    let texel = 2.0 * w / (ndc_per_world * f32(frame.light_map_size.x));
    let q = x + n * (1.5 * texel);
    let t = light_texel(light_ndc(q).xy);
    if (t.x < 0) {
        return true;
    }
    let first = textureLoad(light_position, t, 0);
    if (first.w <= 0.5) {
        return true;
    }
    return dot(first.xyz - q, towards_light(q)) <= 0.5 * texel;
}

@compute @workgroup_size(8, 8, 1)
fn cs_reflect(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= frame.output_size.x || gid.y >= frame.output_size.y) {
        return;
    }
    let px = vec2<i32>(gid.xy);
    let pos = textureLoad(cam_position, px, 0);
    if (pos.w <= 0.5) {
        textureStore(out_reflect, px, vec4<f32>(0.0));
        return;
    }
    let medium = media.medium[u32(round(pos.w - 1.0))];
    let v = frame.camera_position - pos.xyz;
    var n = normalize_or_zero(textureLoad(cam_normal, px, 0).xyz);
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    var k = specular_reflectance(n, v, towards_light(pos.xyz), medium.ior, medium.roughness)
        * light_falloff(pos.xyz);
    // Shadowed by the object itself (its light map) and by the opaque surfaces (their map).
    if (k > 0.0 && (!lit_by_light_map(pos.xyz, n) || shadow_visibility(pos.xyz) < 0.5)) {
        k = 0.0;
    }
    // The other objects' coloured shadows (1 without).
    var l = frame.irradiance * k;
    if (k > 0.0) {
        l = l * caster_transmittance(pos.xyz);
    }
    // The frame's lights before this one.
    if (frame.light_index > 0u) {
        l += textureLoad(previous_reflect, px, 0).rgb;
    }
    textureStore(out_reflect, px, vec4<f32>(l, 1.0));
}
