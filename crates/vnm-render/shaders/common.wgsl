// Shared by the light, camera and gather passes: the generated constants, uniform structs and
// frame bindings (crates/vnm-render/src/model/gpu_data.rs, bindings.rs), the vertex layout and optics.

#include "gpu_types.wgsl"
#include "frame_bindings.wgsl"

// Mirrors `GpuVertex` (crates/vnm-render/src/model/gpu_data.rs); the naga test checks it.
struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) medium: u32,
    // An opaque surface's texture coordinate (0 on the object).
    @location(3) uv: vec2<f32>,
}

struct Varyings {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) @interpolate(flat) medium: u32,
    @location(3) uv: vec2<f32>,
}

fn transform_vertex(v: VertexIn, clip_from_world: mat4x4<f32>) -> Varyings {
    var out: Varyings;
    out.clip = clip_from_world * vec4<f32>(v.position, 1.0);
    out.world = v.position;
    out.normal = v.normal;
    out.medium = v.medium;
    out.uv = v.uv;
    return out;
}

// Texel of the light maps under light NDC point `q` (y down, as the light pass rasterizes), or
// (-1, -1) outside the map. Mirrored on the CPU by the twins and the tau table's pair search.
fn light_texel(q: vec2<f32>) -> vec2<i32> {
    let size = vec2<f32>(frame.light_map_size);
    let t = floor(vec2<f32>(q.x * 0.5 + 0.5, 0.5 - q.y * 0.5) * size);
    if (any(t < vec2<f32>(0.0)) || any(t >= size)) {
        return vec2<i32>(-1);
    }
    return vec2<i32>(t);
}

// Light NDC xy of world point `x` (y up) and its clip w (1 under a directional light's
// orthographic camera). Mirrored by `LightView::ndc`.
fn light_ndc(x: vec3<f32>) -> vec3<f32> {
    let c = frame.light_from_world * vec4<f32>(x, 1.0);
    return vec3<f32>(c.xy / c.w, c.w);
}

// Unit vector from `x` towards the light. Mirrored by `Light::towards`.
fn towards_light(x: vec3<f32>) -> vec3<f32> {
    if (frame.light_type == LIGHT_DIRECTIONAL) {
        return frame.light_dir;
    }
    return safe_normalize(frame.light_position - x);
}

// The share of `frame.irradiance` reaching `x` on a surface facing the light: 1 for a
// directional light; for a point or spot light 1/d^2, times glTF's range window and a spot's
// cone (crates/vnm-render/src/model/light.rs). Mirrored by `Light::falloff`.
fn light_falloff(x: vec3<f32>) -> f32 {
    if (frame.light_type == LIGHT_DIRECTIONAL) {
        return 1.0;
    }
    let d = frame.light_position - x;
    let d2 = max(dot(d, d), 1e-12);
    var f = 1.0 / d2;
    if (frame.light_range > 0.0) {
        let r = d2 / (frame.light_range * frame.light_range);
        let w = clamp(1.0 - r * r, 0.0, 1.0);
        f *= w * w;
    }
    if (frame.light_type == LIGHT_SPOT) {
        let cos_axis = dot(frame.spot_axis, -d / sqrt(d2));
        let a = clamp(cos_axis * frame.spot_scale + frame.spot_offset, 0.0, 1.0);
        f *= a * a;
    }
    return f;
}

// How high `p` lies towards the light: dot(p, light_dir) for a directional light, minus its
// distance from a point or spot light.
fn light_height(p: vec3<f32>) -> f32 {
    if (frame.light_type == LIGHT_DIRECTIONAL) {
        return dot(p, frame.light_dir);
    }
    return -distance(p, frame.light_position);
}

// How far above `p` an occluder must lie to shadow it: `frame.shadow_bias` world units under a
// directional light, that per unit distance from a point or spot light (a texel and a half).
fn shadow_bias_at(p: vec3<f32>) -> f32 {
    if (frame.light_type == LIGHT_DIRECTIONAL) {
        return frame.shadow_bias;
    }
    return frame.shadow_bias * distance(p, frame.light_position);
}

// A point light's cube shadow map (crates/vnm-render/src/model/cube_shadow.rs): the face of
// direction `d` from the light, 0..=5 for +x, -x, +y, -y, +z, -z.
fn cube_face(d: vec3<f32>) -> u32 {
    let a = abs(d);
    if (a.x >= a.y && a.x >= a.z) {
        return select(1u, 0u, d.x >= 0.0);
    }
    if (a.y >= a.z) {
        return select(3u, 2u, d.y >= 0.0);
    }
    return select(5u, 4u, d.z >= 0.0);
}

// Face `f`'s (s, t, m) of `d`: m the distance along its axis, s/m and t/m in [-1, 1] on it.
fn cube_face_coords(f: u32, d: vec3<f32>) -> vec3<f32> {
    switch f {
        case 0u: { return vec3<f32>(-d.z, d.y, d.x); }
        case 1u: { return vec3<f32>(d.z, d.y, -d.x); }
        case 2u: { return vec3<f32>(d.x, -d.z, d.y); }
        case 3u: { return vec3<f32>(d.x, d.z, -d.y); }
        case 4u: { return vec3<f32>(d.x, d.y, d.z); }
        default: { return vec3<f32>(-d.x, d.y, -d.z); }
    }
}

// The atlas clip position of offset `d` from the light on face `f` (its cell: column f % 3,
// row f / 3), its depth the face's perspective over the cube's near..far.
fn cube_clip(f: u32, d: vec3<f32>) -> vec4<f32> {
    let c = cube_face_coords(f, d);
    let col = f32(f % 3u);
    let row = f32(f / 3u);
    let near = frame.shadow_cube_near;
    let far = frame.shadow_cube_far;
    return vec4<f32>(
        (c.x + c.z * (2.0 * col - 2.0)) / 3.0,
        (c.y + c.z * (2.0 * row - 1.0)) / 2.0,
        (c.z - near) * far / (far - near),
        c.z,
    );
}

fn safe_normalize(v: vec3<f32>) -> vec3<f32> {
    let l2 = dot(v, v);
    if (l2 > 1e-30) {
        return v * inverseSqrt(l2);
    }
    return vec3<f32>(0.0, 1.0, 0.0);
}

// 1 - Fresnel reflectance of an unpolarized ray entering a dielectric of relative index `eta`,
// `cos_i` the cosine with the normal on the exterior side. 0 at grazing; never NaN.
fn fresnel_transmittance(eta_in: f32, cos_in: f32) -> f32 {
    let eta = max(eta_in, 1e-3);
    let cos_i = clamp(abs(cos_in), 0.0, 1.0);
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0) {
        return 0.0;
    }
    let cos_t = sqrt(1.0 - sin2_t);
    let rs_den = cos_i + eta * cos_t;
    let rp_den = eta * cos_i + cos_t;
    if (rs_den <= 0.0 || rp_den <= 0.0) {
        return 0.0;
    }
    let rs = (cos_i - eta * cos_t) / rs_den;
    let rp = (eta * cos_i - cos_t) / rp_den;
    return clamp(1.0 - 0.5 * (rs * rs + rp * rp), 0.0, 1.0);
}

// The linear colour of sRGB-encoded RGBA8 `code` (red in the lowest byte, as `pack4x8unorm`
// packs it; alpha unused). CPU mirror: `vnm_bake::srgb_to_linear`.
fn srgb8_to_linear(code: u32) -> vec3<f32> {
    let c = unpack4x8unorm(code).rgb;
    return select(c / 12.92, pow((c + 0.055) / 1.055, vec3<f32>(2.4)), c > vec3<f32>(0.04045));
}

// Linear `rgb` as an sRGB-encoded RGBA8 word, alpha 255 (`srgb8_to_linear` reads it). CPU
// mirror: `model::opaque_textures::srgb8_code`.
fn linear_to_srgb8(rgb: vec3<f32>) -> u32 {
    let c = clamp(rgb, vec3<f32>(0.0), vec3<f32>(1.0));
    let e = select(c * 12.92, 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055, c > vec3<f32>(0.0031308));
    return pack4x8unorm(vec4<f32>(e, 1.0));
}
